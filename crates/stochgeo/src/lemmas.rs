//! Gamma approximations of the aggregated signal amplitude T (Lemma 1, `Lem: T-pdf`) and of the
//! interference I (Lemma 2, `Lem: I-pdf`), in each variant the analysis offers.

use crate::network::Network;
use crate::numerics::{LogGammaRule, ln_gamma, try_integrate, try_integrate_to_infinity};
use crate::{Error, Result, Value};
use serde::{Deserialize, Serialize};

/// A Gamma law with shape ν and scale θ (mean νθ, variance νθ²).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct GammaParams {
    /// Shape ν > 0.
    pub shape: f64,
    /// Scale θ > 0 (unit of the variable).
    pub scale: f64,
}

impl GammaParams {
    /// Moment matching: ν = E²/Var, θ = Var/E (`Eq: Gamma-paras`).
    ///
    /// # Errors
    /// [`Error::InvalidGammaFit`] when a parameter is non-positive or not finite.
    pub fn from_mean_var(variant: &'static str, mean: f64, var: f64) -> Result<Self> {
        Self::checked(variant, mean * mean / var, var / mean)
    }

    pub(crate) fn checked(variant: &'static str, shape: f64, scale: f64) -> Result<Self> {
        for (parameter, value) in [("shape", shape), ("scale", scale)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::InvalidGammaFit {
                    variant,
                    parameter,
                    value,
                });
            }
        }
        Ok(Self { shape, scale })
    }

    /// Mean νθ.
    pub fn mean(&self) -> f64 {
        self.shape * self.scale
    }

    /// Density at x.
    pub fn pdf(&self, x: f64) -> f64 {
        if x <= 0.0 {
            return 0.0;
        }
        ((self.shape - 1.0) * x.ln()
            - x / self.scale
            - self.shape * self.scale.ln()
            - ln_gamma(self.shape))
        .exp()
    }
}

/// Variant of Lemma 1 (signal amplitude T = Σ_{i≤k} d_i^{−α/2}‖h_i‖).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum SignalFit {
    /// As printed (`Eq: T-para1`, `Eq: T-para2`): the cross terms E[‖h_i‖‖h_j‖] are taken as
    /// E‖h‖² = Ω, and E[d_i^{−α/2}d_j^{−α/2}] as the product of the means.
    Literal,
    /// Moment matching done right: cross terms (E‖h‖)², distances still treated as independent.
    Corrected,
    /// Exact moments: cross terms (E‖h‖)²·E[d_i^{−α/2}d_j^{−α/2}] from the joint law of the
    /// ordered distances.
    ExactMoments,
}

/// Variant of Lemma 2 (interference I = Σ_{j∉Φ0} d_j^{−α}|g_j|²).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum InterferenceFit {
    /// As printed (`Eq: I-para1`, `Eq: I-para2`): integrals from r = 0 to ∞ over the whole
    /// plane, ν′ with the printed factor m²/Ω.
    Literal,
    /// Campbell's theorem over the model's region from r = 0 (the serving UAVs counted as
    /// interferers, as the printed integrals do), ν′ derived correctly.
    Campbell,
    /// The interferers are the UAVs beyond the k serving ones: conditional on r_k by Campbell,
    /// then deconditioned (law of total variance).
    Excluded,
}

impl Network {
    /// E[g(u_k)] for u_k = λπr_k² ~ Gamma(k, 1), truncated at λπR² on a disk (the short-drop
    /// convention: u_k > λπR² ⇔ fewer than k UAVs, an outage that contributes 0).
    ///
    /// Method: the [`LogGammaRule`] trapezoid in ln u (weights to 1e-13): the conditional
    /// quantities g(u) of this crate are analytic in ln u in the strip |Im ln u| < π (their
    /// singularities sit at u = −λπh² ≤ 0), so the rule converges geometrically; ≈ 60 nodes
    /// at k = 4. When the disk is small enough that the truncation at λπR² cuts into the law
    /// (λπR² < k + 30√k + 80), the kink would spoil the trapezoid rule and adaptive
    /// Gauss–Kronrod on [0, λπR²] is used instead (rtol 1e-11, bounded budget). Tested against
    /// [`Self::expect_over_uk_adaptive`].
    ///
    /// # Errors
    /// The first error of g; [`Error::Quadrature`] when a value is not finite (or the adaptive
    /// rule fails).
    pub(crate) fn expect_over_uk(
        &self,
        what: &'static str,
        g: impl Fn(f64) -> Result<f64>,
    ) -> Result<f64> {
        self.expect_over_uk_vec(what, 1, |u| g(u).map(|v| vec![v]))
            .map(|v| v[0])
    }

