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

use crate::network::Network;
use crate::numerics::{euler_max_abs_s, gamma_p, gamma_q, ln_gamma};
use crate::toolkit::psi::InterferenceTable;
use crate::{Error, Result};
use num_complex::Complex64;
use rustfft::Fft;
use std::sync::Arc;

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

/// P(SIR > γ | u_k) at each threshold (≤ 0 gives 1) on the grid in ln t, for the k-th UAV's
/// scale mixture `kth` and the inner UAVs' `inner` (empty for k = 1), both as (c, weight):
/// amplitude c·‖h‖ (c in m^{−α/2}, the weights sum to 1). `y_q` is a point with
/// 1 − F_I(y_q | u_k) ≤ 2e-8 (W, as the interference).
///
/// Accuracy: the fine value, accepted when the two grids differ by ≤ [`LOGT_TOLERANCE`]
/// (absolute) at every threshold.
///
/// # Errors
/// [`Error::Quadrature`] when y_q is not finite, the grid would exceed [`MAX_LOGT_POINTS`] or
/// the two-grid estimate stays above [`LOGT_TOLERANCE`] after two refinements; the
/// interference table's errors.
pub(crate) fn coverage_given_uk(
    net: &Network,
    u: f64,
    thresholds: &[f64],
    kth: &[(f64, f64)],
    inner: &[(f64, f64)],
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
    let Some(fine) = solve(net, u, &pos, (kth, inner), y_q)? else {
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
    net: &Network,
    u: f64,
    x_max: f64,
    kth: &[(f64, f64)],
    inner: &[(f64, f64)],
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
    match solve(net, u, &tests, (kth, inner), y_q)? {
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
    net: &Network,
    u: f64,
    tests: &[Test],
    (kth, inner): (Mixture<'_>, Mixture<'_>),
    y_q: f64,
) -> Result<Option<Vec<f64>>> {
    let gmax = tests.iter().map(|t| t.top()).fold(0.0f64, f64::max);
    let y_q = if y_q.is_finite() && y_q > 0.0 {
        y_q
    } else {
        match far_upper_point(net, u)? {
            Some(y) => y,
            None => return Ok(None),
        }
    };
    let f = net.fading();
    let law = shared_law(f.m, f.omega);
    let law = &*law;
    let t_hi = (gmax * y_q).sqrt();
    // P(A ≤ a) = P(m, m a²/Ω) ≤ (m a²/Ω)^m/Γ(m + 1): a_lo below which each component (and so
    // each mixture) holds ≤ LOW_MASS.
    let z_lo = ((LOW_MASS.ln() + ln_gamma(f.m + 1.0)) / f.m).exp();
    let a_lo = (z_lo * f.omega / f.m).sqrt();
    let c_min = kth
        .iter()
        .chain(inner)
        .filter(|&&(_, w)| w > 0.0)
        .map(|&(c, _)| c)
        .fold(f64::INFINITY, f64::min);
    let t_lo = (c_min * a_lo).min(t_hi * (-4.0f64).exp());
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
            net,
            u,
            (tests, y_q, t_lo),
            (kth, inner, law),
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
        value: u,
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
    net: &Network,
    u: f64,
    (tests, y_q, t_lo): (&[Test], f64, f64),
    (kth, inner, law): (Mixture<'_>, Mixture<'_>, &Law),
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
    let fi = FiTable::new(net, u, y_q, ln_y_min, dy)?;
    let pk = PartialMoments::new(law, kth, ln_t_lo, h, n);
    let pi = (!inner.is_empty()).then(|| PartialMoments::new(law, inner, ln_t_lo, h, n));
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
                    for _ in 1..net.k() {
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

/// The largest number of doublings (of the distance above E[I | u_k]) in the search for y_q.
const MAX_UPPER_DOUBLINGS: usize = 64;

/// A point y_q with 1 − F_I(y_q | u_k) ≤ 2e-8 where the uniform route's search (six doublings
/// from mean + 10 sd) ends without one: heavy-tailed I | u_k at small u_k and heights near 0
/// (sd/mean ~ 10²). The same test, up to [`MAX_UPPER_DOUBLINGS`] doublings, one Laplace table
/// (its s range covers every larger y). `None` when I | u_k = 0 (no interferer beyond r_k).
///
/// # Errors
/// [`Error::Quadrature`] when no such point is found; the table's errors.
fn far_upper_point(net: &Network, u: f64) -> Result<Option<f64>> {
    let (mean, var) = net.interference_mean_var_given(u)?;
    if mean <= 0.0 {
        return Ok(None);
    }
    let y0 = mean + 10.0 * var.sqrt();
    let table = InterferenceTable::new(net, u, euler_max_abs_s(y0))?;
    let mut y = y0;
    for _ in 0..MAX_UPPER_DOUBLINGS {
        let cdf = table.cdf(y)?;
        if 1.0 - cdf <= crate::exact::UPPER_POINT_TAIL {
            return Ok(Some(y));
        }
        y = mean + 2.0 * (y - mean);
    }
    Err(Error::Quadrature {
        what: "exact coverage (ln t grid): no point where F_I(y | u_k) ≈ 1",
        value: y,
        error: f64::NAN,
    })
}

thread_local! {
    /// The last [`Law`] built on this thread. Its incomplete-gamma tables (~3·11 000
    /// `gamma_p` calls, ~5 % of a refused node's fallback) depend only on (m, Ω), so the
    /// refused u_k nodes of one network share them; a pure cache (the same values).
    static LAST_LAW: std::cell::RefCell<Option<std::rc::Rc<Law>>> =
        const { std::cell::RefCell::new(None) };
}

/// [`Law::new`]`(m, omega)`, from this thread's cache when (m, Ω) is that of the last call.
fn shared_law(m: f64, omega: f64) -> std::rc::Rc<Law> {
    LAST_LAW.with(|cell| {
        let mut cached = cell.borrow_mut();
        if let Some(law) = cached.as_ref()
            && law.m.to_bits() == m.to_bits()
            && law.omega.to_bits() == omega.to_bits()
        {
            return law.clone();
        }
        let law = std::rc::Rc::new(Law::new(m, omega));
        *cached = Some(law.clone());
        law
    })
}

/// The Nakagami amplitude law A (E A² = Ω) and what the partial moments need of it.
struct Law {
    m: f64,
    omega: f64,
    /// E[A^r] for r = 0, 1, 2.
    moments: [f64; 3],
    /// ln Γ(m + r/2 + 1) for r = 0, 1, 2 (the small-z series).
    ln_gamma_next: [f64; 3],
    /// Above this z = mA²/Ω every P(m + r/2, z) (r ≤ 2) is 1 within 1e-17 (relative).
    z_big: f64,
    /// ln `z_big`: the partial moments compare ln z, which they have without an exp.
    ln_z_big: f64,
    /// P(m + r/2, e^x) for r = 0, 1, 2 on the uniform grid x_j = [`P_TABLE_X0`] +
    /// (j − [`P_TABLE_PAD`])·`step`, j = 0.., up to [`P_TABLE_PAD`] points beyond
    /// ln z_big: the partial moments' values between z = 1e-8 and z_big by interpolation
    /// (see [`Law::p`]).
    table: [Vec<f64>; 3],
    /// The table's step δ in x = ln z: [`LOGT_STEP`]/⌈([`LOGT_STEP`]/[`P_TABLE_STEP`])·
    /// max(1, √(m/25))⌉ (see [`P_TABLE_STEP`]).
    step: f64,
}

/// Lower end (ln z = ln 1e-8) of the tabulated P(m + r/2, e^x): below it the series of
/// [`Law::p`] is used.
const P_TABLE_X0: f64 = -18.420_680_743_952_367;

/// Step in x = ln z of the tabulated P(m + r/2, e^x) for m ≤ 25; above, the step is
/// [`LOGT_STEP`]/⌈(LOGT_STEP/δ)·√(m/25)⌉, δ this step (≈ δ divided by √(m/25)). The 6-point Lagrange error is
/// ∝ δ⁶·max|∂⁶ₓP|, with ∂ₓP = e^{sx − e^x}/Γ(s) the log-gamma density, whose width in x is
/// ~1/√s: so it scales as (δ√s)⁶, and the step shrinks as 1/√m to keep it. Every step is
/// [`LOGT_STEP`] divided by an integer, so it divides 2h exactly for every fine step h of
/// the attempts (0.04, 0.02, 0.01): the nodes of one mixture component, ln z = ln z₀ + 2(i − 1)h, then all sit
/// at the same fraction of a table cell, and [`PartialMoments::new`] computes the six
/// Lagrange weights once per component. Measured against gamma_p over the window
/// (`tests::tabulated_incomplete_gamma_matches_gamma_p`, with δ = 1/500): ≤ 3.2e-15
/// for m ≤ 2, 3.1e-14 at m = 9.54, 2.1e-14 at 28.06, 2.6e-14 at 50 (gamma_p's own ~1e-14
/// relative), 5.8e-14 at m = 100 (with a fixed step it was 7e-13 at m = 100: hence the
/// scaling).
const P_TABLE_STEP: f64 = 0.002;

/// Nodes of one component's small-z series advanced by products between two exact
/// evaluations ([`PartialMoments::new`]).
const SERIES_RESTART: usize = 32;

/// Extra table points at each end, so that every 6-point stencil inside [x0, ln z_big] is
/// made of exact values.
const P_TABLE_PAD: usize = 3;

impl Law {
    fn new(m: f64, omega: f64) -> Self {
        let s = |r: usize| m + 0.5 * r as f64;
        let moments = [0, 1, 2]
            .map(|r| (ln_gamma(s(r)) - ln_gamma(m) + 0.5 * r as f64 * (omega / m).ln()).exp());
        let ln_gamma_next = [0, 1, 2].map(|r| ln_gamma(s(r) + 1.0));
        // Q(s, z) decreases in z and increases in s: search for s = m + 1 (bounded: z grows
        // by 10 % a step from m + 1; Q < 1e-17 well before z = 2(m + 1) + 100).
        let mut z_big = s(2);
        for _ in 0..200 {
            if gamma_q(s(2), z_big) < 1e-17 {
                break;
            }
            z_big *= 1.1;
        }
        // One table of the exact gamma_p per order, shared by every component and node of
        // this u_k node's partial moments: ~3·11 000 calls instead of ~3 per (component,
        // node) (≈ 10⁶ for the 768 inner components).
        // An integer divisor of LOGT_STEP (10 for m ≤ 25): see P_TABLE_STEP.
        let divisor = ((LOGT_STEP / P_TABLE_STEP).round() * (m / 25.0).sqrt().max(1.0)).ceil();
        let step = LOGT_STEP / divisor;
        let len = ((z_big.ln() - P_TABLE_X0) / step).ceil().max(0.0) as usize + 2 * P_TABLE_PAD + 1;
        let table = [0, 1, 2].map(|r| {
            (0..len)
                .map(|j| {
                    let x = P_TABLE_X0 + (j as f64 - P_TABLE_PAD as f64) * step;
                    gamma_p(s(r), x.exp())
                })
                .collect()
        });
        Self {
            m,
            omega,
            moments,
            ln_gamma_next,
            z_big,
            ln_z_big: z_big.ln(),
            table,
            step,
        }
    }

    /// P(m + r/2, z): the leading two terms of its series below z = 1e-8 (relative error
    /// < z² ≤ 1e-16, and no underflow before the exponential), 1 above `z_big`, else
    /// 6-point Lagrange interpolation in x = ln z of the table of exact [`gamma_p`] values
    /// (absolute error ≤ 6e-14 measured, see [`P_TABLE_STEP`]; the direct [`Law::p_direct`]
    /// is the tests' reference).
    fn p(&self, r: usize, z: f64, ln_z: f64) -> f64 {
        if z < 1e-8 {
            self.series(r, z, ln_z)
        } else if z >= self.z_big {
            1.0
        } else {
            let tab = &self.table[r];
            let q = (ln_z - P_TABLE_X0) / self.step + P_TABLE_PAD as f64;
            // Stencil b − 2 … b + 3 around q ∈ [b, b + 1), inside the table (the pads).
            let b = (q.floor().max(2.0) as usize).min(tab.len() - 4);
            let l = lagrange6(q - b as f64);
            let v: f64 = (0..6).map(|i| l[i] * tab[b + i - 2]).sum();
            v.clamp(0.0, 1.0)
        }
    }

    /// P(m + r/2, z) for z < 1e-8: z^s e^{−z}/Γ(s + 1)·(1 + z/(s + 1)), s = m + r/2 (the
    /// leading two terms of the series; relative error < z² ≤ 1e-16, evaluated in logs so
    /// that nothing underflows before the exponential).
    fn series(&self, r: usize, z: f64, ln_z: f64) -> f64 {
        let s = self.s(r);
        (s * ln_z - self.ln_gamma_next[r] - z).exp() * (1.0 + z / (s + 1.0))
    }

    /// The shape s = m + r/2 of order r's partial moment.
    fn s(&self, r: usize) -> f64 {
        self.m + 0.5 * r as f64
    }

    /// P(m + r/2, z) as [`Law::p`] but by [`gamma_p`] itself between 1e-8 and `z_big`.
    #[cfg(test)]
    fn p_direct(&self, r: usize, z: f64, ln_z: f64) -> f64 {
        if z < 1e-8 {
            self.series(r, z, ln_z)
        } else if z >= self.z_big {
            1.0
        } else {
            gamma_p(self.m + 0.5 * r as f64, z)
        }
    }
}

/// Cumulative partial moments C_r(t) = E[T^r; T ≤ t] (r = 0, 1, 2) of a scale mixture
/// Σ w·Law(c·A) at the fine grid nodes (index 0: t = 0; i ≥ 1: t = t_lo·e^{(i−1)h}).
struct PartialMoments {
    c: [Vec<f64>; 3],
    total: f64,
}

impl PartialMoments {
    /// C_r at the fine nodes (step `h` in ln t from t_lo = e^{ln_t_lo}, `n` nodes with node
    /// 0 at t = 0). Component c·A has C_r(t) = w·c^r·E[A^r]·P(m + r/2, z), z = m t²/(Ω c²),
    /// so along the grid ln z = ln z₀ + 2(i − 1)h: below ln 1e-8 the series
    /// ([`Law::series`], advanced by products from node to node), up to ln z_big the table,
    /// 1 above.
    ///
    /// Method and accuracy: when the table step δ divides 2h (every h the route uses: see
    /// [`P_TABLE_STEP`]), the table position of node i is that of the component's first
    /// table node plus (i − i₀)·2h/δ cells, the fraction is the same for all of them, and
    /// each node is six multiply-adds per order from consecutive table entries with the
    /// Lagrange weights of that one fraction: the same interpolant as [`Law::p`] (node
    /// positions differ from the per-node ln z by ≤ N·2h·1e-16 ≈ 2e-13 in ln z, a change of
    /// ≤ 1e-12 relative in t and far below the table's 6e-14 in P). Other h: [`Law::p`] per
    /// node. (`tests::partial_moments_match_gamma_p_per_node`: against gamma_p node by node.)
    fn new(law: &Law, scales: &[(f64, f64)], ln_t_lo: f64, h: f64, n: usize) -> Self {
        let mut c = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        // Per component, beyond z_big its full moments are added from that node on: a
        // difference array, prefix-summed at the end.
        let mut step = [vec![0.0; n + 1], vec![0.0; n + 1], vec![0.0; n + 1]];
        let ln_ratio = (law.m / law.omega).ln();
        let cells = 2.0 * h / law.step;
        let stride = cells.round();
        let uniform = (cells - stride).abs() <= 1e-9 * cells && stride >= 1.0;
        let stride = stride as usize;
        let len = law.table[0].len();
        let series_grow = [0, 1, 2].map(|r| (2.0 * h * law.s(r)).exp());
        let series_inv = [0, 1, 2].map(|r| 1.0 / (law.s(r) + 1.0));
        let z_grow = (2.0 * h).exp();
        let mut total = 0.0;
        for &(sc, w) in scales {
            if w <= 0.0 {
                continue;
            }
            total += w;
            let k = [0, 1, 2].map(|r| w * sc.powi(r as i32) * law.moments[r]);
            let ln_z0 = ln_ratio - 2.0 * sc.ln() + 2.0 * ln_t_lo;
            let ln_z_at = |i: usize| ln_z0 + 2.0 * (i - 1) as f64 * h;
            let mut i = 1;
            if uniform {
                // The series below the table (z < 1e-8), P = E_r·e^{−z}·(1 + z/(s_r + 1)) with
                // E_r = z^{s_r}/Γ(s_r + 1): along the nodes z and E_r are geometric (factors
                // e^{2h}, e^{2h·s_r}), so they are advanced by products and recomputed
                // exactly every SERIES_RESTART nodes (drift ≤ 32 roundings ≈ 7e-15 relative),
                // and at every node while some E_r is below the normal range: a subnormal (or
                // underflowed) start carries too few digits into the products (factor
                // e^{2h·s_r} a node, e^{8} at h = 0.04, m = 100), which gave values near
                // 1e-290 with ~1e-11 relative error. e^{−z} = 1 − z + z²/2 within z³/6 < 2e-25
                // (relative).
                let mut left = 0;
                let (mut z, mut e) = (0.0, [0.0; 3]);
                while i < n && ln_z_at(i) < P_TABLE_X0 {
                    if left == 0 || e.iter().any(|&x| x < f64::MIN_POSITIVE) {
                        let ln_z = ln_z_at(i);
                        z = ln_z.exp();
                        e = [0, 1, 2].map(|r| (law.s(r) * ln_z - law.ln_gamma_next[r]).exp());
                        left = SERIES_RESTART;
                    }
                    let damp = 1.0 - z + 0.5 * z * z;
                    for r in 0..3 {
                        c[r][i] += k[r] * e[r] * damp * (1.0 + z * series_inv[r]);
                        e[r] *= series_grow[r];
                    }
                    z *= z_grow;
                    left -= 1;
                    i += 1;
                }
                // The table, one stencil fraction for the component.
                if i < n && ln_z_at(i) < law.ln_z_big {
                    let q = (ln_z_at(i) - P_TABLE_X0) / law.step + P_TABLE_PAD as f64;
                    let b0 = q.floor();
                    let l = lagrange6(q - b0);
                    let mut b = b0 as usize;
                    while i < n && ln_z_at(i) < law.ln_z_big {
                        // Stencil b − 2 … b + 3 (q ≥ PAD, so b ≥ 2; b ≤ len − 4 as in Law::p).
                        let bb = b.clamp(2, len - 4);
                        for r in 0..3 {
                            let tab = &law.table[r][bb - 2..bb + 4];
                            let v = l[0] * tab[0]
                                + l[1] * tab[1]
                                + l[2] * tab[2]
                                + l[3] * tab[3]
                                + l[4] * tab[4]
                                + l[5] * tab[5];
                            c[r][i] += k[r] * v.clamp(0.0, 1.0);
                        }
                        b += stride;
                        i += 1;
                    }
                }
            } else {
                while i < n && ln_z_at(i) < law.ln_z_big {
                    let ln_z = ln_z_at(i);
                    let z = ln_z.exp();
                    for r in 0..3 {
                        c[r][i] += k[r] * law.p(r, z, ln_z);
                    }
                    i += 1;
                }
            }
            if i < n {
                for r in 0..3 {
                    step[r][i] += k[r];
                }
            }
        }
        for r in 0..3 {
            let mut run = 0.0;
            for i in 0..n {
                run += step[r][i];
                c[r][i] += run;
            }
        }
        Self { c, total }
    }

    /// The Stieltjes weights of this mixture on `grid` (every `stride`-th fine node) and the
    /// mass above the grid's last node: see the module documentation (three-moment weights
    /// on double cells, two moments on [0, t₁]).
    fn weights(&self, grid: &Grid, stride: usize) -> Weights {
        let n = grid.n;
        let fine = |j: usize| if j == 0 { 0 } else { 1 + (j - 1) * stride };
        let at = |r: usize, j: usize| self.c[r][fine(j)];
        let mut w = vec![0.0; n];
        let t1 = grid.t(1);
        let (m0, m1) = (at(0, 1), at(1, 1));
        w[1] += m1 / t1;
        w[0] += m0 - m1 / t1;
        // Nodes of a double cell in units of its left end: 1, e^h, e^{2h}.
        let (s0, s1, s2) = (1.0, grid.h.exp(), (2.0 * grid.h).exp());
        let (d0, d1, d2) = (
            (s0 - s1) * (s0 - s2),
            (s1 - s0) * (s1 - s2),
            (s2 - s0) * (s2 - s1),
        );
        let mut l = 1;
        while l + 2 < n {
            let a = grid.t(l);
            let mu0 = at(0, l + 2) - at(0, l);
            let mu1 = (at(1, l + 2) - at(1, l)) / a;
            let mu2 = (at(2, l + 2) - at(2, l)) / (a * a);
            w[l] += (mu2 - (s1 + s2) * mu1 + s1 * s2 * mu0) / d0;
            w[l + 1] += (mu2 - (s0 + s2) * mu1 + s0 * s2 * mu0) / d1;
            w[l + 2] += (mu2 - (s0 + s1) * mu1 + s0 * s1 * mu0) / d2;
            l += 2;
        }
        let top = (self.total - at(0, n - 1)).max(0.0);
        let lo = w.iter().position(|&x| x != 0.0).unwrap_or(n);
        let hi = w.iter().rposition(|&x| x != 0.0).map_or(0, |i| i + 1);
        Weights { w, top, lo, hi }
    }
}

/// Stieltjes weights of a mixture on a grid's nodes (`w`, non-zero only in lo..hi) and its
/// mass above the last node (`top`, where every φ_j is 1).
struct Weights {
    w: Vec<f64>,
    top: f64,
    lo: usize,
    hi: usize,
}

impl Weights {
    /// E φ(X), X this mixture, φ given at the grid's nodes.
    fn mean_of(&self, phi: &[f64]) -> f64 {
        self.top + (self.lo..self.hi).map(|j| self.w[j] * phi[j]).sum::<f64>()
    }
}

/// The grid in ln t (node 0: t = 0; node i ≥ 1: t_lo·e^{(i−1)h}) with the interpolation
/// pattern of t_i + t_j: for d = |i − j|, ln(t_i + t_j) = ln t_max(i,j) + ln(1 + e^{−dh}),
/// i.e. node max(i, j) + `base[d]` + a fraction with Lagrange weights `lag[d]`.
struct Grid {
    ln_t_lo: f64,
    h: f64,
    n: usize,
    base: Vec<usize>,
    lag: Vec<[f64; 4]>,
}

/// 6-point Lagrange weights at fraction x ∈ [0, 1) for the nodes −2, −1, 0, 1, 2, 3.
fn lagrange6(x: f64) -> [f64; 6] {
    let d = [x + 2.0, x + 1.0, x, x - 1.0, x - 2.0, x - 3.0];
    // Denominators Π_{j≠i}(i − j) for i = −2..=3.
    const DEN: [f64; 6] = [-120.0, 24.0, -12.0, 12.0, -24.0, 120.0];
    std::array::from_fn(|i| {
        let mut prod = 1.0;
        for (j, &dj) in d.iter().enumerate() {
            if j != i {
                prod *= dj;
            }
        }
        prod / DEN[i]
    })
}

/// 4-point Lagrange weights at fraction x ∈ [0, 1) for the nodes −1, 0, 1, 2.
fn lagrange4(x: f64) -> [f64; 4] {
    [
        -x * (x - 1.0) * (x - 2.0) / 6.0,
        (x + 1.0) * (x - 1.0) * (x - 2.0) / 2.0,
        -(x + 1.0) * x * (x - 2.0) / 2.0,
        (x + 1.0) * x * (x - 1.0) / 6.0,
    ]
}

impl Grid {
    fn new(ln_t_lo: f64, h: f64, n: usize) -> Self {
        let (mut base, mut lag) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for d in 0..n {
            let off = (-(d as f64) * h).exp().ln_1p() / h;
            let b = off.floor();
            base.push(b as usize);
            lag.push(lagrange4(off - b));
        }
        Self {
            ln_t_lo,
            h,
            n,
            base,
            lag,
        }
    }

    /// t at node i ≥ 1 (m^{…}, the amplitude's unit).
    fn t(&self, i: usize) -> f64 {
        (self.ln_t_lo + (i - 1) as f64 * self.h).exp()
    }

    /// φ₀(t_i) = F_I(t_i²/γ) at every node (F_I at t = 0: the table's lowest value).
    fn phi0(&self, fi: &FiTable, stride: usize, g: f64) -> Vec<f64> {
        let ln_g = g.ln();
        (0..self.n)
            .map(|i| {
                if i == 0 {
                    fi.bottom()
                } else {
                    fi.eval(
                        2.0 * (self.ln_t_lo + (i - 1) as f64 * self.h) - ln_g,
                        stride,
                    )
                }
            })
            .collect()
    }

    /// φ on log-nodes −1 … n + 2 (index + 1): below node 1 linear in t towards φ(0), above
    /// the last node 1.
    fn extend(&self, phi: &[f64]) -> Vec<f64> {
        let n = self.n;
        let mut ext = vec![1.0; n + 4];
        for (k, slot) in ext.iter_mut().enumerate().take(2) {
            // log-node k − 1 ∈ {−1, 0}: t = t₁·e^{(k−2)h}.
            let r = ((k as f64 - 2.0) * self.h).exp();
            *slot = phi[0] + (phi[1] - phi[0]) * r;
        }
        ext[2..=n].copy_from_slice(&phi[1..n]);
        ext
    }

    /// φ(t_i + t_j) for i, j ≥ 1 from the extended values (the direct [`Grid::apply`]'s;
    /// [`Grid::prepare`] gathers the same coefficients into its banded matrix).
    #[cfg(test)]
    fn shifted(&self, ext: &[f64], i: usize, j: usize) -> f64 {
        let (hi, d) = if i >= j { (i, i - j) } else { (j, j - i) };
        let b = hi + self.base[d];
        if b >= self.n - 1 {
            return 1.0;
        }
        let l = &self.lag[d];
        // ext index of log-node b − 1 is b.
        l[0] * ext[b] + l[1] * ext[b + 1] + l[2] * ext[b + 2] + l[3] * ext[b + 3]
    }

    /// (Kφ)(t_i) = E φ(t_i + Y) at every node, Y the mixture of `wt`: the direct O(N²) sum,
    /// the tests' reference for [`Grid::apply_fast`].
    #[cfg(test)]
    fn apply(&self, phi: &[f64], wt: &Weights) -> Vec<f64> {
        let ext = self.extend(phi);
        (0..self.n)
            .map(|i| {
                let mut acc = wt.top;
                for j in wt.lo..wt.hi {
                    let v = if j == 0 {
                        phi[i]
                    } else if i == 0 {
                        phi[j]
                    } else {
                        self.shifted(&ext, i, j)
                    };
                    acc += wt.w[j] * v;
                }
                acc
            })
            .collect()
    }
}

impl Grid {
    /// The inner mixture's shift operator split at the distance `d0` beyond which the
    /// interpolation pattern of t_i + t_j is node max(i, j) itself (`base[d]` = 0: ln(1 +
    /// e^{−dh}) < h, d ≳ ln(1/h)/h): for those pairs φ(t_i + t_j) = Σ_r lag_r[d]·ext[max + r]
    /// (r = 0..3), so over j < i − d0 the sum is Σ_r ext[i + r]·(w ∗ lag_r)(i) — convolutions
    /// that do not depend on φ, done once here — and over j > i + d0 it is a correlation of
    /// (w_j·ext[j + r]) with lag_r, done by FFT in [`Grid::apply_fast`].
    ///
    /// Everything else of row i ≥ 1 reads ext at i + e for a few e ≥ 0 only, with
    /// coefficients that do not depend on φ either: the band |i − j| < d0 (j ≤ i: ext index
    /// i + base[i − j] + r; j > i: j + base[j − i] + r, both ≥ i), node 0 (φ(t_i + 0) =
    /// ext[i + 1]) and the far pairs below (ext[i + r]). So they are gathered here once into
    /// a banded matrix B[i][e], e < `width`, and a constant per row (the mass above the grid,
    /// the pairs whose stencil lies beyond the last node — value 1 — and the far node N − 1):
    /// each application is then one contiguous dot product per row instead of d0 4-point
    /// interpolations. Building B costs about one old application; it is shared by every
    /// threshold and every one of the k − 1 applications (memory N·width doubles, width ≈
    /// d0 + 4 rounded up to 8: ≤ 8 193 × 472 ≈ 31 MB at h = 0.01).
    fn prepare<'a>(&self, wt: &'a Weights) -> Shift<'a> {
        let n = self.n;
        let d0 = self.base.iter().position(|&b| b == 0).unwrap_or(n).max(1);
        let len = (2 * n).next_power_of_two();
        let (fwd, inv) = crate::toolkit::fft::plans(len);
        let jlo = wt.lo.max(1);
        // w′: the weights of the nodes j ≥ 1 (node 0, t = 0, is φ itself).
        let mut wp = vec![Complex64::new(0.0, 0.0); len];
        for j in jlo..wt.hi {
            wp[j] = Complex64::new(wt.w[j], 0.0);
        }
        fwd.process(&mut wp);
        let norm = 1.0 / len as f64;
        let mut below = Vec::with_capacity(4);
        let mut k_hat = Vec::with_capacity(4);
        for r in 0..4 {
            let mut k = vec![Complex64::new(0.0, 0.0); len];
            for (d, slot) in k.iter_mut().enumerate().take(n).skip(d0) {
                *slot = Complex64::new(self.lag[d][r], 0.0);
            }
            fwd.process(&mut k);
            let mut a: Vec<Complex64> = wp.iter().zip(&k).map(|(x, y)| x * y).collect();
            inv.process(&mut a);
            below.push(a[..n].iter().map(|z| z.re * norm).collect::<Vec<f64>>());
            k_hat.push(k);
        }
        // At i = n − 1 every far pair is beyond the grid (value 1): Σ_{1 ≤ j ≤ n−1−d0} w_j.
        let below_top: f64 = (jlo..wt.hi).filter(|&j| j + d0 < n).map(|j| wt.w[j]).sum();
        // The far node j = n − 1 above (value 1, not in the FFT's sequence).
        let last = if wt.hi == n && n > jlo {
            wt.w[n - 1]
        } else {
            0.0
        };
        // Largest ext offset read by a band pair: j ≤ i gives base[d] + 3, j > i gives
        // d + base[d] + 3 (d < d0); the far pairs below and node 0 read offsets ≤ 3.
        let reach = (0..d0.min(n)).map(|d| d + self.base[d]).max().unwrap_or(0);
        let width = (reach + 4).div_ceil(DOT_LANES) * DOT_LANES;
        let mut band = vec![0.0; n * width];
        let mut row_const = vec![0.0; n];
        for i in 1..n {
            let row = &mut band[i * width..(i + 1) * width];
            let mut c = wt.top;
            if wt.lo == 0 {
                row[1] += wt.w[0];
            }
            let (a, b) = ((i + 1).saturating_sub(d0).max(jlo), (i + d0).min(wt.hi));
            for j in a..b {
                let (hi, d) = if i >= j { (i, i - j) } else { (j, j - i) };
                let bj = hi + self.base[d];
                if bj >= n - 1 {
                    // The stencil lies beyond the last node: φ = 1 there (`Grid::shifted`).
                    c += wt.w[j];
                    continue;
                }
                // ext index of log-node bj − 1 is bj: offset bj − i from the row's start.
                let e = bj - i;
                for (slot, l) in row[e..e + 4].iter_mut().zip(&self.lag[d]) {
                    *slot += wt.w[j] * l;
                }
            }
            if i + 1 >= n {
                c += below_top;
            } else {
                for (r, slot) in row[..4].iter_mut().enumerate() {
                    *slot += below[r][i];
                }
            }
            if i + d0 < n {
                c += last;
            }
            row_const[i] = c;
        }
        // The far-above sequences are real, so taps r and r + 1 share one complex FFT
        // (u_r + i·u_{r+1}): with Z that spectrum, U_r K_r + U_{r+1} K_{r+1} = Z[f]·P[f] +
        // conj(Z[−f])·Q[f], P = (K_r − i K_{r+1})/2, Q = (K_r + i K_{r+1})/2 (K real-input
        // spectra: U_r = (Z + conj Z[−f])/2, U_{r+1} = (Z − conj Z[−f])/(2i)).
        let half_i = Complex64::new(0.0, 0.5);
        let k_pairs = [0, 2].map(|r| {
            let p = (0..len)
                .map(|f| 0.5 * k_hat[r][f] - half_i * k_hat[r + 1][f])
                .collect();
            let q = (0..len)
                .map(|f| 0.5 * k_hat[r][f] + half_i * k_hat[r + 1][f])
                .collect();
            (p, q)
        });
        Shift {
            wt,
            len,
            width,
            band,
            row_const,
            k_pairs,
            fwd,
            inv,
        }
    }

    /// (Kφ)(t_i) = E φ(t_i + Y) at every node, Y the mixture of `shift`: the same sum as the
    /// direct [`Grid::apply`] (row 0 directly, the near pairs as the banded matrix of
    /// [`Grid::prepare`], the far pairs above by FFT convolution), O(N·d0 + N log N) instead
    /// of O(N²); equal to rounding (FFT: ~1e-16 × log N of Σ|w|; measured ≤ 1e-14,
    /// `tests::fast_shift_operator_matches_the_direct_sum`).
    fn apply_fast(&self, phi: &[f64], shift: &Shift<'_>) -> Vec<f64> {
        let n = self.n;
        let wt = shift.wt;
        let mut ext = self.extend(phi);
        // Rows near the top read up to n − 1 + width − 1; those entries get coefficient 0
        // (or are log-nodes above the grid: 1), so pad with ones.
        ext.resize(n + shift.width, 1.0);
        let jlo = wt.lo.max(1);
        // The far pairs above: B(i) = Σ_r Σ_{j ≥ i + d0, j < n − 1} w_j·ext[j + r]·lag_r[j − i]
        // = Σ_r (ũ_r ∗ lag_r)(n − 1 − i) with ũ_r[p] = w_{n−1−p}·ext[n − 1 − p + r] (the
        // node n − 1 itself has value 1: in the row constant).
        // Two taps per complex FFT (see `Shift::k_pairs`).
        let len = shift.len;
        let mut acc = vec![Complex64::new(0.0, 0.0); len];
        let mut u = vec![Complex64::new(0.0, 0.0); len];
        for (pair, (kp, kq)) in shift.k_pairs.iter().enumerate() {
            let r = 2 * pair;
            u.fill(Complex64::new(0.0, 0.0));
            for j in jlo..wt.hi.min(n - 1) {
                u[n - 1 - j] = Complex64::new(wt.w[j] * ext[j + r], wt.w[j] * ext[j + r + 1]);
            }
            shift.fwd.process(&mut u);
            for f in 0..len {
                let mirror = u[(len - f) % len].conj();
                acc[f] += u[f] * kp[f] + mirror * kq[f];
            }
        }
        shift.inv.process(&mut acc);
        let norm = 1.0 / shift.len as f64;
        let w = shift.width;
        (0..n)
            .map(|i| {
                if i == 0 {
                    return wt.top + (wt.lo..wt.hi).map(|j| wt.w[j] * phi[j]).sum::<f64>();
                }
                let near = dot(&shift.band[i * w..(i + 1) * w], &ext[i..i + w]);
                shift.row_const[i] + near + acc[n - 1 - i].re * norm
            })
            .collect()
    }
}

/// Lanes of [`dot`]'s accumulator (and the granule of [`Shift::width`]).
const DOT_LANES: usize = 8;

/// Σ a_e·b_e over equal lengths that are multiples of [`DOT_LANES`]: eight independent
/// partial sums (so LLVM vectorises the loop without reassociating anything: the same bits
/// on every machine), folded pairwise.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; DOT_LANES];
    for (x, y) in a.chunks_exact(DOT_LANES).zip(b.chunks_exact(DOT_LANES)) {
        for k in 0..DOT_LANES {
            acc[k] += x[k] * y[k];
        }
    }
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]))
}

