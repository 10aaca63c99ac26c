//! The approximation-free routes: the interference's Laplace functional beyond the serving
//! UAVs, tabulated; its numerical inversion; the law of the coherent signal amplitude by
//! numerical convolution; the coverage probability of the k-UAV CoMP scheme.

use crate::distance::unit_gamma_density;
use crate::network::{HeightLaw, Network};
use crate::numerics::{GaussLegendre, euler_max_abs_s, gamma_p, ln_gamma};
use crate::toolkit::fft::Convolver;
use crate::toolkit::grids::{Y_GRID, Y_PER_UNIT, y_points_per_unit};
use crate::toolkit::interp::Hermite;
use crate::toolkit::interp::interp;
use crate::toolkit::psi::InterferenceTable;
use crate::toolkit::rate::{checked_nonnegative, checked_probability};
use crate::{Error, Result};
use rayon::prelude::*;
use std::sync::OnceLock;

/// F_I(y | u_k) on the log-y grids of the attempts of one u_k node of the exact route
/// ([`Network::exact_conditional`]), memoised by grid index so that an attempt with a wider
/// (t_max doubled) or finer (T grid refined) T grid re-inverts no point an earlier attempt
/// already inverted.
///
/// The first attempt fixes the node's lattice: ln y = `origin` + j·`dy` for integer j, with
/// the first attempt's grid exactly as [`Network::conditional_on_grid`] sizes it (≥ [`Y_GRID`]
/// points, ≥ [`Y_PER_UNIT`] per unit of ln y; for the rate a step that divides ln x_max).
/// Later attempts keep the step and the origin and only extend the index range to cover their
/// own [y_lo, y_hi]: the step stays ≤ 1/[`Y_PER_UNIT`] (the interpolation error bound holds)
/// and for the rate it still divides ln x_max. The Laplace table is rebuilt only when a point
/// below the smallest y its s_max covers must be inverted (each value comes from a table valid
/// at its y; tables for different s_max differ only by the cut of their two-term expansion,
/// ≤ 1e-12 of Ψ). Deterministic: the sequence of attempts of a node does not depend on the
/// thread count.
struct InterferenceGrid {
    /// u_k = λπr_k² of the node (dimensionless).
    u: f64,
    /// (origin, dy, shift) of the lattice in ln y (y in W), set by the first attempt; `shift`
    /// = ln x_max / dy for the rate, 0 for the coverage.
    lattice: Option<(f64, f64, usize)>,
    /// The Laplace table and the smallest y (W) it may be inverted at.
    table: Option<(f64, InterferenceTable)>,
    /// F_I at lattice index j (clamped to [0, 1]), as inverted.
    memo: std::collections::BTreeMap<i64, f64>,
    /// Points per unit of ln y of the lattice ([`y_per_unit`]), set with it.
    per_unit: f64,
}

/// The points per unit of ln y of a u_k node's F_I lattice: the toolkit's rule
/// ([`y_points_per_unit`]) for the conditional moments of I given u_k.
fn y_per_unit(net: &Network, u: f64) -> Result<f64> {
    let (mean, var) = net.interference_mean_var_given(u)?;
    Ok(y_points_per_unit(mean, var))
}

/// The F_I samples of one attempt: cdf[i] = F_I(e^{y_lo + i·dy}), i < cdf.len().
struct InterferenceSamples {
    /// ln of the grid's lowest y (y in W).
    y_lo: f64,
    /// The grid step in ln y.
    dy: f64,
    /// For the rate: ln x_max / dy (an integer); 0 for the coverage.
    shift: usize,
    /// F_I at the grid points (dimensionless, in [0, 1]).
    cdf: Vec<f64>,
}

impl InterferenceGrid {
    /// An empty grid for the u_k node `u` (dimensionless): nothing is inverted yet.
    fn new(u: f64) -> Self {
        Self {
            u,
            lattice: None,
            table: None,
            memo: std::collections::BTreeMap::new(),
            per_unit: Y_PER_UNIT,
        }
    }

    /// F_I on a grid covering [y_lo, y_hi] (ln y, y in W) for `want`, with the rules of
    /// [`Network::exact_coverage_curve`]: 1 at and above y_q (1 − F_I ≤ 2e-8 there), 0 below
    /// the first two consecutive points (going down) with F_I < [`CDF_FLOOR`], inverted in
    /// between.
    fn samples(
        &mut self,
        net: &Network,
        want: Want<'_>,
        (y_lo, y_hi): (f64, f64),
        y_q: f64,
    ) -> Result<InterferenceSamples> {
        let first = self.lattice.is_none();
        if first {
            self.per_unit = y_per_unit(net, self.u)?;
        }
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
                cdf[i] = 0.0;
                continue;
            }
            let j = j_lo + i as i64;
            let v = match self.memo.get(&j) {
                Some(&v) => v,
                None => {
                    let y = (origin + j as f64 * dy).exp();
                    let v = self.invert(net, y, y_lo.exp())?.clamp(0.0, 1.0);
                    self.memo.insert(j, v);
                    v
                }
            };
            cdf[i] = v;
            below = if v < CDF_FLOOR { below + 1 } else { 0 };
        }
        Ok(InterferenceSamples {
            y_lo,
            dy,
            shift,
            cdf,
        })
    }

    /// F_I(y) (y in W) by [`InterferenceTable::cdf`], the table (re)built for the grid
    /// bottom `y_bottom` (W) when the current one does not cover y.
    fn invert(&mut self, net: &Network, y: f64, y_bottom: f64) -> Result<f64> {
        if let Some((y_min, table)) = &self.table
            && *y_min <= y
        {
            return table.cdf(y);
        }
        let y_min = y_bottom.min(y);
        let table = InterferenceTable::new(net, self.u, euler_max_abs_s(y_min))?;
        let v = table.cdf(y)?;
        self.table = Some((y_min, table));
        Ok(v)
    }
}

/// The Gauss–Legendre rule of order `n` ≤ 32 (every order this module uses: 4, 6, 8, 12 in
/// the table's panels, [`U_POINTS`], [`INNER_POINTS`]), computed once per process: bilby
/// finds the nodes by Newton iteration on every construction, ≈ 2 % of the route when each
/// table and each u_k node built its own.
pub(crate) fn gauss_legendre(n: usize) -> &'static GaussLegendre {
    static RULES: [OnceLock<GaussLegendre>; 33] = [const { OnceLock::new() }; 33];
    RULES[n].get_or_init(|| GaussLegendre::new(n))
}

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

/// `times` successive trapezoid convolutions f ← f ∗ g of densities on the same uniform grid
/// (step dt): c_i = dt·(Σ_{j≤i} f_j g_{i−j} − ½ f_0 g_i − ½ f_i g_0). Each full sum is done by
/// FFT (zero-padded to 2n, O(n log n); absolute rounding ~1e-16 of the peak, negatives clamped
/// to 0), with the plans and g's spectrum computed once for all steps.
///
/// Also returns the mass the steps dropped at t = 0: Σ over steps of a_f·a_g, a = ½·dt·(value
/// at node 0) the trapezoid mass of node 0. Masses held at node 0 (narrow components' cells,
/// the endpoint corrections) act as atoms there: against any other node the formula shifts
/// them correctly (c_i ∋ ½·dt·f_0·g_i = a_f·g_i), but two atoms at 0 must give an atom a_f·a_g
/// at 0 and the trapezoid sum over [0, 0] gives c_0 = 0. Where T's mass sits within a cell of
/// 0 (the rate's grids, hundreds of thousands of cells wide, at heights near 0) this lost
/// 0.5–0.85 of T's mass, which the route then counted as beyond t_max (SIR > x_max): ergodic
/// rates 2–5 nats too high. The caller refuses the grid when this exceeds its tolerance.
fn convolve_repeatedly(mut f: Vec<f64>, g: &[f64], times: usize, dt: f64) -> (Vec<f64>, f64) {
    let n = f.len();
    let mut conv = Convolver::new(n);
    let g_hat = conv.spectrum(g);
    let norm = 1.0 / conv.len() as f64;
    let mut atom_loss = 0.0;
    for _ in 0..times {
        atom_loss += (0.5 * dt * f[0]) * (0.5 * dt * g[0]);
        let full = conv.convolve_with_spectrum(&f, &g_hat);
        let f0 = f[0];
        for (i, fi) in f.iter_mut().enumerate() {
            let full = full[i].re * norm;
            // Round-off negatives of the FFT (~1e-16 of the peak) clamped to 0.
            *fi = ((full - 0.5 * (f0 * g[i] + *fi * g[0])) * dt).max(0.0);
        }
    }
    (f, atom_loss)
}

/// The bound 1 − F_I(y_q | u_k) ≤ 2e-8 that defines the interference upper point y_q
/// ([`Network::interference_upper_point`]; the ln t fallback's search uses the same test).
pub(crate) const UPPER_POINT_TAIL: f64 = 2e-8;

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

/// Σ w·P(c·‖h‖ ≤ x) of a Nakagami scale mixture (pairs (c, w)) at x ≥ 0 (m): the exact
/// mass Σ w·P(m, m·(x/c)²/Ω) (regularised lower incomplete gamma).
fn mixture_mass_below(scales: &[(f64, f64)], (m, omega): (f64, f64), x: f64) -> f64 {
    scales
        .iter()
        .filter(|&&(c, w)| w > 0.0 && c > 0.0)
        .map(|&(c, w)| w * gamma_p(m, m * (x / c).powi(2) / omega))
        .sum()
}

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

/// Relative level below the peak at which an amplitude density is no longer added to the
/// grid going up: beyond it the density falls faster than geometrically (a Gaussian factor),
/// so the remaining mass is below ~1e-16 × a few cells of the peak's, ≲ 1e-16 of the
/// component's mass (a resolved component's sd is ≥ 1 cell) — against the route's 1e-6, and
/// the endpoint correction puts even that back at t = 0. (A floor of 1e-25 gave
/// 20 % more points for m = 2, nothing measurable gained.)
const DENSITY_FLOOR: f64 = 1e-16;

