//! The approximation-free routes: the interference's Laplace functional beyond the serving
//! UAVs, tabulated; its numerical inversion; the law of the coherent signal amplitude by
//! numerical convolution; the coverage probability of the k-UAV CoMP scheme.

mod density;
mod lattice;
mod logt;
pub(crate) mod model;
mod node;
mod population;
mod scales;
mod sums;

use crate::Result;
use crate::distance::unit_gamma_density;
use crate::network::Network;
use crate::numerics::{
    cached_gauss_legendre as gauss_legendre, euler_max_abs_s, gamma_p, ln_gamma,
};
use crate::toolkit::psi::{InterferenceTable, UPPER_POINT_TAIL};
use crate::toolkit::rate::{checked_nonnegative, checked_probability};
pub(crate) use model::Model;
use rayon::prelude::*;
use sums::signal_tail_bound;

/// Gauss–Legendre nodes in v ∈ [0, u_k] for the k − 1 inner UAVs' amplitude mixture (the
/// product rule, [`Network::inner_scales_product`]).
const INNER_POINTS: usize = 32;

/// Gauss–Legendre nodes per panel of the inner UAV's rule in the law of w = v + λπh²
/// ([`Network::inner_scales_by_w`]).
const W_POINTS: usize = 10;

/// Grid sizes of the exact route (accuracy in the tests: ~1e-6 against the k = 1 closed
/// route; see `Network::exact_coverage_curve`).
const T_GRID: usize = 2048;
/// Panels and Gauss–Legendre points per panel of the u_k rule ([`Network::exact_u_rule`]).
const U_PANELS: usize = 8;
const U_POINTS: usize = 6;
/// (a, b) of the u_k rule's top k + a√k + b (dimensionless, u_k = λπr_k²): the Gamma(k) mass
/// above it is 7.6e-10 at k = 1, 7.6e-11 at k = 4, < 1e-11 at k = 16, and what it multiplies
/// is ≤ 1 (coverage; P(SIR > γ | u_k) falls with u_k) or the small rate of a far serving UAV.
const U_TOP: (f64, f64) = (8.0, 12.0);

/// The largest T grid the exact route refines to (from [`T_GRID`], doubling) when the grid
/// does not resolve the amplitude densities to [`RESOLUTION_TOLERANCE`].
const MAX_T_GRID: usize = 16_384;

/// The product of the k-th and the inner UAVs' mixture masses within half of the finest
/// reachable T cell (t_max/([`MAX_T_GRID`] − 1) at the first attempt's t_max: t_max only
/// grows and n only up to [`MAX_T_GRID`]) above which [`Network::exact_conditional`] sends a
/// u_k node to the ln t grid without trying the uniform one.
///
/// Why this value: the uniform grid refuses a node whose convolutions would drop more than
/// [`RESOLUTION_TOLERANCE`] of T's mass as the product of the two atoms at t = 0
/// (`convolve_repeatedly`); that product is the mixtures' trapezoid mass at node 0, i.e.
/// close to their exact mass within half a cell, and a cell mass only grows with the cell.
/// A factor 100 above the refusal leaves room for that closeness (at Hmin = 0, m = 0.5,
/// λ = 100 /km² the products were 0.4–0.8 at every size from 2 048 to 16 384 points, every
/// attempt refused). Only the route changes, never a route's checks: the ln t grid accepts
/// its values by its own error estimate, so a skip that were wrong would cost time only.
const ATOM_SKIP: f64 = 100.0 * RESOLUTION_TOLERANCE;

/// The largest |grid mass − exact mass| of the single-UAV amplitude mixtures on the T grid
/// (both known: the exact mass below t_max is Σ w·P(m, m t_max²/(Ωc²))): the trapezoid
/// rule's O(dt²) error, of the order of the route's stated accuracy (~1e-6).
const RESOLUTION_TOLERANCE: f64 = 1e-6;

/// The largest half-width of the interval in which the coverage contribution of the T mass
/// beyond the grid lies ([lost·F_I(t_max²/γ), lost]); the midpoint is used. Of the order of
/// the route's accuracy: the "lost" mass also holds the grid's ~1e-6 trapezoid error.
const TRUNCATION_TOLERANCE: f64 = 1e-6;

/// Below this value of F_I (found going down the y grid, twice in a row) the CDF of the
/// interference is set to 0: the coverage error is at most this.
const CDF_FLOOR: f64 = 1e-12;