    /// [`Self::expect_over_uk`] of several functions at once (one evaluation of g per node).
    pub(crate) fn expect_over_uk_n<const N: usize>(
        &self,
        what: &'static str,
        g: impl Fn(f64) -> Result<[f64; N]>,
    ) -> Result<[f64; N]> {
        let v = self.expect_over_uk_vec(what, N, |u| g(u).map(|a| a.to_vec()))?;
        let mut out = [0.0; N];
        out.copy_from_slice(&v);
        Ok(out)
    }

    /// [`Self::expect_over_uk`] of `n` functions returned together as a vector of length `n`.
    pub(crate) fn expect_over_uk_vec(
        &self,
        what: &'static str,
        n: usize,
        g: impl Fn(f64) -> Result<Vec<f64>>,
    ) -> Result<Vec<f64>> {
        let k = self.k() as f64;
        let upper = self.mean_count();
        // Zero heights: g grows like u^{1−α} (the variance) towards u = 0, and the weights'
        // left tail, truncated at 1e-30, leaves a relative error (1e-30)^{(k+1−α)/k}; beyond
        // 1e-12 fall back to adaptive quadrature.
        let zero_h = self.heights().range().0 == 0.0;
        let slow_tail = zero_h && (k + 1.0 - self.alpha()) / k < 0.4;
        if slow_tail || (upper.is_finite() && upper < k + 30.0 * k.sqrt() + 80.0) {
            // One adaptive integral per component; g is evaluated once per distinct u_k
            // (the components' rules share most of their nodes), so n components cost about
            // one g per node instead of n. The memo is bounded by the adaptive rule's budget
            // (and, for the costly g of the conditional-Gamma route, by its work budget).
            let memo = std::cell::RefCell::new(std::collections::HashMap::new());
            let cached = |u: f64| -> Result<Vec<f64>> {
                if let Some(v) = memo.borrow().get(&u.to_bits()) {
                    return Ok(Vec::clone(v));
                }
                let v = g(u)?;
                memo.borrow_mut().insert(u.to_bits(), v.clone());
                Ok(v)
            };
            let mut out = vec![0.0; n];
            for (c, o) in out.iter_mut().enumerate() {
                *o = self.expect_over_uk_adaptive(what, |u| cached(u).map(|v| v[c]))?;
            }
            return Ok(out);
        }
        let tail = if zero_h { 1e-30 } else { 1e-13 };
        let rule = LogGammaRule::with_tail(k, 0.5, 1e-13, tail);
        let mut out = vec![0.0; n];
        for &(u, w) in &rule.nodes {
            // u_k = λπR² exactly leaves no interferer inside the disk: the boundary of the
            // short-drop outage, a null set.
            if u >= upper || w == 0.0 {
                continue;
            }
            for (o, v) in out.iter_mut().zip(g(u)?) {
                *o += w * v;
            }
        }
        if let Some(v) = out.iter().find(|v| !v.is_finite()) {
            return Err(Error::Quadrature {
                what,
                value: *v,
                error: f64::NAN,
            });
        }
        Ok(out)
    }

    /// E[g(u_k)] by adaptive Gauss–Kronrod (rtol 1e-11): the reference route. On a disk so
    /// large that the truncated mass is below 1e-30, the semi-infinite map is used: a
    /// finite-interval rule on [0, λπR²] would miss the mass concentrated near u ≈ k.
    ///
    /// # Errors
    /// The first error of g, or [`Error::Quadrature`].
    pub(crate) fn expect_over_uk_adaptive(
        &self,
        what: &'static str,
        g: impl Fn(f64) -> Result<f64>,
    ) -> Result<f64> {
        let k = self.k() as f64;
        let lg = ln_gamma(k);
        let upper = self.mean_count();
        let f = |u: f64| {
            if u >= upper {
                return Ok(0.0);
            }
            let d = crate::distance::unit_gamma_density(k, lg, u);
            if d == 0.0 { Ok(0.0) } else { Ok(d * g(u)?) }
        };
        if upper.is_finite() && upper < k + 30.0 * k.sqrt() + 80.0 {
            try_integrate(what, f, 0.0, upper, 1e-11, 1e-300)
        } else {
            try_integrate_to_infinity(what, f, 0.0, k, 1e-11, 1e-300)
        }
    }