/// Shared per-curve tables of the T grid: ln j, ((j+1)/j)^{2m−1} (for j < n + 2: the
/// two-node upward recurrence reads two ahead) and its reciprocal (j/(j+1))^{2m−1} (so that
/// the downward density recurrence multiplies: a division in its dependency chain was the
/// route's costliest instruction).
///
/// The tables of the doubled grids (2n, 4n, … up to [`MAX_T_GRID`]) hang off the first, built
/// on first use and then shared by every u_k node and attempt (the rate's widenings double n:
/// rebuilding 3·4 096 logarithms and exponentials per attempt was ~5 % of the rate). Their
/// values depend only on (n, m), so which thread builds them does not matter.
#[derive(Clone)]
struct GridTables {
    n: usize,
    m: f64,
    ln_j: Vec<f64>,
    up: Vec<f64>,
    down: Vec<f64>,
    finer: OnceLock<Box<GridTables>>,
}

impl GridTables {
    /// The tables for a grid of `n` points: these, or those of a doubling of them (built
    /// once); a fresh set for any other n (not reached by the route: n = T_GRID·2^i).
    fn with_n(&self, n: usize) -> std::borrow::Cow<'_, GridTables> {
        if n == self.n {
            return std::borrow::Cow::Borrowed(self);
        }
        if n > self.n && n <= MAX_T_GRID && n.is_multiple_of(2 * self.n) {
            return self
                .finer
                .get_or_init(|| Box::new(GridTables::new(2 * self.n, self.m)))
                .with_n(n);
        }
        std::borrow::Cow::Owned(GridTables::new(n, self.m))
    }

    fn new(n: usize, m: f64) -> Self {
        let e = 2.0 * m - 1.0;
        let ln_j = (0..n).map(|j| (j as f64).ln()).collect();
        let up = (0..n + 2)
            .map(|j| {
                if j == 0 {
                    0.0
                } else {
                    (e * (1.0 / j as f64).ln_1p()).exp()
                }
            })
            .collect();
        let down = (0..n)
            .map(|j| {
                if j == 0 {
                    0.0
                } else {
                    (-e * (1.0 / j as f64).ln_1p()).exp()
                }
            })
            .collect();
        Self {
            n,
            m,
            ln_j,
            up,
            down,
            finer: OnceLock::new(),
        }
    }
}

/// Adds the mixture Σ w·f_c(t_j) of Nakagami amplitude densities c·‖h‖ to `out` on the grid
/// t_j = j·dt, f_c(t) = f(t/c)/c, f(x) = 2m^m/(Γ(m)Ω^m)·x^{2m−1}e^{−mx²/Ω}, so that the
/// trapezoid rule on the grid gives each component its exact mass below t_max = (n − 1)·dt,
/// M = w·P(m, m t_max²/(Ωc²)). Returns the mixture's exact mass below t_max and the sum over
/// the resolved components of |M − their uncorrected trapezoid mass| (the size of the
/// endpoint correction below; the caller refines the grid when it is not small).
///
/// Method, per component:
/// * **resolved** (its standard deviation c·sd‖h‖ ≥ [`NARROW_CELLS`] cells, or ≥ 1 cell with
///   the mean more than 8 sd from 0, where the peak is smooth and the trapezoid rule's error
///   ~e^{−2π²(sd/dt)²} ≤ 3e-9 relative): the density is
///   evaluated in logarithms at its peak j* ≈ c√(Ω(2m−1)/(2m))/dt and continued outward by
///   the exact ratio f(t_{j+1})/f(t_j) = ((j+1)/j)^{2m−1}·e^{−β(2j+1)}, β = m(dt/c)²/Ω
///   (shared tables, two multiplications a point, relative drift ~ j·1e-16), until it falls
///   below [`DENSITY_FLOOR`] of the peak; nothing over- or underflows for any m ≤ 50 and any
///   scale. The density is analytic on (0, ∞), so the trapezoid rule's only algebraic error
///   is the (generalised) Euler–Maclaurin term of the endpoint t = 0, where f ~ A·t^{2m−1}:
///   −ζ(1 − 2m)·A·φ(0)·dt^{2m} + O(dt^{2m+1}) for ∫ f φ (at m = 1 the familiar dt²f′(0)/12).
///   It is removed to leading order, for every test function φ at once, by a point mass at
///   t = 0 equal to M − the trapezoid mass (the density value at t₀ raised by twice that over
///   dt). The trapezoid convolutions that follow carry the same endpoint term, so the
///   correction also holds for the densities of the sums. For m < 1 the first cell is, in
///   addition, given its exact mass (f has an unbounded slope there).
/// * **narrow** (sd below one cell, or below [`NARROW_CELLS`] cells with the mean within 8 sd
///   of 0: at large m the peak is thinner than a cell; at small c — far heights beside heavy
///   tails, m ≤ ~2 — the law sits in a few cells at the grid's start, where the trapezoid
///   rule and its endpoint correction lose accuracy): see [`add_narrow_component`].
fn add_nakagami_mixture(
    out: &mut [f64],
    tabs: &GridTables,
    (m, omega, mean_amp): (f64, f64, f64),
    dt: f64,
    scales: &[(f64, f64)],
) -> (f64, f64, f64) {
    let n = tabs.n;
    let e = 2.0 * m - 1.0;
    let ln_norm = 2f64.ln() + m * m.ln() - ln_gamma(m) - m * omega.ln();
    let t_max = (n - 1) as f64 * dt;
    let sd_amp = (omega - mean_amp * mean_amp).max(0.0).sqrt();
    let mut exact_mass = 0.0;
    let mut defect = 0.0;
    let mut narrow = 0.0;
    for &(c, w) in scales {
        if w == 0.0 {
            continue;
        }
        let mass = w * gamma_p(m, m * (t_max / c).powi(2) / omega);
        exact_mass += mass;
        let (mean_cells, sd_cells) = (c * mean_amp / dt, c * sd_amp / dt);
        if sd_cells < 1.0 || (sd_cells < NARROW_CELLS && mean_cells < 8.0 * sd_cells) {
            add_narrow_component(out, (m, omega, mean_amp, sd_amp), dt, (c, w), mass);
            narrow += mass;
            continue;
        }
        // This component's trapezoid sum Σ tw_j f_j / dt, accumulated as it is added.
        let mut trap = 0.0;
        let x1 = dt / c;
        let beta = m * x1 * x1 / omega;
        let ln_pre = w.ln() + ln_norm + e * x1.ln() - c.ln();
        let ln_term = |j: usize| ln_pre + e * tabs.ln_j[j] - beta * (j * j) as f64;
        let mut f0 = if e == 0.0 { ln_pre.exp() } else { 0.0 };
        if e < 1.0 {
            // m < 1: f ~ t^{2m−1} has an unbounded slope at 0 and the trapezoid rule's first
            // cell is off by O(dt^{2m}); give the point t₀ = 0 the value that makes the first
            // cell's trapezoid mass exact: w·P(m, m dt²/(Ωc²)).
            let first = w * gamma_p(m, m * x1 * x1 / omega);
            f0 = 2.0 * first / dt - ln_term(1).exp();
        }
        out[0] += f0;
        trap += 0.5 * f0;
        let j_star = ((e / (2.0 * beta)).sqrt().round() as usize).clamp(1, n - 1);
        let peak = ln_term(j_star).exp();
        if peak > 0.0 {
            let floor = (peak * DENSITY_FLOOR).max(1e-300);
            // Upward from the peak, two nodes a step: f_{j+2} = f_j·(q_j·q_{j+1}) and
            // f_{j+3} = f_{j+1}·(q_{j+1}·q_{j+2}), q_j = f_{j+1}/f_j = up[j]·e^{−β(2j+1)}: two
            // independent product chains (half the latency of one; the relative drift is
            // the same, ~j·1e-16). Only the last node, j = n − 1, has half weight in the
            // trapezoid sum: corrected once after the loop. `up` has entries up to n + 1.
            let e2 = (-2.0 * beta).exp();
            let e4 = e2 * e2;
            let mut ej = (-beta * (2 * j_star + 1) as f64).exp(); // e^{−β(2j+1)}
            let (mut fa, mut fb) = (peak, peak * (tabs.up[j_star] * ej));
            let (mut trap_a, mut trap_b) = (0.0, 0.0);
            let mut j = j_star;
            let mut last; // the highest node written
            loop {
                out[j] += fa;
                trap_a += fa;
                last = j;
                if j + 1 >= n {
                    break;
                }
                out[j + 1] += fb;
                trap_b += fb;
                last = j + 1;
                if fb < floor || j + 2 >= n {
                    break;
                }
                let e1 = ej * e2;
                let (q0, q1, q2) = (
                    tabs.up[j] * ej,
                    tabs.up[j + 1] * e1,
                    tabs.up[j + 2] * (e1 * e2),
                );
                fa *= q0 * q1;
                fb *= q1 * q2;
                ej *= e4;
                j += 2;
            }
            trap += trap_a + trap_b;
            if last == n - 1 {
                trap -= 0.5 * out_last(fa, fb, j, n);
            }
            // Downward: f(t_j) = f(t_{j+1})·(j/(j+1))^{2m−1}·e^{β(2j+1)} (j ≥ 1: full weight).
            // No overflow: j* ≥ 2 means √((2m−1)/2β) ≥ 1.5, so β(2j* − 1) ≤ √(2(2m−1)β)
            // ≤ (2m−1)·2/3 ≤ 67 for m ≤ 50.
            if j_star > 1 {
                let (mut t, mut fj) = (peak, (beta * (2 * j_star - 1) as f64).exp());
                let e2 = (-2.0 * beta).exp();
                for j in (1..j_star).rev() {
                    t *= tabs.down[j] * fj;
                    fj *= e2;
                    out[j] += t;
                    trap += t;
                    if t < floor {
                        break;
                    }
                }
            }
        }
        // The endpoint correction: the trapezoid mass made exact by a point mass at t = 0.
        let d = mass - trap * dt;
        defect += d.abs();
        out[0] += 2.0 * d / dt;
    }
    (exact_mass, defect, narrow)
}

