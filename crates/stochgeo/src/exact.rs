//! The approximation-free routes: the interference's Laplace functional beyond the serving
//! UAVs, tabulated; its numerical inversion; the law of the coherent signal amplitude by
//! numerical convolution; the coverage probability of the k-UAV CoMP scheme.

mod density;
mod lattice;
mod scales;
mod sums;

use crate::distance::unit_gamma_density;
use crate::network::Network;
use crate::numerics::{
    cached_gauss_legendre as gauss_legendre, euler_max_abs_s, gamma_p, ln_gamma,
};
use crate::toolkit::interp::{Hermite, interp};
use crate::toolkit::psi::{InterferenceTable, UPPER_POINT_TAIL};
use crate::toolkit::rate::{checked_finite, checked_nonnegative, checked_probability};
use crate::{Error, Result};
use density::{
    ENDPOINT_CORRECTION_TOLERANCE, GridTables, add_nakagami_mixture, convolve_repeatedly,
    mixture_mass_below, trapezoid_mass,
};
use lattice::{InterferenceGrid, InterferenceSamples};
use rayon::prelude::*;
use sums::{
    TBody, cover_given_uk, ln_t_squared, logistic_convolution, rate_body, signal_tail_bound,
};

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
enum InnerRule {
    /// [`Network::signal_scales`]: the rule in w where it applies.
    Best,
    /// [`Network::inner_scales_product`] (the tests' reference).
    #[cfg(test)]
    Product,
}

