//! The grid constants that more than one route uses, each with the reason for its value, and
//! the rule that sizes the F_I lattice from the interference's spread.

/// The least number of points of an F_I grid in ln y: enough for the Hermite slopes'
/// fourth-order stencils and for a short y range at a single threshold.
pub(crate) const Y_GRID: usize = 96;

/// The least density of an F_I grid, points per unit of ln y. With the fourth-order Hermite
/// slopes the interpolation error falls as h⁴: against the direct double quadrature at k = 2
/// (`exact::logt::tests::uniform_route_matches_a_direct_double_quadrature_at_k2`) 6 points per
/// unit left 2.5e-6 (1.6e-5 with Catmull–Rom slopes), 8 leave < 1e-6, at ≈ 4/3 of the
/// inversions.
pub(crate) const Y_PER_UNIT: f64 = 8.0;

/// The F_I lattice's step in units of the interference's relative spread sd/mean
/// ([`y_points_per_unit`]): 0.75, so that laws with sd/mean ≥ 1/6 (every u_k node of the
/// paper's network below u_k ≈ 6) keep [`Y_PER_UNIT`].
pub(crate) const Y_STEP_PER_SPREAD: f64 = 0.75;

/// The most points per unit of ln y of an F_I lattice (sd/mean down to 0.0104 at the full
/// resolution; below it the step stays 1/128).
pub(crate) const MAX_Y_PER_UNIT: f64 = 128.0;

/// The points per unit of ln y of an F_I grid for an interference of mean `mean` (W) and
/// variance `var` (W²): [`Y_PER_UNIT`], or more where I is concentrated:
/// 1/([`Y_STEP_PER_SPREAD`]·sd/mean), up to [`MAX_Y_PER_UNIT`]; [`Y_PER_UNIT`] when the
/// moments are not positive and finite.
///
/// Why: F_I rises over ≈ 4·sd/mean in ln y, and the cubic Hermite interpolation's error grows
/// like (step/width)⁴. [`Y_PER_UNIT`] was set on the paper's F_I (sd/mean 0.3 at u_k = 1:
/// 6.9e-7 from a direct quadrature); at α = 2.59, m = 39.92, λ = 93.6 /km², k = 16 (sd/mean
/// 0.05…0.1) the 1/8 step moved P(SIR > 10 dB) by 8e-4 with the threshold set (0.894055 with
/// −10…30 dB, 0.894843 at 10 dB alone, where the y range is short enough for a finer step).
pub(crate) fn y_points_per_unit(mean: f64, var: f64) -> f64 {
    if !(mean > 0.0 && var > 0.0 && var.is_finite()) {
        return Y_PER_UNIT;
    }
    let spread = var.sqrt() / mean;
    (1.0 / (Y_STEP_PER_SPREAD * spread)).clamp(Y_PER_UNIT, MAX_Y_PER_UNIT)
}
