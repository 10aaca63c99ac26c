//! The conditional success probability of one drop against independent computations: the
//! closed form against adaptive quadrature and the lattice route, the lattice route against
//! a conditional Monte Carlo that integrates one serving amplitude analytically and against
//! 16× finer lattices, the Gil–Pelaez interference CDF against a direct quadrature of
//! the Gil–Pelaez integral.

use super::*;
use crate::numerics::gamma_q;
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, Gamma};

/// A random drop: `k` serving terms, `n` interferers with path gains of a PPP-like spread
/// (the nearest interferer within a few times the serving scale, the far ones falling off
/// like u^{−α/2}), shapes from `shapes`.
fn random_drop(
    rng: &mut ChaCha8Rng,
    k: usize,
    n: usize,
    shapes: &[f64],
    alpha: f64,
) -> (Vec<ServingTerm>, Vec<InterferingTerm>) {
    let mut u = 0.0;
    let mut gains = Vec::new();
    for _ in 0..(k + n) {
        u += -(1.0 - rng.random::<f64>()).ln();
        gains.push((u + 0.3 * rng.random::<f64>()).powf(-alpha / 2.0));
    }
    let pick = |rng: &mut ChaCha8Rng| shapes[rng.random_range(0..shapes.len())];
    let serving = gains[..k]
        .iter()
        .map(|&g| {
            let m = pick(rng);
            let antennas = f64::from(rng.random_range(1..=2u32));
            ServingTerm {
                power_scale: g / m,
                shape: antennas * m,
            }
        })
        .collect();
    let interferers = gains[k..]
        .iter()
        .map(|&g| {
            let m = pick(rng);
            InterferingTerm {
                scale: g / m,
                shape: m,
            }
        })
        .collect();
    (serving, interferers)
}

/// Conditional Monte Carlo of P(S > θ(I + σ²)): the first serving amplitude integrated
/// analytically, P(X_1 > v − R) = Q(M_1, (v − R)²/s_1) for v = √(θ(I + σ²)) > R, the other
/// amplitudes and the interferers' powers drawn; mean and standard error.
fn conditional_mc(
    serving: &[ServingTerm],
    interferers: &[InterferingTerm],
    theta: f64,
    noise: f64,
    draws: usize,
    seed: u64,
) -> (f64, f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let sd: Vec<Gamma<f64>> = serving[1..]
        .iter()
        .map(|s| Gamma::new(s.shape, s.power_scale).unwrap())
        .collect();
    let id: Vec<Gamma<f64>> = interferers
        .iter()
        .map(|t| Gamma::new(t.shape, t.scale).unwrap())
        .collect();
    let (mut s1, mut s2) = (0.0, 0.0);
    for _ in 0..draws {
        let r: f64 = sd.iter().map(|g| g.sample(&mut rng).sqrt()).sum();
        let i: f64 = id.iter().map(|g| g.sample(&mut rng)).sum();
        let v = (theta * (i + noise)).sqrt();
        let x = if v <= r {
            1.0
        } else {
            gamma_q(serving[0].shape, (v - r).powi(2) / serving[0].power_scale)
        };
        s1 += x;
        s2 += x * x;
    }
    let n = draws as f64;
    let m = s1 / n;
    (m, ((s2 / n - m * m).max(0.0) / n).sqrt())
}

/// The closed form (one serving term, integer shape) against adaptive quadrature over the
/// law of one Gamma interferer with noise: P_s = ∫ Q(M, θ(y + σ²)/s) f_I(y) dy.
#[test]
fn closed_form_matches_quadrature_over_one_interferer() {
    for &(m_s, m_i, p, theta, noise) in &[
        (1.0, 1.0, 0.5, 1.0, 0.0),
        (2.0, 2.0, 0.3, 3.0, 0.1),
        (6.0, 0.5, 1.2, 0.2, 0.05),
        (16.0, 3.3, 0.05, 10.0, 0.02),
    ] {
        let cs = ConditionalSuccess::new(&[theta], noise).unwrap();
        let serving = [ServingTerm {
            power_scale: 1.0 / m_s,
            shape: m_s,
        }];
        let inter = [InterferingTerm {
            scale: p,
            shape: m_i,
        }];
        let mut out = [0.0];
        let ev = cs
            .evaluate(&serving, &inter, &mut ConditionalWork::default(), &mut out)
            .unwrap();
        assert!(ev.closed_form);
        let ln_norm = crate::numerics::ln_gamma(m_i) + m_i * p.ln();
        let f = |y: f64| {
            if y <= 0.0 {
                return 0.0;
            }
            let dens = ((m_i - 1.0) * y.ln() - y / p - ln_norm).exp();
            dens * gamma_q(m_s, theta * (y + noise) * m_s)
        };
        let want =
            crate::numerics::integrate_to_infinity("reference", f, 0.0, p * m_i, 1e-12, 1e-15)
                .unwrap();
        assert!(
            (out[0] - want).abs() < 1e-10,
            "M = {m_s}, m = {m_i}: {} vs {want}",
            out[0]
        );
    }
}

