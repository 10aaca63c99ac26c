//! The exact route's fallback where its uniform T grid refuses: P(SIR > γ | u_k) (and the
//! truncated ergodic rate, [`rate_given_uk`]: the same method with the rate's test function) on a grid in
//! x = ln t, which holds T's heavy tail (heights near 0, large α) and the rise of the coverage
//! functional near t = 0 at once, for any m ≥ 0.5 and any spread of the amplitude scales.
//!
//! Method (per u_k node; called only from the refusal arm of the uniform route, so it never
//! changes a value that route returns):
//! * T | u_k = X + Y₁ + … + Y_{k−1}, independent: X the k-th UAV's amplitude c(u_k, h)·‖h‖,
//!   the Y_i the inner UAVs' (u uniform on [0, u_k]), each a Nakagami scale mixture Σ w·Law(c·A)
//!   over the same quadrature nodes as the uniform route (24 heights; 32 × 24 inner (u, h)).
//! * Instead of T's density, the **test function** is convolved: φ₀(t) = F_I(t²/γ | u_k),
//!   φ_j(t) = E φ_{j−1}(t + Y), and P(SIR > γ | u_k) = E φ_{k−1}(X). Each φ_j is monotone in
//!   [0, 1], equal to 1 (within 2e-8) above t_hi = √(γ_max·y_q), and smooth in ln t; it is
//!   held on the nodes t = 0 and t_i = t_lo·e^{(i−1)h}, interpolated by 4-point Lagrange in
//!   ln t (linearly in t below t₁), positions t_i + t_j from a table of ln(1 + e^{−|i−j|h}).
//! * E g(Y) for a mixture is a Stieltjes sum against its **exact** partial moments on the same
//!   grid: on each double cell [t_{2l−1}, t_{2l+1}] the three nodes get the weights that match
//!   the mixture's mass, first and second moment there (regularised incomplete gamma
//!   functions: E[A^r; A² ≤ z] = E[A^r]·P(m + r/2, mz/Ω)), exact for g quadratic in t on the
//!   cell, so the error is third order in h for any m and any spread of the scales c; the cell
//!   [0, t₁] (mass ≤ 1e-12 by the choice of t_lo) gets mass and first moment; the mass above
//!   t_hi is given the value 1.
//! * F_I(y | u_k) is the Euler inversion of e^{−Ψ(s)}/s with the uniform route's
//!   [`InterferenceTable`] on a uniform grid in ln y (from y_q down to where F_I < 1e-12 twice),
//!   interpolated by 4-point Lagrange in ln y.
//! * **Acceptance**: the whole computation on two grids, (h, Δy) and (2h, 2Δy) (nested: the
//!   coarse nodes are every other fine node), and the fine value is returned only when
//!   Richardson's estimate of its error for the third-order rule, |fine − coarse|/7, is
//!   ≤ [`LOGT_TOLERANCE`] at every threshold. (Measured at the paper's network, k = 4, three
//!   u_k nodes, six thresholds: successive differences at h = 0.04, 0.02, 0.01 fall by 15–40,
//!   faster than 2³ = 8, so the estimate is conservative; the F_I table's Δy contributes
//!   ≤ 1e-7 at Δy = 1/32.) The first attempt is at h = 0.04, Δy = 1/8; else up to two
//!   refinements (h and Δy halved each time), else a typed error. (At h = 0.02 the estimates
//!   over the accepted nodes of three corners of the randomized cross-check were 3e-11…6e-8, ≥ 80 times below the
//!   tolerance; from h = 0.04 every one of those nodes is accepted at the first attempt, its
//!   values within 6e-7 of the h = 0.02 ones, for ~1/3 of the work: the band of the shift
//!   operator is N·d0 with N ∝ 1/h and d0 ≈ ln(1/h)/h.)
//!   Against the closed k = 1 form the accepted values are within 5.8e-7 (6e-8 from h = 0.02)
//!   (`tests::matches_the_closed_k1_form_where_scales_spread`).
//!
//! Cost per u_k node: (k − 1) applications of the inner UAVs' shift operator per threshold
//! and grid (N = ln(t_hi/t_lo)/h ≤ [`MAX_LOGT_POINTS`] nodes): the band |i − j| < d0 ≈
//! ln(1/h)/h as a banded matrix built once per grid (one contiguous dot product per row
//! and application) and the far pairs (interpolated from node max(i, j) itself) as FFT
//! convolutions, O(N·d0 + N log N) instead of O(N²) ([`Grid::apply_fast`], equal to the
//! direct sum to ≤ 1e-14); the mixtures' partial moments by interpolation of one table of
//! incomplete gamma functions per order (≤ 6e-14 from `gamma_p`, [`Law::p`]; one set of
//! Lagrange weights per mixture component, [`PartialMoments::new`]); the F_I table's
//! inversions by the one-pass [`InterferenceTable::cdf`] (≤ 1e-10 from the per-s inversion),
//! now the largest part (~300 inversions at heights near 0).

