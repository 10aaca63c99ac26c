//! The tables the ln t grid's test functions read: F_I on a uniform grid in ln y and the
//! rate's logistic convolution G of it.

#[allow(clippy::wildcard_imports)]
use super::*;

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
pub(super) struct GTable {
    pub(super) a0: f64,
    pub(super) da: f64,
    /// ψ_j = G(a_j)/ln(1 + x_max), j = 0.. (ψ_0 = 1).
    pub(super) psi: Vec<f64>,
    /// F_I at t = 0 (the table's bottom value): ψ(0).
    pub(super) bottom: f64,
}

impl GTable {
    pub(super) fn new(fi: &FiTable, stride: usize, x_max: f64, ln_t_lo: f64) -> Self {
        Self::build(fi, stride, x_max, ln_t_lo, false)
    }

    /// [`GTable::new`]; with `direct` every sum term by term ([`gregory_sum_direct`]: the
    /// tests' reference for the window sums).
    pub(super) fn build(
        fi: &FiTable,
        stride: usize,
        x_max: f64,
        ln_t_lo: f64,
        direct: bool,
    ) -> Self {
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
    pub(super) fn eval(&self, a: f64) -> f64 {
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
pub(super) const GREGORY_END: [f64; 3] = [3.0 / 8.0, 7.0 / 6.0, 23.0 / 24.0];

/// Σ_{l=−P}^{l0} g_l·F(l)·σ_{j−l} term by term ([`GTable::new`]'s sum where its window and
/// end corrections would overlap, j ≤ 2; the tests' reference for the rest).
pub(super) fn gregory_sum_direct(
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

/// F_I(y | u_k) on the grid ln y_j = ln y_q − j·Δy (value 1 at and above y_q; the inversion
/// below, down to the first two values below [`CDF_FLOOR`] or to ln y_min).
pub(super) struct FiTable {
    pub(super) ln_top: f64,
    pub(super) dy: f64,
    pub(super) vals: Vec<f64>,
}

impl FiTable {
    pub(super) fn new(
        (model, cond): (&Model<'_>, &Conditional),
        y_q: f64,
        ln_y_min: f64,
        dy: f64,
    ) -> Result<Self> {
        let ln_top = y_q.ln();
        let count = (((ln_top - ln_y_min) / dy).ceil().max(1.0) as usize + 4).min(MAX_Y_POINTS);
        let y_bottom = (ln_top - count as f64 * dy).exp();
        // One table valid down to the bottom (the first inversion builds it).
        let mut table = None;
        let mut vals = vec![1.0];
        let mut below = 0;
        for j in 1..=count {
            let y = (ln_top - j as f64 * dy).exp();
            // The one-pass Euler inversion (Ψ at every abscissa in one sweep of the table):
            // the same inversion as `euler_inversion` of e^{−Ψ(s)}/s with the per-s
            // `log_laplace_complex`, to ≤ 1e-10 (`exact::tests::batched_euler_cdf_matches_per_point_inversion`),
            // at a fraction of the cost for non-integer m (one complex log per node and k
            // either way, but no per-s cut searches and a vectorised integer-m path).
            let v = model
                .cdf(&cond.interference, &mut table, y, y_bottom)?
                .clamp(0.0, 1.0);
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
    pub(super) fn bottom(&self) -> f64 {
        self.vals[self.vals.len() - 1]
    }

    /// F_I at e^{ln_y} from every `stride`-th value: 4-point Lagrange in ln y (stencil
    /// clamped at the ends), clamped to [0, 1]; 1 above the top, the bottom value below.
    pub(super) fn eval(&self, ln_y: f64, stride: usize) -> f64 {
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