/// One mixture's shift operator on one grid, prepared for repeated application
/// ([`Grid::prepare`]).
struct Shift<'a> {
    wt: &'a Weights,
    /// FFT length (≥ 2N − 1: linear, not circular, convolutions).
    len: usize,
    /// Row length of `band`: a multiple of [`DOT_LANES`] ≥ the largest ext offset + 1.
    width: usize,
    /// Row-major N × `width`: row i's near part is Σ_e band[i][e]·ext[i + e] (the band, node
    /// 0 and the far pairs below; row 0 unused).
    band: Vec<f64>,
    /// Per row i ≥ 1 the φ-independent part: the mass above the grid, the pairs beyond the
    /// last node and the far node N − 1 (all value 1).
    row_const: Vec<f64>,
    /// For the tap pairs (0, 1) and (2, 3): (P, Q) = ((K_r − i K_{r+1})/2, (K_r + i
    /// K_{r+1})/2), K_r the spectrum of lag_r[d] for d ≥ d0 (0 below): the far pairs above
    /// of two taps from one complex FFT ([`Grid::apply_fast`]).
    k_pairs: [(Vec<Complex64>, Vec<Complex64>); 2],
    fwd: Arc<dyn Fft<f64>>,
    inv: Arc<dyn Fft<f64>>,
}

