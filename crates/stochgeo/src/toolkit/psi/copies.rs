//! The interference table's sums for b independent fading copies per interferer: the
//! Laplace functional of (I_1, …, I_b), b interference sums over the same interferer positions
//! with independent Gamma(m) fading each, at a common real point s, and its Taylor
//! coefficients there (the meta distribution's moments, `crate::meta`).
//!
//! For an interferer of mean-normalised path gain p (the table's node) the b copies contribute
//! E[e^{−s Σ_l p g_l}] = (1 + sp)^{−mb}, so the joint Laplace transform is
//! exp(−Ψ_e(s)), Ψ_e(s) = ∫ [1 − (1 + s p)^{−e}] Λ(dp) with the exponent e = m·b: the table's
//! own functional with m replaced by e (b = 1 is [`InterferenceTable::log_laplace`]'s Ψ).
//! Around s the b copies' variables separate: with x = sp/(1 + sp),
//! (1 + s(1 − τ_l)p)^{−m} = (1 + sp)^{−m}(1 − τ_l x)^{−m}, so the Taylor coefficients of
//! −Ψ at (s(1 − τ_1), …, s(1 − τ_b)) are products of the univariate binomial coefficients
//! times the sums W_j = ∫ (1 + sp)^{−e} x^j Λ(dp) of this module, all non-negative.

use super::InterferenceTable;
use num_complex::Complex64;

/// Ψ_e(s) and W_1..W_J of one table at one s for one exponent e (all dimensionless).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct CopySums {
    /// Ψ_e(s) = Σ jac·(1 − (1 + s p)^{−e}) (the analytic tail by its expansion).
    pub(crate) psi: f64,
    /// W_j = Σ jac·(1 + s p)^{−e}·x^j, x = s p/(1 + s p), for j = 1..=J (index j − 1).
    pub(crate) w: Vec<f64>,
}

impl InterferenceTable {
    /// [`CopySums`] at real s ≥ 0 (≤ the table's s_max, 1/W) for each exponent of
    /// `exponents` (any real e: e = m·b for b copies, e = −m for b = −1), with W_j up to
    /// j = `jmax`. One ln(1 + s p) and the powers of x per node serve every exponent.
    ///
    /// Method: every node explicitly, 1 − (1 + z)^{−e} as −expm1(−e·ln_1p z) (no cancellation
    /// at small z); the table's analytic tail (where s_max·p < 1e-6) by the two-term
    /// expansions 1 − (1 + z)^{−e} ≈ e z − e(e + 1)z²/2 and (1 + z)^{−e}x^j ≈ z^j(1 − (e + j)z),
    /// integrated in closed form (relative error ≤ (|e| + j + 1)²·1e-12 of terms that are
    /// themselves small against the sums).
    pub(crate) fn copy_sums(&self, s: f64, exponents: &[f64], jmax: usize) -> Vec<CopySums> {
        let mut out: Vec<CopySums> = exponents
            .iter()
            .map(|_| CopySums {
                psi: 0.0,
                w: vec![0.0; jmax],
            })
            .collect();
        let mut xp = vec![0.0; jmax];
        for &(jac, p) in &self.nodes {
            let z = s * p;
            let l = z.ln_1p();
            let x = z / (1.0 + z);
            let mut acc = 1.0;
            for v in &mut xp {
                acc *= x;
                *v = acc;
            }
            for (o, &e) in out.iter_mut().zip(exponents) {
                let el = -e * l;
                o.psi -= jac * el.exp_m1();
                let r = jac * el.exp();
                for (w, &v) in o.w.iter_mut().zip(&xp) {
                    *w += r * v;
                }
            }
        }
        if !self.tails.is_empty() {
            let (m, so) = (self.m, s * self.omega);
            let lin = self.tail_lin;
            let quad = self.tail_quad * 2.0 * m / (m + 1.0);
            // ∫ p^j over the tails: (Ω/m)^j Σ πλ·wt·∫ w^{−jα/2} dw.
            let pow_int = |j: usize| -> f64 {
                let q = (self.omega / m).powi(j as i32);
                self.tails
                    .iter()
                    .map(|&(wt, wc, wend)| {
                        self.pil
                            * wt
                            * q
                            * Self::power_integral(j as f64 * self.alpha / 2.0, wc, wend)
                    })
                    .sum()
            };
            let p_int: Vec<f64> = (0..=jmax + 1).map(pow_int).collect();
            for (o, &e) in out.iter_mut().zip(exponents) {
                o.psi += e / m * so * lin - e * (e + 1.0) / (2.0 * m * m) * so * so * quad;
                for (j, w) in o.w.iter_mut().enumerate() {
                    let j = j + 1;
                    let sj = s.powi(j as i32);
                    *w += sj * p_int[j] - (e + j as f64) * sj * s * p_int[j + 1];
                }
            }
        }
        out
    }