/// The smallest threshold the exact rate's y grid is built for: beyond y = t_max²/γ the CDF of
/// I is bracketed by [F_I(y_hi), 1] and the logistic kernel by ln(1 + γ) ≤ 1e-5.
const RATE_LOW_THRESHOLD: f64 = 1e-5;

/// The largest half-width of the bracket of the exact rate's contribution of the T mass
/// beyond the grid, [lost·G(t_max), lost·ln(1 + x_max)] per u_k node (nats): the rate's
/// stated accuracy (~1e-5) is not spent on it.
const RATE_TRUNCATION_TOLERANCE: f64 = 1e-6;

/// A scale mixture: (amplitude scale c, weight) per node.
pub(crate) type Scales = Vec<(f64, f64)>;

/// The largest weight (quadrature weight × Gamma(k) density) of a u_k node that
/// [`Network::exact_over_uk`] skips: with ≤ 144 nodes (the tests' reference rule) and values ≤ ln(1 + x_max) ≤ 50 nats
/// (the rate's truncation x_max is e¹⁴ − 1 or e⁵⁰ − 1; ≤ 1 for the coverage), the skipped
/// terms sum to ≤ 144 · 50 · 1e-20 < 8e-17, far below the route's ~5e-6 accuracy.
const NEGLIGIBLE_U_WEIGHT: f64 = 1e-20;

/// Which rule the inner UAVs' scale mixture uses.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum InnerRule {
    /// [`Network::signal_scales`]: the rule in w where it applies.
    Best,
    /// [`Network::inner_scales_product`] (the tests' reference).
    #[cfg(test)]
    Product,
}

impl InnerRule {
    /// Whether this is the product rule (the tests' reference).
    fn is_product(self) -> bool {
        !matches!(self, Self::Best)
    }
}

/// What one conditioning node of the exact route computes.
#[derive(Clone, Copy)]
pub(crate) enum Want<'a> {
    /// P(SIR > γ | u_k) at each threshold.
    Coverage(&'a [f64]),
    /// E[ln(1 + min(SIR, x_max)) | u_k] and P(SIR > x_max | u_k).
    Rate { x_max: f64 },
}

impl Network {
    /// The u_k nodes of the exact route as (u_k, weight × Gamma(k) density): the expectation
    /// over u_k ~ Gamma(k) restricted to u_k ≤ λπR² (beyond it the drop is short: an outage),
    /// by composite Gauss–Legendre, 48 nodes ([`U_POINTS`] = 6 on [`U_PANELS`] = 8 panels
    /// graded as (i/P)³, (i/P)⁵ at k = 1) of [0, min(k + 8√k + 12, λπR²)] ([`U_TOP`]; the
    /// Gamma(k) mass above the top is ≤ 7.6e-10).
    ///
    /// Accuracy (scan `u_rule_scan`): against 144 nodes (24 panels graded
    /// (i/P)³ on the wider top k + 12√k + 20), coverage over −10…30 dB (21 thresholds) and
    /// the rate truncated at e¹⁴ − 1, on 12 networks (k = 1…16, m = 0.5…5, α = 2.5 and 4,
    /// λ = 1…100 /km², fixed heights and Hmin = 5 m): ≤ 4.2e-7 in coverage and ≤ 7e-7 nats in
    /// rate, except three networks where the previous 72-node rule (12 panels on the wider
    /// top) is as far off, i.e. the conditionals' own grid noise (the route's ~5e-6 / ~1e-5,
    /// not smooth in u_k): k = 4, m = 0.5, α = 2.5, λ = 100 /km², H = 100 m, coverage 5.5e-6
    /// (72 nodes: 1.4e-5); k = 4, m = 2, λ = 1 /km², Hmin = 5 m, rate 1.4e-5 nats (72 nodes:
    /// 8e-6); k = 16, m = 0.5, α = 2.5, λ = 100 /km², Hmin = 5 m, coverage 4.7e-5 (72 nodes:
    /// 1.5e-5, 30 nodes 6e-6: not convergent, noise). 36 nodes (6 panels) are 6.6e-5 off at
    /// the first of these and 2.7e-6 nats at k = 16, m = 2; (i/P)³ at k = 1 was 4.2e-6 and
    /// 1.3e-5 nats off at λ = 1 /km², m = 5, α = 2.5, Hmin = 5 m.
    ///
    /// Why not the log-trapezoid rule of the Gamma(k) law (`numerics::LogGammaRule`, 31 nodes
    /// at k = 4 from the density's aliasing error): P(SIR > γ | u_k) has its own variation in
    /// ln u_k, and against a step-0.1 log rule (116 nodes) the former 72-node panels were
    /// within 1.1e-6 at k = 4 and 4.5e-7 at k = 8 (m = 1.5) over −10…30 dB, while the log rule
    /// needs step 0.2 (51 nodes) to reach 8e-7 at k = 4 and is still 7e-6 off at k = 8.
    pub(crate) fn exact_u_rule(&self) -> Vec<(f64, f64)> {
        // At k = 1 the Gamma(1) density does not vanish at u_k = 0, where the coverage
        // varies on the scale λπHmin² (1e-4 at λ = 1 /km², Hmin = 5 m): a stronger grading
        // (i/P)⁵ (scan: 3.8e-7 there against 4.2e-6 for (i/P)³); for k ≥ 2 the density
        // ∝ u_k^{k−1} damps it and (i/P)⁵ would starve the bulk (5.5e-6 nats at k = 16).
        let grade = if self.k() == 1 { 5 } else { 3 };
        self.graded_u_rule(U_PANELS, U_POINTS, grade, U_TOP)
    }