/// The rate's test function before scaling, G(a) = ∫_{a − ln x_max}^{∞} F_I(e^v)·σ(a − v) dv
/// (a = ln t², nats), divided by ln(1 + x_max), on the grid a_j = ln y_q + ln x_max − j·Δ
/// (Δ the F_I table's step at the grid's stride), j = 0..: the lower limit of a_j is the
/// table node v_j = ln y_q − j·Δ itself.
///
/// Method: Gregory's fourth-order end-corrected trapezoid rule (weights 3/8, 7/6, 23/24 at
/// both ends) over the table nodes from v_j up to v_{−P} = ln y_q + P·Δ, where F_I = 1
/// (within 2e-8) above y_q and P·Δ ≥ ln x_max + 40 makes σ(a − v_{−P}) ≤ e^{−40}; the part
/// beyond v_{−P} exactly, ∫ σ(a − v) dv = ln(1 + e^{a − v_{−P}}). Where the lower limit lies
/// below the table's bottom (F_I ≤ its bottom value there, ≤ [`CDF_FLOOR`] or P(I = 0)), that
/// part is bottom·[ln(1 + x_max) − ln(1 + e^{a − v_bottom})] exactly. O(Δ⁴) (the integrand
/// is smooth on [v_j, ∞): the kink of min(·, x_max) is the lower limit itself). The P nodes
/// above y_q (F_I = 1) are one window of a prefix sum of σ, so each a_j costs its table
/// nodes only (equal to the term-by-term sum to ≤ 3e-15,
/// `tests::rate_test_function_window_sums_match_the_direct_sum`).
struct GTable {
    a0: f64,
    da: f64,
    /// ψ_j = G(a_j)/ln(1 + x_max), j = 0.. (ψ_0 = 1).
    psi: Vec<f64>,
    /// F_I at t = 0 (the table's bottom value): ψ(0).
    bottom: f64,
}

