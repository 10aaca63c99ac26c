//! The per-node sums over T's grid: P(SIR > γ | u_k) with its truncation bracket, the rate's
//! body and the logistic convolution of F_I, and the Markov/Cantelli tail bound of T.

use super::UPPER_POINT_TAIL;
use super::density::GridTables;
use crate::toolkit::interp::{Hermite, partition};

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
    /// The grid index of the first point (t_j = (start + i)·dt for point i).
    start: usize,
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
            start: range.start,
            ln_t2: &ln_t2[range],
        }
    }

    /// The number of points.
    pub(super) fn len(&self) -> usize {
        self.w.len()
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

/// P(SINR > g | ·) and the half-width of its truncation bracket with noise σ² > 0:
/// E_T φ(T), φ(t) = F_I(t²/g − σ²) for t > t* = √(gσ²), 0 below, on the T grid t_j = j·dt.
///
/// Method. Where φ is smooth on the scale of a cell the grid's trapezoid weights w_j read
/// φ(t_j), as [`cover_given_uk`] does. Near t* it is not: φ jumps there from 0 to P(I = 0)
/// and then follows F_I at y = (t² − t*²)/g, whose logarithm changes by ≈ dt/(t − t*) over
/// a cell — far more than the F_I lattice's step in the first cells above t*. There each
/// node's weight stands for T's (trapezoid) density, linear between the nodes, so node j gets
/// the hat average φ̄_j = ∫ hat_j·φ dt / ∫ hat_j (hat_j the linear B-spline of node j, the
/// trapezoid rule's own reading of the grid: second order for every φ), from the cells'
/// moments ∫ φ dt and ∫ (t − t_c)·φ dt. Those are integrals in v = ln y (dt = g·e^v/(2t)·dv):
/// 4-point Gauss–Legendre on each cell of the F_I lattice (where its interpolant is a cubic)
/// and closed forms where the interpolant is constant (below and above the lattice). A node
/// whose hat spans at most one lattice step in ln y takes φ(t_j).
///
/// Below the lattice F_I is held at its lowest value; the third value returned bounds what
/// that costs, (lowest − P(I = 0)) × T's mass where it is read (the lattice reaches down to
/// [`super::lattice::NOISE_FLOOR_RATIO`]·σ², or to where F_I is P(I = 0) within its floor).
pub(super) struct NoisySum<'a> {
    pub(super) cdf_at: &'a Hermite,
    /// The F_I lattice: ln of its lowest y, its step in ln y, its number of points, its lowest
    /// and highest values.
    pub(super) lattice: (f64, f64, usize, f64, f64),
    pub(super) body: &'a TBody<'a>,
    /// T's grid step (m^{…}, T's unit) and number of points.
    pub(super) grid: (f64, usize),
    pub(super) sigma2: f64,
    /// P(I = 0).
    pub(super) void: f64,
}

