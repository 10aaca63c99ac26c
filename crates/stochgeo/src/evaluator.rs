//! One prepared evaluator per analysis route: the single place that decides "can this route
//! evaluate this network?".
//!
//! [`Network::evaluator`] checks every capability once and either fails with a typed error
//! ([`Error::Unsupported`], [`Error::Divergent`], …) or returns an [`Evaluator`] holding the
//! route's prepared state (the Gamma parameters of Theorem 3, the integer m of the closed k = 1
//! form, …). Its methods then only validate their own arguments (thresholds, density points)
//! and compute; a capability that depends on the quantity (the ergodic rate needs
//! P(N ≤ k) ≤ [`MAX_INTERFERENCE_FREE_PROBABILITY`]; the exact route has no densities) is also
//! decided in the constructor and stored.

use crate::coverage::{Analysis, Quantity, Theorem3};
use crate::lemmas::{InterferenceFit, SignalFit};
use crate::network::{HeightLaw, MAX_INTERFERENCE_FREE_PROBABILITY, Network};
#[cfg(test)]
use crate::toolkit::rate::threshold_integral;
use crate::toolkit::rate::{RATE_TAIL_TOLERANCE, check_rate_tail, checked_rate};
use crate::{Error, Result};

/// The smallest SIR threshold (linear) the evaluators accept: 1e-5 = −50 dB.
pub const MIN_THRESHOLD: f64 = 1e-5;

/// The largest SIR threshold (linear) the evaluators accept: 1e6 = +60 dB.
pub const MAX_THRESHOLD: f64 = 1e6;

/// The largest CoMP set size k of the exact route (the range its accuracy is tested on).
pub const MAX_EXACT_K: usize = 16;

/// The largest Nakagami m of the exact route: the network's own limit (`limits`: m ≤ 100), so
/// that the default analysis never changes route as m grows. Checked against the simulation
/// at m = 80, 99.5 and 100 (k = 1…16, α = 2.3…6, within 2.4σ at 2·10⁶ drops, and continuous
/// from m = 50: P(SIR > 0 dB) 0.98857 → 0.98952 at the paper's network); the amplitude
/// densities are built in logarithms and the downward recurrence stays below e^{134}, so
/// nothing overflows, and the grid's resolution checks decide as everywhere else.
pub const MAX_EXACT_M: f64 = crate::network::limits::NAKAGAMI_M_MAX;

/// The largest integer m for which the closed k = 1 form (exact derivatives of the Laplace
/// transform, an alternating sum of m terms) is used; above it the alternating sum loses more
/// than 1e-7 to cancellation and the general route takes over.
pub const MAX_CLOSED_K1_M: u32 = 8;

/// Where the continuous height law's lower end counts as "at zero" for the moment-based routes
/// (Gamma, conditional Gamma): Hmin < 1e-3·Hmax. Their height integrands grow like h^(2−α)
/// towards h = 0, which 24 Gauss–Legendre nodes cannot resolve.
const MOMENT_ROUTE_MIN_HEIGHT_RATIO: f64 = 1e-3;

/// The factor by which the lower bound on P(SIR > e¹⁴ − 1) must exceed
/// [`RATE_TAIL_TOLERANCE`] before the exact rate skips its first pass: far beyond the route's
/// own error in that probability (~1e-5 absolute at worst, here 1e-4), so that the skip is
/// taken only where the first pass's check would fail with certainty.
const RATE_SKIP_MARGIN: f64 = 100.0;

/// The prepared state of one route.
#[derive(Clone, Debug)]
enum Route {
    Gamma(Theorem3),
    ConditionalGamma,
    /// k = 1, integer m ≤ [`MAX_CLOSED_K1_M`].
    ExactClosedK1 {
        m: u32,
    },
    ExactGeneral,
    /// A non-default channel (LoS/NLoS, noise, antennas, association): `channel_analysis.rs`.
    Channel,
}