    /// Ψ_e(s) for a complex exponent e at real s ≥ 0: Σ jac·(1 − (1 + s p)^{−e}), the
    /// log-Laplace functional of b = e/m copies for complex b (the imaginary moments
    /// E[P_s^{it}] of a Rayleigh link: e = i·t·m). (1 + z)^{−e} = exp(−e·ln_1p z) on the
    /// principal branch (1 + z ≥ 1 is real), 1 − that by the complex expm1 in real arithmetic;
    /// the tail as in [`Self::copy_sums`].
    pub(crate) fn copy_psi_complex(&self, s: f64, e: Complex64) -> Complex64 {
        let mut acc = Complex64::new(0.0, 0.0);
        for &(jac, p) in &self.nodes {
            let l = (s * p).ln_1p();
            let (a, b) = (-e.re * l, -e.im * l);
            // expm1(a + ib) = expm1(a)·cos b − 2 sin²(b/2) + i·e^a·sin b.
            let (sh, ch) = (0.5 * b).sin_cos();
            let two_sh2 = 2.0 * sh * sh;
            let em1 = a.exp_m1();
            acc -=
                Complex64::new(em1 * (1.0 - two_sh2) - two_sh2, (em1 + 1.0) * 2.0 * sh * ch) * jac;
        }
        if !self.tails.is_empty() {
            let (m, so) = (self.m, s * self.omega);
            let quad = self.tail_quad * 2.0 * m / (m + 1.0);
            acc += e / m * (so * self.tail_lin) - e * (e + 1.0) / (2.0 * m * m) * (so * so * quad);
        }
        acc
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::network::{HeightLaw, Network};

    /// Reference by adaptive quadrature per height node in x = ln w: Ψ_e(s) and W_j.
    fn reference(net: &Network, u: f64, s: f64, e: f64, jmax: usize) -> (f64, Vec<f64>) {
        let f = net.fading();
        let (m, om, a) = (f.m, f.omega, net.alpha());
        let r0sq = u / net.lambda_pi();
        let big = net.radius();
        let mut psi = 0.0;
        let mut w = vec![0.0; jmax];
        for (h, wt) in net.heights().nodes() {
            let w0 = r0sq + h * h;
            let xmax = if big.is_finite() {
                ((big * big + h * h) / w0).ln()
            } else {
                f64::INFINITY
            };
            let integral = |g: &dyn Fn(f64) -> f64| {
                let gw = |x: f64| {
                    let ww = w0 * x.exp();
                    if ww.is_infinite() {
                        return 0.0;
                    }
                    g(om * ww.powf(-a / 2.0) / m) * ww
                };
                if xmax.is_finite() {
                    crate::numerics::integrate("copies reference", gw, 0.0, xmax, 1e-13, 0.0)
                        .unwrap()
                } else {
                    crate::numerics::integrate_to_infinity(
                        "copies reference",
                        gw,
                        0.0,
                        1.0 / (a / 2.0 - 1.0),
                        1e-13,
                        0.0,
                    )
                    .unwrap()
                }
            };
            let pil = std::f64::consts::PI * net.lambda() * wt;
            psi += pil * integral(&|p: f64| -(-e * (s * p).ln_1p()).exp_m1());
            for (j, slot) in w.iter_mut().enumerate() {
                let jj = (j + 1) as i32;
                *slot += pil
                    * integral(&|p: f64| {
                        let z = s * p;
                        (-e * z.ln_1p()).exp() * (z / (1.0 + z)).powi(jj)
                    });
            }
        }
        (psi, w)
    }

    /// Ψ_e and W_j of the table (explicit nodes and closed-form tails) against adaptive
    /// quadrature, for exponents of b = 1…4 copies and b = −1, on a disk and on the plane,
    /// with fixed and uniform heights (the uniform law through the closed-form height density).
    #[test]
    fn copy_sums_match_adaptive_quadrature() {
        let nets = [
            Network::builder().build().unwrap(),
            Network::builder()
                .nakagami(3.0, 1.0)
                .alpha(3.5)
                .heights(HeightLaw::Fixed(40.0))
                .region(crate::Region::Plane)
                .build()
                .unwrap(),
            Network::builder()
                .nakagami(1.0, 2.0)
                .alpha(4.0)
                .heights(HeightLaw::Fixed(0.0))
                .region(crate::Region::Plane)
                .build()
                .unwrap(),
        ];
        let mut worst: f64 = 0.0;
        for net in &nets {
            let m = net.fading().m;
            for &(u, s) in &[(0.3, 2e3), (3.0, 5e4), (12.0, 1e6)] {
                let table = InterferenceTable::new(net, u, s).unwrap();
                let exps: Vec<f64> = [1.0, 2.0, 3.0, 4.0, -1.0].iter().map(|b| b * m).collect();
                let got = table.copy_sums(s, &exps, 5);
                for (g, &e) in got.iter().zip(&exps) {
                    let (psi, w) = reference(net, u, s, e, 5);
                    let rel = ((g.psi - psi) / psi).abs();
                    assert!(rel < 1e-9, "Ψ_e, e = {e}, u = {u}: {} vs {psi}", g.psi);
                    worst = worst.max(rel);
                    for (j, (a, b)) in g.w.iter().zip(&w).enumerate() {
                        let rel = ((a - b) / b).abs();
                        assert!(rel < 1e-8, "W_{}, e = {e}, u = {u}: {a} vs {b}", j + 1);
                        worst = worst.max(rel);
                    }
                }
                // The complex exponent at a real value: the real sums.
                let c = table.copy_psi_complex(s, Complex64::new(2.0 * m, 0.0));
                assert!(((c.re - got[1].psi) / got[1].psi).abs() < 1e-13 && c.im == 0.0);
            }
        }
        eprintln!("worst relative error of the copy sums: {worst:e}");
    }

    /// One copy (e = m) is the table's own functional: Ψ_m(s) = Ψ(s) and
    /// Ψ^{(j)}(s) = (−1)^{j+1}(m)_j s^{−j} W_j (the derivatives of [`InterferenceTable::log_laplace`]).
    #[test]
    fn one_copy_is_the_tables_functional_and_its_derivatives() {
        let net = Network::builder().nakagami(3.0, 1.0).build().unwrap();
        let (u, s) = (2.0, 3e4);
        let table = InterferenceTable::new(&net, u, s).unwrap();
        let d = table.log_laplace(s, 4);
        let c = &table.copy_sums(s, &[3.0], 4)[0];
        assert!(((c.psi - d[0]) / d[0]).abs() < 1e-12);
        let mut rising = 1.0;
        for j in 1..=4 {
            rising *= 3.0 + (j - 1) as f64;
            let sign = if j % 2 == 0 { -1.0 } else { 1.0 };
            let from_w = sign * rising * c.w[j - 1] / s.powi(j as i32);
            assert!(
                ((from_w - d[j]) / d[j]).abs() < 1e-10,
                "j = {j}: {from_w} vs {}",
                d[j]
            );
        }
        // Imaginary exponents: |1 − (1+z)^{−it}| ≤ 2, and the real part of the functional
        // is Σ jac·(1 − cos(t ln(1+z))) ≥ 0.
        for t in [0.1, 1.0, 7.0] {
            let z = table.copy_psi_complex(s, Complex64::new(0.0, 3.0 * t));
            assert!(z.re >= 0.0 && z.is_finite());
        }
    }
}