    /// Composite Gauss–Legendre for E[· ; u_k ≤ λπR²], u_k ~ Gamma(k): `panels` panels of
    /// [0, min(k + a√k + b, λπR²)] (`top` = (a, b)) with edges graded as (i/P)^`grade`,
    /// `points` nodes each, as (u_k, weight × Gamma(k) density).
    fn graded_u_rule(
        &self,
        panels: usize,
        points: usize,
        grade: i32,
        top: (f64, f64),
    ) -> Vec<(f64, f64)> {
        let kf = self.k() as f64;
        let u_top = (kf + top.0 * kf.sqrt() + top.1).min(self.mean_count());
        let gl = gauss_legendre(points);
        let lg = ln_gamma(kf);
        // Panels graded as (i/P)^grade: at high thresholds P(SIR > γ | u_k) falls by orders
        // of magnitude within u_k < 1, and uniform panels would miss it.
        let edge = |i: usize| u_top * (i as f64 / panels as f64).powi(grade);
        (0..panels)
            .flat_map(|p| gl.on(edge(p), edge(p + 1)).collect::<Vec<_>>())
            .map(|(u, w)| (u, w * unit_gamma_density(kf, lg, u)))
            .collect()
    }

    /// The exact coverage probability of the k-UAV CoMP scheme at each linear threshold
    /// (thresholds ≤ 0 give 1; any positive value is accepted here, the evaluator limits
    /// what users pass).
    ///
    /// Method: condition on u_k = λπr_k² ([`Self::exact_u_rule`]: 48 Gauss–Legendre nodes on
    /// graded panels; truncated at λπR² on a disk: the short-drop convention). Given u_k, the k − 1 inner UAVs are i.i.d. with u uniform on [0, u_k],
    /// independent of the interferers beyond r_k, so P(SIR > γ | u_k) = E_T[F_I(T²/γ | u_k)]
    /// where
    /// * the density of T = Σ d_i^{−α/2}‖h_i‖ is built on a grid of ≥ 2 048 points over
    ///   [0, t_max]: each term's density is the exact Nakagami scale mixture (32 × 24 Gauss
    ///   nodes over (u, h)), built in logarithms, then k − 1 trapezoid convolutions by FFT.
    ///   The grid doubles (to 16 384) until the single-UAV mixtures' grid mass matches their
    ///   exact mass to 1e-6, else a typed error;
    /// * t_max = min(mean + 14 sd of T, √(γ_max·y_q)) with y_q a point where
    ///   1 − F_I(y_q) ≤ 2e-8: beyond it every threshold is (almost) covered, so heavy-tailed T
    ///   (heights near 0) never stretches the grid; the mass of T beyond t_max contributes
    ///   lost·(1 + F_I(t_max²/γ))/2, its error bound ≤ 1e-6 is checked (else t_max doubles;
    ///   when Cantelli's bound on F_I already shows the check must fail, before any inversion:
    ///   `coverage_must_widen`);
    /// * F_I(y | u_k) is the Abate–Whitt Euler inversion of e^{−Ψ(s)}/s, Ψ the log-Laplace
    ///   functional of the interference beyond r_k ([`InterferenceTable`]: for uniform heights
    ///   the exact height density, else the height nodes' steps; complex s, up to
    ///   [`euler_max_abs_s`] of the smallest y inverted; nodes with |s|·p below ≈ 1e-3 summed by
    ///   a four-term expansion), on a log grid of y (≥ 96 points, ≥ [`Y_PER_UNIT`] per unit of
    ///   ln y), interpolated by cubic Hermite splines; inverted only between the first two
    ///   points below [`CDF_FLOOR`] and y_q (1 above it, 0 below them). The grid is a lattice
    ///   fixed by the u_k node's first attempt ([`InterferenceGrid`]): a widened or refined
    ///   attempt extends it and re-inverts no point (a widened grid keeps the first step); in the sum
    ///   over T the points where the spline is exactly 0 or 1 are taken by prefix sums of the
    ///   T weights, only the band between is evaluated (same value to rounding).
    ///
    /// The u_k nodes run in parallel on the caller's rayon pool (summed in node order: the
    /// value does not depend on the thread count).
    ///
    /// No Gamma fit and no independence assumption is involved. Accuracy: ~5e-6 absolute
    /// (against the independent closed k = 1 route, which uses no grid and no inversion:
    /// 5.1e-6 at −6 dB, ≤ 2e-6 elsewhere over −10…30 dB; at k = 2 < 1e-6 of a direct double
    /// quadrature per u_k node; at the paper's k = 4, 5.9e-7 of the ln t route of
    /// `exact::logt`), dominated by the grids.
    ///
    /// # Errors
    /// [`Error::Quadrature`] when the grid cannot resolve the densities or the truncation
    /// bound fails; the interference table's errors.
    pub(crate) fn exact_coverage_curve(&self, thresholds: &[f64]) -> Result<Vec<f64>> {
        let model = Model::new(self)?;
        let total = model.over_nodes(
            Want::Coverage(thresholds),
            thresholds.len(),
            InnerRule::Best,
            &model.rule()?,
        )?;
        Ok(total.into_iter().map(|x| x.clamp(0.0, 1.0)).collect())
    }