/// The lattice route against the closed form on random drops without CoMP (every
/// serving shape an integer): the measured error of the general route, ≤ 1e-6 (the per-drop
/// accuracy the engine states).
#[test]
fn lattice_route_matches_the_closed_form() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let th = [0.1, 0.5, 1.0, 3.16, 10.0];
    let mut worst: f64 = 0.0;
    let mut work = ConditionalWork::default();
    for case in 0..24 {
        let n = [0, 1, 3, 20, 200][case % 5];
        let noise = if case % 3 == 0 { 0.02 } else { 0.0 };
        let (serving, inter) = random_drop(&mut rng, 1, n, &[1.0, 2.0, 3.0], 3.0);
        let cs = ConditionalSuccess::new(&th, noise).unwrap();
        let mut closed = vec![0.0; th.len()];
        let mut lattice = vec![0.0; th.len()];
        let ev = cs
            .evaluate(&serving, &inter, &mut work, &mut closed)
            .unwrap();
        assert!(ev.closed_form);
        if n == 0 && noise == 0.0 {
            continue;
        }
        let ev = cs
            .general(&serving, &inter, &mut work, &mut lattice, START_CELLS)
            .unwrap();
        for (a, b) in closed.iter().zip(&lattice) {
            worst = worst.max((a - b).abs());
        }
        assert!(
            closed
                .iter()
                .zip(&lattice)
                .all(|(a, b)| (a - b).abs() < 1e-6),
            "case {case} (n = {n}, M = {}): {closed:?} vs {lattice:?}, {ev:?}",
            serving[0].shape
        );
    }
    eprintln!("worst |lattice − closed form| = {worst:e}");
}

/// The lattice route for CoMP sets (k = 2…6, non-integer shapes, noise, no interferer)
/// against the conditional Monte Carlo (within 4σ + 1e-6) and against lattices 16 times finer
/// (within 1e-6: the stated accuracy).
#[test]
fn lattice_route_matches_conditional_monte_carlo_and_finer_lattices() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let th = [0.3, 1.0, 5.0];
    let mut work = ConditionalWork::default();
    let (mut worst_fine, mut worst_z): (f64, f64) = (0.0, 0.0);
    for case in 0..10 {
        let k = 2 + case % 5;
        let n = [0, 2, 8, 60, 300][case % 5];
        let noise = if case % 2 == 0 { 0.05 } else { 0.0 };
        let (serving, inter) = random_drop(&mut rng, k, n, &[0.5, 1.0, 1.7, 2.0, 4.4], 2.8);
        let cs = ConditionalSuccess::new(&th, noise).unwrap();
        let mut got = vec![0.0; th.len()];
        let ev = cs.evaluate(&serving, &inter, &mut work, &mut got).unwrap();
        let mut fine = vec![0.0; th.len()];
        cs.general(&serving, &inter, &mut work, &mut fine, 16 * ev.cells)
            .unwrap();
        for (j, &t) in th.iter().enumerate() {
            worst_fine = worst_fine.max((got[j] - fine[j]).abs());
            assert!(
                (got[j] - fine[j]).abs() < 1e-6,
                "case {case}, θ = {t}: {} vs finer {}",
                got[j],
                fine[j]
            );
            let (mc, se) = conditional_mc(&serving, &inter, t, noise, 200_000, 100 + case as u64);
            let z = (got[j] - mc).abs() / se.max(1e-12);
            worst_z = worst_z.max(if se > 0.0 { z } else { 0.0 });
            assert!(
                (got[j] - mc).abs() < 4.0 * se + 1e-6,
                "case {case} (k = {k}, n = {n}), θ = {t}: {} vs MC {mc} ± {se}",
                got[j]
            );
        }
    }
    eprintln!(
        "worst |Δ| against 16× finer lattices {worst_fine:e}, worst |z| against MC {worst_z:.2}"
    );
}

/// F_I(y) by direct quadrature of the Gil–Pelaez integral
/// ½ − (1/π)∫₀^∞ Im[e^{−iωy}φ(ω)]/ω dω (20-point Gauss–Legendre panels a quarter of the
/// shortest oscillation or decay scale wide, up to the ω where |φ| ≤ 1e-14): independent of
/// the FFT grid, the aliasing period, the far power series and the interpolation.
fn gil_pelaez_quadrature(inter: &[InterferingTerm], y: f64) -> f64 {
    use num_complex::Complex64;
    let phi = |w: f64| -> Complex64 {
        inter
            .iter()
            .map(|t| -(Complex64::new(1.0, -w * t.scale)).ln() * t.shape)
            .sum::<Complex64>()
            .exp()
    };
    let p_max = inter.iter().map(|t| t.scale).fold(0.0, f64::max);
    let mut top = 1.0 / p_max;
    while phi(top).norm() > 1e-14 {
        top *= 1.5;
    }
    let width = 0.25 * (std::f64::consts::TAU / y).min(1.0 / p_max);
    let panels = (top / width).ceil() as usize;
    let gl = crate::numerics::GaussLegendre::new(20);
    let mut acc = 0.0;
    for i in 0..panels {
        let (a, b) = (i as f64 * width, (i + 1) as f64 * width);
        acc += gl.integrate(a, b, |w| {
            (Complex64::from_polar(1.0, -w * y) * phi(w)).im / w
        });
    }
    0.5 - acc / std::f64::consts::PI
}

