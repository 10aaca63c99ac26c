//! Distance laws of the n-th nearest UAV and their negative moments.
//!
//! With u = λπr², the horizontal distances of the ordered PPP points map to the arrival times
//! of a unit-rate Poisson process: u_n ~ Gamma(n, 1), and u_j − u_i ~ Gamma(j − i, 1)
//! independent of u_i. Heights are i.i.d. marks, independent of positions. The serving-distance
//! laws are those of the infinite plane; on a disk of radius R they are exact given that the
//! disk holds at least n UAVs (probability 1 − Q(n, λπR²); 1 − 1e-190 at the paper's values).

use crate::network::Network;
use crate::numerics::{
    Chebyshev, LogGammaRule, gamma_p, ln_gamma, try_integrate_to_infinity, upper_gamma,
};
use crate::{Error, Result, Value};

/// M_n(a, s) = E[(u + a)^{−s}] for u ~ Gamma(n, 1), a ≥ 0.
///
/// Exact form (substituting w = u + a and expanding (w − a)^{n−1} binomially):
/// M_n(a, s) = e^a/Γ(n) · Σ_{k=0}^{n−1} C(n−1, k)(−a)^{n−1−k} Γ(k+1−s, a),
/// a finite sum of upper incomplete gamma functions of possibly negative order. The sum
/// alternates; when its terms cancel by more than 1e-4 (large a), the expectation is taken
/// with the [`LogGammaRule`] of Gamma(n) instead (the integrand is analytic in ln u for
/// |Im ln u| < π; `rule`, when given, must be that rule — callers in loops build it once), so
/// the result is accurate to ~1e-12 relative either way.
pub(crate) fn gamma_shift_moment(n: usize, a: f64, s: f64) -> Result<f64> {
    gamma_shift_moment_with(n, a, s, None)
}

/// [`gamma_shift_moment`] with a prebuilt rule for Gamma(n) (see there).
pub(crate) fn gamma_shift_moment_with(
    n: usize,
    a: f64,
    s: f64,
    rule: Option<&LogGammaRule>,
) -> Result<f64> {
    let nf = n as f64;
    if a == 0.0 {
        if nf > s {
            return Ok((ln_gamma(nf - s) - ln_gamma(nf)).exp());
        }
        return Err(Error::Divergent {
            quantity: "E[d_n^-β] with zero height",
            reason: format!(
                "E[r_n^-{}] is infinite for n = {n} ≤ β/2 = {}",
                Value(2.0 * s),
                Value(s)
            ),
        });
    }
    let lgn = ln_gamma(nf);
    let mut sum = 0.0;
    let mut abs_sum = 0.0;
    let mut binom = 1.0;
    for k in 0..n {
        if k > 0 {
            binom *= (n - k) as f64 / k as f64;
        }
        let p = (n - 1 - k) as i32;
        let sign = if p % 2 == 0 { 1.0 } else { -1.0 };
        let term = sign * binom * a.powi(p) * upper_gamma(k as f64 + 1.0 - s, a);
        sum += term;
        abs_sum += term.abs();
    }
    let closed = sum * (a - lgn).exp();
    if abs_sum <= 1e4 * sum.abs() && closed.is_finite() && closed > 0.0 {
        return Ok(closed);
    }
    let own;
    let rule = match rule {
        Some(r) => r,
        None => {
            own = LogGammaRule::new(nf, 0.5, 1e-14);
            &own
        }
    };
    Ok(rule.nodes.iter().map(|&(u, w)| w * (u + a).powf(-s)).sum())
}

/// Density of Gamma(n, 1) at u ≥ 0 (the law of u_n = λπr_n²), with its value e⁰ = 1 at
/// u = 0 for n = 1.
pub(crate) fn unit_gamma_density(n: f64, ln_gamma_n: f64, u: f64) -> f64 {
    if u > 0.0 {
        ((n - 1.0) * u.ln() - u - ln_gamma_n).exp()
    } else if n == 1.0 {
        1.0
    } else {
        0.0
    }
}