impl GTable {
    fn new(fi: &FiTable, stride: usize, x_max: f64, ln_t_lo: f64) -> Self {
        Self::build(fi, stride, x_max, ln_t_lo, false)
    }

    /// [`GTable::new`]; with `direct` every sum term by term ([`gregory_sum_direct`]: the
    /// tests' reference for the window sums).
    fn build(fi: &FiTable, stride: usize, x_max: f64, ln_t_lo: f64, direct: bool) -> Self {
        let ds = fi.dy * stride as f64;
        let len = (fi.vals.len() - 1) / stride + 1;
        let ln_x = x_max.ln();
        let cap = x_max.ln_1p();
        let bottom = fi.bottom();
        let a0 = fi.ln_top + ln_x;
        // Down to 2 ln t_lo with room for the interpolation stencil.
        let big_j = (((a0 - 2.0 * ln_t_lo) / ds).ceil().max(0.0) as usize + 4).max(len + 4);
        let p = ((ln_x.max(0.0) + 40.0) / ds).ceil() as usize;
        // F at table index l (v_l = ln_top − l·Δ): 1 above the top, the bottom value below.
        let f_at = |l: isize| -> f64 {
            if l < 0 {
                1.0
            } else if (l as usize) < len {
                fi.vals[l as usize * stride]
            } else {
                bottom
            }
        };
        // σ(a_j − v_l) = σ(ln x_max − q·Δ), q = j − l ∈ [0, big_j + p].
        let sig: Vec<f64> = (0..=big_j + p)
            .map(|q| {
                let x = ln_x - q as f64 * ds;
                1.0 / (1.0 + (-x).exp())
            })
            .collect();
        // Prefix sums of σ: the nodes l < 0 (F = 1) contribute the window Σ_{q=j+1}^{j+P} σ_q
        // (rounding ≤ 2 ulp of the prefix, ≤ (P + big_j)·1: the order of the direct sum's own).
        let mut prefix = Vec::with_capacity(sig.len() + 1);
        prefix.push(0.0);
        for (q, &x) in sig.iter().enumerate() {
            prefix.push(prefix[q] + x);
        }
        let mut psi = Vec::with_capacity(big_j + 1);
        for j in 0..=big_j {
            // Lower node: the table node v_j, or the bottom node when v_j is below it.
            let l0 = j.min(len - 1);
            let sum = if l0 < 3 || direct {
                // The ends' corrections would overlap the window: the direct sum.
                gregory_sum_direct(&f_at, &sig, j, l0, p)
            } else {
                // Nodes l = −P..−1: F = 1, the window, with the lower end's Gregory weights
                // at l = −P, −P + 1, −P + 2 (q = j + P, j + P − 1, j + P − 2).
                let mut s = prefix[j + p + 1] - prefix[j + 1];
                for (e, g) in GREGORY_END.iter().enumerate() {
                    s += (g - 1.0) * sig[j + p - e];
                }
                // Nodes l = 0..=l0, the upper end's weights at l0, l0 − 1, l0 − 2.
                let mut t = 0.0;
                for l in 0..=l0 {
                    t += fi.vals[l * stride] * sig[j - l];
                }
                for (e, g) in GREGORY_END.iter().enumerate() {
                    t += (g - 1.0) * fi.vals[(l0 - e) * stride] * sig[j - l0 + e];
                }
                s + t
            };
            let a = a0 - j as f64 * ds;
            let v_top = fi.ln_top + p as f64 * ds;
            let mut g = sum * ds + (a - v_top).exp().ln_1p();
            if j > l0 {
                let v_bottom = fi.ln_top - l0 as f64 * ds;
                g += bottom * (cap - (a - v_bottom).exp().ln_1p());
            }
            psi.push((g / cap).clamp(0.0, 1.0));
        }
        psi[0] = 1.0;
        Self {
            a0,
            da: ds,
            psi,
            bottom,
        }
    }

