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
use crate::numerics::GaussLegendre;
use crate::{Error, Result};

/// The smallest SIR threshold (linear) the evaluators accept: 1e-5 = −50 dB.
pub const MIN_THRESHOLD: f64 = 1e-5;

/// The largest SIR threshold (linear) the evaluators accept: 1e6 = +60 dB.
pub const MAX_THRESHOLD: f64 = 1e6;

/// The largest CoMP set size k of the exact route (the range its accuracy is tested on).
pub const MAX_EXACT_K: usize = 16;

/// The largest Nakagami m of the exact route (tested up to here; the amplitude densities are
/// built in logarithms, so nothing overflows, but the grid's resolution check is what decides).
pub const MAX_EXACT_M: f64 = 50.0;

/// The largest integer m for which the closed k = 1 form (exact derivatives of the Laplace
/// transform, an alternating sum of m terms) is used; above it the alternating sum loses more
/// than 1e-7 to cancellation and the general route takes over.
pub const MAX_CLOSED_K1_M: u32 = 8;

/// Where the continuous height law's lower end counts as "at zero" for the moment-based routes
/// (Gamma, conditional Gamma): Hmin < 1e-3·Hmax. Their height integrands grow like h^(2−α)
/// towards h = 0, which 24 Gauss–Legendre nodes cannot resolve.
const MOMENT_ROUTE_MIN_HEIGHT_RATIO: f64 = 1e-3;