/// A prepared analysis route for one network: coverage, ergodic rate and densities.
///
/// ```
/// use uavcomp_stochgeo::{Analysis, Network};
/// let net = Network::builder().build().unwrap();
/// let ev = net.evaluator(Analysis::ConditionalGamma).unwrap();
/// let p = ev.coverage(&[0.1, 1.0, 10.0]).unwrap();
/// assert!(p[0] > p[1] && p[1] > p[2]);
/// // Thresholds outside −50…+60 dB are a typed error, not a panic.
/// assert!(ev.coverage(&[f64::INFINITY]).is_err());
/// ```
#[derive(Clone, Debug)]
pub struct Evaluator {
    net: Network,
    analysis: Analysis,
    route: Route,
    /// Why the ergodic rate cannot be reported, if it cannot.
    rate_unsupported: Option<Error>,
    /// Why densities cannot be evaluated, if they cannot.
    density_unsupported: Option<Error>,
}

fn unsupported(route: &'static str, reason: String) -> Error {
    Error::Unsupported { route, reason }
}

/// The analysis name as a static string (for error messages).
fn route_name(a: Analysis) -> &'static str {
    match a {
        Analysis::Gamma { .. } => "a Gamma variant of Theorem 3",
        Analysis::ConditionalGamma => "conditional-gamma",
        Analysis::Exact => "exact",
    }
}

impl Network {
    /// Prepares the route `analysis` for this network, checking once everything the route
    /// needs.
    ///
    /// * Gamma variants: builds Theorem 3's parameters (Lemma 1, Lemma 2); refused for a
    ///   continuous height law with Hmin < 1e-3·Hmax.
    /// * `ConditionalGamma`: the same height condition for k > 1; the conditional laws at
    ///   u_k = k are built once as a probe.
    /// * `Exact`: k ≤ [`MAX_EXACT_K`], m ≤ [`MAX_EXACT_M`]; any Hmin ≥ 0. The closed k = 1 form
    ///   for integer m ≤ [`MAX_CLOSED_K1_M`] (an integer, never a truncating cast), the general
    ///   grid/inversion route otherwise.
    ///
    /// # Errors
    /// [`Error::Unsupported`] naming the route, the parameter and the supported range;
    /// [`Error::Divergent`] / [`Error::InvalidGammaFit`] from the Gamma parameters.
    pub fn evaluator(&self, analysis: Analysis) -> Result<Evaluator> {
        let name = route_name(analysis);
        let paper = self.channel().is_paper();
        let (hmin, hmax) = self.heights().range();
        let continuous = !matches!(self.heights(), HeightLaw::Fixed(_));
        let low_heights = continuous && hmin < MOMENT_ROUTE_MIN_HEIGHT_RATIO * hmax;
        let low_reason = || {
            format!(
                "Hmin = {hmin} m is below 1e-3·Hmax = {} m: the height integrands grow like h^(2-α) towards h = 0 and the height quadrature cannot resolve them (use Hmin >= 1e-3·Hmax, a fixed height, or the exact route)",
                MOMENT_ROUTE_MIN_HEIGHT_RATIO * hmax
            )
        };
        let channel_reason = || {
            "a non-default channel (LoS/NLoS, noise, antennas, association) is analysed by the exact route only; the Gamma fits of Lemmas 1-2 are not extended (docs/model.md, Channels)".to_string()
        };
        let route = match analysis {
            Analysis::Gamma {
                signal,
                interference,
            } => {
                if !paper {
                    return Err(unsupported(name, channel_reason()));
                }
                if low_heights {
                    return Err(unsupported(name, low_reason()));
                }
                let t = self.theorem3(signal, interference)?;
                // Degenerate fits (both shapes below MIN_RULE_SHAPE) are refused here, once.
                t.check_rule_shapes()?;
                Route::Gamma(t)
            }
            Analysis::ConditionalGamma => {
                if !paper {
                    return Err(unsupported(name, channel_reason()));
                }
                if low_heights && self.k() > 1 {
                    return Err(unsupported(name, low_reason()));
                }
                self.conditional_gamma_probe()?;
                Route::ConditionalGamma
            }
            Analysis::Exact => {
                self.check_exact_domain()?;
                if paper {
                    match closed_k1_order(self.k(), self.fading().m) {
                        Some(m) => Route::ExactClosedK1 { m },
                        None => Route::ExactGeneral,
                    }
                } else {
                    crate::channel_analysis::check_channel(self)?;
                    Route::Channel
                }
            }
        };
        let rate_unsupported = self.rate_refusal();
        let density_unsupported = if matches!(analysis, Analysis::Exact) {
            Some(unsupported(
                name,
                "densities (Fig. 7) are not implemented for the exact route; use conditional-gamma"
                    .into(),
            ))
        } else {
            None
        };
        Ok(Evaluator {
            net: self.clone(),
            analysis,
            route,
            rate_unsupported,
            density_unsupported,
        })
    }