use super::model::{Conditional, Model, StateScales};
use crate::numerics::{gamma_p, gamma_q, ln_gamma};
use crate::{Error, Result};
use num_complex::Complex64;
use rustfft::Fft;
use std::sync::Arc;

mod grid;
mod law;
mod tables;
use grid::{Grid, lagrange4, lagrange6};
use law::{Law, PartialMoments, Weights, shared_law};
use tables::{FiTable, GTable};

/// The largest accepted a-posteriori error estimate of P(SIR > γ | u_k): the two grids'
/// |fine − coarse|/[`RICHARDSON_DIVISOR`] (see the module documentation).
pub(crate) const LOGT_TOLERANCE: f64 = 5e-6;

/// 2^p − 1 for the order p = 3 of the cell rule: |fine − coarse|/7 estimates the fine
/// value's error.
const RICHARDSON_DIVISOR: f64 = 7.0;

/// Step in ln t of the fine grid of the first attempt (the coarse grid has twice it); each
/// further attempt halves it (up to [`LOGT_ATTEMPTS`]).
const LOGT_STEP: f64 = 0.04;

/// The number of attempts (grid steps LOGT_STEP, ½, ¼ of it) before the typed error.
const LOGT_ATTEMPTS: i32 = 3;

/// Step in ln y of the fine F_I table of the first attempt (the coarse one uses every other
/// point); each further attempt halves it.
const LOGT_Y_STEP: f64 = 1.0 / 8.0;

/// The largest number of fine grid nodes in ln t (a bound on the work: the products are
/// O(N²) per threshold and UAV); beyond it the typed error.
const MAX_LOGT_POINTS: usize = 8_193;

/// The largest number of F_I inversions of one table (a bound on the work).
const MAX_Y_POINTS: usize = 4_096;

/// The mass of each amplitude mixture below t_lo (lower end of the grid in ln t): there the
/// cell rule is linear in t, so this bounds its error.
const LOW_MASS: f64 = 1e-12;

/// Below this F_I (twice in a row, going down the ln y grid) the CDF is set to its last value
/// (monotone: the error is at most this).
const CDF_FLOOR: f64 = 1e-12;

/// P(SIR > γ | ·) at each threshold (≤ 0 gives 1) on the grid in ln t, for the conditional
/// laws `cond` of a node of `model` (the k-th UAV's scale mixture and the inner UAVs', each
/// per link state: amplitude c·A_ξ, c in m^{−α/2}, the weights sum to 1). `y_q` is a point
/// with 1 − F_I(y_q | ·) ≤ 2e-8 (W, as the interference).
///
/// Accuracy: the fine value, accepted when the two grids differ by ≤ [`LOGT_TOLERANCE`]
/// (absolute) at every threshold.
///
/// # Errors
/// [`Error::Quadrature`] when y_q is not finite, the grid would exceed [`MAX_LOGT_POINTS`] or
/// the two-grid estimate stays above [`LOGT_TOLERANCE`] after two refinements; with noise
/// (the coverage functional jumps at t = √(γσ²), where the grid's third-order rule does not
/// hold); the interference table's errors.
pub(crate) fn coverage_given_uk(
    model: &Model<'_>,
    cond: &Conditional,
    thresholds: &[f64],
    y_q: f64,
) -> Result<Vec<f64>> {
    let pos: Vec<Test> = thresholds
        .iter()
        .copied()
        .filter(|&g| g > 0.0)
        .map(Test::Coverage)
        .collect();
    if pos.is_empty() {
        return Ok(vec![1.0; thresholds.len()]);
    }
    let Some(fine) = solve(model, cond, &pos, y_q)? else {
        // No interferer beyond r_k: SIR = ∞, every threshold is covered.
        return Ok(vec![1.0; thresholds.len()]);
    };
    let mut next = 0;
    let mut out = Vec::with_capacity(thresholds.len());
    for &g in thresholds {
        if g > 0.0 {
            out.push(fine[next].clamp(0.0, 1.0));
            next += 1;
        } else {
            out.push(1.0);
        }
    }
    Ok(out)
}