/// The tail tolerance of the exact ergodic rate: P(SIR > e^t − 1) must fall below this at the
/// end of the t-range integrated. It is the coverage's own accuracy (~1e-6: the truncated-mass
/// term of the grid carries up to that much at every threshold), so the rate is good to ~1e-5.
const RATE_TAIL_TOLERANCE: f64 = 1e-6;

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
        if !self.channel().is_paper() {
            // Only the exact route knows the channel; its own checks say what it cannot do.
            crate::channel_analysis::check_route(self, analysis)?;
            return Ok(Evaluator {
                net: self.clone(),
                analysis,
                route: Route::Channel,
                rate_unsupported: None,
                density_unsupported: Some(unsupported(
                    name,
                    "densities are not implemented for a non-default channel".into(),
                )),
            });
        }
        let (hmin, hmax) = self.heights().range();
        let continuous = !matches!(self.heights(), HeightLaw::Fixed(_));
        let low_heights = continuous && hmin < MOMENT_ROUTE_MIN_HEIGHT_RATIO * hmax;
        let low_reason = || {
            format!(
                "Hmin = {hmin} m is below 1e-3·Hmax = {} m: the height integrands grow like h^(2-α) towards h = 0 and the height quadrature cannot resolve them (use Hmin >= 1e-3·Hmax, a fixed height, or the exact route)",
                MOMENT_ROUTE_MIN_HEIGHT_RATIO * hmax
            )
        };
        let route = match analysis {
            Analysis::Gamma {
                signal,
                interference,
            } => {
                if low_heights {
                    return Err(unsupported(name, low_reason()));
                }
                let t = self.theorem3(signal, interference)?;
                // Degenerate fits (both shapes below MIN_RULE_SHAPE) are refused here, once.
                t.check_rule_shapes()?;
                Route::Gamma(t)
            }
            Analysis::ConditionalGamma => {
                if low_heights && self.k() > 1 {
                    return Err(unsupported(name, low_reason()));
                }
                self.conditional_gamma_probe()?;
                Route::ConditionalGamma
            }
            Analysis::Exact => {
                let m = self.fading().m;
                if self.k() > MAX_EXACT_K {
                    return Err(unsupported(
                        name,
                        format!(
                            "CoMP set size k = {} is above {MAX_EXACT_K}, the range the route is tested on",
                            self.k()
                        ),
                    ));
                }
                if m > MAX_EXACT_M {
                    return Err(unsupported(
                        name,
                        format!(
                            "Nakagami m = {m} is above {MAX_EXACT_M}, the range the route is tested on"
                        ),
                    ));
                }
                match closed_k1_order(self.k(), m) {
                    Some(m) => Route::ExactClosedK1 { m },
                    None => Route::ExactGeneral,
                }
            }
        };
        let p_free = self.at_most_probability(self.k());
        let rate_unsupported = (p_free > MAX_INTERFERENCE_FREE_PROBABILITY).then(|| {
            Error::Divergent {
                quantity: "ergodic rate (interference-limited)",
                reason: format!(
                    "P(N <= k) = {p_free:e} > {MAX_INTERFERENCE_FREE_PROBABILITY:e}: drops with no interferer have SIR = +inf (enlarge the region or raise the density; see docs/model.md, 'Short and interference-free drops')"
                ),
            }
        });
        let density_unsupported = matches!(analysis, Analysis::Exact).then(|| {
            unsupported(
                name,
                "densities (Fig. 7) are not implemented for the exact route; use conditional-gamma"
                    .into(),
            )
        });
        Ok(Evaluator {
            net: self.clone(),
            analysis,
            route,
            rate_unsupported,
            density_unsupported,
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

    /// Whether [`Self::ergodic_rate`] can be evaluated here, decided in the constructor and
    /// computed nothing: `Ok`, or the capability error the rate would return.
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
    /// [`Error::Divergent`] when P(N ≤ k) > [`MAX_INTERFERENCE_FREE_PROBABILITY`].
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
        let net = &self.net;
        match &self.route {
            Route::Gamma(t) => thresholds.iter().map(|&g| t.coverage(g)).collect(),
            Route::ConditionalGamma => net.conditional_gamma_coverage(thresholds),
            Route::ExactClosedK1 { m } => thresholds
                .iter()
                .map(|&g| net.exact_coverage_k1(*m, g))
                .collect(),
            Route::ExactGeneral => net.exact_coverage_curve(thresholds),
            Route::Channel => net.channel_coverage(self.analysis, thresholds),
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
            Route::Channel => net.channel_ergodic_rate(self.analysis)?,
        };
        if rate.is_finite() && rate >= 0.0 {
            Ok(rate)
        } else {
            Err(Error::Quadrature {
                what: "ergodic rate",
                value: rate,
                error: f64::NAN,
            })
        }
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
        if end > RATE_TAIL_TOLERANCE {
            return Err(Error::Quadrature {
                what: "exact ergodic rate: P(SIR > e^50) is above 1e-6, the tail is not resolved",
                value: end,
                error: f64::NAN,
            });
        }
        Ok(rate)
    }

    /// R ≈ ∫₀^{τ_end} P(SIR > e^τ − 1) dτ by 8-point Gauss–Legendre on panels graded towards
    /// τ = 0 (edges 0, 1e-4, 1e-3, 3e-3, 0.01, 0.03, 0.1, 0.2, 0.35, 0.5, 0.75, 1, then unit
    /// panels), and the coverage at τ_end: the tests' independent route to the rate, through
    /// the coverage curve. The grading matters: P(SIR > x) can fall from 1 to 0.8 within
    /// x < 0.05 (k = 1), and unit panels from τ = 0 (6 points each, as a first version of this route had)
    /// were 6.3e-4 nats off there.
    #[cfg(test)]
    fn rate_by_thresholds(&self, tau_end: u32) -> Result<(f64, f64)> {
        let gl = GaussLegendre::new(8);
        let mut edges = vec![
            0.0, 1e-4, 1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.2, 0.35, 0.5, 0.75, 1.0,
        ];
        edges.extend((2..=tau_end).map(f64::from));
        let nodes: Vec<(f64, f64)> = edges
            .windows(2)
            .flat_map(|w| gl.on(w[0], w[1]).collect::<Vec<_>>())
            .collect();
        let mut th: Vec<f64> = nodes.iter().map(|&(t, _)| t.exp_m1()).collect();
        th.push(f64::from(tau_end).exp_m1());
        let p = self.coverage_unchecked(&th)?;
        let integral = nodes.iter().zip(&p).map(|(&(_, w), p)| w * p).sum();
        Ok((integral, p[nodes.len()]))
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
mod tests {
    use super::*;
    use crate::Region;

    fn db(x: f64) -> f64 {
        10f64.powf(x / 10.0)
    }

    #[test]
    fn thresholds_outside_the_range_are_typed_errors_not_panics() {
        let net = Network::builder().comp_size(2).build().unwrap();
        for a in [Analysis::Exact, Analysis::ConditionalGamma, Analysis::PAPER] {
            let ev = net.evaluator(a).unwrap();
            for g in [
                db(3100.0),
                f64::INFINITY,
                f64::NAN,
                -1.0,
                0.0,
                db(-51.0),
                db(61.0),
            ] {
                assert!(
                    matches!(ev.coverage(&[1.0, g]), Err(Error::InvalidParameter { .. })),
                    "{} at {g}",
                    a.name()
                );
            }
            // The edges themselves are accepted and give probabilities.
            let p = ev.coverage(&[MIN_THRESHOLD, MAX_THRESHOLD]).unwrap();
            assert!(p.iter().all(|p| (0.0..=1.0).contains(p)), "{p:?}");
        }
    }

    #[test]
    fn non_integer_m_at_k1_takes_the_general_route() {
        // The closed form needs an integer m; m = 1.5 used to be truncated to 1.
        let at = |m: f64| {
            Network::builder()
                .comp_size(1)
                .nakagami(m, 1.0)
                .build()
                .unwrap()
        };
        let ev = at(1.5).evaluator(Analysis::Exact).unwrap();
        assert!(matches!(ev.route, Route::ExactGeneral));
        assert!(matches!(
            at(2.0).evaluator(Analysis::Exact).unwrap().route,
            Route::ExactClosedK1 { m: 2 }
        ));
        let th = [db(-5.0), 1.0, db(5.0)];
        let p15 = ev.coverage(&th).unwrap();
        let p1 = at(1.0).coverage_probability(Analysis::Exact, &th).unwrap();
        for (a, b) in p15.iter().zip(&p1) {
            assert!(
                (a - b).abs() > 1e-3,
                "m = 1.5 gives the m = 1 curve: {a} vs {b}"
            );
        }
    }

    #[test]
    fn closed_k1_form_agrees_with_the_general_route_up_to_its_limit() {
        // The two k = 1 routes share only the interference table: the closed form uses exact
        // Laplace derivatives, the general one a T grid and Euler inversion.
        for m in [1u32, 3, MAX_CLOSED_K1_M] {
            let net = Network::builder()
                .comp_size(1)
                .nakagami(f64::from(m), 1.0)
                .build()
                .unwrap();
            let th = [0.1, 1.0, 10.0];
            let general = net.exact_coverage_curve(&th).unwrap();
            for (&g, p) in th.iter().zip(&general) {
                let closed = net.exact_coverage_k1(m, g).unwrap();
                assert!(
                    (p - closed).abs() < 1e-5,
                    "m = {m}, γ = {g}: {p} vs {closed}"
                );
            }
        }
    }

    #[test]
    fn general_route_matches_the_closed_k1_form_coverage_and_rate() {
        // k = 1, m = 2: the closed form (exact Laplace derivatives, no T grid, no inversion;
        // its rate as a threshold integral over graded panels) against the general route (T
        // grid, Euler inversion; the rate as one logistic convolution per u node).
        let net = Network::builder().comp_size(1).build().unwrap();
        let th: Vec<f64> = (-10..=30).step_by(4).map(|d| db(f64::from(d))).collect();
        let general = net.exact_coverage_curve(&th).unwrap();
        let mut worst: f64 = 0.0;
        for (&g, p) in th.iter().zip(&general) {
            let closed = net.exact_coverage_k1(2, g).unwrap();
            worst = worst.max((p - closed).abs());
        }
        eprintln!("k = 1 coverage: worst |general − closed| = {worst:e}");
        // Measured: 5.1e-6 at −6 dB (the general route's T grid and inversion), ≤ 2e-6
        // elsewhere.
        assert!(worst < 1e-5, "{worst}");
        let ev = net.evaluator(Analysis::Exact).unwrap();
        assert!(matches!(ev.route, Route::ExactClosedK1 { m: 2 }));
        let (closed_rate, end) = ev.rate_by_thresholds(14).unwrap();
        let general_rate = ev.ergodic_rate().unwrap();
        eprintln!("k = 1 rate: closed {closed_rate} general {general_rate} (tail {end:e})");
        // Measured: 3e-9.
        assert!(end < 1e-6 && (general_rate - closed_rate).abs() < 1e-6);
    }

    #[test]
    fn general_route_matches_the_closed_k1_form_where_scales_spread() {
        // Heights from 0 (or a low fixed height) at large α: the single-UAV amplitude scales
        // spread over orders of magnitude, so the T grid holds narrow components (moment and
        // cell-mass representation) beside resolved ones with their endpoint correction; the
        // closed k = 1 form (exact Laplace derivatives, no T grid) is the independent check.
        // Before those two representations the grid refused the first two networks.
        let cases = [
            (
                5.73,
                5.4,
                1u32,
                HeightLaw::Uniform {
                    min: 0.0,
                    max: 200.0,
                },
                2617.0,
            ),
            (
                4.96,
                12.2,
                3,
                HeightLaw::Uniform {
                    min: 0.0,
                    max: 200.0,
                },
                2018.0,
            ),
            (3.5, 34.7, 1, HeightLaw::Fixed(57.7), 1134.0),
        ];
        let th: Vec<f64> = [-10.0, -5.0, 0.0, 5.0, 10.0, 20.0].map(db).to_vec();
        let mut answered = 0;
        for (alpha, lambda, m, heights, radius) in cases {
            let net = Network::builder()
                .alpha(alpha)
                .density_per_km2(lambda)
                .nakagami(f64::from(m), 1.0)
                .comp_size(1)
                .heights(heights)
                .disk(radius)
                .build()
                .unwrap();
            let general = match net.exact_coverage_curve(&th) {
                Ok(v) => v,
                Err(e) => {
                    // Where the grid cannot resolve the coverage functional it must say so.
                    eprintln!("α = {alpha}, m = {m}: {e}");
                    assert!(matches!(e, Error::Quadrature { .. }), "{e}");
                    continue;
                }
            };
            answered += 1;
            let mut worst: f64 = 0.0;
            for (&g, p) in th.iter().zip(&general) {
                worst = worst.max((p - net.exact_coverage_k1(m, g).unwrap()).abs());
            }
            eprintln!("α = {alpha}, m = {m}: worst |general − closed| = {worst:e}");
            assert!(worst < 2e-5, "α = {alpha}, m = {m}: {worst}");
        }
        eprintln!("{answered} of 3 answered");
        assert!(answered >= 1);
    }

    #[test]
    fn rate_by_convolution_matches_the_threshold_integral() {
        // k = 4 (the paper's defaults), a non-integer m at k = 2, and fig8's α = 4 at
        // λ = 8 /km² (where the rate's widenings at a fixed grid size once put it 9.3e-5 nats
        // below this integral): the one-sweep rate against ∫ P(SIR > e^t − 1) dt over the same
        // route's coverage curve.
        for net in [
            Network::builder().build().unwrap(),
            Network::builder()
                .comp_size(2)
                .nakagami(1.5, 1.0)
                .build()
                .unwrap(),
            Network::builder()
                .alpha(4.0)
                .density_per_km2(8.0)
                .build()
                .unwrap(),
        ] {
            let ev = net.evaluator(Analysis::Exact).unwrap();
            assert!(matches!(ev.route, Route::ExactGeneral));
            let fast = ev.ergodic_rate().unwrap();
            let (by_thresholds, end) = ev.rate_by_thresholds(14).unwrap();
            eprintln!(
                "k = {}: rate {fast} vs threshold integral {by_thresholds}",
                net.k()
            );
            assert!(end < 1e-6);
            assert!(
                (fast - by_thresholds).abs() < 1e-5,
                "{fast} vs {by_thresholds}"
            );
        }
    }

    #[test]
    fn rate_tail_check_never_claims_more_than_the_exact_coverage() {
        // The check that lets the exact rate skip its first pass, against the route's own
        // P(SIR > x) (an independent computation: inversions and T grids, where the check's
        // lower bound has neither) at x = 30, 50 and 60 dB (the top of the accepted range,
        // just below e¹⁴ − 1), on the paper's network (tails ≪ 1e-6: the first pass is kept)
        // and on a heavy-tailed corner (heights from 0, α = 5.9, m = 0.6, λ = 100 /km², k = 4,
        // where it must fire to be of use): it may never say "above p + 5e-6" (the route's
        // accuracy), and on the corner its bound is within a factor 10 (measured ~3).
        let corner = Network::builder()
            .alpha(5.9)
            .density_per_km2(100.0)
            .nakagami(0.6, 1.0)
            .heights(crate::HeightLaw::Uniform {
                min: 0.0,
                max: 300.0,
            })
            .build()
            .unwrap();
        let xs = [1e3, 1e5, 1e6];
        for (net, heavy) in [(Network::builder().build().unwrap(), false), (corner, true)] {
            let ev = net.evaluator(Analysis::Exact).unwrap();
            let cover = ev.coverage(&xs).unwrap();
            for (&x, &p) in xs.iter().zip(&cover) {
                eprintln!("heavy = {heavy}, x = {x:e}: coverage {p:e}");
                assert!(
                    !net.rate_tail_exceeds(x, p + 5e-6).unwrap(),
                    "x = {x}, p = {p}"
                );
                if heavy {
                    assert!(
                        net.rate_tail_exceeds(x, 0.1 * p).unwrap(),
                        "x = {x}, p = {p}"
                    );
                }
            }
            let skip = net
                .rate_tail_exceeds(14f64.exp_m1(), RATE_SKIP_MARGIN * RATE_TAIL_TOLERANCE)
                .unwrap();
            assert_eq!(skip, heavy);
        }
    }

    #[test]
    fn large_m_gives_finite_values() {
        for m in [20.0, 50.0] {
            let net = Network::builder().nakagami(m, 1.0).build().unwrap();
            let ev = net.evaluator(Analysis::Exact).unwrap();
            let p = ev.coverage(&[db(-10.0), 1.0, db(10.0)]).unwrap();
            assert!(
                p[0] > 0.99 && p[0] >= p[1] && p[1] >= p[2],
                "m = {m}: {p:?}"
            );
            match ev.ergodic_rate() {
                Ok(r) => assert!(r.is_finite() && r > 0.5, "m = {m}: rate {r}"),
                Err(e) => assert!(matches!(e, Error::Quadrature { .. }), "m = {m}: {e}"),
            }
        }
        let over = Network::builder().nakagami(60.0, 1.0).build().unwrap();
        assert!(matches!(
            over.evaluator(Analysis::Exact),
            Err(Error::Unsupported { .. })
        ));
    }

    #[test]
    fn tiny_and_zero_heights_give_values_or_typed_errors_quickly() {
        let t0 = std::time::Instant::now();
        let fixed_tiny = Network::builder()
            .heights(HeightLaw::Fixed(1e-9))
            .build()
            .unwrap();
        // Serving UAVs almost on the ground make T heavy-tailed: either a value (the
        // simulation gives ≈ 1) or the route's typed error that the truncation is not resolved.
        match fixed_tiny.coverage_probability(Analysis::Exact, &[db(-5.0), 1.0, db(10.0)]) {
            Ok(p) => assert!(p[0] > 0.9, "{p:?}"),
            Err(e) => assert!(matches!(e, Error::Quadrature { .. }), "{e}"),
        }
        let zero = Network::builder()
            .heights(HeightLaw::Uniform {
                min: 0.0,
                max: 300.0,
            })
            .build()
            .unwrap();
        assert_eq!(zero.best_analysis(), Analysis::Exact);
        match zero.coverage_probability(Analysis::Exact, &[1.0]) {
            Ok(p) => assert!((0.0..=1.0).contains(&p[0])),
            Err(e) => assert!(matches!(e, Error::Quadrature { .. }), "{e}"),
        }
        for a in [Analysis::ConditionalGamma, Analysis::PAPER] {
            assert!(
                matches!(zero.evaluator(a), Err(Error::Unsupported { .. })),
                "{}",
                a.name()
            );
            let tiny = zero
                .to_builder()
                .heights(HeightLaw::Uniform {
                    min: 1e-9,
                    max: 300.0,
                })
                .build()
                .unwrap();
            assert!(matches!(tiny.evaluator(a), Err(Error::Unsupported { .. })));
        }
        assert!(t0.elapsed().as_secs_f64() < 60.0, "{:?}", t0.elapsed());
    }

    #[test]
    fn rate_follows_the_short_drop_convention() {
        // μ = λπR² ≈ 2.8: P(N ≤ 4) ≈ 0.85, the rate is infinite in the model.
        let small = Network::builder()
            .disk(300.0)
            .density_per_km2(10.0)
            .build()
            .unwrap();
        let ev = small.evaluator(Analysis::Exact).unwrap();
        assert!(matches!(ev.ergodic_rate(), Err(Error::Divergent { .. })));
        // The coverage is still defined (short drops are outages).
        let p = ev.coverage(&[1.0]).unwrap()[0];
        assert!(p < 1.0 - small.at_most_probability(3) + 1e-9);
        let plane = Network::builder().region(Region::Plane).build().unwrap();
        assert!(
            plane
                .evaluator(Analysis::ConditionalGamma)
                .unwrap()
                .ergodic_rate()
                .is_ok()
        );
    }

    #[test]
    fn exact_route_has_no_densities_and_says_so() {
        let net = Network::builder().build().unwrap();
        let ev = net.evaluator(Analysis::Exact).unwrap();
        assert!(matches!(
            ev.density(Quantity::Sir, &[1.0]),
            Err(Error::Unsupported { .. })
        ));
        let cg = net.evaluator(Analysis::ConditionalGamma).unwrap();
        assert!(cg.density(Quantity::Sir, &[-1.0]).is_err());
        let d = cg.density(Quantity::Sir, &[0.5, 2.0]).unwrap();
        assert!(d.iter().all(|v| v.is_finite() && *v > 0.0));
    }
}