impl NoisySum<'_> {
    /// (value, truncation half-width, bound of the error below the lattice) at threshold g.
    pub(super) fn cover(&self, g: f64, (t_max, y_q): (f64, f64), lost: f64) -> (f64, f64, f64) {
        let ((dt, n_grid), s2, body) = (self.grid, self.sigma2, self.body);
        let dy = self.lattice.1;
        let t_star = (g * s2).sqrt();
        let n = body.len();
        let t_of = |j: usize| j as f64 * dt;
        let y_of = |t: f64| t * t / g - s2;
        let node = |i: usize| body.start + i;
        // The first point above t*, and the first from which the hat lies above t* and spans
        // at most one lattice step in ln y (both monotone in i).
        let above = partition(n, |i| t_of(node(i)) <= t_star);
        let smooth = above
            + partition(n - above, |i| {
                let j = node(above + i);
                let (lo, hi) = (t_of(j.saturating_sub(1)), t_of(j + 1));
                !(lo > t_star && (y_of(hi) / y_of(lo)).ln() <= dy)
            });
        let mut sum = 0.0;
        let mut below = 0.0;
        let first = above.saturating_sub(1);
        if first < smooth {
            // Cell moments for the global cells c0..=c1 that the hats of points first..smooth
            // reach: from the left cell of the first to the right cell of the last.
            let c0 = node(first).saturating_sub(1);
            let c1 = (node(smooth - 1)).min(n_grid.saturating_sub(2));
            let cells: Vec<(f64, f64, f64)> = (c0..=c1)
                .map(|c| self.cell_moments(g, t_star, (t_of(c), t_of(c + 1))))
                .collect();
            let at = |c: usize| cells[c - c0];
            for i in first..smooth {
                let j = node(i);
                let (mut num, mut area, mut reach) = (0.0, 0.0, 0.0);
                if j > c0 {
                    let (_, m1, b) = at(j - 1);
                    num += m1;
                    area += 0.5 * dt * dt;
                    reach += b;
                }
                if j + 1 < n_grid && j <= c1 {
                    let (m0, m1, b) = at(j);
                    num += dt * m0 - m1;
                    area += 0.5 * dt * dt;
                    reach += b;
                }
                if area > 0.0 {
                    sum += body.w[i] * (num / area).clamp(0.0, 1.0);
                }
                // The share of the node's mass read below the lattice (hat ≤ 1 there).
                below += body.w[i] * (reach / dt).min(1.0);
            }
        }
        if smooth < n {
            sum += self.cdf_at.weighted_sum(
                |i| y_of(t_of(node(smooth + i))).ln(),
                &body.w[smooth..],
                &body.cum[smooth..],
                (0.0, 1.0),
            );
        }
        let y_end = y_of(t_max);
        let mut f_end = if y_end > 0.0 {
            self.cdf_at.eval(y_end.ln()).clamp(0.0, 1.0)
        } else {
            0.0
        };
        if y_end >= y_q * (1.0 - 1e-12) {
            f_end = f_end.max(1.0 - UPPER_POINT_TAIL);
        }
        let (lowest, void) = (self.lattice.3, self.void);
        (
            sum + 0.5 * lost * (1.0 + f_end),
            0.5 * lost * (1.0 - f_end),
            (lowest - void).max(0.0) * below,
        )
    }

    /// ∫ φ dt and ∫ (t − a)·φ dt over the cell [a, b] (φ = 0 up to t*), and the length of the
    /// part of the cell where F_I is read below the lattice.
    fn cell_moments(&self, g: f64, t_star: f64, (a, b): (f64, f64)) -> (f64, f64, f64) {
        let s2 = self.sigma2;
        let lo = a.max(t_star);
        if b <= lo {
            return (0.0, 0.0, 0.0);
        }
        let (y_lo_ln, dy, ny, lowest, highest) = self.lattice;
        let t_at = |v: f64| (g * (v.exp() + s2)).sqrt();
        let v_of = |t: f64| (t * t / g - s2).ln();
        let v_a = if lo <= t_star {
            f64::NEG_INFINITY
        } else {
            v_of(lo)
        };
        let v_b = v_of(b);
        let v_last = y_lo_ln + (ny - 1) as f64 * dy;
        let (mut m0, mut m1, mut reach) = (0.0, 0.0, 0.0);
        // Constant parts: ∫ c dt = c·(t₂ − t₁), ∫ (t − a)·c dt = c·((t₂ − a)² − (t₁ − a)²)/2.
        let mut constant = |c: f64, t1: f64, t2: f64| {
            m0 += c * (t2 - t1);
            m1 += c * ((t2 - a).powi(2) - (t1 - a).powi(2)) / 2.0;
        };
        if v_a < y_lo_ln {
            let t2 = if v_b <= y_lo_ln { b } else { t_at(y_lo_ln) };
            constant(lowest, lo, t2);
            reach += t2 - lo;
        }
        if v_b > v_last {
            let t1 = if v_a >= v_last { lo } else { t_at(v_last) };
            constant(highest, t1, b);
        }
        let (from, to) = (v_a.max(y_lo_ln), v_b.min(v_last));
        if to > from {
            let gl = crate::numerics::cached_gauss_legendre(4);
            let k0 = ((from - y_lo_ln) / dy).floor().max(0.0) as usize;
            let k1 = (((to - y_lo_ln) / dy).ceil().max(0.0) as usize).min(ny - 1);
            for k in k0..k1.max(k0 + 1) {
                let c = (y_lo_ln + k as f64 * dy).max(from);
                let d = (y_lo_ln + (k + 1) as f64 * dy).min(to);
                if d <= c {
                    continue;
                }
                for (v, wv) in gl.on(c, d) {
                    let t = t_at(v);
                    let f = self.cdf_at.eval(v).clamp(0.0, 1.0) * wv * g * v.exp() / (2.0 * t);
                    m0 += f;
                    m1 += f * (t - a);
                }
            }
        }
        (m0, m1, reach)
    }
}