/// E[ln(1 + min(SIR, x_max)) | u_k] (nats) and P(SIR > x_max | u_k) on the grid in ln t, for
/// the mixtures and `y_q` of [`coverage_given_uk`], x_max > 0 (linear).
///
/// Method: the same test-function convolution with φ₀(t) = G(ln t²)/ln(1 + x_max), G the
/// uniform route's logistic convolution of F_I (`Network::exact_rate_truncated`):
/// E[ln(1 + min(t²/I, x_max))] = ∫_{a − ln x_max}^{∞} F_I(e^v)·σ(a − v) dv = G(a), a = ln t²
/// (by parts in v = ln I; σ the logistic function). φ₀ rises from F_I(0)·… at t = 0 to 1 at
/// t_hi = √(x_max·y_q) (within 2e-8), as the coverage's φ₀ does, so the grid, the moment
/// rule and the acceptance are those of the coverage ([`GTable`] for G). P(SIR > x_max | u_k)
/// is the coverage test function at γ = x_max, on the same grids.
///
/// Accuracy: both values accepted when Richardson's |fine − coarse|/7 is ≤
/// [`LOGT_TOLERANCE`] (the rate in nats: ≤ 5e-6 nats, the uniform route's rate is ~1e-5).
///
/// # Errors
/// As [`coverage_given_uk`].
pub(crate) fn rate_given_uk(
    model: &Model<'_>,
    cond: &Conditional,
    x_max: f64,
    y_q: f64,
) -> Result<Vec<f64>> {
    if !(x_max > 0.0 && x_max.is_finite()) {
        return Err(Error::InvalidParameter {
            name: "rate truncation x_max (linear SIR)",
            value: x_max,
            valid: "finite and > 0",
        });
    }
    let tests = [Test::Rate(x_max), Test::Coverage(x_max)];
    match solve(model, cond, &tests, y_q)? {
        Some(v) => Ok(vec![
            crate::toolkit::rate::checked_nonnegative("ln t grid: conditional rate", v[0])?,
            crate::toolkit::rate::checked_probability("ln t grid: P(SIR > x_max | u_k)", v[1])?,
        ]),
        // No interferer beyond r_k: SIR = ∞, min(SIR, x_max) = x_max.
        None => Ok(vec![x_max.ln_1p(), 1.0]),
    }
}

/// What one test function on the ln t grid computes.
#[derive(Clone, Copy, Debug)]
enum Test {
    /// P(SIR > γ | u_k): φ₀(t) = F_I(t²/γ).
    Coverage(f64),
    /// E[ln(1 + min(SIR, x_max)) | u_k] (nats): φ₀(t) = G(ln t²)/ln(1 + x_max).
    Rate(f64),
}

impl Test {
    /// The threshold that sets the grid's top t_hi = √(γ·y_q).
    fn top(self) -> f64 {
        match self {
            Test::Coverage(g) | Test::Rate(g) => g,
        }
    }

    /// The factor from E φ_{k−1}(X) to the value (1; ln(1 + x_max) nats for the rate).
    fn scale(self) -> f64 {
        match self {
            Test::Coverage(_) => 1.0,
            Test::Rate(x) => x.ln_1p(),
        }
    }
}