/// The value the two-chain upward recurrence of [`add_nakagami_mixture`] wrote at node n − 1
/// (`fa` at node j, `fb` at j + 1).
fn out_last(fa: f64, fb: f64, j: usize, n: usize) -> f64 {
    if j == n - 1 { fa } else { fb }
}

/// Components of an amplitude mixture near t = 0 whose standard deviation is below this many
/// T-grid cells are represented by moments or cell masses instead of their density (see
/// [`add_nakagami_mixture`]): there the endpoint correction of the trapezoid rule would be a
/// large share of the component's mass (at m = 1 it is (dt/c)²/6 ≈ 1.3e-2 of it at 4 cells),
/// while the moment and cell-mass representations' errors do not depend on the width.
const NARROW_CELLS: f64 = 4.0;

/// Adds one narrow Nakagami component (scale c, weight w, `mass` = its exact mass below
/// t_max) to `out` as point masses on grid nodes (trapezoid density values, doubled at the
/// ends).
///
/// Method: when the component lies below t_max (mean + 12 sd), three consecutive nodes around
/// its mean get the unique weights that match its mass, mean and variance exactly
/// (w_i = M·(v + d_j d_k)/((d_i − d_j)(d_i − d_k)), d the nodes' offsets from the mean in
/// cells, v the variance in cells²); the error in E φ(T) is then of third order,
/// ≤ sup|φ‴|·E|X − μ|³/6 with E|X − μ|³ ≲ 2 dt³ here. When those weights are not all
/// ≥ 0 (a law too wide or too skewed for three nodes, e.g. m < 1 at t = 0), each cell
/// [t_j, t_{j+1}] gets its exact mass and first moment (regularised incomplete gamma
/// functions: ‖h‖² ~ Gamma(m, Ω/m) and E[‖h‖; ‖h‖² ≤ z] = E‖h‖·P(m + ½, mz/Ω)), split
/// between its two nodes so that both are kept: the variance grows by at most dt²/4, an
/// error ≤ ½ sup|φ″|·dt²/4 — second order in dt, like the trapezoid rule on the rest.
/// At most ⌈(mean + 40 sd)/dt⌉ + 2 cells (≤ 4·40 + 8·4 + 2 for a narrow component), each
/// two gamma_p pairs.
fn add_narrow_component(
    out: &mut [f64],
    (m, omega, mean_amp, sd_amp): (f64, f64, f64, f64),
    dt: f64,
    (c, w): (f64, f64),
    mass: f64,
) {
    let n = out.len();
    let end_factor = |j: usize| if j == 0 || j == n - 1 { 2.0 } else { 1.0 };
    let mut put = |j: usize, mj: f64| out[j] += mj / dt * end_factor(j);
    let (mu, sd) = (c * mean_amp / dt, c * sd_amp / dt);
    let top = (n - 1) as f64;
    if mu + 12.0 * sd < top && n >= 3 {
        let a = ((mu.round() as usize).saturating_sub(1)).min(n - 3);
        let d = [a as f64 - mu, a as f64 + 1.0 - mu, a as f64 + 2.0 - mu];
        let v = sd * sd;
        let wt = |i: usize, j: usize, k: usize| (v + d[j] * d[k]) / ((d[i] - d[j]) * (d[i] - d[k]));
        let ws = [wt(0, 1, 2), wt(1, 0, 2), wt(2, 0, 1)];
        if ws.iter().all(|&x| x >= 0.0) {
            for (i, &x) in ws.iter().enumerate() {
                put(a + i, mass * x);
            }
            return;
        }
    }
    // Cell masses, from the cell holding mean − 40 sd (below it: < 1e-30 of the mass for the
    // m ≥ ~9 laws that start there; 0 otherwise) to mean + 40 sd or t_max.
    let z = |t: f64| m * (t / c).powi(2) / omega;
    let j0 = ((mu - 40.0 * sd).floor().max(0.0) as usize).min(n - 2);
    let j1 = ((mu + 40.0 * sd).ceil().max(0.0) as usize + 1).min(n - 1);
    let (mut p_lo, mut q_lo) = if j0 == 0 {
        (0.0, 0.0)
    } else {
        let z0 = z(j0 as f64 * dt);
        (gamma_p(m, z0), gamma_p(m + 0.5, z0))
    };
    // The mass below the first cell goes with the first cell (see above: negligible).
    let mut carry = w * p_lo;
    for j in j0..j1.max(j0 + 1) {
        let zh = z((j + 1) as f64 * dt);
        let (p_hi, q_hi) = (gamma_p(m, zh), gamma_p(m + 0.5, zh));
        let cell = w * (p_hi - p_lo) + carry;
        carry = 0.0;
        if cell > 0.0 {
            // The cell's mean position in cells from t_j, clamped to the cell (rounding).
            let first = w * c * mean_amp * (q_hi - q_lo) / dt;
            let x = (first / cell - j as f64).clamp(0.0, 1.0);
            put(j, cell * (1.0 - x));
            put(j + 1, cell * x);
        }
        (p_lo, q_lo) = (p_hi, q_hi);
    }
}

/// The largest total endpoint correction (mass, summed over the resolved components of one
/// mixture) accepted before the T grid is refined: the correction removes the leading
/// Euler–Maclaurin term exactly, and what it leaves is smaller by a factor ~dt/(c·sd‖h‖)
/// ≤ 1/[`NARROW_CELLS`] and enters the coverage through F_I near T = 0, where F_I ≈ 0.
const ENDPOINT_CORRECTION_TOLERANCE: f64 = 1e-3;

/// Trapezoid mass of grid values with step dt.
fn trapezoid_mass(f: &[f64], dt: f64) -> f64 {
    let n = f.len();
    dt * (f.iter().sum::<f64>() - 0.5 * (f[0] + f[n - 1]))
}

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
    pub(crate) fn signal_scales(&self, u: f64) -> (Scales, Scales) {
        let lp = self.lambda_pi();
        let a = self.alpha();
        let nodes = self.heights().nodes();
        let c_of = |v: f64, h: f64| lp.powf(a / 4.0) * (v + lp * h * h).powf(-a / 4.0);
        let kth = nodes.iter().map(|&(h, w)| (c_of(u, h), w)).collect();
        let inner = if self.k() > 1 {
            self.inner_scales_by_w(u)
                .unwrap_or_else(|| self.inner_scales_product(u))
        } else {
            Vec::new()
        };
        (kth, inner)
    }

    /// The inner UAV's scale mixture by the product rule: [`INNER_POINTS`] Gauss–Legendre
    /// nodes in v ∈ [0, u] × the height law's nodes (the route's earlier rule; the reference of the tests of [`Self::inner_scales_by_w`]).
    pub(crate) fn inner_scales_product(&self, u: f64) -> Scales {
        let lp = self.lambda_pi();
        let a = self.alpha();
        let nodes = self.heights().nodes();
        let c_of = |v: f64, h: f64| lp.powf(a / 4.0) * (v + lp * h * h).powf(-a / 4.0);
        gauss_legendre(INNER_POINTS)
            .on(0.0, u)
            .flat_map(|(v, wv)| nodes.iter().map(move |&(h, wh)| (v, h, wv / u * wh)))
            .map(|(v, h, w)| (c_of(v, h), w))
            .collect()
    }

    /// The inner UAV's scale mixture as a Gauss rule for the law of w = v + λπh²
    /// (v ~ U[0, u], h ~ U[a, b], 0 < a < b), or `None` for other height laws (or when the rule
    /// would need more nodes than the product rule).
    ///
    /// Method. With L = λπ and F(x) = clamp((x − a)/(b − a), 0, 1) the height CDF, w has the
    /// density p(w) = [F(√(w/L)) − F(√((w − u)⁺/L))]/u on [La², Lb² + u], continuous with
    /// kinks at La², Lb², La² + u, Lb² + u. Between consecutive kinks p is analytic: below
    /// La² + u the second term is 0 and the first is affine in √w, so in x = ln w the
    /// integrand p(w)·w·g(w) has no singularity at finite x; at and above La² + u the
    /// variable is x = ln(w − u), where √(w − u) = e^{x/2} is entire and √w = √(u + e^x) has
    /// its branch points at Im x = ±π (the √(w − u) branch point, which may lie within
    /// La² of the piece, is moved to x = −∞). Each piece is cut into panels of width
    /// H = min(1, 2.5·σ) in x with [`W_POINTS`] Gauss–Legendre nodes, σ = (4/α)·sd(ln‖h‖) ≈
    /// (2/α)·√(1/m + 1/(2m²)) the width in ln w over which a Nakagami amplitude density
    /// f_c(t) changes at fixed t (c ∝ w^{−α/4}; the bound ψ′(m) ≤ 1/m + 1/(2m²) + 1/(6m³)
    /// without the last term, a sizing rule only). The integrands g(w) = f_{c(w)}(t) are then
    /// analytic in a strip of half-width ~σ around each panel, so the rule converges
    /// geometrically; its error is measured, not assumed: the tests compare the coverage and
    /// the rate with the product rule (≤ 1e-7, ≤ 1e-6 nats), the mixture's moments E[c^p]
    /// with a 256 × 96-node product rule, and the total weight with 1 (1e-13).
    fn inner_scales_by_w(&self, u: f64) -> Option<Scales> {
        let HeightLaw::Uniform { min: a, max: b } = *self.heights() else {
            return None;
        };
        if !(a > 0.0 && b > a && u > 0.0) {
            return None;
        }
        let l = self.lambda_pi();
        let alpha = self.alpha();
        let m = self.fading().m;
        let c_of = |w: f64| l.powf(alpha / 4.0) * w.powf(-alpha / 4.0);
        let cdf_h = |h2: f64| ((h2 / l).sqrt() - a) / (b - a);
        let big_f = |h2: f64| cdf_h(h2).clamp(0.0, 1.0);
        // F(√((e + u)/L)) − F(√(e/L)) without cancellation when u ≪ e and neither end is
        // clamped: √x − √y = (x − y)/(√x + √y) (the subtraction lost up to e/u of relative
        // precision: 1e-12 of the total weight at u_k = 1e-3 in a dense network).
        let big_f_diff = |e: f64| {
            let (hi, lo) = (cdf_h(e + u), cdf_h(e));
            if hi <= 1.0 && lo >= 0.0 {
                (u / l) / (((e + u) / l).sqrt() + (e / l).sqrt()) / (b - a)
            } else {
                hi.clamp(0.0, 1.0) - lo.clamp(0.0, 1.0)
            }
        };
        let (wa, wb) = (l * a * a, l * b * b);
        let mut kinks = [wa, wb, wa + u, wb + u];
        kinks.sort_by(f64::total_cmp);
        let sigma = (2.0 / alpha) * (1.0 / m + 0.5 / (m * m)).sqrt();
        let width = (2.5 * sigma).min(1.0);
        let gl = gauss_legendre(W_POINTS);
        let cap = INNER_POINTS * self.heights().nodes().len();
        let mut out = Vec::new();
        for pair in kinks.windows(2) {
            let (lo, hi) = (pair[0], pair[1]);
            if hi <= lo {
                continue;
            }
            // Below La² + u: x = ln w (the second term of p is 0); above: x = ln(w − u).
            let shifted = lo >= wa + u;
            let (x_lo, x_hi) = if shifted {
                ((lo - u).max(wa).ln(), (hi - u).ln())
            } else {
                (lo.ln(), hi.ln())
            };
            if x_hi <= x_lo {
                continue;
            }
            let panels = ((x_hi - x_lo) / width).ceil().max(1.0) as usize;
            if out.len() + panels * W_POINTS > cap {
                return None;
            }
            let h = (x_hi - x_lo) / panels as f64;
            for k in 0..panels {
                let p_lo = x_lo + k as f64 * h;
                for (x, gw) in gl.on(p_lo, p_lo + h) {
                    let e = x.exp();
                    let (w, dens) = if shifted {
                        (u + e, big_f_diff(e) / u)
                    } else {
                        (e, big_f(e) / u)
                    };
                    // dw = e^x dx in both variables.
                    out.push((c_of(w), gw * e * dens));
                }
            }
        }
        Some(out)
    }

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
        let finite = |v: f64, what: &'static str| {
            if v.is_finite() {
                Ok(v)
            } else {
                Err(Error::Quadrature {
                    what,
                    value: v,
                    error: f64::NAN,
                })
            }
        };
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

