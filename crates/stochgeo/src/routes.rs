//! The prepared analysis routes, one struct per analysis, each holding its prepared state and
//! doing every capability check in its constructor: [`GammaRoute`] (Theorem 3 with the Gamma
//! fits of Lemmas 1–2), [`ConditionalGammaRoute`] (Gamma fits given u_k, averaged) and
//! [`ExactRoute`] (approximation-free, every channel). [`crate::Evaluator`] dispatches to them.

use crate::coverage::{Quantity, Theorem3};
use crate::lemmas::{InterferenceFit, SignalFit};
use crate::network::{HeightLaw, Network};
use crate::toolkit::rate::{RATE_TAIL_TOLERANCE, check_rate_tail};
use crate::{Error, Result};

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
pub(crate) const RATE_SKIP_MARGIN: f64 = 100.0;

pub(crate) fn unsupported(route: &'static str, reason: String) -> Error {
    Error::Unsupported { route, reason }
}

/// Refuses a non-default channel for a moment-based route, and heights near 0 where the
/// height quadrature cannot resolve the moments (`with_k1` = false: the conditional Gamma
/// route at k = 1 needs no inner-UAV moments and accepts them).
fn check_moment_route(net: &Network, route: &'static str, with_k1: bool) -> Result<()> {
    if !net.channel().is_paper() {
        return Err(unsupported(
            route,
            "a non-default channel (LoS/NLoS, noise, antennas, association) is analysed by the exact route only; the Gamma fits of Lemmas 1-2 are not extended (docs/model.md, Channels)".to_string(),
        ));
    }
    let (hmin, hmax) = net.heights().range();
    let continuous = !matches!(net.heights(), HeightLaw::Fixed(_));
    if continuous && hmin < MOMENT_ROUTE_MIN_HEIGHT_RATIO * hmax && (with_k1 || net.k() > 1) {
        return Err(unsupported(
            route,
            format!(
                "Hmin = {hmin} m is below 1e-3·Hmax = {} m: the height integrands grow like h^(2-α) towards h = 0 and the height quadrature cannot resolve them (use Hmin >= 1e-3·Hmax, a fixed height, or the exact route)",
                MOMENT_ROUTE_MIN_HEIGHT_RATIO * hmax
            ),
        ));
    }
    Ok(())
}

/// Theorem 3 with the Gamma laws of Lemma 1 and Lemma 2: its prepared parameters.
#[derive(Clone, Debug)]
pub(crate) struct GammaRoute {
    theorem3: Theorem3,
}

impl GammaRoute {
    /// Builds Theorem 3's parameters for `net`.
    ///
    /// # Errors
    /// [`Error::Unsupported`] for a non-default channel or a continuous height law with
    /// Hmin < 1e-3·Hmax; [`Error::Divergent`] / [`Error::InvalidGammaFit`] from the fits; the
    /// degenerate-fit refusal of [`Theorem3::check_rule_shapes`].
    pub(crate) fn new(
        net: &Network,
        signal: SignalFit,
        interference: InterferenceFit,
    ) -> Result<Self> {
        check_moment_route(net, "a Gamma variant of Theorem 3", true)?;
        let theorem3 = net.theorem3(signal, interference)?;
        theorem3.check_rule_shapes()?;
        Ok(Self { theorem3 })
    }

    pub(crate) fn coverage(&self, thresholds: &[f64]) -> Result<Vec<f64>> {
        thresholds
            .iter()
            .map(|&g| self.theorem3.coverage(g))
            .collect()
    }

    pub(crate) fn ergodic_rate(&self) -> Result<f64> {
        self.theorem3.ergodic_rate()
    }

    pub(crate) fn density(&self, q: Quantity, x: &[f64]) -> Result<Vec<f64>> {
        x.iter().map(|&v| self.theorem3.density(q, v)).collect()
    }
}

/// The conditional Gamma route: Gamma fits of T and I given u_k from their exact conditional
/// moments, `Eq: CP` averaged over u_k.
#[derive(Clone, Debug)]
pub(crate) struct ConditionalGammaRoute {
    net: Network,
}

impl ConditionalGammaRoute {
    /// Checks the route for `net` and probes its fits once.
    ///
    /// # Errors
    /// [`Error::Unsupported`] for a non-default channel or (k > 1) heights near 0; the probe's
    /// refusal of degenerate fits.
    pub(crate) fn new(net: &Network) -> Result<Self> {
        check_moment_route(net, "conditional-gamma", false)?;
        net.conditional_gamma_probe()?;
        Ok(Self { net: net.clone() })
    }