    /// The exact route's domain, the same for every channel (checked in this one place): k ≤
    /// [`MAX_EXACT_K`] and every link state's Nakagami m ≤ [`MAX_EXACT_M`] (the network's m
    /// for the paper's single state).
    ///
    /// # Errors
    /// [`Error::Unsupported`] naming the parameter, its value and the supported range.
    fn check_exact_domain(&self) -> Result<()> {
        let name = route_name(Analysis::Exact);
        if self.k() > MAX_EXACT_K {
            return Err(unsupported(
                name,
                format!(
                    "CoMP set size k = {} is above {MAX_EXACT_K}, the range the route is tested on",
                    self.k()
                ),
            ));
        }
        for s in self.channel().states(self.alpha(), self.fading().m) {
            let m = s.m();
            if m > MAX_EXACT_M {
                return Err(unsupported(
                    name,
                    format!(
                        "Nakagami m = {m} is above {MAX_EXACT_M}, the range the route is tested on"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Why the ergodic rate cannot be reported, if it cannot (the same rule for every route
    /// and channel): without noise, drops with no interferer have SIR = +∞, so the rate is
    /// refused when P(N ≤ k) > [`MAX_INTERFERENCE_FREE_PROBABILITY`]; with noise the SINR is
    /// finite in every drop and the rate is defined.
    fn rate_refusal(&self) -> Option<Error> {
        if self.channel().normalized_noise() > 0.0 {
            return None;
        }
        let p_free = self.at_most_probability(self.k());
        (p_free > MAX_INTERFERENCE_FREE_PROBABILITY).then(|| Error::Divergent {
            quantity: "ergodic rate (interference-limited)",
            reason: format!(
                "P(N <= k) = {p_free:e} > {MAX_INTERFERENCE_FREE_PROBABILITY:e}: drops with no interferer have SIR = +inf (add noise, enlarge the region or raise the density; see docs/model.md, 'Short and interference-free drops')"
            ),
        })
    }

    /// The most accurate evaluator that can be built for this network: `Exact`, else
    /// `ConditionalGamma`, else Theorem 3 with exact moments and the interferers beyond r_k.
    ///
    /// # Errors
    /// The exact route's error when none can be built.
    pub fn best_evaluator(&self) -> Result<Evaluator> {
        let exact = self.evaluator(Analysis::Exact);
        if exact.is_ok() {
            return exact;
        }
        for a in [
            Analysis::ConditionalGamma,
            Analysis::Gamma {
                signal: SignalFit::ExactMoments,
                interference: InterferenceFit::Excluded,
            },
        ] {
            if let Ok(e) = self.evaluator(a) {
                return Ok(e);
            }
        }
        exact
    }
}

/// The closed k = 1 form applies: k = 1 and m an integer in 1..=[`MAX_CLOSED_K1_M`].
fn closed_k1_order(k: usize, m: f64) -> Option<u32> {
    if k != 1 || m.fract() != 0.0 || !(1.0..=f64::from(MAX_CLOSED_K1_M)).contains(&m) {
        return None;
    }
    // m is an integer in 1..=8 here: the conversion is exact.
    (1..=MAX_CLOSED_K1_M).find(|&i| f64::from(i) == m)
}

/// Checks every threshold is a linear SIR in [`MIN_THRESHOLD`, `MAX_THRESHOLD`].
fn check_thresholds(thresholds: &[f64]) -> Result<()> {
    for &g in thresholds {
        if !(MIN_THRESHOLD..=MAX_THRESHOLD).contains(&g) {
            return Err(Error::InvalidParameter {
                name: "SIR threshold γ (linear)",
                value: g,
                valid: "in [1e-5, 1e6], i.e. -50 to +60 dB",
            });
        }
    }
    Ok(())
}

impl Evaluator {
    /// The route this evaluator runs.
    pub fn analysis(&self) -> Analysis {
        self.analysis
    }

    /// The network it evaluates.
    pub fn network(&self) -> &Network {
        &self.net
    }

    /// Coverage probability P(SIR > γ) (dimensionless) at each linear threshold γ, `Eq: CP`
    /// for the Gamma variants, its conditional form averaged over u_k for `ConditionalGamma`,
    /// the approximation-free value for `Exact` (accuracy ~5e-6 absolute; see docs/model.md).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a threshold outside [1e-5, 1e6] (−50…+60 dB) or NaN;
    /// [`Error::Quadrature`] where a numerical step cannot reach its stated accuracy.
    pub fn coverage(&self, thresholds: &[f64]) -> Result<Vec<f64>> {
        check_thresholds(thresholds)?;
        self.coverage_unchecked(thresholds)
    }

    /// [`Self::coverage`] for any positive thresholds (the rate integrates beyond 60 dB).
    fn coverage_unchecked(&self, thresholds: &[f64]) -> Result<Vec<f64>> {
        let net = &self.net;
        match &self.route {
            Route::Gamma(t) => thresholds.iter().map(|&g| t.coverage(g)).collect(),
            Route::ConditionalGamma => net.conditional_gamma_coverage(thresholds),
            Route::ExactClosedK1 { m } => thresholds
                .iter()
                .map(|&g| net.exact_coverage_k1(*m, g))
                .collect(),
            Route::ExactGeneral => net.exact_coverage_curve(thresholds),
            Route::Channel => net.channel_coverage(thresholds),
        }
    }

    /// Ergodic rate E[ln(1 + SIR)] (nats): `Eq: ADR` for the Gamma variants, averaged over u_k
    /// for `ConditionalGamma`; for `Exact` (either form), one sweep over u_k that convolves each
    /// node's tabulated CDF of I with the logistic kernel and its T density
    /// (`Network::exact_rate_truncated`), R = ∫₀^{x_max} P(SIR > x)/(1 + x) dx at
    /// x_max = e^14 − 1, extended to e^50 − 1 when P(SIR > e^14 − 1) > 1e-6, with a typed error
    /// if the coverage is still above 1e-6 there. Accuracy ~1e-5 nats (against the threshold
    /// integral of the coverage: 3e-9 at k = 1 through the closed form, 9e-6 at k = 4).
    ///
    /// # Errors
    /// [`Error::Divergent`] when P(N ≤ k) > [`MAX_INTERFERENCE_FREE_PROBABILITY`] (drops without
    /// interferer make the rate infinite); the route's numerical errors.
    pub fn ergodic_rate(&self) -> Result<f64> {
        if let Some(e) = &self.rate_unsupported {
            return Err(e.clone());
        }
        let net = &self.net;
        let rate = match &self.route {
            Route::Gamma(t) => t.ergodic_rate()?,
            Route::ConditionalGamma => net.conditional_gamma_rate()?,
            Route::ExactClosedK1 { .. } | Route::ExactGeneral => self.exact_rate()?,
            Route::Channel => net.channel_ergodic_rate()?,
        };
        checked_rate("ergodic rate", rate)
    }

    /// The exact rate, for both exact routes (the closed k = 1 form has no rate of its own):
    /// one sweep over u_k ([`Network::exact_rate_truncated`]: the logistic convolution of each
    /// node's F_I table with its T density, i.e. R = ∫₀^{x_max} P(SIR > x)/(1 + x) dx without
    /// tabulating thresholds) at x_max = e^14 − 1, then e^50 − 1 if P(SIR > e^14 − 1) > 1e-6
    /// (directly at e^50 − 1 where a lower bound on that probability shows it).
    fn exact_rate(&self) -> Result<f64> {
        let x_first = 14f64.exp_m1();
        // Where a lower bound on P(SIR > e¹⁴ − 1) (no inversion: `rate_tail_exceeds`)
        // already exceeds the tolerance by the margin [`RATE_SKIP_MARGIN`], the first pass's
        // tail check would fail and its values be thrown away: start at e⁵⁰ − 1. The result is
        // the one the two passes give (heavy tails: heights near 0, where the first pass costs
        // as much as the second).
        let skip_first = self
            .net
            .rate_tail_exceeds(x_first, RATE_SKIP_MARGIN * RATE_TAIL_TOLERANCE)?;
        let first = if skip_first {
            None
        } else {
            Some(self.net.exact_rate_truncated(x_first)?)
        };
        let (rate, end) = match first {
            Some((rate, end)) if end <= RATE_TAIL_TOLERANCE => (rate, end),
            _ => self.net.exact_rate_truncated(50f64.exp_m1())?,
        };
        check_rate_tail(
            "exact ergodic rate: P(SIR > e^50) is above 1e-6, the tail is not resolved",
            end,
        )?;
        Ok(rate)
    }

    /// R ≈ ∫₀^{τ_end} P(SIR > e^τ − 1) dτ and the coverage at τ_end, by the toolkit's
    /// threshold integral ([`threshold_integral`]) over this evaluator's coverage: the tests'
    /// independent route to the rate, through the coverage curve.
    #[cfg(test)]
    fn rate_by_thresholds(&self, tau_end: u32) -> Result<(f64, f64)> {
        threshold_integral(tau_end, |th| self.coverage_unchecked(th))
    }

    /// Density of S (per W), I (per W) or the SIR (dimensionless) at each x ≥ 0: `Eq: S-ccdf`,
    /// `Eq: I-apdf`, `Eq: SIR1-apdf` for the Gamma variants; their mixture over u_k for
    /// `ConditionalGamma`. x = +∞ gives 0.
    ///
    /// # Errors
    /// [`Error::Unsupported`] for the exact route; [`Error::InvalidParameter`] for x < 0 or
    /// NaN; [`Error::Quadrature`] (SIR).
    pub fn density(&self, q: Quantity, x: &[f64]) -> Result<Vec<f64>> {
        if let Some(e) = &self.density_unsupported {
            return Err(e.clone());
        }
        for &v in x {
            if v.is_nan() || v < 0.0 {
                return Err(Error::InvalidParameter {
                    name: "density argument x (W for S and I, linear for the SIR)",
                    value: v,
                    valid: ">= 0",
                });
            }
        }
        let net = &self.net;
        match &self.route {
            Route::Gamma(t) => x.iter().map(|&v| t.density(q, v)).collect(),
            Route::ConditionalGamma => net.conditional_gamma_density(q, x),
            Route::ExactClosedK1 { .. } | Route::ExactGeneral | Route::Channel => Err(unsupported(
                "exact",
                "densities are not implemented for the exact route".into(),
            )),
        }
    }
}

#[cfg(test)]
mod tests;
