//! The meta distribution F̄(θ, x) = P(P_s(θ | Φ) > x) from the analytic moments: the beta
//! approximation from M_1 and M_2 (an approximation, Haenggi 2016) and the Gil–Pelaez
//! inversion of the imaginary moments (exact up to its stated numerical error; Rayleigh
//! links at k = 1 only, where M_{it} is available).

use num_complex::Complex64;

use super::moments::MetaAnalysis;
use crate::{Error, Result};

/// Checks reliabilities: each x in [0, 1].
///
/// # Errors
/// [`Error::InvalidParameter`] naming x and the range.
pub fn check_reliabilities(x: &[f64]) -> Result<()> {
    for &v in x {
        if !(0.0..=1.0).contains(&v) {
            return Err(Error::InvalidParameter {
                name: "reliability x (the meta distribution's argument, P_s > x)",
                value: v,
                valid: "in [0, 1]",
            });
        }
    }
    Ok(())
}

/// The beta approximation of the meta distribution (Haenggi, "The meta distribution of the
/// SIR in Poisson bipolar and cellular networks", IEEE TWC 15(4), 2016, Sec. III-D): the law
/// of P_s replaced by the beta law with the same mean M_1 and variance M_2 − M_1²,
/// F̄(x) ≈ 1 − I_x(M_1 β/(1 − M_1), β), β = (M_1 − M_2)(1 − M_1)/(M_2 − M_1²), I_x the
/// regularized incomplete beta function. **An approximation** (no error bound; its accuracy
/// is measured against the simulation in the tests), at each reliability of `x`.
///
/// # Errors
/// [`Error::InvalidParameter`] for an x outside [0, 1] or moments that no law on [0, 1]
/// has (0 < M_1 < 1 and M_1² < M_2 < M_1 are needed: a degenerate P_s has no beta law).
pub fn beta_approximation(m1: f64, m2: f64, x: &[f64]) -> Result<Vec<f64>> {
    check_reliabilities(x)?;
    if !(m1 > 0.0 && m1 < 1.0) {
        return Err(Error::InvalidParameter {
            name: "mean M_1 of the beta approximation",
            value: m1,
            valid: "in (0, 1) (a P_s that is almost surely 0 or 1 has no beta law)",
        });
    }
    if !(m2 > m1 * m1 && m2 < m1) {
        return Err(Error::InvalidParameter {
            name: "second moment M_2 of the beta approximation",
            value: m2,
            valid: "in (M_1², M_1): a variance in (0, M_1(1 − M_1))",
        });
    }
    let beta = (m1 - m2) * (1.0 - m1) / (m2 - m1 * m1);
    let a = m1 * beta / (1.0 - m1);
    x.iter()
        .map(|&v| {
            statrs::function::beta::checked_beta_reg(a, beta, v)
                .map(|i| 1.0 - i)
                .map_err(|_| Error::InvalidParameter {
                    name: "beta approximation's parameters (a, β)",
                    value: a,
                    valid: "a > 0 and β > 0",
                })
        })
        .collect()
}

/// A value of the meta distribution by Gil–Pelaez inversion, with its numerical error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InvertedPoint {
    /// The reliability x.
    pub reliability: f64,
    /// F̄(θ, x) = P(P_s > x) (dimensionless).
    pub value: f64,
    /// A bound on the discretisation (aliasing) error, from Markov's inequality on the
    /// negative moment M_{−b′}.
    pub aliasing_bound: f64,
    /// An estimate (not a bound) of the truncation error: the last terms' size continued
    /// with their observed decay and phase step (Dirichlet's test).
    pub truncation_estimate: f64,
}

/// Frequencies of the Gil–Pelaez sum (t_k = (k + ½)h, k < this): the imaginary moments of
/// ln P_s decay like t^{−δ}-ish (the density of ln P_s is singular at 0, where P_s → 1), so
/// the sum is long; one sweep over u_1 computes all of them.
const GP_TERMS: usize = 2048;

/// The aliasing error the period of the Gil–Pelaez sum is chosen for.
const GP_ALIASING: f64 = 1e-7;

/// The largest truncation estimate accepted (absolute, in F̄).
pub const GP_TRUNCATION_TOLERANCE: f64 = 1e-3;

