//! The cell masses against the amplitude's CDF P(A ≤ t) = P(M, M t²/Ω_A) (exact routes:
//! integer, narrow and wide non-integer shapes), and a convolution's masses against the
//! law of a sum whose CDF is known in closed form.

use super::*;
use crate::numerics::gamma_p;

fn cdf(law: &AmplitudeLaw, c: f64, t: f64) -> f64 {
    gamma_p(law.shape, law.shape * (t / c).powi(2) / law.spread)
}

/// Integer shapes and narrow components: every cell mass equals the CDF difference at its
/// edges to rounding; a wide non-integer component keeps its total mass on the grid exactly
/// and its cell masses within O(dt²) of the CDF differences.
#[test]
fn cell_masses_are_the_cdf_differences() {
    for &(m, c, dt, n, tol) in &[
        (2.0, 1.0, 0.01, 600, 1e-13),
        (1.0, 0.7, 0.05, 200, 1e-13),
        (0.8, 1.0, 0.2, 40, 1e-13),
        (2.5, 1.3, 0.002, 4000, 1e-6),
    ] {
        let laws = [AmplitudeLaw::new(m, 1.0, 1.0)];
        let sc = [Scale {
            c,
            w: 1.0,
            state: 0,
        }];
        let got = mixture_masses(&sc, &laws, dt, n);
        let mut worst: f64 = 0.0;
        for (j, &g) in got.iter().enumerate() {
            let want = cdf(&laws[0], c, (j + 1) as f64 * dt) - cdf(&laws[0], c, j as f64 * dt);
            worst = worst.max((g - want).abs());
        }
        assert!(worst < tol, "m = {m}: worst cell error {worst:e}");
        let total: f64 = got.iter().sum();
        assert!(
            (total - cdf(&laws[0], c, n as f64 * dt)).abs() < 1e-12,
            "m = {m}: {total}"
        );
    }
}

/// Two Rayleigh amplitudes (M = 1, Ω_A = 1): the cell masses of their convolution, read at
/// t_j = (j + 1)·dt (each term rounded to its cell's midpoint), match the CDF of A₁ + A₂
/// computed by quadrature of P(A₁ ≤ t − a)·f_{A₂}(a) to O(dt²).
#[test]
fn convolved_masses_match_the_sum_law() {
    let laws = [AmplitudeLaw::new(1.0, 1.0, 1.0)];
    let (dt, n) = (0.002, 4000);
    let one = mixture_masses(
        &[Scale {
            c: 1.0,
            w: 1.0,
            state: 0,
        }],
        &laws,
        dt,
        n,
    );
    let mut conv = Convolver::new(n);
    let mut spec = conv.spectrum(&one);
    let g = conv.spectrum(&one);
    for (x, y) in spec.iter_mut().zip(&g) {
        *x *= y;
    }
    let sum = masses_from_spectrum(&mut conv, spec, n);
    let gl = crate::numerics::GaussLegendre::new(32);
    for &t in &[0.5, 1.0, 1.77, 3.0] {
        // P(A₁ + A₂ ≤ t) = ∫₀ᵗ f(a)·F(t − a) da, f(a) = 2a e^{−a²}, F(x) = 1 − e^{−x²}.
        let want = gl.integrate(0.0, t, |a| {
            2.0 * a * (-a * a).exp() * (1.0 - (-(t - a).powi(2)).exp())
        });
        // Cells whose point (j + 1)·dt is ≤ t, the last one half.
        let j = (t / dt).round() as usize - 1;
        let got: f64 = sum[..j].iter().sum::<f64>() + 0.5 * sum[j];
        assert!((got - want).abs() < 1e-5, "t = {t}: {got} vs {want}");
    }
}