    /// The exact ergodic rate truncated at x_max, E[ln(1 + min(SINR, x_max))] (nats), and
    /// P(SINR > x_max), from one sweep over the conditioning nodes (the same T densities and
    /// F_I tables as the coverage).
    ///
    /// Method: given the node and T = t, integrating by parts in y = I,
    /// E[ln(1 + min(t²/I, x_max))] = ∫_{a − ln x_max}^{∞} F_I(e^v) σ(a − v) dv =: G(a),
    /// a = ln t², σ the logistic function — a convolution of F_I on its log-y grid with the
    /// logistic kernel. The y grid's step divides ln x_max exactly, so the lower limit is a
    /// grid point; G is the trapezoid sum on that grid (the integrand is smooth and ~0 at the
    /// lower limit, where F_I(t²/x_max) ≤ P(SIR > x_max)), plus the part beyond the grid's
    /// top y_hi = t_max²/[`RATE_LOW_THRESHOLD`], bracketed by F_I ∈ [F_I(y_hi), 1] (midpoint;
    /// half-width ≤ 5e-6·(1 − F_I(y_hi))). With noise the kernel is
    /// K_a(y) = e^a/((y + σ²)(y + σ² + e^a)) in y (`sums::noisy_rate_kernel`), the same
    /// integral for the SINR. Then the rate given the node is Σ_j w_j f_T(t_j)·G(ln t_j²)
    /// (G interpolated by cubic Hermite splines) plus the T mass beyond t_max, bracketed by
    /// [lost·G(ln t_max²), lost·ln(1 + x_max)] (half-width ≤ [`RATE_TRUNCATION_TOLERANCE`],
    /// else t_max doubles). Accuracy ~1e-5 nats: against ∫ P(SIR > e^τ − 1) dτ on panels graded
    /// towards τ = 0, 3e-9 at k = 1 through the closed form's coverage, 9e-6 at k = 4 and 5e-6
    /// at k = 2, m = 1.5 through this route's own coverage (whose truncation midpoints, up to
    /// 1e-6 a threshold, that integral also carries).
    ///
    /// # Errors
    /// As [`Self::exact_coverage_curve`].
    pub(crate) fn exact_rate_truncated(&self, x_max: f64) -> Result<(f64, f64)> {
        // With the rule in w, one u_k node of fig8's α = 3.6, λ = 8 /km² point once took a
        // grid widened twice at a fixed n and gave a conditional rate 1.0e-4 nats below the
        // integral of the same node's coverage over thresholds: the rate's widenings now keep
        // the cell width (`Model::node`), and both rules agree (test
        // `inner_rule_in_w_keeps_the_coverage_and_the_rate_of_the_product_rule`).
        let model = Model::new(self)?;
        let total = model.over_nodes(Want::Rate { x_max }, 2, InnerRule::Best, &model.rule()?)?;
        Ok((
            checked_nonnegative("exact truncated ergodic rate", total[0])?,
            checked_probability("exact rate: P(SIR > x_max)", total[1])?,
        ))
    }