    /// ∫_{r0}^{R} r (r² + h²)^{−β/2} dr in closed form (m^{2−β}); R = ∞ needs β > 2.
    pub(crate) fn radial_integral(h: f64, beta: f64, r0: f64, big_r: f64) -> f64 {
        let a = r0 * r0 + h * h;
        if big_r.is_infinite() {
            return a.powf(1.0 - beta / 2.0) / (beta / 2.0 - 1.0) / 2.0;
        }
        if a == 0.0 {
            // From the origin at zero height: finite for β < 2 only (callers check).
            let b = big_r * big_r;
            return b.powf(1.0 - beta / 2.0) / (2.0 - beta);
        }
        // ln(b/a) from b − a = (R − r0)(R + r0): the difference b^{1−β/2} − a^{1−β/2}, written
        // as a^{1−β/2}·expm1((1 − β/2)·ln(b/a)), keeps its relative accuracy as r0 → R (the
        // conditional interference of a CoMP set reaching the disk's edge), where the plain
        // difference of powers cancels to noise and the moment-matched shape to garbage.
        let l = ((big_r - r0) * (big_r + r0) / a).ln_1p();
        if (beta - 2.0).abs() < 1e-12 {
            0.5 * l
        } else {
            a.powf(1.0 - beta / 2.0) * ((1.0 - beta / 2.0) * l).exp_m1() / (2.0 - beta)
        }
    }

    /// E_h of [`Self::radial_integral`], with divergence checks.
    fn mean_radial(&self, beta: f64, r0: f64, big_r: f64) -> Result<f64> {
        if big_r.is_infinite() && beta <= 2.0 {
            return Err(Error::Divergent {
                quantity: "interference moment",
                reason: format!("∫ r^(1-{}) dr to ∞ with exponent ≤ 2", Value(beta)),
            });
        }
        let continuous = !matches!(self.heights(), crate::HeightLaw::Fixed(_));
        if r0 == 0.0 && beta >= 2.0 && continuous && self.heights().range().0 == 0.0 {
            return Err(Error::Unsupported {
                route: "interference moment from r = 0",
                reason: format!(
                    "Hmin = 0 with a continuous height law: ∫ r(r²+h²)^(-{b}/2) dr grows like h^(2-{b}) as h → 0, which the height quadrature cannot resolve (use Hmin > 0)",
                    b = Value(beta)
                ),
            });
        }
        let mut acc = 0.0;
        for (h, w) in self.heights().nodes() {
            if h == 0.0 && r0 == 0.0 {
                return Err(Error::Divergent {
                    quantity: "interference moment from r = 0",
                    reason: "an interferer at zero height and zero distance: ∫₀ r^(1-β) dr diverges for β ≥ 2".into(),
                });
            }
            acc += w * Self::radial_integral(h, beta, r0, big_r);
        }
        Ok(acc)
    }

    /// Conditional mean and variance of I given that the k-th serving UAV is at u_k = λπr_k²:
    /// the interferers form a PPP beyond r_k (Campbell), E = 2πλΩ·E_h∫ r d^{−α},
    /// Var = 2πλ·Ω²(m+1)/m·E_h∫ r d^{−2α}.
    ///
    /// # Errors
    /// Divergence (see [`Error::Divergent`]).
    pub fn interference_mean_var_given(&self, u_k: f64) -> Result<(f64, f64)> {
        let r0 = (u_k / self.lambda_pi()).sqrt();
        let f = self.fading();
        let c = 2.0 * std::f64::consts::PI * self.lambda();
        let r = self.radius();
        if r0 >= r {
            return Ok((0.0, 0.0));
        }
        Ok((
            c * f.omega * self.mean_radial(self.alpha(), r0, r)?,
            c * f.fourth_moment() * self.mean_radial(2.0 * self.alpha(), r0, r)?,
        ))
    }

