//! The ergodic rate's shared pieces: the tail check of a truncated rate, the guards that
//! refuse a value that is not a number instead of reporting it (a NaN rate must never become
//! 0 nats), and (for the tests) R = E[ln(1 + SINR)] = ∫₀^∞ P(SINR > e^τ − 1) dτ (nats) by a
//! threshold integral over any route's coverage: the independent check of the exact route's
//! rate, which convolves F_I with its kernels instead.

#[cfg(test)]
use crate::numerics::GaussLegendre;
use crate::{Error, Result};

/// The panel edges in τ = ln(1 + x) of the threshold integral inside [0, 1]: graded towards
/// τ = 0, because P(SINR > x) can fall from 1 to 0.8 within x < 0.05 (k = 1), and a serving
/// NLoS link against LoS interferers gives SIR ≪ 1 with a power-law tail (unit panels from
/// τ = 0 were 6.3e-4 nats off at k = 1; decades below 1e-3 missing cost 1.7e-3 nats at
/// high-rise urban, k = 1). Above τ = 1 unit panels follow.
#[cfg(test)]
const GRADED_EDGES: [f64; 14] = [
    0.0, 1e-6, 1e-5, 1e-4, 1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.2, 0.35, 0.5, 0.75, 1.0,
];

/// Gauss–Legendre points per panel of the threshold integral.
#[cfg(test)]
const RATE_PANEL_POINTS: usize = 8;

/// The largest P(SINR > e^τ_end − 1) at which a threshold integral truncated at τ_end is
/// accepted (dimensionless): the coverage's own accuracy (~1e-6), so that the truncation costs
/// at most ~1e-6·(the tail's mean excess) nats.
pub(crate) const RATE_TAIL_TOLERANCE: f64 = 1e-6;

/// R ≈ ∫₀^{τ_end} P(SINR > e^τ − 1) dτ (nats) by [`RATE_PANEL_POINTS`]-point Gauss–Legendre on
/// the panels of [`GRADED_EDGES`] then unit panels up to τ_end (an integer ≥ 1), and the
/// coverage at the end, P(SINR > e^τ_end − 1): one call of `coverage` with every threshold
/// (linear, ascending panels; the last entry is e^τ_end − 1).
///
/// Accuracy: that of the coverage (absolute ε per threshold gives ≤ ε·τ_end nats) plus the
/// panels' quadrature error (≤ 1e-7 nats on the exact route's curves, tests), plus the
/// truncated tail, which the caller bounds by the returned end value ([`check_rate_tail`]).
///
/// # Errors
/// The coverage's errors.
#[cfg(test)]
pub(crate) fn threshold_integral(
    tau_end: u32,
    coverage: impl FnOnce(&[f64]) -> Result<Vec<f64>>,
) -> Result<(f64, f64)> {
    let gl = GaussLegendre::new(RATE_PANEL_POINTS);
    let mut edges = GRADED_EDGES.to_vec();
    edges.extend((2..=tau_end.max(1)).map(f64::from));
    let nodes: Vec<(f64, f64)> = edges
        .windows(2)
        .flat_map(|w| gl.on(w[0], w[1]).collect::<Vec<_>>())
        .collect();
    let mut th: Vec<f64> = nodes.iter().map(|&(t, _)| t.exp_m1()).collect();
    th.push(f64::from(tau_end.max(1)).exp_m1());
    let p = coverage(&th)?;
    if p.len() != th.len() {
        return Err(Error::Quadrature {
            what: "threshold integral of the rate: the coverage returned a wrong number of values",
            value: p.len() as f64,
            error: f64::NAN,
        });
    }
    let integral = nodes.iter().zip(&p).map(|(&(_, w), p)| w * p).sum();
    Ok((
        checked_rate("rate by its threshold integral", integral)?,
        p[nodes.len()],
    ))
}

/// Refuses a rate truncated at τ_end whose coverage there, `tail` = P(SINR > e^τ_end − 1), is
/// above [`RATE_TAIL_TOLERANCE`]: the truncated part is then not resolved.
///
/// # Errors
/// [`Error::Quadrature`] naming `what`, with the tail as its value.
pub(crate) fn check_rate_tail(what: &'static str, tail: f64) -> Result<()> {
    if tail.is_nan() || tail > RATE_TAIL_TOLERANCE {
        return Err(Error::Quadrature {
            what,
            value: tail,
            error: f64::NAN,
        });
    }
    Ok(())
}