impl Network {
    /// PDF of the horizontal distance r_n of the n-th nearest UAV (per m), `Eq: rn-pdf`:
    /// f(r) = 2(λπ)^n r^{2n−1} e^{−λπr²}/Γ(n).
    pub fn horizontal_pdf(&self, n: usize, r: f64) -> f64 {
        if r <= 0.0 || n == 0 {
            return 0.0;
        }
        let lp = self.lambda_pi();
        let nf = n as f64;
        (2f64.ln() + nf * lp.ln() + (2.0 * nf - 1.0) * r.ln() - lp * r * r - ln_gamma(nf)).exp()
    }

    /// CDF of r_n: P(n, λπr²).
    pub fn horizontal_cdf(&self, n: usize, r: f64) -> f64 {
        if r <= 0.0 {
            0.0
        } else {
            gamma_p(n as f64, self.lambda_pi() * r * r)
        }
    }

    /// PDF of the 3D distance d_n = √(r_n² + h²) (per m), `Eq: dn-pdf` corrected:
    /// f(x) = ∫_{Hmin}^{min(Hmax, x)} f_H(h)·2(λπ)^n x (x² − h²)^{n−1} e^{−λπ(x² − h²)}/Γ(n) dh
    /// (the printed form has +λ(x² − h)^{1/2} in the exponent and limits in h instead of h²).
    /// Evaluated by adaptive quadrature over h (point mass for a fixed height).
    ///
    /// # Errors
    /// [`Error::Quadrature`] if the integral fails.
    pub fn distance_pdf(&self, n: usize, x: f64) -> Result<f64> {
        let (lo, hi) = self.heights().range();
        let jac = |h: f64| {
            let r2 = x * x - h * h;
            if r2 <= 0.0 {
                0.0
            } else {
                self.horizontal_pdf(n, r2.sqrt()) * x / r2.sqrt()
            }
        };
        if lo == hi {
            return Ok(jac(lo));
        }
        let top = hi.min(x);
        if top <= lo {
            return Ok(0.0);
        }
        crate::numerics::integrate(
            "f_{d_n}",
            |h| self.heights().pdf(h) * jac(h),
            lo,
            top,
            1e-11,
            1e-300,
        )
    }

    /// CDF of d_n: E_h[P(n, λπ(x² − h²))·1{h < x}], adaptive over h ∈ [Hmin, min(Hmax, x)].
    ///
    /// # Errors
    /// [`Error::Quadrature`] if the integral fails.
    pub fn distance_cdf(&self, n: usize, x: f64) -> Result<f64> {
        let (lo, hi) = self.heights().range();
        let p = |h: f64| {
            if x > h {
                gamma_p(n as f64, self.lambda_pi() * (x * x - h * h))
            } else {
                0.0
            }
        };
        if lo == hi {
            return Ok(p(lo));
        }
        if x <= lo {
            return Ok(0.0);
        }
        let top = hi.min(x);
        // Beyond Hmax the CDF of the height is 1: the height integral splits at min(Hmax, x).
        crate::numerics::integrate(
            "F_{d_n}",
            |h| self.heights().pdf(h) * p(h),
            lo,
            top,
            1e-12,
            1e-300,
        )
    }

    /// E[d_n^{−β}] of the n-th nearest (horizontally) UAV, `Eq: T-para3` corrected:
    /// (λπ)^{β/2} E_h[M_n(λπh², β/2)] with M_n the finite incomplete-gamma sum of
    /// [`gamma_shift_moment`]; heights by Gauss–Legendre. Units: m^{−β}.
    ///
    /// # Errors
    /// [`Error::Divergent`] when infinite (zero heights and n ≤ β/2).
    pub fn moment(&self, n: usize, beta: f64) -> Result<f64> {
        let lp = self.lambda_pi();
        let mut acc = 0.0;
        for (h, w) in self.heights().nodes() {
            acc += w * gamma_shift_moment(n, lp * h * h, beta / 2.0)?;
        }
        Ok(lp.powf(beta / 2.0) * acc)
    }