/// The accepted fine values of `tests` (positive thresholds) at u_k = u, or `None` when there
/// is no interferer beyond r_k.
///
/// # Errors
/// As [`coverage_given_uk`].
fn solve(
    model: &Model<'_>,
    cond: &Conditional,
    tests: &[Test],
    y_q: f64,
) -> Result<Option<Vec<f64>>> {
    if model.sigma2 > 0.0 {
        return Err(Error::Quadrature {
            what: "exact coverage (ln t grid): with noise the coverage functional jumps at t = √(γσ²), where the grid's third-order rule does not hold",
            value: model.sigma2,
            error: f64::NAN,
        });
    }
    let gmax = tests.iter().map(|t| t.top()).fold(0.0f64, f64::max);
    let y_q = if y_q.is_finite() && y_q > 0.0 {
        y_q
    } else {
        match far_upper_point(model, cond)? {
            Some(y) => y,
            None => return Ok(None),
        }
    };
    let laws: Vec<_> = model
        .laws
        .iter()
        .map(|l| shared_law(l.m, l.omega))
        .collect();
    let t_hi = (gmax * y_q).sqrt();
    // P(A ≤ a) = P(m, m a²/Ω) ≤ (m a²/Ω)^m/Γ(m + 1): a_lo below which each component (and so
    // each mixture) holds ≤ LOW_MASS; the lowest c·a_lo over the states' components.
    let mut t_lo = f64::INFINITY;
    for (xi, l) in model.laws.iter().enumerate() {
        let z_lo = ((LOW_MASS.ln() + ln_gamma(l.m + 1.0)) / l.m).exp();
        let a_lo = (z_lo * l.omega / l.m).sqrt();
        let c_min = cond.kth[xi]
            .iter()
            .chain(&cond.inner[xi])
            .filter(|&&(_, w)| w > 0.0)
            .map(|&(c, _)| c)
            .fold(f64::INFINITY, f64::min);
        t_lo = t_lo.min(c_min * a_lo);
    }
    let t_lo = t_lo.min(t_hi * (-4.0f64).exp());
    if !(t_lo > 0.0 && t_lo.is_finite()) {
        return Err(Error::Quadrature {
            what: "exact coverage (ln t grid): no positive lower end of the amplitude law",
            value: t_lo,
            error: f64::NAN,
        });
    }
    let mut worst = f64::INFINITY;
    for attempt in 0..LOGT_ATTEMPTS {
        let scale = 0.5f64.powi(attempt);
        let values = two_grids(
            (model, cond),
            (tests, y_q, t_lo),
            &laws,
            LOGT_STEP * scale,
            LOGT_Y_STEP * scale,
        )?;
        // Richardson's estimate of the fine value's error for a third-order rule:
        // |fine − coarse|/(2³ − 1). (Measured ratios of successive differences on the
        // paper's network at k = 4: 15–40, i.e. faster than third order: the estimate is
        // conservative.)
        worst = values[0]
            .iter()
            .zip(&values[1])
            .map(|(a, b)| (a - b).abs() / RICHARDSON_DIVISOR)
            .fold(0.0, f64::max);
        if worst.is_finite() && worst <= LOGT_TOLERANCE {
            return Ok(Some(values[0].clone()));
        }
    }
    Err(Error::Quadrature {
        what: "exact coverage (ln t grid): the two-grid error estimate exceeds 5e-6",
        value: tests.first().map_or(f64::NAN, |t| t.top()),
        error: worst,
    })
}