/// An ergodic rate (nats) that is a number: finite and > 0 (E[ln(1 + SINR)] > 0 whenever the
/// SINR is positive with positive probability, so 0 or less can only come from a failed
/// computation, as can NaN).
///
/// # Errors
/// [`Error::Quadrature`] naming `what`, with the value.
pub(crate) fn checked_rate(what: &'static str, rate: f64) -> Result<f64> {
    if rate.is_finite() && rate > 0.0 {
        Ok(rate)
    } else {
        Err(Error::Quadrature {
            what,
            value: rate,
            error: f64::NAN,
        })
    }
}

/// A value that is finite (NaN and ±∞ refused).
///
/// # Errors
/// [`Error::Quadrature`] naming `what`, with the value.
pub(crate) fn checked_finite(what: &'static str, v: f64) -> Result<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Error::Quadrature {
            what,
            value: v,
            error: f64::NAN,
        })
    }
}

/// A conditional rate or probability that is a number: finite and ≥ 0 (a conditional value
/// may be 0, e.g. far serving UAVs). NaN is refused, never clamped.
///
/// # Errors
/// [`Error::Quadrature`] naming `what`, with the value.
pub(crate) fn checked_nonnegative(what: &'static str, v: f64) -> Result<f64> {
    let v = checked_finite(what, v)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(Error::Quadrature {
            what,
            value: v,
            error: f64::NAN,
        })
    }
}

/// A probability that is a number, clamped to [0, 1] against rounding (NaN is refused:
/// `f64::clamp` would pass it through and `max` would turn it into 0).
///
/// # Errors
/// [`Error::Quadrature`] naming `what`, with the value.
pub(crate) fn checked_probability(what: &'static str, p: f64) -> Result<f64> {
    if p.is_nan() {
        return Err(Error::Quadrature {
            what,
            value: p,
            error: f64::NAN,
        });
    }
    Ok(p.clamp(0.0, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_nan_or_non_positive_rate_is_an_error_not_zero() {
        for v in [f64::NAN, 0.0, -1e-300, -1.0, f64::INFINITY] {
            let e = checked_rate("test rate", v).unwrap_err().to_string();
            assert!(e.contains("test rate"), "{e}");
        }
        assert_eq!(checked_rate("r", 0.25).unwrap(), 0.25);
        assert!(checked_nonnegative("c", f64::NAN).is_err());
        assert_eq!(checked_nonnegative("c", 0.0).unwrap(), 0.0);
        assert!(checked_probability("p", f64::NAN).is_err());
        assert_eq!(checked_probability("p", 1.0 + 1e-15).unwrap(), 1.0);
        assert!(check_rate_tail("t", f64::NAN).is_err());
        assert!(check_rate_tail("t", 2e-6).is_err());
        assert!(check_rate_tail("t", 1e-7).is_ok());
    }

    /// The threshold integral of a known coverage: P(SIR > x) = 1/(1 + x)^a gives
    /// R = ∫₀^∞ e^{−aτ} dτ = 1/a exactly (and e^{−a·τ_end} at the end).
    #[test]
    fn threshold_integral_matches_a_closed_form() {
        for a in [0.3, 1.0, 4.0] {
            let (r, end) = threshold_integral(60, |th| {
                Ok(th.iter().map(|&x| (1.0 + x).powf(-a)).collect())
            })
            .unwrap();
            assert!(
                (r - 1.0 / a).abs() < 1e-9 + (-a * 60.0f64).exp() / a,
                "{a}: {r}"
            );
            assert!((end - (-a * 60.0f64).exp()).abs() < 1e-12);
        }
        // A coverage that fails, or returns NaN, is an error.
        assert!(threshold_integral(20, |th| Ok(vec![f64::NAN; th.len()])).is_err());
        assert!(threshold_integral(20, |_| Ok(vec![0.5])).is_err());
    }
}