    /// Whether P(SINR > x) (x > 0, linear) is certainly above `threshold` for the discretised
    /// law the exact route computes (the conditioning rule, the height nodes, the serving
    /// scale mixtures): a lower bound on it exceeds the threshold. No inversion and no T grid.
    ///
    /// Method: given the node, T and I are independent (the serving UAVs and the interferers
    /// of a Poisson process) and T = X + Y₁ + … + Y_{k−1} ≥ max(X, Y_i) with independent
    /// summands, so for every t₀ > 0
    /// P(SINR > x | ·) ≥ P(T > t₀)·F_I(t₀²/x − σ²) ≥ [1 − P(X ≤ t₀)·P(Y ≤ t₀)^{k−1}]·
    /// F_I(t₀²/x − σ²), the amplitude CDFs exact (regularised incomplete gamma functions of
    /// each scale node) and F_I(y) ≥ max(1 − μ/y, 1 − σ_I²/(σ_I² + (y − μ)²)) (Markov,
    /// Cantelli; μ, σ_I² the exact conditional moments of I); the best of six
    /// t₀ = √(x·(μ·r + σ²)), r = 2, 4, 16, 64, 256, 4096, per node of weight ≥ 1e-4 (the
    /// others add ≥ 0: dropped). First, cheaply, an upper bound on that lower bound — P(T > t₀)
    /// at the smallest t₀ by Markov/Cantelli from T's exact moments ([`signal_tail_bound`]) —
    /// so that networks with light tails (the paper's) pay only for the moments. Used by the
    /// evaluator to skip a rate pass whose tail check would fail anyway.
    ///
    /// # Errors
    /// The conditional moments' errors.
    pub(crate) fn rate_tail_exceeds(&self, x: f64, threshold: f64) -> Result<bool> {
        Model::new(self)?.rate_tail_exceeds(x, threshold)
    }

    /// Σ over the u_k nodes of weight × the per-node values of `want` (`len` of them), with
    /// the inner UAVs' `rule` (the tests compare the rules).
    #[cfg(test)]
    fn exact_over_uk(
        &self,
        want: Want<'_>,
        len: usize,
        rule: InnerRule,
        u_nodes: &[(f64, f64)],
    ) -> Result<Vec<f64>> {
        Model::new(self)?.over_nodes(want, len, rule, u_nodes)
    }

    /// A point y with 1 − F_I(y | u) ≤ [`UPPER_POINT_TAIL`] (by inversion, from mean + 10 sd
    /// outward), or ∞.
    pub(crate) fn interference_upper_point(&self, u: f64) -> Result<f64> {
        let (mean, var) = self.interference_mean_var_given(u)?;
        if mean <= 0.0 {
            return Ok(f64::INFINITY);
        }
        let sd = var.sqrt();
        let y0 = mean + 10.0 * sd;
        let table = InterferenceTable::new(self, u, euler_max_abs_s(y0))?;
        let mut y = y0;
        for _ in 0..6 {
            let cdf = table.cdf(y)?;
            if 1.0 - cdf <= UPPER_POINT_TAIL {
                return Ok(y);
            }
            y = mean + 2.0 * (y - mean);
        }
        Ok(f64::INFINITY)
    }