/// What one u_k node of the exact route computes.
#[derive(Clone, Copy)]
enum Want<'a> {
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
    /// `exact_logt`), dominated by the grids.
    ///
    /// # Errors
    /// [`Error::Quadrature`] when the grid cannot resolve the densities or the truncation
    /// bound fails; the interference table's errors.
    pub(crate) fn exact_coverage_curve(&self, thresholds: &[f64]) -> Result<Vec<f64>> {
        let total = self.exact_over_uk(
            Want::Coverage(thresholds),
            thresholds.len(),
            InnerRule::Best,
            &self.exact_u_rule(),
        )?;
        Ok(total.into_iter().map(|x| x.clamp(0.0, 1.0)).collect())
    }

    /// The exact ergodic rate truncated at x_max, E[ln(1 + min(SIR, x_max))] (nats), and
    /// P(SIR > x_max), from one sweep over u_k (the same T densities and F_I tables as the
    /// coverage).
    ///
    /// Method: given u_k and T = t, integrating by parts in y = I,
    /// E[ln(1 + min(t²/I, x_max))] = ∫_{a − ln x_max}^{∞} F_I(e^v) σ(a − v) dv =: G(a),
    /// a = ln t², σ the logistic function — a convolution of F_I on its log-y grid with the
    /// logistic kernel. The y grid's step divides ln x_max exactly, so the lower limit is a
    /// grid point; G is the trapezoid sum on that grid (the integrand is smooth and ~0 at the
    /// lower limit, where F_I(t²/x_max) ≤ P(SIR > x_max)), plus the part beyond the grid's
    /// top y_hi = t_max²/[`RATE_LOW_THRESHOLD`], bracketed by F_I ∈ [F_I(y_hi), 1] (midpoint;
    /// half-width ≤ 5e-6·(1 − F_I(y_hi))). Then the rate given u_k is Σ_j w_j f_T(t_j)·G(ln t_j²)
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
        // the cell width (`exact_conditional`), and both rules agree (test
        // `inner_rule_in_w_keeps_the_coverage_and_the_rate_of_the_product_rule`).
        let total = self.exact_over_uk(
            Want::Rate { x_max },
            2,
            InnerRule::Best,
            &self.exact_u_rule(),
        )?;
        Ok((
            checked_nonnegative("exact truncated ergodic rate", total[0])?,
            checked_probability("exact rate: P(SIR > x_max)", total[1])?,
        ))
    }

    /// Whether P(SIR > x) (x > 0, linear) is certainly above `threshold` for the discretised
    /// law the exact route computes (the u_k rule, the height nodes, the inner UAVs' scale
    /// mixture): a lower bound on it exceeds the threshold. No inversion and no T grid.
    ///
    /// Method: given u_k, T and I are independent (the k nearest UAVs and those beyond r_k of
    /// a Poisson process) and T = X + Y₁ + … + Y_{k−1} ≥ max(X, Y_i) with independent
    /// summands, so for every t₀ > 0
    /// P(SIR > x | u_k) ≥ P(T > t₀)·F_I(t₀²/x) ≥ [1 − P(X ≤ t₀)·P(Y ≤ t₀)^{k−1}]·F_I(t₀²/x),
    /// the amplitude CDFs exact (regularised incomplete gamma functions of each scale node)
    /// and F_I(y) ≥ max(1 − μ/y, 1 − σ²/(σ² + (y − μ)²)) (Markov, Cantelli; μ, σ² the exact
    /// conditional moments of I); the best of six t₀ = √(x·μ·r), r = 2, 4, 16, 64, 256, 4096,
    /// per u_k node of weight ≥ 1e-4 (the others add ≥ 0: dropped). First, cheaply, an upper
    /// bound on that lower bound — P(T > t₀) at the smallest t₀ by Markov/Cantelli from T's
    /// exact moments ([`signal_tail_bound`]) — so that networks with light tails (the paper's)
    /// pay only for the moments. Used by the evaluator to skip a rate pass whose tail check
    /// would fail anyway.
    ///
    /// # Errors
    /// The conditional moments' errors.
    pub(crate) fn rate_tail_exceeds(&self, x: f64, threshold: f64) -> Result<bool> {
        const RATIOS: [f64; 6] = [2.0, 4.0, 16.0, 64.0, 256.0, 4096.0];
        let f = self.fading();
        let (m, omega) = (f.m, f.omega);
        // P(c·A ≤ t) = P(m, m t²/(Ω c²)) for a mixture of scales c.
        let cdf = |sc: &[(f64, f64)], t: f64| -> f64 {
            sc.iter()
                .map(|&(c, w)| w * gamma_p(m, m * (t / c).powi(2) / omega))
                .sum::<f64>()
                .clamp(0.0, 1.0)
        };
        let mut nodes = Vec::new();
        let mut upper = 0.0;
        for &(u, w) in &self.exact_u_rule() {
            if w < 1e-4 {
                continue;
            }
            let (mean, var) = self.interference_mean_var_given(u)?;
            if !(mean > 0.0 && mean.is_finite() && var.is_finite()) {
                continue;
            }
            let (kth, inner) = self.signal_scales(u);
            let t_min = (x * mean * RATIOS[0]).sqrt();
            upper += w * signal_tail_bound(self.grid_signal_moments(&kth, &inner), t_min);
            nodes.push((w, mean, var, kth, inner));
        }
        if upper <= threshold {
            return Ok(false);
        }
        let mut total = 0.0;
        for (w, mean, var, kth, inner) in nodes {
            let mut best: f64 = 0.0;
            for r in RATIOS {
                let y = mean * r;
                let t0 = (x * y).sqrt();
                let a = y - mean;
                let f_i = (1.0 - 1.0 / r).max(1.0 - var / (var + a * a));
                let below_inner = if inner.is_empty() {
                    1.0
                } else {
                    cdf(&inner, t0).powi(self.k() as i32 - 1)
                };
                let p_t = 1.0 - cdf(&kth, t0) * below_inner;
                best = best.max(p_t.max(0.0) * f_i);
            }
            total += w * best;
            if total > threshold {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// Σ over the u_k nodes of weight × the per-node values of `want` (`len` of them).
    fn exact_over_uk(
        &self,
        want: Want<'_>,
        len: usize,
        rule: InnerRule,
        u_nodes: &[(f64, f64)],
    ) -> Result<Vec<f64>> {
        let tabs = GridTables::new(T_GRID, self.fading().m);
        // The u_k nodes are independent: rayon on the caller's pool, results summed in node
        // order so that the value does not depend on the thread count.
        // A node of weight ≤ NEGLIGIBLE_U_WEIGHT is not computed (its term is taken as 0):
        // its value is in [0, 1] (coverage) or [0, ln(1 + x_max)] (rate), so the sum moves by
        // ≤ weight × that, a bound that needs no computation. These are the u_k ≪ 1 nodes of
        // large k (Gamma(k) density u^{k−1}/(k − 1)!: < 1e-30 below u = 0.05 at k = 16), where
        // the uniform grid refuses and the ln t fallback costs ~1 s a node.
        let per_node: Vec<Result<Vec<f64>>> = u_nodes
            .par_iter()
            .map(|&(u, w)| {
                if w.abs() <= NEGLIGIBLE_U_WEIGHT {
                    Ok(vec![0.0; len])
                } else {
                    self.exact_conditional(u, want, &tabs, rule)
                }
            })
            .collect();
        let mut total = vec![0.0; len];
        for (&(_, w), c) in u_nodes.iter().zip(per_node) {
            for (t, ci) in total.iter_mut().zip(c?) {
                *t += w * ci;
            }
        }
        Ok(total)
    }

    /// Mean and variance of T | u_k for the quadrature nodes the grid uses (the discretised
    /// law, finite even where the exact variance is not, e.g. at zero heights).
    fn grid_signal_moments(&self, kth: &[(f64, f64)], inner: &[(f64, f64)]) -> (f64, f64) {
        let f = self.fading();
        let eh = f.mean_amplitude();
        let moments = |sc: &[(f64, f64)]| {
            let c1: f64 = sc.iter().map(|&(c, w)| w * c).sum();
            let c2: f64 = sc.iter().map(|&(c, w)| w * c * c).sum();
            (eh * c1, f.omega * c2 - (eh * c1).powi(2))
        };
        let (mk, vk) = moments(kth);
        let km1 = (self.k() - 1) as f64;
        if inner.is_empty() {
            return (mk, vk);
        }
        let (mi, vi) = moments(inner);
        (mk + km1 * mi, vk + km1 * vi)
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
        let tabs = GridTables::new(T_GRID, self.fading().m);
        self.exact_conditional(u, Want::Coverage(thresholds), &tabs, InnerRule::Best)
    }

    /// The amplitude scales c = (λπ)^{α/4}(v + λπh²)^{−α/4} (dimensionless: T in units of
    /// the scale at u = 1, h = 0) given u_k = u, as (c, weight): of the k-th UAV (v = u, one
    /// per height node) and of one inner UAV (v uniform on [0, u]; empty at k = 1).
    ///
    /// The inner UAV's scale depends on (v, h) only through w = v + λπh², so its rule is a
    /// rule for the one-dimensional law of w: for a uniform height law with Hmin > 0,
    /// [`Self::inner_scales_by_w`] (≈ 40–120 nodes); otherwise (fixed or tabulated heights,
    /// Hmin = 0, or a w law too wide for fewer nodes) the product rule
    /// [`Self::inner_scales_product`] ([`INNER_POINTS`] Gauss–Legendre nodes in v × the
    /// height nodes).
    fn exact_conditional(
        &self,
        u: f64,
        want: Want<'_>,
        tabs: &GridTables,
        rule: InnerRule,
    ) -> Result<Vec<f64>> {
        let (gmin, gmax) = match want {
            Want::Coverage(thresholds) => {
                let pos: Vec<f64> = thresholds.iter().copied().filter(|&g| g > 0.0).collect();
                if pos.is_empty() {
                    return Ok(vec![1.0; thresholds.len()]);
                }
                pos.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &g| {
                    (lo.min(g), hi.max(g))
                })
            }
            Want::Rate { x_max } => (RATE_LOW_THRESHOLD, x_max),
        };
        let (kth, inner) = match rule {
            InnerRule::Best => self.signal_scales(u),
            #[cfg(test)]
            InnerRule::Product => {
                let (kth, _) = self.signal_scales(u);
                let inner = if self.k() > 1 {
                    self.inner_scales_product(u)
                } else {
                    Vec::new()
                };
                (kth, inner)
            }
        };
        let (mean, var) = self.grid_signal_moments(&kth, &inner);
        let t_mom = mean + 14.0 * var.max(0.0).sqrt();
        let y_q = self.interference_upper_point(u)?;
        let t_cover = (gmax * y_q).sqrt();
        let mut t_max = t_mom.min(t_cover);
        let fallback = |outcome: GridOutcome, t_max: f64| -> Result<Vec<f64>> {
            // The uniform grid refuses: the grid in ln t where it reaches its accuracy
            // (`exact_logt`, coverage and rate), else this typed error.
            let fallback = match want {
                Want::Coverage(th) => {
                    crate::exact_logt::coverage_given_uk(self, u, th, &kth, &inner, y_q)
                }
                Want::Rate { x_max } => {
                    crate::exact_logt::rate_given_uk(self, u, x_max, &kth, &inner, y_q)
                }
            };
            if let Ok(v) = fallback {
                return Ok(v);
            }
            Err(Error::Quadrature {
                what: match outcome {
                    GridOutcome::Refine => {
                        "exact coverage: the T grid cannot resolve the amplitude densities within 16 384 points"
                    }
                    _ => "exact coverage: the signal mass beyond the T grid is not resolved",
                },
                value: t_max,
                error: f64::NAN,
            })
        };
        // Where the k-th and the inner UAVs' amplitude mixtures both hold more than this
        // within half of the finest cell any attempt can reach, every attempt would be refused
        // for the atoms its convolutions drop at t = 0: straight to the ln t grid.
        if self.atoms_unresolvable(&kth, &inner, t_max) {
            return fallback(GridOutcome::Refine, t_max);
        }
        let mut n = T_GRID;
        let mut fi = InterferenceGrid::new(u);
        // At most three refinements of the grid and eight widenings of t_max.
        let (mut refined, mut widened) = (0, 0);
        loop {
            let may_widen = t_max < t_cover && widened < 8;
            match self.conditional_on_grid(
                want,
                (gmin, gmax, y_q),
                (t_max, may_widen, (mean, var)),
                n,
                tabs,
                &kth,
                &inner,
                &mut fi,
            )? {
                GridOutcome::Done(v) => return Ok(v),
                GridOutcome::Refine if n < MAX_T_GRID && refined < 3 => {
                    n *= 2;
                    refined += 1;
                }
                GridOutcome::Widen
                    if t_max < t_cover
                        && widened < 8
                        && (matches!(want, Want::Coverage(_)) || n < MAX_T_GRID) =>
                {
                    t_max = (2.0 * t_max).min(t_cover);
                    widened += 1;
                    // The rate widens at a constant cell width: its sums have no check like
                    // the coverage's `LOW_CELLS` test of narrow components (held as moments,
                    // exact only to second order in dt) where the functional varies, so a
                    // coarser grid is not accepted silently (a twice-widened grid at fixed n
                    // once gave a node 1.0e-4 nats off its own coverage integral). Beyond
                    // [`MAX_T_GRID`] the node goes to the ln t grid (`exact_logt`).
                    if matches!(want, Want::Rate { .. }) {
                        n *= 2;
                    }
                }
                outcome => return fallback(outcome, t_max),
            }
        }
    }

    /// Whether the k-th (`kth`) and the inner UAVs' (`inner`) amplitude mixtures both hold so
    /// much within half of the finest T cell any attempt from `t_max` (m) can reach
    /// (t_max/([`MAX_T_GRID`] − 1)) that the product exceeds [`ATOM_SKIP`]: then every
    /// uniform attempt would be refused for the atoms its convolutions drop at t = 0, and
    /// [`Self::exact_conditional`] goes to the ln t grid at once. False for k = 1.
    fn atoms_unresolvable(&self, kth: &[(f64, f64)], inner: &[(f64, f64)], t_max: f64) -> bool {
        if inner.is_empty() {
            return false;
        }
        let half_cell = 0.5 * t_max / (MAX_T_GRID - 1) as f64;
        let (m, omega) = (self.fading().m, self.fading().omega);
        // The k-th UAV's mixture first (a component per height node): when it holds less
        // than ATOM_SKIP the product does too, and the inner mixture is not summed.
        let kth_mass = mixture_mass_below(kth, (m, omega), half_cell);
        kth_mass > ATOM_SKIP
            && kth_mass * mixture_mass_below(inner, (m, omega), half_cell) > ATOM_SKIP
    }

    /// The coverage's truncation check before any inversion: whether the bracket half-width
    /// ½·lost·(1 − F_I(y_end | u_k)) at the largest threshold (y_end = t_max²/γ_max, where it
    /// is widest) must exceed [`TRUNCATION_TOLERANCE`], from an upper bound on F_I alone.
    ///
    /// Method: Cantelli's inequality, P(I ≤ μ − a) ≤ σ²/(σ² + a²) for a > 0, with the exact
    /// conditional mean and variance of I given u_k (`interference_mean_var_given`, a
    /// closed form per height node: no inversion). When even that bound leaves the
    /// half-width above the tolerance, the check after the inversions would (up to the
    /// ~1e-6 interpolation of F_I) ask for a wider grid too, and this attempt's table and
    /// inversions would be thrown away: at the paper's defaults 37 of the 72 u_k nodes of a
    /// 16-threshold curve widen once, and the bound catches 36 of them (F_I(y_end) there is
    /// 1e-6…0.1, the bound 0.03…0.4). Only the choice of t_max changes, never an accepted
    /// attempt's checks, so a bound that fired wrongly would cost time, not accuracy.
    fn coverage_must_widen(&self, u: f64, lost: f64, y_end: f64) -> Result<bool> {
        if 0.5 * lost <= TRUNCATION_TOLERANCE {
            return Ok(false);
        }
        let (mean, var) = self.interference_mean_var_given(u)?;
        if !(mean > 0.0 && var.is_finite() && y_end < mean) {
            return Ok(false);
        }
        let a = mean - y_end;
        let upper = var / (var + a * a);
        Ok(0.5 * lost * (1.0 - upper) > TRUNCATION_TOLERANCE)
    }

    /// One attempt of [`Self::exact_conditional`] on a grid of `n` points over
    /// [0, t_max].
    fn conditional_on_grid(
        &self,
        want: Want<'_>,
        (gmin, gmax, y_q): (f64, f64, f64),
        (t_max, may_widen, t_moments): (f64, bool, (f64, f64)),
        n: usize,
        tabs: &GridTables,
        kth: &[(f64, f64)],
        inner: &[(f64, f64)],
        fi: &mut InterferenceGrid,
    ) -> Result<GridOutcome> {
        let f = self.fading();
        let (m, omega) = (f.m, f.omega);
        let tabs = tabs.with_n(n);
        let tabs = &*tabs;
        let dt = t_max / (n - 1) as f64;
        let mut f_t = vec![0.0; n];
        let law = (m, omega, f.mean_amplitude());
        let (exact_k, defect_k, narrow_k) = add_nakagami_mixture(&mut f_t, tabs, law, dt, kth);
        if (trapezoid_mass(&f_t, dt) - exact_k).abs() > RESOLUTION_TOLERANCE
            || defect_k > ENDPOINT_CORRECTION_TOLERANCE
        {
            return Ok(GridOutcome::Refine);
        }
        let mut narrow_mass = narrow_k;
        if !inner.is_empty() {
            let mut g_in = vec![0.0; n];
            let (exact_in, defect_in, narrow_in) =
                add_nakagami_mixture(&mut g_in, tabs, law, dt, inner);
            if (trapezoid_mass(&g_in, dt) - exact_in).abs() > RESOLUTION_TOLERANCE
                || defect_in > ENDPOINT_CORRECTION_TOLERANCE
            {
                return Ok(GridOutcome::Refine);
            }
            narrow_mass += narrow_in;
            // T's mass within a cell of t = 0 that the convolutions drop (their doc comment):
            // beyond the tolerance this grid's T law is wrong, not just coarse. The first step
            // leaves node 0 empty (c_0 = 0, up to rounding), so its product of the two atoms
            // is all of it: checked before the k − 1 FFT convolutions are paid for.
            if (0.5 * dt * f_t[0]) * (0.5 * dt * g_in[0]) > RESOLUTION_TOLERANCE {
                return Ok(GridOutcome::Refine);
            }
            let (sum, atom_loss) = convolve_repeatedly(f_t, &g_in, self.k() - 1, dt);
            if atom_loss > RESOLUTION_TOLERANCE {
                return Ok(GridOutcome::Refine);
            }
            f_t = sum;
        }
        // Trapezoid weights and the lower end of T's support (cumulative mass 1e-14).
        let tw: Vec<f64> = (0..n)
            .map(|j| if j == 0 || j == n - 1 { 0.5 * dt } else { dt })
            .collect();
        let mut cum = 0.0;
        let mut j_lo = 0;
        for j in 0..n {
            cum += tw[j] * f_t[j];
            if cum > 1e-14 {
                j_lo = j.saturating_sub(1);
                break;
            }
        }
        let lost = (1.0 - trapezoid_mass(&f_t, dt)).max(0.0);
        // `lost` is taken as T's mass beyond t_max (P(SIR > γ) for every γ ≤ t_max²/y_q). That
        // mass is bounded by the discretised law's exact moments (Markov, and Cantelli when
        // t_max is above the mean); a grid whose `lost` exceeds the bound by more than the
        // mixtures' resolution tolerances has lost mass inside [0, t_max] instead, and its
        // values would be wrong by that much: refused, never accepted.
        if lost > signal_tail_bound(t_moments, t_max) + self.k() as f64 * RESOLUTION_TOLERANCE {
            return Ok(GridOutcome::Refine);
        }
        let t_lo = (j_lo as f64 * dt).max(dt);
        // The rate's truncation check before any inversion: G(ln t_max²) ≥ ln(1 + min(t_max²/
        // y_q, x_max))·F_I(y_q) with F_I(y_q) ≥ 1 − 2e-8, so the bracket's half-width is at most
        // ½·lost·(ln(1 + x_max) − that); when even this bound exceeds the tolerance while
        // t_max may still grow, widen now — the check after the inversions would (nearly
        // always) ask for it, and the F_I table of this attempt would be thrown away (at the
        // paper's defaults 45 of the 72 u_k nodes widen once). Only the choice of t_max
        // changes; every attempt keeps all its checks, so the accuracy argument is unchanged.
        if let Want::Rate { x_max } = want
            && may_widen
            && y_q.is_finite()
        {
            let g_lower = (t_max * t_max / y_q).min(x_max).ln_1p() * (1.0 - UPPER_POINT_TAIL);
            if 0.5 * lost * (x_max.ln_1p() - g_lower) > RATE_TRUNCATION_TOLERANCE {
                return Ok(GridOutcome::Widen);
            }
        }
        if matches!(want, Want::Coverage(_))
            && may_widen
            && self.coverage_must_widen(fi.u, lost, t_max * t_max / gmax)?
        {
            return Ok(GridOutcome::Widen);
        }
        // F_I on the log-y grid ([`InterferenceGrid`]: memoised across this node's attempts).
        let y_range = ((t_lo * t_lo / gmax).ln(), (t_max * t_max / gmin).ln());
        let InterferenceSamples {
            y_lo,
            dy,
            shift,
            cdf,
        } = fi.samples(self, want, y_range, y_q)?;
        // ln t_j², and the upper end of the mass on the grid (the points above j_hi hold
        // < 1e-16 of it: skipped in the sums, error ≤ 1e-16).
        let ln_t2 = ln_t_squared(tabs, dt);
        let mut j_hi = n;
        let mut tail = 0.0;
        for j in (j_lo..n).rev() {
            tail += tw[j] * f_t[j];
            if tail > 1e-16 {
                j_hi = (j + 2).min(n);
                break;
            }
        }
        // P(SIR > g | u_k) and the half-width of its truncation bracket.
        let cdf_at = Hermite::new(y_lo, dy, &cdf);
        let body = TBody::new(&tw, &f_t, &ln_t2, j_lo..j_hi);
        let cover = |g: f64| cover_given_uk(&cdf_at, &body, g, (t_max, y_q), lost);
        let finite = |v: f64, what: &'static str| checked_finite(what, v);
        let thresholds = match want {
            Want::Coverage(thresholds) => {
                // With narrow components (moments or cell masses, exact only to second order
                // in dt against a φ that varies on a scale ≫ dt), the coverage functional
                // φ(t) = F_I(t²/γ) must be resolved where they sit: in the first
                // [`LOW_CELLS`] cells, where φ may rise within a cell when the thresholds
                // and I's spread span more than the grid's range, T must hold no mass that φ
                // sees. (Without narrow components the grid is the densities' trapezoid rule,
                // accepted by the mass check as before.)
                let ln_g = gmin.ln();
                let seen: f64 = (0..LOW_CELLS.min(n))
                    .map(|j| {
                        let at = 2.0 * ((j + 1) as f64 * dt).ln() - ln_g;
                        tw[j] * f_t[j].abs() * interp(y_lo, dy, &cdf, at).clamp(0.0, 1.0)
                    })
                    .sum();
                if narrow_mass > RESOLUTION_TOLERANCE && seen > RESOLUTION_TOLERANCE {
                    return Ok(GridOutcome::Refine);
                }
                thresholds
            }
            Want::Rate { x_max } => {
                let (end, end_half) = cover(x_max);
                let g = logistic_convolution(&cdf, dy, shift);
                // G on the grid v_shift.. = ln t_lo².., i.e. at a = ln t².
                let g_at = Hermite::new(y_lo + shift as f64 * dy, dy, &g);
                let body = rate_body(&g_at, &body);
                let (g_end, cap) = (g_at.eval(2.0 * t_max.ln()).max(0.0), x_max.ln_1p());
                if 0.5 * lost * (cap - g_end) > RATE_TRUNCATION_TOLERANCE {
                    return Ok(GridOutcome::Widen);
                }
                let rate = body + 0.5 * lost * (g_end + cap);
                return Ok(GridOutcome::Done(vec![
                    finite(rate, "exact conditional ergodic rate")?,
                    finite(end + end_half, "exact conditional coverage")?,
                ]));
            }
        };
        let mut out = Vec::with_capacity(thresholds.len());
        for &g in thresholds {
            if g <= 0.0 {
                out.push(1.0);
                continue;
            }
            let (v, half) = cover(g);
            if half > TRUNCATION_TOLERANCE {
                return Ok(GridOutcome::Widen);
            }
            out.push(finite(v, "exact conditional coverage")?);
        }
        Ok(GridOutcome::Done(out))
    }
}

/// The number of T-grid cells from t = 0 in which the coverage functional F_I(t²/γ_min) must
/// see no more than [`RESOLUTION_TOLERANCE`] of T's mass: there the densities are held as
/// moments or cell masses and φ may vary within a cell (it varies on the scale of
/// t·(relative spread of I)/2, ≥ a few cells at 32 cells for spreads ≥ 0.2).
const LOW_CELLS: usize = 32;

/// What one grid attempt of the exact route found.
enum GridOutcome {
    Done(Vec<f64>),
    /// The amplitude densities are not resolved: refine the grid.
    Refine,
    /// The mass beyond t_max matters at some threshold: widen the grid.
    Widen,
}

#[cfg(test)]
mod tests;