    /// ψ(a) by 4-point Lagrange in a (1 at and above a_0; the stencil clamped at the lower
    /// end, which lies below every grid node).
    fn eval(&self, a: f64) -> f64 {
        let p = (self.a0 - a) / self.da;
        if p <= 0.0 {
            return 1.0;
        }
        let last = self.psi.len() - 1;
        let b = (p.floor() as usize).min(last - 2);
        let l = lagrange4(p - b as f64);
        let at = |k: isize| {
            let idx = b as isize + k;
            if idx < 0 {
                1.0
            } else {
                self.psi[(idx as usize).min(last)]
            }
        };
        (l[0] * at(-1) + l[1] * at(0) + l[2] * at(1) + l[3] * at(2)).clamp(0.0, 1.0)
    }
}

/// Gregory's end weights of [`GTable`]'s rule (the first three nodes at either end; 1
/// inside).
const GREGORY_END: [f64; 3] = [3.0 / 8.0, 7.0 / 6.0, 23.0 / 24.0];

/// Σ_{l=−P}^{l0} g_l·F(l)·σ_{j−l} term by term ([`GTable::new`]'s sum where its window and
/// end corrections would overlap, j ≤ 2; the tests' reference for the rest).
fn gregory_sum_direct(
    f_at: &dyn Fn(isize) -> f64,
    sig: &[f64],
    j: usize,
    l0: usize,
    p: usize,
) -> f64 {
    let count = l0 + p + 1; // nodes l = −P..=l0
    let mut sum = 0.0;
    for (idx, l) in (-(p as isize)..=l0 as isize).enumerate() {
        let e = idx.min(count - 1 - idx);
        let g = GREGORY_END.get(e).copied().unwrap_or(1.0);
        let q = (j as isize - l) as usize;
        sum += g * f_at(l) * sig[q];
    }
    sum
}