/// The SINR rate's test function G(a) = E[ln(1 + min(e^a/(I + σ²), x_max))] (nats) at
/// a_i = `y_lo` + (`shift` + i)·`dy`, i = 0.., from F_I on its lattice (`cdf` at ln y =
/// `y_lo` + l·`dy`), for σ² > 0.
///
/// Method: by parts in y, G(a) = ∫_{y_c}^{∞} F_I(y)·K_a(y) dy with
/// K_a(y) = e^a/((y + σ²)(y + σ² + e^a)) and y_c = max(0, e^a/x_max − σ²) (where the cap
/// binds, ln(1 + min(·)) is constant); for σ² = 0 this is [`logistic_convolution`] (in
/// v = ln y, K_a·y = σ(a − v)). On the lattice: the trapezoid rule in v (F_I and y·K_a are
/// smooth there), a partial first cell from y_c; below the lattice F_I is its lowest value
/// and above it within [its highest value, 1] (midpoint), both with ∫ K_a dy in closed form,
/// ln(1 + e^a/(y₁ + σ²)) − ln(1 + e^a/(y₂ + σ²)).
pub(super) fn noisy_rate_kernel(
    cdf: &[f64],
    (y_lo, dy, shift): (f64, f64, usize),
    sigma2: f64,
    x_max: f64,
) -> Vec<f64> {
    let ny = cdf.len();
    let last = ny - 1;
    let ys: Vec<f64> = (0..ny).map(|l| (y_lo + l as f64 * dy).exp()).collect();
    // ∫_{y1}^{y2} K_a dy for E = e^a.
    let band = |e: f64, y1: f64, y2: f64| (e / (y1 + sigma2)).ln_1p() - (e / (y2 + sigma2)).ln_1p();
    (shift.min(ny)..ny)
        .map(|i| {
            let a = y_lo + i as f64 * dy;
            let e = a.exp();
            let y_c = (e / x_max - sigma2).max(0.0);
            let k = |l: usize| cdf[l] * e * ys[l] / ((ys[l] + sigma2) * (ys[l] + sigma2 + e));
            let mut g = 0.0;
            // Below the lattice: F = cdf[0].
            if y_c < ys[0] {
                g += cdf[0] * band(e, y_c, ys[0]);
            }
            // The lattice: from the first node at or above y_c (partial cell before it).
            let l0 = ys.partition_point(|&y| y < y_c);
            if l0 < ny {
                if l0 > 0 && y_c > 0.0 {
                    // The partial cell [ln y_c, v_{l0}]: trapezoid with F linear in v.
                    let (vc, v1) = (y_c.ln(), y_lo + l0 as f64 * dy);
                    let frac = (vc - (v1 - dy)) / dy;
                    let f_c = cdf[l0 - 1] + (cdf[l0] - cdf[l0 - 1]) * frac;
                    let k_c = f_c * e * y_c / ((y_c + sigma2) * (y_c + sigma2 + e));
                    g += 0.5 * (v1 - vc) * (k_c + k(l0));
                }
                let mut s: f64 = (l0..ny).map(k).sum();
                s -= 0.5 * (k(l0) + k(last));
                g += s * dy;
            }
            // Above the lattice: F within [cdf[last], 1].
            g += 0.5 * (1.0 + cdf[last]) * (e / (ys[last] + sigma2)).ln_1p();
            g
        })
        .collect()
}
