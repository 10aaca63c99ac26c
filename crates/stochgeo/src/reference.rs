//! Slow, independent reference routes: the tests' oracles for the fast evaluations.
//!
//! Each function computes a quantity that a fast route of [`crate::Evaluator`] (or of
//! [`Theorem3`]) also computes, by a different method — adaptive Gauss–Kronrod instead of
//! fixed log rules, nested integrals instead of closed forms — so that agreement between the
//! two is evidence for both. They are not part of the main API: they are slower by orders of
//! magnitude (milliseconds to seconds per value) and every adaptive step is bounded by
//! [`crate::numerics::MAX_QUADRATURE_EVALS`] evaluations, so they fail with a typed error
//! instead of running on where an integrand is hard.

use crate::Result;
use crate::coverage::Theorem3;
use crate::numerics::{
    gamma_q, ln_gamma, pcf_d_scaled, try_integrate_real_line, try_integrate_to_infinity,
};

/// `Eq: CP` by adaptive Gauss–Kronrod in s = ln(x/θ′) over the real line (rtol 1e-12).
/// (In x itself the integrand is singular at 0 for ν′ < 1 or ν < 2, where adaptive quadrature
/// reported convergence to a wrong value: 1e-10 off at ν = 0.5.) γ ≤ 0 gives 1, γ = ∞ gives 0.
///
/// # Errors
/// [`crate::Error::Quadrature`].
pub(crate) fn coverage_adaptive(t: &Theorem3, gamma_th: f64) -> Result<f64> {
    if gamma_th <= 0.0 {
        return Ok(1.0);
    }
    if gamma_th.is_infinite() {
        return Ok(0.0);
    }
    let (s, i) = (t.signal, t.interference);
    let c = (gamma_th * i.scale).sqrt() / s.scale;
    let lg = ln_gamma(i.shape);
    let f = |x: f64| {
        let y = x.exp();
        let d = (i.shape * x - y - lg).exp();
        Ok(if d == 0.0 {
            0.0
        } else {
            d * gamma_q(s.shape, c * y.sqrt())
        })
    };
    let scale = 1.0 / i.shape.sqrt();
    try_integrate_real_line("Eq: CP (reference)", f, i.shape.ln(), scale, 1e-12, 1e-16)
        .map(|p| p.clamp(0.0, 1.0))
}

/// Ergodic rate E[ln(1 + SIR)] (nats) as the double integral `Eq: ADR`: adaptive quadrature of
/// ln(1 + z)·f_SIR(z) with the SIR density `Eq: SIR1-apdf` itself adaptive.
///
/// # Errors
/// [`crate::Error::Quadrature`].
pub(crate) fn ergodic_rate_double(t: &Theorem3) -> Result<f64> {
    Theorem3::integrate_log(
        "Eq: ADR (reference)",
        |z| Ok(z.ln_1p() * t.sir_pdf(z)?),
        t.sir_scale(),
    )
}

/// Ergodic rate (nats) through the parabolic cylinder function, `Eq: ADR1` **with the factor
/// 2Γ(ν + 2ν′) that the printed formula misses** (see docs/errata.md E6):
/// R = 2Γ(p)(2/θ′)^{−p/2}/(2θ^ν θ′^{ν′}Γ(ν)Γ(ν′))·∫ z^{(ν−2)/2} ln(1+z) e^{w²/4}D_{−p}(w) dz,
/// p = ν + 2ν′, w = √(θ′z/(2θ²)), adaptive over z.
///
/// # Errors
/// [`crate::Error::Quadrature`].
pub(crate) fn ergodic_rate_pcf(t: &Theorem3) -> Result<f64> {
    let (s, i) = (t.signal, t.interference);
    let p = s.shape + 2.0 * i.shape;
    let ln_c = (2.0f64).ln() + ln_gamma(p)
        - 0.5 * p * (2.0 / i.scale).ln()
        - (2.0f64.ln()
            + s.shape * s.scale.ln()
            + i.shape * i.scale.ln()
            + ln_gamma(s.shape)
            + ln_gamma(i.shape));
    let g = |z: f64| {
        let w = (i.scale * z / (2.0 * s.scale * s.scale)).sqrt();
        let d = pcf_d_scaled(p, w)?;
        Ok((ln_c + 0.5 * (s.shape - 2.0) * z.ln() + d.ln()).exp() * z.ln_1p())
    };
    Theorem3::integrate_log("Eq: ADR1 (reference)", g, t.sir_scale())
}

/// Ergodic rate (nats) by R = ∫₀^∞ P(SIR > e^t − 1) dt (integration by parts of `Eq: ADR`),
/// adaptive Gauss–Kronrod over [`coverage_adaptive`].
///
/// # Errors
/// [`crate::Error::Quadrature`].
pub(crate) fn ergodic_rate_by_coverage(t: &Theorem3) -> Result<f64> {
    let scale = t.sir_scale().ln_1p().max(0.1);
    try_integrate_to_infinity(
        "ergodic rate by coverage (reference)",
        |x| coverage_adaptive(t, x.exp_m1()),
        0.0,
        scale,
        1e-9,
        1e-12,
    )
}