    /// Lemma 2: Gamma parameters (ν′, θ′) of the interference in the chosen variant.
    ///
    /// # Errors
    /// [`Error::Divergent`] (e.g. α ≤ 2 on the plane, zero heights from r = 0),
    /// [`Error::InvalidGammaFit`], [`Error::Quadrature`].
    pub fn interference_gamma(&self, fit: InterferenceFit) -> Result<GammaParams> {
        let f = self.fading();
        let (m, omega) = (f.m, f.omega);
        let pil = std::f64::consts::PI * self.lambda();
        match fit {
            InterferenceFit::Literal => {
                let j1 = self.mean_radial(self.alpha(), 0.0, f64::INFINITY)?;
                let j2 = self.mean_radial(2.0 * self.alpha(), 0.0, f64::INFINITY)?;
                let nu = 2.0 * m * m * pil * j1 * j1 / ((m + 1.0) * omega * j2);
                let theta = (m + 1.0) * omega * j2 / (m * j1);
                GammaParams::checked("Lemma 2 literal", nu, theta)
            }
            InterferenceFit::Campbell => {
                let (mean, var) = self.interference_mean_var_given(0.0)?;
                GammaParams::from_mean_var("Lemma 2 Campbell", mean, var)
            }
            InterferenceFit::Excluded => {
                let (mean, var) = self.excluded_interference_moments()?;
                GammaParams::from_mean_var("Lemma 2 excluded", mean, var)
            }
        }
    }

    /// Unconditional mean and variance of the interference from the UAVs beyond the k serving
    /// ones: E[I] = E[μ(u_k)], Var[I] = E[σ²(u_k)] + Var[μ(u_k)], u_k ~ Gamma(k).
    ///
    /// # Errors
    /// As [`Self::interference_mean_var_given`].
    pub fn excluded_interference_moments(&self) -> Result<(f64, f64)> {
        self.interference_mean_var_given(1.0)?; // surfaces divergence errors early
        // Zero heights: given u_k the variance grows like u_k^{1−α} as u_k → 0, and
        // E[u_k^{1−α}] over Gamma(k) is finite only for k > α − 1.
        let k = self.k() as f64;
        if self.heights().range().0 == 0.0 && k <= self.alpha() - 1.0 {
            return Err(Error::Divergent {
                quantity: "variance of the interference beyond r_k with zero heights",
                reason: format!(
                    "E[r_k^(2-2α)] is infinite for k = {k} ≤ α − 1 = {}",
                    Value(self.alpha() - 1.0)
                ),
            });
        }
        let [m1, v1, m2] = self.expect_over_uk_n("excluded interference moments", |u| {
            let (m, v) = self.interference_mean_var_given(u)?;
            Ok([m, v, m * m])
        })?;
        Ok((m1, v1 + m2 - m1 * m1))
    }

    /// Mean and second moment of T = Σ_{i≤k} d_i^{−α/2}‖h_i‖ in the chosen variant (the
    /// `Literal` variant returns the printed appendix's "second moment").
    ///
    /// # Errors
    /// [`Error::Divergent`], [`Error::Quadrature`].
    pub fn signal_moments(&self, fit: SignalFit) -> Result<(f64, f64)> {
        let k = self.k();
        let a = self.alpha();
        let f = self.fading();
        let eh = f.mean_amplitude();
        let mu1: Vec<f64> = (1..=k)
            .map(|n| self.moment(n, a / 2.0))
            .collect::<Result<_>>()?;
        let mu2: Vec<f64> = (1..=k).map(|n| self.moment(n, a)).collect::<Result<_>>()?;
        let s1: f64 = mu1.iter().sum();
        let s2: f64 = mu2.iter().sum();
        let cross_indep = s1 * s1 - mu1.iter().map(|x| x * x).sum::<f64>();
        let mean = eh * s1;
        let second = match fit {
            SignalFit::Literal => f.omega * (s2 + cross_indep),
            SignalFit::Corrected => f.omega * s2 + eh * eh * cross_indep,
            SignalFit::ExactMoments => {
                let mut cross = 0.0;
                for i in 1..=k {
                    for j in i + 1..=k {
                        cross += 2.0 * self.cross_moment(i, j, a / 2.0)?;
                    }
                }
                f.omega * s2 + eh * eh * cross
            }
        };
        Ok((mean, second))
    }

    /// Lemma 1: Gamma parameters (ν, θ) of T in the chosen variant. `Literal` evaluates the
    /// printed `Eq: T-para1`/`Eq: T-para2` literally.
    ///
    /// # Errors
    /// [`Error::InvalidGammaFit`], [`Error::Divergent`], [`Error::Quadrature`].
    pub fn signal_gamma(&self, fit: SignalFit) -> Result<GammaParams> {
        let (mean, second) = self.signal_moments(fit)?;
        let name = match fit {
            SignalFit::Literal => "Lemma 1 literal",
            SignalFit::Corrected => "Lemma 1 corrected",
            SignalFit::ExactMoments => "Lemma 1 exact moments",
        };
        GammaParams::from_mean_var(name, mean, second - mean * mean)
    }
}

#[cfg(test)]
mod tests;