/// An upper bound on P(T > t) for a law on [0, ∞) with mean μ and variance σ² (`moments`):
/// min(1, μ/t) (Markov) and, for t > μ, σ²/(σ² + (t − μ)²) (Cantelli). A mean that is not
/// finite (or t ≤ 0) gives the trivial bound 1; a variance that is not, Markov's alone.
fn signal_tail_bound((mean, var): (f64, f64), t: f64) -> f64 {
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
fn ln_t_squared(tabs: &GridTables, dt: f64) -> Vec<f64> {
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
struct TBody<'a> {
    w: Vec<f64>,
    cum: Vec<f64>,
    ln_t2: &'a [f64],
}

impl<'a> TBody<'a> {
    fn new(tw: &[f64], f_t: &[f64], ln_t2: &'a [f64], range: std::ops::Range<usize>) -> Self {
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
fn cover_given_uk(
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
fn rate_body(g_at: &Hermite, body: &TBody<'_>) -> f64 {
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
fn logistic_convolution(cdf: &[f64], dy: f64, shift: usize) -> Vec<f64> {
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
mod tests {
    use super::*;
    use crate::HeightLaw;
    use crate::numerics::{EULER_POINTS, euler_abscissae, euler_combine_checked, euler_inversion};
    use crate::toolkit::psi::{EULER_CHECK_TOLERANCE, LARGE_Z_CUT};
    use num_complex::Complex64;

    /// Networks for the inner-rule tests: the paper's, heavy tails (α = 2.1), a narrow
    /// amplitude law (m = 50, α = 6), a low Hmin, a dense network.
    fn inner_rule_networks() -> Vec<Network> {
        vec![
            Network::builder().build().unwrap(),
            Network::builder().alpha(2.1).build().unwrap(),
            Network::builder()
                .nakagami(50.0, 1.0)
                .alpha(6.0)
                .build()
                .unwrap(),
            Network::builder()
                .nakagami(0.6, 1.0)
                .heights(HeightLaw::Uniform {
                    min: 1.0,
                    max: 120.0,
                })
                .build()
                .unwrap(),
            Network::builder()
                .density_per_km2(100.0)
                .alpha(4.0)
                .build()
                .unwrap(),
        ]
    }

    #[test]
    fn inner_rule_in_w_matches_a_fine_product_rule() {
        // The rule in w against an independent product rule in (h, v): composite
        // Gauss–Legendre in ln h (24 panels × 12) and, per h, in y = ln(v + λπh²) (32 panels
        // × 12; in these variables the integrand has no nearby singularity even at a low Hmin,
        // where the plain (v, h) product rule converges slowly), compared for the total
        // weight, the moments E[c^p] and the mixture density Σ w·f_c(t) at fixed t (the values
        // the T grid takes), relative to the mixture's peak.
        let gl = GaussLegendre::new(12);
        let composite = |lo: f64, hi: f64, panels: usize| -> Vec<(f64, f64)> {
            let h = (hi - lo) / panels as f64;
            (0..panels)
                .flat_map(|i| {
                    gl.on(lo + i as f64 * h, lo + (i + 1) as f64 * h)
                        .collect::<Vec<_>>()
                })
                .collect()
        };
        let mut worst_moment: f64 = 0.0;
        let mut worst_density: f64 = 0.0;
        for net in inner_rule_networks() {
            let HeightLaw::Uniform { min, max } = *net.heights() else {
                unreachable!()
            };
            let (l, a) = (net.lambda_pi(), net.alpha());
            let f = net.fading();
            let (m, omega) = (f.m, f.omega);
            let ln_norm = 2f64.ln() + m * m.ln() - ln_gamma(m) - m * omega.ln();
            let dens = |sc: &[(f64, f64)], t: f64| -> f64 {
                sc.iter()
                    .map(|&(c, w)| {
                        let x = t / c;
                        w * (ln_norm + (2.0 * m - 1.0) * x.ln() - m * x * x / omega - c.ln()).exp()
                    })
                    .sum()
            };
            for u in [1e-3, 0.05, 1.0, 4.0, 20.0] {
                let mut fine = Vec::new();
                for (s, ws) in composite(min.ln(), max.ln(), 24) {
                    let h = s.exp();
                    let w0 = l * h * h;
                    for (y, wy) in composite(w0.ln(), (w0 + u).ln(), 32) {
                        let w = y.exp();
                        // dh = h ds, dv = w dy; densities 1/(max − min) and 1/u.
                        let wt = ws * h / (max - min) * wy * w / u;
                        fine.push((l.powf(a / 4.0) * w.powf(-a / 4.0), wt));
                    }
                }
                let by_w = net.inner_scales_by_w(u).expect("uniform heights, Hmin > 0");
                assert!(by_w.len() < INNER_POINTS * 24, "{}", by_w.len());
                let mass: f64 = by_w.iter().map(|&(_, w)| w).sum();
                assert!((mass - 1.0).abs() < 1e-13, "mass {mass} at u = {u}");
                for p in [-2.0, -1.0, 1.0, 2.0, 4.0] {
                    let mom =
                        |sc: &[(f64, f64)]| sc.iter().map(|&(c, w)| w * c.powf(p)).sum::<f64>();
                    let (x, y) = (mom(&by_w), mom(&fine));
                    worst_moment = worst_moment.max((x / y - 1.0).abs());
                }
                let mean: f64 = fine.iter().map(|&(c, w)| w * c).sum::<f64>() * f.mean_amplitude();
                let ts: Vec<f64> = (1..60).map(|i| mean * f64::from(i) / 20.0).collect();
                let peak = ts.iter().map(|&t| dens(&fine, t)).fold(0.0, f64::max);
                for &t in &ts {
                    worst_density =
                        worst_density.max((dens(&by_w, t) - dens(&fine, t)).abs() / peak);
                }
                eprintln!(
                    "α = {a}, m = {m}, H ≥ {min}, u = {u}: {} nodes (worst so far: moments {worst_moment:e}, density {worst_density:e})",
                    by_w.len()
                );
            }
        }
        eprintln!("rule in w: worst moment {worst_moment:e}, worst density {worst_density:e}");
        assert!(worst_moment < 1e-10, "{worst_moment}");
        assert!(worst_density < 1e-9, "{worst_density}");
    }

    #[test]
    fn inner_rule_in_w_keeps_the_coverage_and_the_rate_of_the_product_rule() {
        // The route with the rule in w against the same route with the product rule it
        // replaced: the paper's k = 4 curve, heavy tails at k = 2, a large α at a low density
        // (the fig8 point whose rate stays on the product rule, see `exact_rate_truncated`).
        let th: Vec<f64> = (0..16)
            .map(|i| 10f64.powf((-10.0 + 2.0 * f64::from(i)) / 10.0))
            .collect();
        let nets = [
            Network::builder().build().unwrap(),
            Network::builder()
                .alpha(2.1)
                .k(2)
                .nakagami(1.5, 1.0)
                .build()
                .unwrap(),
            Network::builder()
                .alpha(3.6)
                .density_per_km2(8.0)
                .build()
                .unwrap(),
        ];
        let mut worst_cov: f64 = 0.0;
        let mut worst_rate: f64 = 0.0;
        for net in &nets {
            let u_nodes = net.exact_u_rule();
            let want = Want::Coverage(&th);
            let a = net
                .exact_over_uk(want, th.len(), InnerRule::Best, &u_nodes)
                .unwrap();
            let b = net
                .exact_over_uk(want, th.len(), InnerRule::Product, &u_nodes)
                .unwrap();
            for (x, y) in a.iter().zip(&b) {
                worst_cov = worst_cov.max((x - y).abs());
            }
            let want = Want::Rate {
                x_max: 14f64.exp_m1(),
            };
            let a = net
                .exact_over_uk(want, 2, InnerRule::Best, &u_nodes)
                .unwrap();
            let b = net
                .exact_over_uk(want, 2, InnerRule::Product, &u_nodes)
                .unwrap();
            worst_rate = worst_rate.max((a[0] - b[0]).abs());
        }
        eprintln!("rule in w vs product: coverage {worst_cov:e}, rate {worst_rate:e} nats");
        assert!(worst_cov < 1e-7, "{worst_cov}");
        assert!(worst_rate < 1e-6, "{worst_rate}");
    }

    #[test]
    fn trapezoid_convolution_reports_the_atoms_it_drops_at_zero() {
        // f = a·δ₀, g = b·δ₀ + q·δ₃ on a grid of step dt (trapezoid values: 2a/dt at node 0,
        // q/dt inside). By hand: f ∗ g = ab·δ₀ + aq·δ₃ and (f ∗ g) ∗ g = ab²·δ₀ + 2abq·δ₃ +
        // aq²·δ₆. The trapezoid rule drops the atom products at node 0: after one step it
        // keeps aq (reports ab), after two aq(b + q) (reports ab: the second step has no atom
        // at 0 left, and what the first lost would have been carried by a factor
        // mass(g) = b + q ≤ 1, so the report bounds the total loss).
        let (a, b, q, dt) = (0.3, 0.25, 0.5, 0.01);
        let n = 16;
        let mut f = vec![0.0; n];
        f[0] = 2.0 * a / dt;
        let mut g = vec![0.0; n];
        g[0] = 2.0 * b / dt;
        g[3] = q / dt;
        let (one, loss1) = convolve_repeatedly(f.clone(), &g, 1, dt);
        assert!((loss1 - a * b).abs() < 1e-15, "{loss1}");
        assert!((trapezoid_mass(&one, dt) - a * q).abs() < 1e-14);
        let (two, loss2) = convolve_repeatedly(f, &g, 2, dt);
        assert!((loss2 - a * b).abs() < 1e-15, "{loss2}");
        assert!((trapezoid_mass(&two, dt) - a * q * (b + q)).abs() < 1e-14);
        let missing = a * (b + q).powi(2) - trapezoid_mass(&two, dt);
        assert!(missing <= loss2 + 1e-15, "{missing} {loss2}");
    }

    #[test]
    fn signal_tail_bound_holds_for_known_laws() {
        // Exponential(1) (mean 1, variance 1): P(T > t) = e^{−t} ≤ the bound; the bound is
        // Markov's 1/t below the mean's Cantelli crossover and 1/(1 + (t − 1)²) above.
        for t in [0.1, 0.5, 1.0, 2.0, 3.0, 10.0, 100.0] {
            let bound = signal_tail_bound((1.0, 1.0), t);
            assert!((-t).exp() <= bound, "t = {t}: {bound}");
            let want = (1.0 / t).min(1.0).min(if t > 1.0 {
                1.0 / (1.0 + (t - 1.0) * (t - 1.0))
            } else {
                1.0
            });
            assert!((bound - want).abs() < 1e-15, "t = {t}: {bound} vs {want}");
        }
        assert_eq!(signal_tail_bound((f64::NAN, 1.0), 1.0), 1.0);
        assert_eq!(signal_tail_bound((1.0, f64::INFINITY), 5.0), 0.2);
    }

    #[test]
    fn uniform_route_agrees_with_the_ln_t_grid_where_t_sits_in_the_first_cell() {
        // Heights from 0, α = 5.9, m = 0.6, λ = 100 /km², k = 8 (a corner of the randomized cross-check): the
        // rate's grid at x_max = e¹⁴ − 1 spans ~10⁵ times T's typical value, so T's mass sits
        // within a cell of 0, where the trapezoid convolutions drop the atom products. Before
        // the check on that loss (and on `lost` against the moments' tail bound) the uniform
        // route accepted these nodes with 52 % of T's mass "beyond t_max": conditional rates
        // of 9.55 nats where the ln t grid (exact_logt, an independent method: test-function
        // convolutions against exact partial moments) gives 4.16, and P(SIR > e¹⁴ | u_k) of
        // 0.53 instead of 1.9e-3. Whatever route answers, the values must agree with it.
        let net = Network::builder()
            .alpha(5.9)
            .density_per_km2(100.0)
            .nakagami(0.6, 1.0)
            .k(8)
            .heights(HeightLaw::Uniform {
                min: 0.0,
                max: 300.0,
            })
            .build()
            .unwrap();
        let tabs = GridTables::new(T_GRID, net.fading().m);
        let x_max = 14f64.exp_m1();
        let th = [10f64.powf(5.5)];
        for u in [1.2683, 4.1557, 9.5468] {
            let (kth, inner) = net.signal_scales(u);
            let y_q = net.interference_upper_point(u).unwrap();
            let rate = net
                .exact_conditional(u, Want::Rate { x_max }, &tabs, InnerRule::Best)
                .unwrap();
            let logt = crate::exact_logt::rate_given_uk(&net, u, x_max, &kth, &inner, y_q).unwrap();
            let cover = net
                .exact_conditional(u, Want::Coverage(&th), &tabs, InnerRule::Best)
                .unwrap();
            let logt_cover =
                crate::exact_logt::coverage_given_uk(&net, u, &th, &kth, &inner, y_q).unwrap();
            eprintln!(
                "u = {u}: rate {} vs {}, end {:e} vs {:e}, P(SIR > 55 dB) {:e} vs {:e}",
                rate[0], logt[0], rate[1], logt[1], cover[0], logt_cover[0]
            );
            assert!(
                (rate[0] - logt[0]).abs() < 2e-5,
                "u = {u}: {rate:?} vs {logt:?}"
            );
            assert!(
                (rate[1] - logt[1]).abs() < 1e-5,
                "u = {u}: {rate:?} vs {logt:?}"
            );
            assert!(
                (cover[0] - logt_cover[0]).abs() < 1e-5,
                "u = {u}: {cover:?} vs {logt_cover:?}"
            );
        }
    }

    #[test]
    fn atom_skip_fires_only_where_the_finest_uniform_grid_refuses() {
        // `atoms_unresolvable` sends a u_k node to the ln t grid without any uniform attempt.
        // Where it fires, the finest attempt any path can reach (16 384 points at the first
        // attempt's t_max) must refuse, so the skip changes nothing but the time; on the
        // paper's network it must never fire.
        let corner = Network::builder()
            .alpha(5.0)
            .density_per_km2(100.0)
            .nakagami(0.5, 1.0)
            .k(4)
            .heights(HeightLaw::Uniform {
                min: 0.0,
                max: 200.0,
            })
            .build()
            .unwrap();
        let paper = Network::builder().build().unwrap();
        let x_max = 50f64.exp_m1();
        let th = [0.1, 1.0, 10.0];
        let tabs = GridTables::new(MAX_T_GRID, 0.5);
        let mut fired = 0;
        for (net, expect_skip) in [(&corner, true), (&paper, false)] {
            let tabs_net = GridTables::new(MAX_T_GRID, net.fading().m);
            let tabs = if expect_skip { &tabs } else { &tabs_net };
            for u in [2e-3, 1e-2, 0.1, 0.5, 1.0, 2.0, 4.0] {
                let (kth, inner) = net.signal_scales(u);
                let (mean, var) = net.grid_signal_moments(&kth, &inner);
                let y_q = net.interference_upper_point(u).unwrap();
                for want in [Want::Coverage(&th), Want::Rate { x_max }] {
                    let gmax = match want {
                        Want::Coverage(_) => 10.0,
                        Want::Rate { x_max } => x_max,
                    };
                    let gmin = match want {
                        Want::Coverage(_) => 0.1,
                        Want::Rate { .. } => RATE_LOW_THRESHOLD,
                    };
                    let t_max = (mean + 14.0 * var.sqrt()).min((gmax * y_q).sqrt());
                    let skip = net.atoms_unresolvable(&kth, &inner, t_max);
                    if !expect_skip {
                        assert!(!skip, "paper network, u = {u}");
                        continue;
                    }
                    if !skip {
                        continue;
                    }
                    fired += 1;
                    let mut fi = InterferenceGrid::new(u);
                    let outcome = net
                        .conditional_on_grid(
                            want,
                            (gmin, gmax, y_q),
                            (t_max, false, (mean, var)),
                            MAX_T_GRID,
                            tabs,
                            &kth,
                            &inner,
                            &mut fi,
                        )
                        .unwrap();
                    assert!(
                        matches!(outcome, GridOutcome::Refine),
                        "u = {u}: the finest grid answered where the skip fired"
                    );
                }
            }
        }
        eprintln!("the atom skip fired at {fired} of 14 (u_k, quantity) pairs of the corner");
        assert!(fired >= 4, "{fired}");
    }

    #[test]
    fn uniform_height_table_matches_a_direct_double_quadrature() {
        // Ψ(s) of the table (the closed-form height density for uniform heights, and the step
        // table it replaced) against an independent double quadrature of its definition,
        // πλ·E_h∫_{r₀²+h²}^{R²+h²} [1 − (1 + s·p(w))^{−m}] dw: composite Gauss–Legendre in h
        // (8 panels × 20) and, per h, in ln w (panels of 0.25 × 20 up to where |s|·p < 1e-10,
        // then the two-term expansion in closed form, error ~1e-30 relative), at the Euler
        // abscissae k = 0, 1, 6, 13, 26 of y = 0.01 and 0.3 × E[I | u] (both sides of the
        // cut's range) — through both evaluators (`cdf`'s
        // batched one with its four-term cut, and the per-s one). Networks: the paper's, m = 1,
        // a low Hmin (wide ramp), a small disk (the ramps r₀² + h² and R² + h² overlap), the
        // plane, large α with m = 3.
        let nets = [
            Network::builder().build().unwrap(),
            Network::builder().nakagami(1.0, 1.0).build().unwrap(),
            Network::builder()
                .heights(HeightLaw::Uniform {
                    min: 1.0,
                    max: 120.0,
                })
                .alpha(2.2)
                .build()
                .unwrap(),
            Network::builder()
                .disk(200.0)
                .density_per_km2(100.0)
                .build()
                .unwrap(),
            Network::builder()
                .region(crate::Region::Plane)
                .build()
                .unwrap(),
            Network::builder()
                .nakagami(3.0, 1.0)
                .alpha(5.0)
                .build()
                .unwrap(),
        ];
        let gl = GaussLegendre::new(20);
        let (mut worst_new, mut worst_old, mut worst_euler): (f64, f64, f64) = (0.0, 0.0, 0.0);
        for net in &nets {
            let HeightLaw::Uniform { min: a, max: b } = *net.heights() else {
                unreachable!()
            };
            let f = net.fading();
            let (m, omega, alpha) = (f.m, f.omega, net.alpha());
            let mi = m as u32;
            let q = omega / m;
            let big2 = net.radius().powi(2);
            let pil = std::f64::consts::PI * net.lambda();
            for u in [0.05, 2.0, (0.5 * net.mean_count()).min(9.0)] {
                let r0sq = u / net.lambda_pi();
                let (mean, _) = net.interference_mean_var_given(u).unwrap();
                let s_max = euler_max_abs_s(1e-3 * mean);
                let new = InterferenceTable::new(net, u, s_max).unwrap();
                let old = InterferenceTable::build(net, u, s_max, false).unwrap();
                for yf in [0.01, 0.3] {
                    let y = yf * mean;
                    let abscissae = euler_abscissae(y);
                    let batched = new.log_laplace_euler(y);
                    for k in [0, 1, 6, 13, EULER_POINTS - 1] {
                        let sk = abscissae[k];
                        let w_far = (1e10 * sk.norm() * q).powf(2.0 / alpha);
                        let mut reference = Complex64::new(0.0, 0.0);
                        let hp = (b - a) / 8.0;
                        for i in 0..8u32 {
                            for (h, wh) in gl.on(a + f64::from(i) * hp, a + f64::from(i + 1) * hp) {
                                let (lo, hi) = (r0sq + h * h, big2 + h * h);
                                let top = hi.min(w_far.max(lo));
                                let mut inner = Complex64::new(0.0, 0.0);
                                if top > lo {
                                    let (xa, xb) = (lo.ln(), top.ln());
                                    let panels = ((xb - xa) / 0.25).ceil().max(1.0) as usize;
                                    let xp = (xb - xa) / panels as f64;
                                    for j in 0..panels {
                                        let x0 = xa + j as f64 * xp;
                                        for (x, wx) in gl.on(x0, x0 + xp) {
                                            let w = x.exp();
                                            let z = sk * (q * w.powf(-alpha / 2.0));
                                            inner +=
                                                crate::numerics::integer_m_term(z, mi) * (wx * w);
                                        }
                                    }
                                }
                                if hi > top {
                                    let e1 =
                                        InterferenceTable::power_integral(alpha / 2.0, top, hi);
                                    let e2 = InterferenceTable::power_integral(alpha, top, hi);
                                    inner += sk * (m * q * e1)
                                        - sk * sk * (0.5 * m * (m + 1.0) * q * q * e2);
                                }
                                reference += inner * (pil * wh / (b - a));
                            }
                        }
                        let rel = |v: Complex64| (v - reference).norm() / reference.norm();
                        worst_new = worst_new.max(rel(new.log_laplace_complex(sk)));
                        worst_old = worst_old.max(rel(old.log_laplace_complex(sk)));
                        worst_euler = worst_euler.max(rel(batched[k]));
                    }
                }
                eprintln!(
                    "α = {alpha}, m = {m}, H ∈ [{a}, {b}], R² = {big2:e}, u = {u}: {} nodes (step table {}); worst so far: closed ρ {worst_new:e} (batched {worst_euler:e}), step table {worst_old:e}",
                    new.nodes.len(),
                    old.nodes.len()
                );
            }
        }
        assert!(worst_new < 1e-11, "{worst_new}");
        assert!(worst_euler < 1e-11, "{worst_euler}");
    }

    #[test]
    fn skipping_negligible_u_nodes_moves_the_sums_by_at_most_their_weight() {
        // At k = 16 the first u_k nodes carry Gamma(16) weights < 1e-20 and are skipped: the
        // curve and the rate against the full sums with those nodes computed.
        let net = Network::builder().k(16).build().unwrap();
        let nodes = net.exact_u_rule();
        let skipped: Vec<(f64, f64)> = nodes
            .iter()
            .copied()
            .filter(|&(_, w)| w.abs() <= NEGLIGIBLE_U_WEIGHT)
            .collect();
        assert!(skipped.len() >= 3, "{}", skipped.len());
        let tabs = GridTables::new(T_GRID, net.fading().m);
        let th = [0.1, 1.0, 10.0];
        let x_max = 14f64.exp_m1();
        let full = |want: Want<'_>, len: usize| -> Vec<f64> {
            let mut total = vec![0.0; len];
            for &(u, w) in &nodes {
                let v = net
                    .exact_conditional(u, want, &tabs, InnerRule::Best)
                    .unwrap();
                for (t, x) in total.iter_mut().zip(v) {
                    *t += w * x;
                }
            }
            total
        };
        let got = net
            .exact_over_uk(Want::Coverage(&th), 3, InnerRule::Best, &nodes)
            .unwrap();
        let want = full(Want::Coverage(&th), 3);
        let bound: f64 = skipped.iter().map(|&(_, w)| w.abs()).sum::<f64>() + 1e-16;
        for (a, b) in got.iter().zip(&want) {
            assert!((a - b).abs() <= bound, "{a} vs {b}");
        }
        let got = net
            .exact_over_uk(Want::Rate { x_max }, 2, InnerRule::Best, &nodes)
            .unwrap();
        let want = full(Want::Rate { x_max }, 2);
        assert!((got[0] - want[0]).abs() <= bound * x_max.ln_1p() + 1e-14);
        assert!((got[1] - want[1]).abs() <= bound);
    }

    #[test]
    fn non_integer_batched_log_laplace_matches_the_per_s_form() {
        // The real-arithmetic non-integer-m branch of `log_laplace_euler` against the
        // per-s complex-logarithm form `log_laplace_complex` (the same cut per s_k, so the
        // same explicit nodes; only the arithmetic differs): m < 1, m just above an integer,
        // large m; heights from 0 (nodes with |s·p| up to ~1e30) and a small α; u_k from
        // 0.01 to 20; y across the CDF's rise. Relative to |Ψ(s_k)|, worst over all k.
        let nets = [
            (0.5, 6.0, 0.0),
            (0.6, 5.9, 0.0),
            (0.75, 4.79, 1.0),
            (2.7, 2.1, 50.0),
            (7.3, 4.5, 0.0),
            (30.5, 3.0, 50.0),
        ]
        .map(|(m, alpha, hmin)| {
            Network::builder()
                .nakagami(m, 1.0)
                .alpha(alpha)
                .heights(HeightLaw::Uniform {
                    min: hmin,
                    max: 200.0,
                })
                .build()
                .unwrap()
        });
        let (mut worst, mut worst_raw): (f64, f64) = (0.0, 0.0);
        for net in &nets {
            for u in [0.01, 1.0, 20.0] {
                let (mean, _) = net.interference_mean_var_given(u).unwrap();
                let y_min = 1e-4 * mean;
                let table = InterferenceTable::new(net, u, euler_max_abs_s(y_min)).unwrap();
                for f in [1e-4, 1e-2, 0.3, 1.0, 3.0, 100.0] {
                    let y = f * mean;
                    let batched = table.log_laplace_euler(y);
                    for (k, s) in euler_abscissae(y).into_iter().enumerate() {
                        let per_s = table.log_laplace_complex(s);
                        // `log_laplace_complex`'s ln(1 + z) = ln|1 + z| + i·arg loses
                        // ε/|z| of relative accuracy in ln|1 + z| at small |z|: its explicit
                        // terms with |z| < 0.01 are replaced by ln(1 + z) from its Taylor
                        // series (30 terms: error < 0.01³⁰) — independent of both forms.
                        let cut = 1e-6 / s.norm();
                        let fix: Complex64 = table
                            .nodes
                            .iter()
                            .take_while(|&&(_, p)| p >= cut)
                            .filter(|&&(_, p)| (s * p).norm() < 0.01)
                            .map(|&(jac, p)| {
                                let z = s * p;
                                let (mut ln1p, mut pow) = (Complex64::new(0.0, 0.0), z);
                                for j in 1..=30 {
                                    let sign = if j % 2 == 1 { 1.0 } else { -1.0 };
                                    ln1p += pow * (sign / f64::from(j));
                                    pow *= z;
                                }
                                let term = |l: Complex64| {
                                    -(l * -net.fading().m).exp() + Complex64::new(1.0, 0.0)
                                };
                                let one = Complex64::new(1.0, 0.0);
                                (term(ln1p) - term((one + z).ln())) * jac
                            })
                            .sum();
                        // Below the cut `log_laplace_complex` keeps the two-term expansion
                        // mz − m(m+1)z²/2, whose relative error (m+1)(m+2)|z|²/6 reaches
                        // ~1e-10 at m = 30.5, while `log_laplace_euler` sums four terms below
                        // its own cut (fi7's series): the reference adds the binomial series'
                        // terms j = 3..=8 of 1 − (1 + z)^{−m} = Σ (−1)^{j+1}·m(m+1)⋯(m+j−1)/j!·z^j
                        // there (|z| < 1e-6: the rest < 1e-50 relative).
                        let m = net.fading().m;
                        let beyond: Complex64 = table
                            .nodes
                            .iter()
                            .skip_while(|&&(_, p)| p >= cut)
                            .map(|&(jac, p)| {
                                let z = s * p;
                                let (mut coef, mut pow, mut sum) =
                                    (m * (m + 1.0) / 2.0, z * z, Complex64::new(0.0, 0.0));
                                for j in 3..=8 {
                                    coef *= (m + f64::from(j) - 1.0) / f64::from(j);
                                    pow *= z;
                                    let sign = if j % 2 == 1 { 1.0 } else { -1.0 };
                                    sum += pow * (sign * coef);
                                }
                                sum * jac
                            })
                            .sum();
                        let reference = per_s + fix + beyond;
                        assert!(batched[k].re.is_finite() && batched[k].im.is_finite());
                        worst_raw = worst_raw.max((batched[k] - per_s).norm() / per_s.norm());
                        worst = worst.max((batched[k] - reference).norm() / reference.norm());
                    }
                }
            }
        }
        eprintln!(
            "non-integer m: worst |batched − per-s|/|Ψ| = {worst:e} ({worst_raw:e} against the plain per-s form)"
        );
        assert!(worst < 3e-13, "{worst}");
    }

    #[test]
    fn large_z_series_matches_the_explicit_terms() {
        // `add_large_z_terms` (saturated nodes as jac, |z| ≥ 30 by the series in 1/z)
        // and the small-|z| cut `small_z_cut` against every node with |z| ≥ 1e-6 explicit, and
        // for integer m the saturated nodes against the full geometric sums, on random
        // networks (m from 0.5 to 40 and integers to 60, heights from 0, α in (2, 6], λ 1 to
        // 100 /km², u_k from 1e-3 to 30) and y from 1e-12 to 10 of E[I | u_k] (|z| up to
        // ~1e40). Relative to |Ψ(s_k)|, worst over all k.
        use rand::{RngExt, SeedableRng};
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(20261215);
        let mut worst: f64 = 0.0;
        let mut used = 0usize;
        for _ in 0..40 {
            let m = match rng.random_range(0..4) {
                0 | 1 => rng.random_range(0.5..12.5f64),
                2 => rng.random_range(12.5..40.0f64),
                // Integer m (the saturated nodes of the vectorised geometric sums).
                _ => f64::from(rng.random_range(1..=60u32)),
            };
            let alpha = rng.random_range(2.05..6.0);
            let lambda = rng.random_range(1.0..100.0);
            let hmin = if rng.random_bool(0.5) { 0.0 } else { 5.0 };
            let net = Network::builder()
                .nakagami(m, 1.0)
                .alpha(alpha)
                .density_per_km2(lambda)
                .heights(HeightLaw::Uniform {
                    min: hmin,
                    max: rng.random_range(hmin + 10.0..300.0),
                })
                .build()
                .unwrap();
            let u = 10f64.powf(rng.random_range(-3.0..1.5));
            let (mean, _) = net.interference_mean_var_given(u).unwrap();
            let y_min = 1e-12 * mean;
            let table = InterferenceTable::new(&net, u, euler_max_abs_s(y_min)).unwrap();
            for f in [1e-12, 1e-8, 1e-4, 1e-2, 1.0, 10.0] {
                let y = f * mean;
                let fast = table.log_laplace_euler_with(y, 0, true);
                let explicit = table.log_laplace_euler_with(y, 0, false);
                let big = table.nodes.partition_point(|&(_, p)| {
                    crate::numerics::EULER_A / (2.0 * y) * p >= LARGE_Z_CUT
                });
                used += usize::from(big > 0);
                for k in 0..EULER_POINTS {
                    assert!(fast[k].re.is_finite() && fast[k].im.is_finite());
                    worst = worst.max((fast[k] - explicit[k]).norm() / explicit[k].norm());
                }
            }
        }
        eprintln!(
            "large-z series: worst relative difference {worst:e}, {used} of 240 cases use it"
        );
        assert!(used >= 60, "{used}");
        assert!(worst < 1e-13, "{worst}");
    }

    /// α = 2.59, λ = 93.6 /km², m = 39.92, k = 16, U(10.9, 169.6) m: I | u_k concentrated
    /// about its mean (sd/mean 0.05…0.2), a case of the random scan.
    fn concentrated_network() -> Network {
        Network::builder()
            .alpha(2.59)
            .density_per_km2(93.6)
            .nakagami(39.92, 1.0)
            .k(16)
            .heights(HeightLaw::Uniform {
                min: 10.9,
                max: 169.6,
            })
            .build()
            .unwrap()
    }

    #[test]
    fn concentrated_interference_coverage_does_not_depend_on_the_threshold_set() {
        // α = 2.59, m = 39.92, λ = 93.6 /km², k = 16: I | u_k has sd/mean 0.05…0.2, F_I rises
        // within a fraction of a unit of ln y. The y lattice's step follows from the threshold
        // range (≥ 96 points) unless the spread sets it (`y_per_unit`): with the fixed 1/8
        // step P(SIR > 10 dB) was 0.894055 with −10…30 dB and 0.894843 alone (a simulation of
        // 400 000 drops: 0.89477 ± 0.00095).
        let net = concentrated_network();
        let db = |x: f64| 10f64.powf(x / 10.0);
        let alone = net.exact_coverage_curve(&[db(10.0)]).unwrap()[0];
        let wide = net
            .exact_coverage_curve(&[-10.0, -5.0, 0.0, 5.0, 10.0, 20.0, 30.0].map(db))
            .unwrap();
        eprintln!("P(SIR > 10 dB): alone {alone}, in −10…30 dB {}", wide[4]);
        assert!((alone - wide[4]).abs() < 2e-6, "{alone} vs {}", wide[4]);
        // 5 dB: none of 400 000 simulated drops uncovered.
        assert!(wide[3] > 1.0 - 1e-5, "{}", wide[3]);
    }

    #[test]
    fn concentrated_interference_cdf_has_its_exact_moments() {
        // I | u_k concentrated about its mean (α = 2.59, m = 39.92, λ = 93.6 /km², k = 16;
        // sd/mean 0.10 … 0.05 at u_k = 5.85 … 40.9), where the 26-term Euler sum had not
        // converged near the top of the CDF's rise (values up to 1.0076). Against the exact
        // conditional moments (`interference_mean_var_given`, closed form per height node):
        // E I = ∫ (1 − F) dy and E I² = 2∫ y (1 − F) dy by Simpson's rule on 4 000 points up
        // to 4 means (the rest of the tail is below 1 − F(y_q) ≤ 2e-8 there). F within
        // [−1e-6, 1 + 1e-6] everywhere.
        let net = concentrated_network();
        for u in [5.85, 16.455, 40.86] {
            let (mean, var) = net.interference_mean_var_given(u).unwrap();
            let top = 4.0 * mean;
            let n: u32 = 4_000;
            let h = top / f64::from(n);
            let table = InterferenceTable::new(&net, u, euler_max_abs_s(0.2 * mean)).unwrap();
            let (mut m1, mut m2) = (0.0, 0.0);
            let mut long = 0;
            for i in 0..=n {
                let y = f64::from(i) * h;
                // Below 0.2 mean F < 1e-9 here (the rise is ≥ 5 sd above): 0, not inverted.
                let f = if y < 0.2 * mean {
                    0.0
                } else {
                    table.cdf(y).unwrap()
                };
                assert!(
                    (-1e-6..=1.0 + 1e-6).contains(&f),
                    "u = {u}, y = {y:e}: F = {f}"
                );
                let s = euler_abscissae(y.max(1e-300));
                if y >= 0.2 * mean {
                    let psi = table.log_laplace_euler(y);
                    let re: [f64; EULER_POINTS] =
                        std::array::from_fn(|k| ((-psi[k]).exp() / s[k]).re);
                    long += usize::from(euler_combine_checked(&re, y).1 > EULER_CHECK_TOLERANCE);
                }
                let w = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                } * h
                    / 3.0;
                m1 += w * (1.0 - f);
                m2 += w * 2.0 * y * (1.0 - f);
            }
            let second = var + mean * mean;
            eprintln!(
                "u = {u}: sd/mean {:.3}, E I rel. error {:.2e}, E I² {:.2e}, {long} of {n} points on the long sum",
                var.sqrt() / mean,
                (m1 - mean) / mean,
                (m2 - second) / second
            );
            assert!(long > 0, "u = {u}: the case no longer needs the long sum");
            assert!(((m1 - mean) / mean).abs() < 2e-6, "u = {u}: {m1} vs {mean}");
            assert!(
                ((m2 - second) / second).abs() < 4e-6,
                "u = {u}: {m2} vs {second}"
            );
        }
    }

    #[test]
    fn batched_euler_cdf_matches_per_point_inversion() {
        // `cdf` (Ψ at all Euler abscissae in one pass, one cut for all of them) against the
        // per-s route (`log_laplace_complex` + `euler_inversion`): integer m (the vectorised
        // geometric sum), non-integer m (complex logarithm), m = 1, heights from 0 and a
        // small α (many explicit nodes), on both sides of the CDF's rise.
        let nets = [
            Network::builder().build().unwrap(),
            Network::builder().nakagami(1.0, 1.0).build().unwrap(),
            Network::builder()
                .nakagami(2.7, 1.0)
                .alpha(2.1)
                .build()
                .unwrap(),
            Network::builder()
                .nakagami(7.0, 1.0)
                .alpha(4.5)
                .heights(HeightLaw::Uniform {
                    min: 0.0,
                    max: 200.0,
                })
                .build()
                .unwrap(),
        ];
        let mut worst: f64 = 0.0;
        for net in &nets {
            for u in [0.05, 1.0, 6.0] {
                let (mean, _) = net.interference_mean_var_given(u).unwrap();
                let y_min = 1e-3 * mean;
                let table = InterferenceTable::new(net, u, euler_max_abs_s(y_min)).unwrap();
                for f in [1e-3, 0.03, 0.3, 1.0, 3.0, 30.0] {
                    let y = f * mean;
                    let per_s = euler_inversion(|s| (-table.log_laplace_complex(s)).exp() / s, y);
                    // The 26-term sum itself (`cdf` may go on to more terms where its
                    // truncation estimate is large: `cdf_long`, tested separately).
                    let s = euler_abscissae(y);
                    let psi = table.log_laplace_euler(y);
                    let re: [f64; EULER_POINTS] =
                        std::array::from_fn(|k| ((-psi[k]).exp() / s[k]).re);
                    let batched = euler_combine_checked(&re, y).0;
                    assert!(batched.is_finite() && per_s.is_finite());
                    worst = worst.max((batched - per_s).abs());
                }
            }
        }
        eprintln!("worst |batched − per-s| = {worst:e}");
        // The two differ in rounding order and in the cut (≤ 1e-12 of Ψ): far below the
        // inversion's own ~1e-8.
        assert!(worst < 1e-10, "{worst}");
    }

    #[test]
    fn cantelli_bound_holds_for_the_inverted_cdf() {
        // The coverage pre-check widens only if ½·lost·(1 − U) > tol with U Cantelli's bound;
        // that is safe when F_I(y) ≤ U, checked here against the inversion (accuracy ~1e-8)
        // below the mean, where the bound is used, for the widening nodes' range of u_k and
        // two other networks. Also checks that the bound is not vacuous there (U < 1).
        let nets = [
            Network::builder().build().unwrap(),
            Network::builder()
                .alpha(2.1)
                .nakagami(1.5, 1.0)
                .build()
                .unwrap(),
            Network::builder()
                .alpha(3.6)
                .density_per_km2(8.0)
                .build()
                .unwrap(),
        ];
        let mut worst_margin = f64::INFINITY;
        for net in &nets {
            for u in [0.5, 5.6, 12.0, 30.0, 48.0] {
                let (mean, var) = net.interference_mean_var_given(u).unwrap();
                for frac in [0.2, 0.5, 0.7, 0.8, 0.95] {
                    let y = frac * mean;
                    let table = InterferenceTable::new(net, u, euler_max_abs_s(y)).unwrap();
                    let f = table.cdf(y).unwrap();
                    let upper = var / (var + (mean - y).powi(2));
                    assert!(upper < 1.0);
                    assert!(
                        f <= upper + 1e-8,
                        "u = {u}, y/mean = {frac}: F = {f}, U = {upper}"
                    );
                    worst_margin = worst_margin.min(upper - f);
                }
            }
        }
        eprintln!("smallest Cantelli margin U − F_I = {worst_margin:e}");
    }

    #[test]
    fn u_rule_matches_a_rule_of_three_times_the_nodes() {
        // The 48-node u_k rule against 24 panels × 6 points on the old, wider top
        // k + 12√k + 20 (an independent placement of every node): the paper's k = 4, k = 1 at
        // λ = 16 /km² and m = 1, k = 8 with fixed heights, m = 5, λ = 100 /km². The broad scan
        // (`u_rule_scan`, ignored) gave ≤ 5e-8 here.
        let th: Vec<f64> = (0..21)
            .map(|i| 10f64.powf((-10.0 + 2.0 * f64::from(i)) / 10.0))
            .collect();
        let x_max = 14f64.exp_m1();
        let nets = scan_networks();
        let (mut worst_cov, mut worst_rate): (f64, f64) = (0.0, 0.0);
        for net in [&nets[0], &nets[1], &nets[7]] {
            let eval = |nodes: &[(f64, f64)]| {
                let c = net
                    .exact_over_uk(Want::Coverage(&th), th.len(), InnerRule::Best, nodes)
                    .unwrap();
                let r = net
                    .exact_over_uk(Want::Rate { x_max }, 2, InnerRule::Best, nodes)
                    .unwrap();
                (c, r[0])
            };
            let nodes = net.exact_u_rule();
            assert_eq!(nodes.len(), U_PANELS * U_POINTS);
            let (c, r) = eval(&nodes);
            let (rc, rr) = eval(&net.graded_u_rule(24, 6, 3, (12.0, 20.0)));
            for (a, b) in c.iter().zip(&rc) {
                worst_cov = worst_cov.max((a - b).abs());
            }
            worst_rate = worst_rate.max((r - rr).abs());
        }
        eprintln!("u_k rule vs 144 nodes: coverage {worst_cov:e}, rate {worst_rate:e} nats");
        assert!(worst_cov < 1e-6, "{worst_cov}");
        assert!(worst_rate < 2e-6, "{worst_rate}");
    }

    /// The u_k rule's scan: candidates against a reference of twice the panels, over
    /// −10…30 dB and the truncated rate (x_max = e¹⁴ − 1), printed per network.
    #[test]
    #[ignore = "one-off scan of u_k rules (minutes in release)"]
    fn u_rule_scan() {
        use std::fmt::Write;
        let th: Vec<f64> = (0..21)
            .map(|i| 10f64.powf((-10.0 + 2.0 * f64::from(i)) / 10.0))
            .collect();
        let x_max = 14f64.exp_m1();
        type Cand = (usize, usize, i32, (f64, f64));
        let cands: Vec<Cand> = vec![
            (12, 6, 3, (12.0, 20.0)),
            (8, 6, 3, (8.0, 12.0)),
            (8, 6, 4, (8.0, 12.0)),
            (8, 6, 5, (8.0, 12.0)),
            (10, 6, 3, (8.0, 12.0)),
            (8, 8, 3, (8.0, 12.0)),
            (6, 6, 3, (8.0, 12.0)),
            (5, 6, 3, (8.0, 12.0)),
        ];
        let mut worst = vec![(0.0f64, 0.0f64); cands.len()];
        let pick: Option<usize> = std::env::var("SCAN_NET").ok().map(|v| v.parse().unwrap());
        for (idx, net) in scan_networks().iter().enumerate() {
            if pick.is_some_and(|p| p != idx) {
                continue;
            }
            let eval = |nodes: &[(f64, f64)]| {
                let c = net
                    .exact_over_uk(Want::Coverage(&th), th.len(), InnerRule::Best, nodes)
                    .unwrap();
                let r = net
                    .exact_over_uk(Want::Rate { x_max }, 2, InnerRule::Best, nodes)
                    .unwrap();
                (c, r[0])
            };
            let t0 = std::time::Instant::now();
            let (rc, rr) = eval(&net.graded_u_rule(24, 6, 3, (12.0, 20.0)));
            let mut line = format!(
                "net {idx}: k={} m={} a={} l={:e} h={:?} rate={rr:.6}:",
                net.k(),
                net.fading().m,
                net.alpha(),
                net.lambda(),
                net.heights()
            );
            for (i, &(p, n, g, t)) in cands.iter().enumerate() {
                let (c, r) = eval(&net.graded_u_rule(p, n, g, t));
                let dc = c
                    .iter()
                    .zip(&rc)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                let dr = (r - rr).abs();
                worst[i].0 = worst[i].0.max(dc);
                worst[i].1 = worst[i].1.max(dr);
                let _ = write!(line, " [{p}x{n}g{g}t{}: {dc:.1e} {dr:.1e}]", t.0);
            }
            eprintln!("{line} ({:.1} s)", t0.elapsed().as_secs_f64());
        }
        eprintln!("worst: {worst:?}");
    }

    /// Networks of the u_k rule's checks: k = 1…16, m from 0.5 to 5, α = 2.5 and 4, λ from 1
    /// to 100 /km², fixed heights and a low Hmin.
    fn scan_networks() -> Vec<Network> {
        let b = |k: usize, m: f64, alpha: f64, lambda: f64, h: HeightLaw| {
            Network::builder()
                .k(k)
                .nakagami(m, 1.0)
                .alpha(alpha)
                .density_per_km2(lambda)
                .heights(h)
                .build()
                .unwrap()
        };
        let fixed = HeightLaw::Fixed(100.0);
        let low = HeightLaw::Uniform {
            min: 5.0,
            max: 300.0,
        };
        let paper = HeightLaw::default();
        vec![
            Network::builder().build().unwrap(),
            b(1, 1.0, 4.0, 16.0, paper.clone()),
            b(1, 0.5, 2.5, 100.0, fixed.clone()),
            b(2, 5.0, 4.0, 16.0, low.clone()),
            b(4, 0.5, 2.5, 100.0, fixed.clone()),
            b(4, 2.0, 4.0, 1.0, low.clone()),
            b(8, 1.0, 2.5, 16.0, paper.clone()),
            b(8, 5.0, 4.0, 100.0, fixed.clone()),
            b(16, 2.0, 4.0, 16.0, paper.clone()),
            b(16, 0.5, 2.5, 100.0, low.clone()),
            b(1, 5.0, 2.5, 1.0, low),
            b(2, 1.0, 4.0, 100.0, fixed),
        ]
    }
}