/// The Gil–Pelaez interference CDF (FFT grid, Hermite interpolation) against a direct
/// quadrature of the Gil–Pelaez integral at points of its grid and between them, within 1e-8
/// (the method's bound is ≈ 4e-9), for drops of many and of few interferers.
#[test]
fn gil_pelaez_cdf_matches_direct_quadrature() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut worst: f64 = 0.0;
    for case in 0..8 {
        let n = [5, 40, 450, 12][case % 4];
        let (_, inter) = random_drop(&mut rng, 1, n, &[1.0, 2.0, 0.8, 3.0], 3.2);
        let mut work = gp::GpWork::default();
        let cdf = gp::interference_cdf(&inter, &mut work).expect("within the budget");
        let mean: f64 = inter.iter().map(|t| t.shape * t.scale).sum();
        for i in (1..60).step_by(3) {
            let y = mean * (0.2 + 0.05 * f64::from(i) + 0.0123);
            let want = gil_pelaez_quadrature(&inter, y);
            let got = cdf.hermite.eval(y).clamp(0.0, 1.0);
            worst = worst.max((got - want).abs());
            assert!(
                (got - want).abs() < 1e-8,
                "n = {n}, y = {y}: {got} vs {want}"
            );
        }
    }
    eprintln!("worst |FFT Gil–Pelaez − direct quadrature| = {worst:e}");
}

/// A drop of one interferer with m = 0.5 (|φ| ~ ω^{−1/2}: beyond the Gil–Pelaez budget) goes
/// through the pointwise inversion and still matches the closed form and the conditional
/// Monte Carlo.
#[test]
fn few_interferers_of_small_shape_take_the_pointwise_inversion() {
    let inter = [InterferingTerm {
        scale: 0.8,
        shape: 0.5,
    }];
    let mut work = ConditionalWork::default();
    assert!(gp::interference_cdf(&inter, &mut work.gp).is_none());
    let th = [0.5, 2.0];
    let cs = ConditionalSuccess::new(&th, 0.0).unwrap();
    // k = 1, M = 2: against the closed form.
    let one = [ServingTerm {
        power_scale: 0.5,
        shape: 2.0,
    }];
    let (mut a, mut b) = (vec![0.0; 2], vec![0.0; 2]);
    cs.evaluate(&one, &inter, &mut work, &mut a).unwrap();
    cs.general(&one, &inter, &mut work, &mut b, START_CELLS)
        .unwrap();
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() < 1e-6, "{x} vs {y}");
    }
    // k = 3 against the conditional Monte Carlo.
    let three = [
        ServingTerm {
            power_scale: 0.5,
            shape: 2.0,
        },
        ServingTerm {
            power_scale: 0.2,
            shape: 1.0,
        },
        ServingTerm {
            power_scale: 0.1,
            shape: 0.5,
        },
    ];
    cs.evaluate(&three, &inter, &mut work, &mut a).unwrap();
    for (j, &t) in th.iter().enumerate() {
        let (mc, se) = conditional_mc(&three, &inter, t, 0.0, 200_000, 3);
        assert!(
            (a[j] - mc).abs() < 4.0 * se + 1e-6,
            "θ = {t}: {} vs {mc} ± {se}",
            a[j]
        );
    }
}

/// Bad input is a typed error naming the parameter; a drop with neither interferer nor
/// noise succeeds with probability 1.
#[test]
fn bad_drops_are_typed_errors() {
    assert!(ConditionalSuccess::new(&[0.0], 0.0).is_err());
    assert!(ConditionalSuccess::new(&[1.0], -1.0).is_err());
    let cs = ConditionalSuccess::new(&[1.0], 0.0).unwrap();
    let mut w = ConditionalWork::default();
    let mut out = [0.0];
    let e = cs
        .evaluate(&[], &[], &mut w, &mut out)
        .unwrap_err()
        .to_string();
    assert!(e.contains("serving terms"), "{e}");
    let bad = [ServingTerm {
        power_scale: f64::NAN,
        shape: 1.0,
    }];
    let e = cs
        .evaluate(&bad, &[], &mut w, &mut out)
        .unwrap_err()
        .to_string();
    assert!(e.contains("power scale"), "{e}");
    let two = [ServingTerm {
        power_scale: 1.0,
        shape: 2.0,
    }; 2];
    cs.evaluate(&two, &[], &mut w, &mut out).unwrap();
    assert_eq!(out[0], 1.0);
}