    /// E[d_i^{−β} d_j^{−β}] for i ≠ j from the joint law of ordered PPP distances (they are
    /// dependent): with i < j, u_i ~ Gamma(i) and u_j = u_i + w, w ~ Gamma(j − i) independent,
    /// E = (λπ)^β ∫ f_{Γ(i)}(u)·E_h[(u + λπh²)^{−β/2}]·E_{h′}[M_{j−i}(u + λπh′², β/2)] du,
    /// the inner expectation in closed form, the outer by the trapezoid rule in ln u
    /// ([`LogGammaRule`]; adaptive for zero heights; tested against 2D adaptive quadrature).
    /// For i = j it is the ordinary moment of order 2β.
    ///
    /// # Errors
    /// [`Error::Divergent`] or [`Error::Quadrature`].
    pub fn cross_moment(&self, i: usize, j: usize, beta: f64) -> Result<f64> {
        if i == j {
            return self.moment(i, 2.0 * beta);
        }
        let (i, j) = (i.min(j), i.max(j));
        let lp = self.lambda_pi();
        let s = beta / 2.0;
        let nodes = self.heights().nodes();
        if self.heights().range().0 == 0.0 && (i as f64) <= s {
            return Err(Error::Divergent {
                quantity: "E[d_i^-β d_j^-β] with zero height",
                reason: format!(
                    "the nearest-point factor r_{i}^-{} is not integrable",
                    Value(beta)
                ),
            });
        }
        let n = j - i;
        let inner_rule = LogGammaRule::new(n as f64, 0.5, 1e-14);
        let what = "E[d_i^-β d_j^-β]";
        if self.heights().range().0 == 0.0 {
            // Zero heights: g may grow like a power of 1/u at 0, and the log rule's left tail
            // would be cut too early; adaptive Gauss–Kronrod (rtol 1e-11) instead.
            let lgi = ln_gamma(i as f64);
            let f = |u: f64| {
                let mut g = 0.0;
                let mut big = 0.0;
                for &(h, w) in &nodes {
                    let a = u + lp * h * h;
                    g += w * a.powf(-s);
                    // The first error of the inner moment is kept (never turned into NaN).
                    big += w * gamma_shift_moment_with(n, a, s, Some(&inner_rule))?;
                }
                Ok(unit_gamma_density(i as f64, lgi, u) * g * big)
            };
            return Ok(
                lp.powf(beta) * try_integrate_to_infinity(what, f, 0.0, i as f64, 1e-11, 0.0)?
            );
        }
        // Positive heights: the log rule over u_i (g analytic in ln u for |Im ln u| < π).
        // M_n(a, s) is needed at (u-nodes × heights) arguments a; it is a smooth function of
        // ln a (analytic for |Im ln a| < π), so a Chebyshev interpolant in ln a over the range
        // the rule visits replaces ≈ 3 000 incomplete-gamma sums by ≈ 50.
        let outer = LogGammaRule::new(i as f64, 0.5, 1e-13);
        let (hmin, hmax) = self.heights().range();
        let u_hi = outer.nodes.iter().fold(0.0f64, |m, n| m.max(n.0));
        let (t_lo, t_hi) = ((lp * hmin * hmin).ln(), (u_hi + lp * hmax * hmax).ln());
        let fit_f =
            |t: f64| gamma_shift_moment_with(n, t.exp(), s, Some(&inner_rule)).unwrap_or(f64::NAN);
        let m_n = Chebyshev::fit(
            "M_n(a, s) interpolant",
            fit_f,
            t_lo,
            t_hi.max(t_lo + 1e-9),
            1e-13,
        )?;
        let v = outer.mean_of(what, |u| {
            let mut g = 0.0;
            let mut big = 0.0;
            for &(h, w) in &nodes {
                let a = u + lp * h * h;
                g += w * a.powf(-s);
                big += w * m_n.eval(a.ln());
            }
            Ok(g * big)
        })?;
        Ok(lp.powf(beta) * v)
    }
}

#[cfg(test)]
mod tests;