/// The values of `tests` (positive thresholds) on the fine grid (step h in ln t, F_I
/// table step dy in ln y) and on the coarse one (2h, 2dy): [fine, coarse].
///
/// # Errors
/// [`Error::Quadrature`] when the grid would exceed [`MAX_LOGT_POINTS`]; the interference
/// table's errors.
fn two_grids(
    (model, cond): (&Model<'_>, &Conditional),
    (tests, y_q, t_lo): (&[Test], f64, f64),
    laws: &[std::rc::Rc<Law>],
    h: f64,
    dy: f64,
) -> Result<Vec<Vec<f64>>> {
    let gmax = tests.iter().map(|t| t.top()).fold(0.0f64, f64::max);
    let t_hi = (gmax * y_q).sqrt();
    // Fine grid: nodes 0 (t = 0) and 1..=cells + 1 with `cells` a multiple of 4, so that
    // both the fine and the coarse grid (every other node) are made of whole double cells.
    let cells = ((t_hi / t_lo).ln() / h / 4.0).ceil().max(1.0) as usize * 4;
    let n = cells + 2;
    if n > MAX_LOGT_POINTS {
        return Err(Error::Quadrature {
            what: "exact coverage (ln t grid): the grid in ln t would exceed 8 193 points",
            value: n as f64,
            error: f64::NAN,
        });
    }
    let ln_t_lo = t_lo.ln();
    let ln_y_min = 2.0 * ln_t_lo - gmax.ln();
    let fi = FiTable::new((model, cond), y_q, ln_y_min, dy)?;
    let pk = PartialMoments::new(&groups(laws, &cond.kth), ln_t_lo, h, n);
    let pi = cond
        .has_inner()
        .then(|| PartialMoments::new(&groups(laws, &cond.inner), ln_t_lo, h, n));
    let mut values = Vec::with_capacity(2);
    for stride in [1usize, 2] {
        let grid = Grid::new(ln_t_lo, h * stride as f64, (n - 2) / stride + 2);
        let wk = pk.weights(&grid, stride);
        let wi = pi.as_ref().map(|p| p.weights(&grid, stride));
        // The far part of the inner UAVs' shift operator, prepared once for every threshold
        // and every one of the k − 1 applications.
        let shift = wi.as_ref().map(|w| grid.prepare(w));
        // G of the rate test functions on this grid's F_I table (every `stride`-th value).
        let gs: Vec<Option<GTable>> = tests
            .iter()
            .map(|&t| match t {
                Test::Rate(x) => Some(GTable::new(&fi, stride, x, ln_t_lo)),
                Test::Coverage(_) => None,
            })
            .collect();
        let cover = tests
            .iter()
            .zip(&gs)
            .map(|(&t, gt)| {
                let mut phi = match (t, gt) {
                    (Test::Rate(_), Some(gt)) => grid.phi0_rate(gt),
                    (Test::Coverage(g), _) | (Test::Rate(g), None) => grid.phi0(&fi, stride, g),
                };
                if let Some(shift) = &shift {
                    for _ in 1..model.net.k() {
                        phi = grid.apply_fast(&phi, shift);
                    }
                }
                wk.mean_of(&phi) * t.scale()
            })
            .collect::<Vec<f64>>();
        values.push(cover);
    }
    Ok(values)
}

/// A Nakagami scale mixture as (scale c, weight) pairs: amplitude c·‖h‖.
type Mixture<'a> = &'a [(f64, f64)];

/// A per-state mixture as (amplitude law, components) groups.
fn groups<'a>(laws: &'a [std::rc::Rc<Law>], sc: &'a StateScales) -> Vec<(&'a Law, Mixture<'a>)> {
    laws.iter()
        .map(|l| &**l)
        .zip(sc.iter().map(Vec::as_slice))
        .collect()
}

/// The largest number of doublings (of the distance above E[I | u_k]) in the search for y_q.
const MAX_UPPER_DOUBLINGS: usize = 64;

/// A point y_q with 1 − F_I(y_q | ·) ≤ 2e-8 where the uniform route's search (six doublings
/// from mean + 10 sd) ends without one: heavy-tailed I at small u_k and heights near 0
/// (sd/mean ~ 10²). The same test, up to [`MAX_UPPER_DOUBLINGS`] doublings, one Laplace table
/// (its s range covers every larger y). `None` when I = 0 (no interferer).
///
/// # Errors
/// [`Error::Quadrature`] when no such point is found; the table's errors.
fn far_upper_point(model: &Model<'_>, cond: &Conditional) -> Result<Option<f64>> {
    let (mean, _) = model.interference_moments(&cond.interference)?;
    if mean <= 0.0 {
        return Ok(None);
    }
    let y = model.upper_point(&cond.interference, MAX_UPPER_DOUBLINGS)?;
    if y.is_finite() {
        return Ok(Some(y));
    }
    Err(Error::Quadrature {
        what: "exact coverage (ln t grid): no point where F_I(y | u_k) ≈ 1",
        value: y,
        error: f64::NAN,
    })
}

#[cfg(test)]
mod tests;
