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

/// P(SINR > γ) at k = 1 for a link model with every UAV at one height (m) on a disk and
/// integer serving shapes N·m_ξ: an independent route to the exact route's link-model
/// conditionals (no conditioning rule in u or v, no populations in w, no T grid, no F_I
/// inversion).
///
/// Method: the serving UAV at horizontal distance r in state ξ (density 2πλr·P_ξ(r)·
/// e^{−Λ(r)}, Λ(r) = λπr² for the nearest association and the mean number of UAVs whose path
/// gain exceeds G_ξ(r) for the strongest), its power g·X with X ~ Gamma(M, NΩ/M), M = N·m_ξ,
/// so that P(g·X > γ(I + σ²)) = Σ_{j<M} (−s)^j/j!·L^{(j)}(s) at s = γM/(gNΩ), L the Laplace
/// transform of I + σ², L = e^f with f = −sσ² − Ψ(s); L^{(n)} by the recursion
/// L^{(n)} = Σ_k C(n − 1, k) f^{(k+1)} L^{(n−1−k)} (every term of one sign: no cancellation)
/// and Ψ^{(j)}(s) = Σ_ξ' ∫ 2πλr'·P_ξ'(r')·(−1)^{j+1}(m')_j p^j (1 + sp)^{−m'−j} dr' over the
/// interferers (r' > r, resp. G_ξ'(r') < g), p = Ω·G_ξ'(r')/m'. Every integral by adaptive
/// Gauss–Kronrod (relative 1e-10 inside, 1e-9 outside), in r.
///
/// # Errors
/// [`crate::Error::InvalidParameter`] unless the network has k = 1, a fixed height, a disk
/// and integer serving shapes; [`crate::Error::Quadrature`].
pub(crate) fn k1_fixed_height_coverage(
    net: &crate::Network,
    thresholds: &[f64],
) -> Result<Vec<f64>> {
    use crate::channel::Association;
    use crate::network::HeightLaw;
    use crate::numerics::integrate;
    let invalid = |name: &'static str, value: f64| crate::Error::InvalidParameter {
        name,
        value,
        valid: "k = 1, a fixed height, a disk and integer serving shapes (reference route)",
    };
    let &HeightLaw::Fixed(h) = net.heights() else {
        return Err(invalid("height law", f64::NAN));
    };
    if net.k() != 1 {
        return Err(invalid("k", net.k() as f64));
    }
    let radius = net.radius();
    if !radius.is_finite() {
        return Err(invalid("radius (m)", radius));
    }
    let ch = net.channel();
    let states = ch.states(net.alpha(), net.fading().m);
    let n_ant = ch.antennas() as f64;
    let omega = net.fading().omega;
    let sigma2 = ch.normalized_noise();
    let lambda = net.lambda();
    let two_pi_l = 2.0 * std::f64::consts::PI * lambda;
    let strongest = ch.association() == Association::StrongestAverage;
    let gain = |xi: usize, r: f64| states[xi].path_gain(r * r + h * h);
    let prob = |xi: usize, r: f64| ch.state_probability(xi, r, h);
    // The r above which UAVs of state ξ have path gain below g.
    let r_weaker = |xi: usize, g: f64| {
        let s = &states[xi];
        let w = (s.excess_gain() / g).powf(2.0 / s.alpha());
        (w - h * h).max(0.0).sqrt().min(radius)
    };
    let count_stronger = |g: f64| -> Result<f64> {
        let mut total = 0.0;
        for xi in 0..states.len() {
            let top = r_weaker(xi, g);
            total += integrate(
                "Λ(G > g)",
                |r| two_pi_l * r * prob(xi, r),
                0.0,
                top,
                1e-12,
                0.0,
            )?;
        }
        Ok(total)
    };
    let mut out = Vec::with_capacity(thresholds.len());
    for &gamma in thresholds {
        let mut total = 0.0;
        for xi in 0..states.len() {
            let shape = n_ant * states[xi].m();
            if shape.fract() != 0.0 {
                return Err(invalid("serving shape N·m", shape));
            }
            let m_serv = shape as usize;
            let cond = |r: f64| -> Result<f64> {
                let g = gain(xi, r);
                let s = gamma * shape / (g * n_ant * omega);
                // Ψ^{(j)}(s), j = 1..M − 1, over the interferers of each state.
                let mut psi = vec![0.0; m_serv];
                for (xj, st) in states.iter().enumerate() {
                    let lo = if strongest { r_weaker(xj, g) } else { r };
                    if lo >= radius {
                        continue;
                    }
                    let m = st.m();
                    for (j, slot) in psi.iter_mut().enumerate().skip(1) {
                        let rising: f64 = (0..j).map(|i| m + i as f64).product();
                        let sign = if j % 2 == 1 { 1.0 } else { -1.0 };
                        let f = |rr: f64| {
                            let p = omega * st.path_gain(rr * rr + h * h) / m;
                            two_pi_l
                                * rr
                                * prob(xj, rr)
                                * p.powi(j as i32)
                                * (1.0 + s * p).powf(-m - j as f64)
                        };
                        *slot += sign * rising * integrate("Ψ^(j)", f, lo, radius, 1e-10, 0.0)?;
                    }
                }
                // Ψ(s) itself.
                let mut psi0 = 0.0;
                for (xj, st) in states.iter().enumerate() {
                    let lo = if strongest { r_weaker(xj, g) } else { r };
                    if lo >= radius {
                        continue;
                    }
                    let m = st.m();
                    let f = |rr: f64| {
                        let p = omega * st.path_gain(rr * rr + h * h) / m;
                        two_pi_l * rr * prob(xj, rr) * -(-m * (s * p).ln_1p()).exp_m1()
                    };
                    psi0 += integrate("Ψ", f, lo, radius, 1e-11, 0.0)?;
                }
                // f^{(k)}: f' = −σ² − Ψ', f^{(k)} = −Ψ^{(k)}.
                let fd = |k: usize| if k == 1 { -sigma2 - psi[1] } else { -psi[k] };
                let mut l = vec![(-s * sigma2 - psi0).exp()];
                for n in 1..m_serv {
                    let mut acc = 0.0;
                    let mut binom = 1.0;
                    for k in 0..n {
                        acc += binom * fd(k + 1) * l[n - 1 - k];
                        binom *= (n - 1 - k) as f64 / (k + 1) as f64;
                    }
                    l.push(acc);
                }
                let mut cov = 0.0;
                let mut fact = 1.0;
                for (j, lj) in l.iter().enumerate() {
                    if j > 0 {
                        fact *= j as f64;
                    }
                    cov += (-s).powi(j as i32) / fact * lj;
                }
                Ok(cov)
            };
            let outer = |r: f64| -> f64 {
                let g = gain(xi, r);
                let lam = if strongest {
                    count_stronger(g).unwrap_or(f64::NAN)
                } else {
                    std::f64::consts::PI * lambda * r * r
                };
                two_pi_l * r * prob(xi, r) * (-lam).exp() * cond(r).unwrap_or(f64::NAN)
            };
            total += integrate(
                "k = 1 coverage (reference)",
                outer,
                0.0,
                radius,
                1e-9,
                1e-14,
            )?;
        }
        if !total.is_finite() {
            return Err(crate::Error::Quadrature {
                what: "k = 1 link-model coverage (reference): an inner integral failed",
                value: total,
                error: f64::NAN,
            });
        }
        out.push(total);
    }
    Ok(out)
}
