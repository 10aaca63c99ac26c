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

use crate::coverage::{Analysis, Quantity};
use crate::network::{MAX_INTERFERENCE_FREE_PROBABILITY, Network};
use crate::routes::{ConditionalGammaRoute, ExactRoute, GammaRoute, unsupported};
use crate::toolkit::rate::checked_rate;
#[cfg(test)]
use crate::toolkit::rate::threshold_integral;
use crate::{Error, Result};

/// The smallest SIR threshold (linear) the evaluators accept: 1e-5 = −50 dB.
pub const MIN_THRESHOLD: f64 = 1e-5;

/// The largest SIR threshold (linear) the evaluators accept: 1e6 = +60 dB.
pub const MAX_THRESHOLD: f64 = 1e6;

/// The prepared route of an evaluator: one struct per analysis (`routes.rs`).
#[derive(Clone, Debug)]
enum Route {
    Gamma(GammaRoute),
    ConditionalGamma(ConditionalGammaRoute),
    Exact(ExactRoute),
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
    /// * `Exact`: k ≤ [`crate::MAX_EXACT_K`], m ≤ [`crate::MAX_EXACT_M`]; any Hmin ≥ 0. The closed k = 1 form
    ///   for integer m ≤ [`crate::MAX_CLOSED_K1_M`] (an integer, never a truncating cast), the general
    ///   grid/inversion route otherwise.
    ///
    /// # Errors
    /// [`Error::Unsupported`] naming the route, the parameter and the supported range;
    /// [`Error::Divergent`] / [`Error::InvalidGammaFit`] from the Gamma parameters.
    pub fn evaluator(&self, analysis: Analysis) -> Result<Evaluator> {
        let route = match analysis {
            Analysis::Gamma {
                signal,
                interference,
            } => Route::Gamma(GammaRoute::new(self, signal, interference)?),
            Analysis::ConditionalGamma => {
                Route::ConditionalGamma(ConditionalGammaRoute::new(self)?)
            }
            Analysis::Exact => Route::Exact(ExactRoute::new(self)?),
        };
        let density_unsupported = matches!(analysis, Analysis::Exact).then(|| {
            unsupported(
                route_name(analysis),
                "densities (Fig. 7) are not implemented for the exact route; use conditional-gamma"
                    .into(),
            )
        });
        Ok(Evaluator {
            net: self.clone(),
            analysis,
            route,
            rate_unsupported: self.rate_refusal(),
            density_unsupported,
        })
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

    /// The default analysis: the exact one, wherever it answers — and where it refuses, its
    /// typed error, never an approximation silently. The approximate analyses (Theorem 3's
    /// Gamma variants, conditional Gamma) are the paper's formulas and stay available when
    /// requested explicitly; measured against the exact analysis over random networks of the
    /// whole accepted domain they are off by up to ~1 in coverage and ~14 nats in rate
    /// (`docs/model.md`, "Measured error of the approximate analyses"), so no stated error of
    /// theirs holds there. (The former fallback made `best` jump route as a parameter moved:
    /// exact 0.9886 at m = 50, conditional-gamma 0.9424 at m = 100, simulation 0.9885 / 0.9899.)
    ///
    /// # Errors
    /// The exact analysis' error ([`Error::Unsupported`] naming the parameter and its range,
    /// e.g. k > [`crate::MAX_EXACT_K`]).
    pub fn best_evaluator(&self) -> Result<Evaluator> {
        self.evaluator(Analysis::Exact).map_err(|e| match e {
            Error::Unsupported { route, reason } => Error::Unsupported {
                route,
                reason: format!(
                    "{reason}; the approximate analyses (conditional-gamma, the Gamma variants) can be requested explicitly, their measured errors are in docs/model.md"
                ),
            },
            other => other,
        })
    }
}

/// Checks every threshold is a linear SIR in [`MIN_THRESHOLD`, `MAX_THRESHOLD`].
pub(crate) fn check_thresholds(thresholds: &[f64]) -> Result<()> {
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
    /// The exact route's strategy (`grid`, `closed-k1 m = …`, `link-model`), for the tests.
    #[cfg(test)]
    fn exact_strategy(&self) -> Option<String> {
        match &self.route {
            Route::Exact(r) => Some(r.strategy()),
            _ => None,
        }
    }

    /// The route this evaluator runs.
    pub fn analysis(&self) -> Analysis {
        self.analysis
    }

    /// The network it evaluates.
    pub fn network(&self) -> &Network {
        &self.net
    }

    /// Whether [`Self::ergodic_rate`] can be evaluated here, decided in the constructor and
    /// computing nothing: `Ok`, or the capability error the rate would return.
    ///
    /// ```
    /// use uavcomp_stochgeo::{Analysis, Network};
    /// // A 100 m disk at 1 UAV/km² holds no interferer in most drops: the rate is refused.
    /// let net = Network::builder().density_per_km2(1.0).disk(100.0).build().unwrap();
    /// let ev = net.evaluator(Analysis::Exact).unwrap();
    /// assert!(ev.rate_supported().is_err() && ev.ergodic_rate().is_err());
    /// let ev = Network::builder().build().unwrap().evaluator(Analysis::Exact).unwrap();
    /// assert!(ev.rate_supported().is_ok());
    /// ```
    ///
    /// # Errors
    /// [`Error::Divergent`] when P(N ≤ k) > [`MAX_INTERFERENCE_FREE_PROBABILITY`] without noise.
    pub fn rate_supported(&self) -> Result<()> {
        self.rate_unsupported.clone().map_or(Ok(()), Err)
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
        match &self.route {
            Route::Gamma(r) => r.coverage(thresholds),
            Route::ConditionalGamma(r) => r.coverage(thresholds),
            Route::Exact(r) => r.coverage(thresholds),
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
        let rate = match &self.route {
            Route::Gamma(r) => r.ergodic_rate()?,
            Route::ConditionalGamma(r) => r.ergodic_rate()?,
            Route::Exact(r) => r.ergodic_rate()?,
        };
        checked_rate("ergodic rate", rate)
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
        match &self.route {
            Route::Gamma(r) => r.density(q, x),
            Route::ConditionalGamma(r) => r.density(q, x),
            Route::Exact(_) => Err(unsupported(
                "exact",
                "densities are not implemented for the exact route".into(),
            )),
        }
    }
}

#[cfg(test)]
mod tests;