    pub(crate) fn coverage(&self, thresholds: &[f64]) -> Result<Vec<f64>> {
        self.net.conditional_gamma_coverage(thresholds)
    }

    pub(crate) fn ergodic_rate(&self) -> Result<f64> {
        self.net.conditional_gamma_rate()
    }

    pub(crate) fn density(&self, q: Quantity, x: &[f64]) -> Result<Vec<f64>> {
        self.net.conditional_gamma_density(q, x)
    }
}

/// How the exact route evaluates a network.
#[derive(Clone, Copy, Debug)]
enum ExactStrategy {
    /// The paper's channel, k = 1 and integer m ≤ [`MAX_CLOSED_K1_M`]: exact derivatives of
    /// the Laplace transform.
    ClosedK1 { m: u32 },
    /// Every other network, whatever its channel: the link model's conditioning rule and
    /// conditional laws (`exact/model.rs`), the uniform T grid with the ln t strategy as its
    /// fallback (`exact.rs`, `exact/logt.rs`).
    Grid,
}

/// The approximation-free route, for every channel.
#[derive(Clone, Debug)]
pub(crate) struct ExactRoute {
    net: Network,
    strategy: ExactStrategy,
}

impl ExactRoute {
    /// Checks the exact route's domain, the same for every channel: k ≤ [`MAX_EXACT_K`] and
    /// every link state's Nakagami m ≤ [`MAX_EXACT_M`] (the network's m for the paper's single
    /// state); a LoS/NLoS or strongest-association channel is analysed on a disk only.
    ///
    /// # Errors
    /// [`Error::Unsupported`] naming the parameter, its value and the supported range;
    /// [`Error::InvalidParameter`] from the channel's check.
    pub(crate) fn new(net: &Network) -> Result<Self> {
        let name = "exact";
        if net.k() > MAX_EXACT_K {
            return Err(unsupported(
                name,
                format!(
                    "CoMP set size k = {} is above {MAX_EXACT_K}, the range the route is tested on",
                    net.k()
                ),
            ));
        }
        for s in net.channel().states(net.alpha(), net.fading().m) {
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
        crate::exact::Model::new(net)?;
        let strategy = match closed_k1_order(net.k(), net.fading().m) {
            Some(m) if net.channel().is_paper() => ExactStrategy::ClosedK1 { m },
            _ => ExactStrategy::Grid,
        };
        Ok(Self {
            net: net.clone(),
            strategy,
        })
    }

    /// The strategy's name, for the tests: `closed-k1` with its m, `grid`.
    #[cfg(test)]
    pub(crate) fn strategy(&self) -> String {
        match self.strategy {
            ExactStrategy::ClosedK1 { m } => format!("closed-k1 m = {m}"),
            ExactStrategy::Grid => "grid".into(),
        }
    }

    pub(crate) fn coverage(&self, thresholds: &[f64]) -> Result<Vec<f64>> {
        match self.strategy {
            ExactStrategy::ClosedK1 { m } => thresholds
                .iter()
                .map(|&g| self.net.exact_coverage_k1(m, g))
                .collect(),
            ExactStrategy::Grid => self.net.exact_coverage_curve(thresholds),
        }
    }

    /// The exact rate, for every channel (both forms; the closed k = 1 form has no rate of
    /// its own): one sweep over the conditioning nodes (`Network::exact_rate_truncated`: the
    /// logistic convolution of each node's F_I table — with noise its SINR kernel — with its
    /// T density) at x_max = e^14 − 1, then e^50 − 1 if P(SINR > e^14 − 1) > 1e-6 (directly at
    /// e^50 − 1 where a lower bound on that probability shows it), with the tail check.
    pub(crate) fn ergodic_rate(&self) -> Result<f64> {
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
}

/// The closed k = 1 form applies: k = 1 and m an integer in 1..=[`MAX_CLOSED_K1_M`].
fn closed_k1_order(k: usize, m: f64) -> Option<u32> {
    if k != 1 || m.fract() != 0.0 || !(1.0..=f64::from(MAX_CLOSED_K1_M)).contains(&m) {
        return None;
    }
    // m is an integer in 1..=8 here: the conversion is exact.
    (1..=MAX_CLOSED_K1_M).find(|&i| f64::from(i) == m)
}