    /// The uniform route's P(SIR > γ | u_k) at one u_k node, for tests that check the
    /// conditional itself against an independent quadrature.
    #[cfg(test)]
    pub(crate) fn uniform_conditional_coverage(
        &self,
        u: f64,
        thresholds: &[f64],
    ) -> Result<Vec<f64>> {
        let model = Model::new(self)?;
        let cond = model.conditional(u, false)?;
        model.node(Want::Coverage(thresholds), &model.tables(), &cond)
    }
}

impl Model<'_> {
    /// Σ over the conditioning nodes of weight × the per-node values of `want` (`len` of
    /// them).
    pub(crate) fn over_nodes(
        &self,
        want: Want<'_>,
        len: usize,
        rule: InnerRule,
        nodes: &[(f64, f64)],
    ) -> Result<Vec<f64>> {
        let tabs = self.tables();
        // The nodes are independent: rayon on the caller's pool, results summed in node
        // order so that the value does not depend on the thread count.
        // A node of weight ≤ NEGLIGIBLE_U_WEIGHT is not computed (its term is taken as 0):
        // its value is in [0, 1] (coverage) or [0, ln(1 + x_max)] (rate), so the sum moves by
        // ≤ weight × that, a bound that needs no computation. These are the u_k ≪ 1 nodes of
        // large k (Gamma(k) density u^{k−1}/(k − 1)!: < 1e-30 below u = 0.05 at k = 16), where
        // the uniform grid refuses and the ln t fallback costs ~1 s a node.
        let per_node: Vec<Result<Vec<f64>>> = nodes
            .par_iter()
            .map(|&(x, w)| {
                if w.abs() <= NEGLIGIBLE_U_WEIGHT {
                    Ok(vec![0.0; len])
                } else {
                    let cond = self.conditional(x, rule.is_product())?;
                    self.node(want, &tabs, &cond)
                }
            })
            .collect();
        let mut total = vec![0.0; len];
        for (&(_, w), c) in nodes.iter().zip(per_node) {
            for (t, ci) in total.iter_mut().zip(c?) {
                *t += w * ci;
            }
        }
        Ok(total)
    }

    /// [`Network::rate_tail_exceeds`] for this model.
    fn rate_tail_exceeds(&self, x: f64, threshold: f64) -> Result<bool> {
        const RATIOS: [f64; 6] = [2.0, 4.0, 16.0, 64.0, 256.0, 4096.0];
        let s2 = self.sigma2;
        // P(c·A ≤ t) = P(m, m t²/(Ω c²)) for a mixture of scales c, summed over the states.
        let cdf = |sc: &model::StateScales, t: f64| -> f64 {
            let mut acc = 0.0;
            for (s, l) in sc.iter().zip(&self.laws) {
                acc += s
                    .iter()
                    .map(|&(c, w)| w * gamma_p(l.m, l.m * (t / c).powi(2) / l.omega))
                    .sum::<f64>();
            }
            acc.clamp(0.0, 1.0)
        };
        let mut nodes = Vec::new();
        let mut upper = 0.0;
        for &(u, w) in &self.rule()? {
            if w < 1e-4 {
                continue;
            }
            let cond = self.conditional(u, false)?;
            let (mean, var) = self.interference_moments(&cond.interference)?;
            if !(mean > 0.0 && mean.is_finite() && var.is_finite()) {
                continue;
            }
            let t_min = (x * (mean * RATIOS[0] + s2)).sqrt();
            upper += w * signal_tail_bound(self.grid_signal_moments(&cond), t_min);
            nodes.push((w, mean, var, cond));
        }
        if upper <= threshold {
            return Ok(false);
        }
        let mut total = 0.0;
        for (w, mean, var, cond) in nodes {
            let mut best: f64 = 0.0;
            for r in RATIOS {
                let y = mean * r;
                let t0 = (x * (y + s2)).sqrt();
                let a = y - mean;
                let f_i = (1.0 - 1.0 / r).max(1.0 - var / (var + a * a));
                let below_inner = if cond.has_inner() {
                    cdf(&cond.inner, t0).powi(self.net.k() as i32 - 1)
                } else {
                    1.0
                };
                let p_t = 1.0 - cdf(&cond.kth, t0) * below_inner;
                best = best.max(p_t.max(0.0) * f_i);
            }
            total += w * best;
            if total > threshold {
                return Ok(true);
            }
        }
        Ok(false)
    }
}

#[cfg(test)]
mod tests;