impl Grid {
    /// The rate's φ₀(t_i) = G(ln t_i²)/ln(1 + x_max) at every node (t = 0: F_I(0)).
    fn phi0_rate(&self, gt: &GTable) -> Vec<f64> {
        (0..self.n)
            .map(|i| {
                if i == 0 {
                    gt.bottom
                } else {
                    gt.eval(2.0 * (self.ln_t_lo + (i - 1) as f64 * self.h))
                }
            })
            .collect()
    }
}

/// F_I(y | u_k) on the grid ln y_j = ln y_q − j·Δy (value 1 at and above y_q; the inversion
/// below, down to the first two values below [`CDF_FLOOR`] or to ln y_min).
struct FiTable {
    ln_top: f64,
    dy: f64,
    vals: Vec<f64>,
}

impl FiTable {
    fn new(net: &Network, u: f64, y_q: f64, ln_y_min: f64, dy: f64) -> Result<Self> {
        let ln_top = y_q.ln();
        let count = (((ln_top - ln_y_min) / dy).ceil().max(1.0) as usize + 4).min(MAX_Y_POINTS);
        let y_bottom = (ln_top - count as f64 * dy).exp();
        let table = InterferenceTable::new(net, u, euler_max_abs_s(y_bottom))?;
        let mut vals = vec![1.0];
        let mut below = 0;
        for j in 1..=count {
            let y = (ln_top - j as f64 * dy).exp();
            // The one-pass Euler inversion (Ψ at every abscissa in one sweep of the table):
            // the same inversion as `euler_inversion` of e^{−Ψ(s)}/s with the per-s
            // `log_laplace_complex`, to ≤ 1e-10 (`exact::tests::batched_euler_cdf_matches_per_point_inversion`),
            // at a fraction of the cost for non-integer m (one complex log per node and k
            // either way, but no per-s cut searches and a vectorised integer-m path).
            let v = table.cdf(y)?.clamp(0.0, 1.0);
            vals.push(v);
            below = if v < CDF_FLOOR { below + 1 } else { 0 };
            if below >= 2 {
                break;
            }
        }
        // Make the length odd so that the coarse table (every other value) ends on a value.
        if vals.len() % 2 == 0 {
            let last = vals[vals.len() - 1];
            vals.push(last);
        }
        Ok(Self { ln_top, dy, vals })
    }

    /// The lowest tabulated value (F_I at y → 0: P(I = 0) or ≈ 0).
    fn bottom(&self) -> f64 {
        self.vals[self.vals.len() - 1]
    }

    /// F_I at e^{ln_y} from every `stride`-th value: 4-point Lagrange in ln y (stencil
    /// clamped at the ends), clamped to [0, 1]; 1 above the top, the bottom value below.
    fn eval(&self, ln_y: f64, stride: usize) -> f64 {
        let len = (self.vals.len() - 1) / stride + 1;
        let p = (self.ln_top - ln_y) / (self.dy * stride as f64);
        if p <= 0.0 {
            return 1.0;
        }
        if p >= (len - 1) as f64 {
            return self.bottom();
        }
        let b = p.floor() as usize;
        let l = lagrange4(p - b as f64);
        let at = |k: isize| {
            let idx = (b as isize + k).clamp(0, len as isize - 1) as usize;
            self.vals[idx * stride]
        };
        (l[0] * at(-1) + l[1] * at(0) + l[2] * at(1) + l[3] * at(2)).clamp(0.0, 1.0)
    }
}

#[cfg(test)]
mod tests;
