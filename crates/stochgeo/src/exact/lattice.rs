//! F_I(y | u_k) on the memoised log-y lattice of one u_k node (its attempts share the
//! inversions).

use super::model::{Conditional, Model};
use super::{CDF_FLOOR, Want};
use crate::Result;
use crate::toolkit::grids::{Y_GRID, Y_PER_UNIT, y_points_per_unit};
use crate::toolkit::psi::InterferenceTable;

/// F_I(y | ·) on the log-y grids of the attempts of one conditioning node of the exact route
/// ([`Model::node`]), memoised by grid index so that an attempt with a wider
/// (t_max doubled) or finer (T grid refined) T grid re-inverts no point an earlier attempt
/// already inverted.
///
/// The first attempt fixes the node's lattice: ln y = `origin` + j·`dy` for integer j, with
/// the first attempt's grid exactly as [`Model::on_grid`] sizes it (≥ [`Y_GRID`]
/// points, ≥ [`Y_PER_UNIT`] per unit of ln y; for the rate a step that divides ln x_max).
/// Later attempts keep the step and the origin and only extend the index range to cover their
/// own [y_lo, y_hi]: the step stays ≤ 1/[`Y_PER_UNIT`] (the interpolation error bound holds)
/// and for the rate it still divides ln x_max. The Laplace table is rebuilt only when a point
/// below the smallest y its s_max covers must be inverted (each value comes from a table valid
/// at its y; tables for different s_max differ only by the cut of their two-term expansion,
/// ≤ 1e-12 of Ψ; a link model's per-state tables are valid for every s). Deterministic: the
/// sequence of attempts of a node does not depend on the thread count.
///
/// With noise the coverage reads F_I at y = t²/γ − σ², which reaches y → 0 at t → √(γσ²):
/// the lattice then reaches down to [`NOISE_FLOOR_RATIO`]·σ² (below it F_I is held at its
/// lowest value; `sums::NoisySum` bounds what that costs), and a value counts as "below the
/// floor" when it is within [`CDF_FLOOR`] of the void probability P(I = 0) (F_I ≥ P(I = 0)
/// on y > 0, so the values below two such points are that within the floor).
pub(super) struct InterferenceGrid {
    /// (origin, dy, shift) of the lattice in ln y (y in W), set by the first attempt; `shift`
    /// = ln x_max / dy for the rate, 0 for the coverage.
    pub(super) lattice: Option<(f64, f64, usize)>,
    /// The paper channel's Laplace table and the smallest y (W) it may be inverted at.
    pub(super) table: Option<(f64, InterferenceTable)>,
    /// F_I at lattice index j (clamped to [0, 1]), as inverted.
    pub(super) memo: std::collections::BTreeMap<i64, f64>,
    /// Points per unit of ln y of the lattice ([`y_per_unit`]), set with it.
    pub(super) per_unit: f64,
}

/// The smallest y of a noisy coverage's F_I lattice, as a fraction of σ²: at 1e-9 the T mass
/// whose F_I(t²/γ − σ²) is read below the lattice lies within t ∈ (t*, t*·(1 + 5e-10)],
/// t* = √(γσ²) (`sums::NoisySum`).
pub(super) const NOISE_FLOOR_RATIO: f64 = 1e-9;

/// The F_I samples of one attempt: cdf[i] = F_I(e^{y_lo + i·dy}), i < cdf.len().
pub(super) struct InterferenceSamples {
    /// ln of the grid's lowest y (y in W).
    pub(super) y_lo: f64,
    /// The grid step in ln y.
    pub(super) dy: f64,
    /// For the rate: ln x_max / dy (an integer); 0 for the coverage.
    pub(super) shift: usize,
    /// F_I at the grid points (dimensionless, in [0, 1]).
    pub(super) cdf: Vec<f64>,
}

impl InterferenceGrid {
    /// An empty grid: nothing is inverted yet.
    pub(super) fn new() -> Self {
        Self {
            lattice: None,
            table: None,
            memo: std::collections::BTreeMap::new(),
            per_unit: Y_PER_UNIT,
        }
    }

    /// F_I on a grid covering [y_lo, y_hi] (ln y, y in W) for `want`, with the rules of
    /// [`Network::exact_coverage_curve`]: 1 at and above y_q (1 − F_I ≤ 2e-8 there), P(I = 0)
    /// (0 for the SIR) below the first two consecutive points (going down) with
    /// F_I − P(I = 0) < [`CDF_FLOOR`], inverted in between.
    pub(super) fn samples(
        &mut self,
        (model, cond): (&Model<'_>, &Conditional),
        want: Want<'_>,
        (y_lo, y_hi): (f64, f64),
        y_q: f64,
    ) -> Result<InterferenceSamples> {
        let first = self.lattice.is_none();
        if first {
            let (mean, var) = model.interference_moments(&cond.interference)?;
            self.per_unit = y_points_per_unit(mean, var);
        }
        // With noise the floor test is against P(I = 0) (0 for the SIR: the same test).
        let void = if model.sigma2 > 0.0 {
            model.void_probability(&cond.interference)
        } else {
            0.0
        };
        let per_unit = self.per_unit;
        let (origin, dy, shift) = *self.lattice.get_or_insert_with(|| match want {
            // At least Y_GRID points, and ≥ `per_unit` per unit of ln y; for the rate, a step
            // that divides ln x_max exactly (the lower limit of its logistic convolution is
            // then a grid point).
            Want::Coverage(_) => {
                let ny = ((y_hi - y_lo) * per_unit).ceil().max(Y_GRID as f64) as usize;
                (y_lo, (y_hi - y_lo) / (ny - 1) as f64, 0)
            }
            Want::Rate { x_max } => {
                let shift = (x_max.ln() * per_unit).ceil().max(1.0) as usize;
                (y_lo, x_max.ln() / shift as f64, shift)
            }
        });
        // The lattice indices of this attempt: from the point at or below y_lo to the first
        // at or above y_hi (the first attempt: 0..ny, its own grid). The bounds are finite
        // (t_lo ≥ dt > 0, γ in [1e-5, 1e6]): the counts are bounded by the range over dy.
        let j_lo = ((y_lo - origin) / dy).floor() as i64;
        let y_lo = origin + j_lo as f64 * dy;
        let ny = match want {
            // The first attempt's own grid, exactly as sized above (the quotient below could
            // round to one point more).
            Want::Coverage(_) if first => {
                ((y_hi - y_lo) * per_unit).ceil().max(Y_GRID as f64) as usize
            }
            _ => ((y_hi - y_lo) / dy).ceil().max(1.0) as usize + 1,
        };
        let top = if y_q.is_finite() {
            (((y_q.ln() - y_lo) / dy).ceil().max(0.0) as usize).min(ny)
        } else {
            ny
        };
        let mut cdf = vec![1.0; ny];
        let mut below = 0;
        for i in (0..top).rev() {
            if below >= 2 {
                cdf[i] = void;
                continue;
            }
            let j = j_lo + i as i64;
            let v = match self.memo.get(&j) {
                Some(&v) => v,
                None => {
                    let y = (origin + j as f64 * dy).exp();
                    let v = model
                        .cdf(&cond.interference, &mut self.table, y, y_lo.exp())?
                        .clamp(0.0, 1.0);
                    self.memo.insert(j, v);
                    v
                }
            };
            cdf[i] = v;
            below = if v - void < CDF_FLOOR { below + 1 } else { 0 };
        }
        Ok(InterferenceSamples {
            y_lo,
            dy,
            shift,
            cdf,
        })
    }
}
