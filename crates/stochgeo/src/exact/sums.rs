//! The per-node sums over T's grid: P(SIR > γ | u_k) with its truncation bracket, the rate's
//! body and the logistic convolution of F_I, and the Markov/Cantelli tail bound of T.

use super::UPPER_POINT_TAIL;
use super::density::GridTables;
use crate::toolkit::interp::Hermite;

/// An upper bound on P(T > t) for a law on [0, ∞) with mean μ and variance σ² (`moments`):
/// min(1, μ/t) (Markov) and, for t > μ, σ²/(σ² + (t − μ)²) (Cantelli). A mean that is not
/// finite (or t ≤ 0) gives the trivial bound 1; a variance that is not, Markov's alone.
pub(super) fn signal_tail_bound((mean, var): (f64, f64), t: f64) -> f64 {
    if !(mean.is_finite() && mean >= 0.0 && t > 0.0) {
        return 1.0;
    }
    let mut bound = (mean / t).min(1.0);
    if t > mean && var.is_finite() {
        let (v, a) = (var.max(0.0), t - mean);
        bound = bound.min(v / (v + a * a));
    }
    bound
}

/// ln t_j² = 2(ln j + ln dt) on the T grid t_j = j·dt (−∞ at j = 0), from the shared ln j
/// table (a logarithm per grid point was ~1.5 % of the route; this differs from
/// 2·ln(j·dt) by rounding, ~1e-16 relative).
pub(super) fn ln_t_squared(tabs: &GridTables, dt: f64) -> Vec<f64> {
    let ln_dt = dt.ln();
    tabs.ln_j
        .iter()
        .enumerate()
        .map(|(j, &l)| {
            if j == 0 {
                f64::NEG_INFINITY
            } else {
                2.0 * (l + ln_dt)
            }
        })
        .collect()
}

/// The T-grid points j_lo..j_hi that the per-node sums run over: trapezoid weight × density
/// w_j = tw_j·f_T(t_j), their prefix sums, and a_j = ln t_j² (increasing in j).
pub(super) struct TBody<'a> {
    pub(super) w: Vec<f64>,
    pub(super) cum: Vec<f64>,
    ln_t2: &'a [f64],
}

impl<'a> TBody<'a> {
    pub(super) fn new(
        tw: &[f64],
        f_t: &[f64],
        ln_t2: &'a [f64],
        range: std::ops::Range<usize>,
    ) -> Self {
        let w: Vec<f64> = range.clone().map(|j| tw[j] * f_t[j]).collect();
        let mut cum = Vec::with_capacity(w.len() + 1);
        let mut acc = 0.0;
        cum.push(acc);
        for &x in &w {
            acc += x;
            cum.push(acc);
        }
        Self {
            w,
            cum,
            ln_t2: &ln_t2[range],
        }
    }
}

/// P(SIR > g | u_k) and the half-width of its truncation bracket: Σ_j w_j·F_I(t_j²/g) over
/// the grid (F_I interpolated in ln y, clamped to [0, 1]; where the interpolant is exactly 0
/// below the floor points or exactly 1 from y_q up, by prefix sums of w: see
/// [`Hermite::weighted_sum`]) plus the T mass beyond t_max, `lost`, at the midpoint of its
/// bracket [lost·F_I(t_max²/g), lost]. At and above y_q (`y_q`, W) the bracket's lower end is
/// at least 1 − [`UPPER_POINT_TAIL`]: F_I is nondecreasing and F_I(y_q) passed that test
/// ([`Network::interference_upper_point`]), while the interpolant there mixes the table's 1
/// above y_q with inverted values just below it, whose oscillation about 1 (~3e-5) once made
/// a grid at t_max = √(γ_max·y_q) refuse a half-width of ½·0.29·3e-5 that is in truth
/// ≤ ½·0.29·2e-8 (α = 2.59, m = 39.92, k = 16: the typed error of that network).
pub(super) fn cover_given_uk(
    cdf_at: &Hermite,
    body: &TBody<'_>,
    g: f64,
    (t_max, y_q): (f64, f64),
    lost: f64,
) -> (f64, f64) {
    let y_end = t_max * t_max / g;
    let mut f_end = cdf_at.eval(y_end.ln()).clamp(0.0, 1.0);
    // y_end = y_q up to the rounding of t_max = √(γ_max·y_q).
    if y_end >= y_q * (1.0 - 1e-12) {
        f_end = f_end.max(1.0 - UPPER_POINT_TAIL);
    }
    let ln_g = g.ln();
    let sum = cdf_at.weighted_sum(|j| body.ln_t2[j] - ln_g, &body.w, &body.cum, (0.0, 1.0));
    (sum + 0.5 * lost * (1.0 + f_end), 0.5 * lost * (1.0 - f_end))
}

/// The rate's body given u_k: Σ_j w_j·max(G(ln t_j²), 0) over the grid points with t_j > 0
/// (G the logistic convolution of F_I, interpolated).
pub(super) fn rate_body(g_at: &Hermite, body: &TBody<'_>) -> f64 {
    // j = 0 (t = 0, ln t² = −∞) contributes nothing: the sum starts after it.
    let skip = usize::from(body.ln_t2.first().is_some_and(|&a| a == f64::NEG_INFINITY));
    (skip..body.w.len())
        .map(|j| body.w[j] * g_at.eval(body.ln_t2[j]).max(0.0))
        .sum()
}

/// G_i = ∫_{v_i − shift·dy}^{∞} F(e^v) σ(v_i − v) dv for i ≥ `shift` (returned from i = shift
/// on), σ(x) = 1/(1 + e^{−x}), from the samples F(e^{v_l}) = `cdf[l]` on the uniform grid v_l:
/// the trapezoid rule on the grid, plus the part beyond the last point, where F ∈ [F_last, 1]
/// and ∫_{v_last}^{∞} σ(v_i − v) dv = ln(1 + e^{v_i − v_last}) exactly (midpoint of the
/// bracket). O(ny²) with the kernel tabulated once per offset.
pub(super) fn logistic_convolution(cdf: &[f64], dy: f64, shift: usize) -> Vec<f64> {
    let ny = cdf.len();
    let last = ny - 1;
    // σ(d·dy) for d = −last..=last at index d + last.
    let sig: Vec<f64> = (0..2 * ny - 1)
        .map(|i| {
            let x = (i as f64 - last as f64) * dy;
            1.0 / (1.0 + (-x).exp())
        })
        .collect();
    (shift.min(ny)..ny)
        .map(|i| {
            let lo = i - shift;
            let k = |l: usize| cdf[l] * sig[i + last - l];
            let mut sum: f64 = (lo..ny).map(k).sum();
            sum -= 0.5 * (k(lo) + k(last));
            let beyond = ((i as f64 - last as f64) * dy).exp().ln_1p();
            sum * dy + 0.5 * (1.0 + cdf[last]) * beyond
        })
        .collect()
}