impl MetaAnalysis {
    /// F̄(θ, x) at threshold θ for each reliability x by Gil–Pelaez inversion of the
    /// imaginary moments: with Z = ln P_s (given a served drop),
    /// P(P_s > x) = ½ + (1/π)∫_0^∞ Im[e^{−it ln x} M_{it}]/t dt (Haenggi 2016, Eq. (25)),
    /// times P(served). Discretised by the midpoint rule t_k = (k + ½)h, which replaces
    /// sign(Z − ln x) by a square wave of period 2L, L = 2π/h: the error is at most
    /// P(|Z − ln x| ≥ L) — 0 above when L ≥ −ln x, and below
    /// P(P_s < x e^{−L}) ≤ (x e^{−L})^{b′}·M_{−b′} (Markov) with b′ the largest of 1, ½, ¼
    /// whose negative moment is finite — chosen ≤ 1e-7. Truncated after [`GP_TERMS`] terms;
    /// the truncation is estimated from the last terms' size, decay and phase step (an
    /// estimate, not a bound: it assumes they continue smoothly), and reported.
    /// x = 0 and x = 1 are exact (P(served) and 0).
    ///
    /// # Errors
    /// [`Error::Unsupported`] unless the network's route has the imaginary moments (Rayleigh,
    /// k = 1); [`Error::InvalidParameter`] for x outside [0, 1] or θ outside its range;
    /// [`Error::Quadrature`] when the truncation estimate exceeds
    /// [`GP_TRUNCATION_TOLERANCE`]; the moments' errors.
    pub fn gil_pelaez(&self, threshold: f64, x: &[f64]) -> Result<Vec<InvertedPoint>> {
        check_reliabilities(x)?;
        let served = self.served_probability();
        // The negative moment of the aliasing bound: the largest b′ with a finite M_{−b′}.
        let mut neg = None;
        for bp in [1.0, 0.5, 0.25] {
            if let Ok(v) = self.real_moment(&[threshold], -bp) {
                neg = Some((bp, v[0]));
                break;
            }
        }
        let Some((bp, m_neg)) = neg else {
            return Err(Error::Unsupported {
                route: "meta distribution by Gil-Pelaez",
                reason: format!(
                    "at θ = {threshold}: no negative moment M_-b' (b' = 1, 1/2, 1/4) is finite, so the aliasing error of the inversion has no bound"
                ),
            });
        };
        let inner: Vec<f64> = x.iter().copied().filter(|&v| v > 0.0 && v < 1.0).collect();
        let period = inner
            .iter()
            .map(|&v| {
                let below = v.ln() + (m_neg.ln() - GP_ALIASING.ln()) / bp;
                below.max(-v.ln())
            })
            .fold(1.0, f64::max);
        let h = std::f64::consts::TAU / period;
        let ts: Vec<f64> = (0..GP_TERMS).map(|k| (k as f64 + 0.5) * h).collect();
        let moments = if inner.is_empty() {
            Vec::new()
        } else {
            self.imaginary_moments(threshold, &ts)?
        };
        // Decay of |M_{it}| over the last octave of the sum (|M| ~ t^{−ν}) and the phase step
        // of its last terms.
        let n = moments.len();
        let (nu, last, dpsi) = if n >= 4 {
            let (a, b) = (moments[n / 2].norm(), moments[n - 1].norm());
            let nu = (a / b).ln() / (ts[n - 1] / ts[n / 2]).ln();
            let dpsi = (moments[n - 1] / moments[n - 2]).arg();
            (nu.max(0.05), b, dpsi)
        } else {
            (1.0, 0.0, 0.0)
        };
        // The tail Σ_{k≥K} Im[e^{−it_k ln x} M(t_k)]/(π(k + ½)): by |M(t)| ≤ |M(t_K)|(t_K/t)^ν
        // at most |M(t_K)|(1/(K + ½) + 1/ν)/π; for terms whose phase turns by φ per step
        // (φ = h·ln(1/x) + the moments' own phase step) and whose size decreases, by
        // Dirichlet's test at most |M(t_K)|/((K + ½)|sin(φ/2)|)/π. The smaller of the two.
        let kf = GP_TERMS as f64 + 0.5;
        let truncation = |v: f64| -> f64 {
            let phi = -h * v.ln() + dpsi;
            let dirichlet = 1.0 / (kf * (0.5 * phi).sin().abs().max(1e-300));
            last * dirichlet.min(1.0 / kf + 1.0 / nu) / std::f64::consts::PI
        };
        x.iter()
            .map(|&v| {
                if v == 0.0 {
                    return Ok(InvertedPoint {
                        reliability: v,
                        value: served,
                        aliasing_bound: 0.0,
                        truncation_estimate: 0.0,
                    });
                }
                if v == 1.0 {
                    return Ok(InvertedPoint {
                        reliability: v,
                        value: 0.0,
                        aliasing_bound: 0.0,
                        truncation_estimate: 0.0,
                    });
                }
                let truncation = truncation(v);
                if truncation > GP_TRUNCATION_TOLERANCE {
                    return Err(Error::Quadrature {
                        what: "meta distribution by Gil-Pelaez inversion: the imaginary moments decay too slowly for the sum's length",
                        value: v,
                        error: truncation,
                    });
                }
                let lx = v.ln();
                let mut sum = 0.0;
                for (k, (m, &t)) in moments.iter().zip(&ts).enumerate() {
                    let z = Complex64::from_polar(1.0, -t * lx) * m;
                    sum += z.im / (k as f64 + 0.5);
                }
                let value = served * (0.5 + sum / std::f64::consts::PI);
                Ok(InvertedPoint {
                    reliability: v,
                    value,
                    aliasing_bound: served * (v * (-period).exp()).powf(bp) * m_neg,
                    truncation_estimate: served * truncation,
                })
            })
            .collect()
    }
}
