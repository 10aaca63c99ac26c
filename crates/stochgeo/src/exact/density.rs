//! The law of T | u_k on the uniform grid: Nakagami scale mixtures as densities (with the
//! endpoint correction) or, for narrow components, moments and cell masses; the repeated
//! trapezoid convolutions by the toolkit's FFT convolver.

use super::MAX_T_GRID;
use crate::numerics::{gamma_p, ln_gamma};
use crate::toolkit::fft::Convolver;
use std::sync::OnceLock;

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
pub(super) fn convolve_repeatedly(
    mut f: Vec<f64>,
    g: &[f64],
    times: usize,
    dt: f64,
) -> (Vec<f64>, f64) {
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

/// Σ w·P(c·‖h‖ ≤ x) of a Nakagami scale mixture (pairs (c, w)) at x ≥ 0 (m): the exact
/// mass Σ w·P(m, m·(x/c)²/Ω) (regularised lower incomplete gamma).
pub(super) fn mixture_mass_below(scales: &[(f64, f64)], (m, omega): (f64, f64), x: f64) -> f64 {
    scales
        .iter()
        .filter(|&&(c, w)| w > 0.0 && c > 0.0)
        .map(|&(c, w)| w * gamma_p(m, m * (x / c).powi(2) / omega))
        .sum()
}

/// Relative level below the peak at which an amplitude density is no longer added to the
/// grid going up: beyond it the density falls faster than geometrically (a Gaussian factor),
/// so the remaining mass is below ~1e-16 × a few cells of the peak's, ≲ 1e-16 of the
/// component's mass (a resolved component's sd is ≥ 1 cell) — against the route's 1e-6, and
/// the endpoint correction puts even that back at t = 0. (A floor of 1e-25 gave
/// 20 % more points for m = 2, nothing measurable gained.)
pub(super) const DENSITY_FLOOR: f64 = 1e-16;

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
pub(super) struct GridTables {
    pub(super) n: usize,
    pub(super) m: f64,
    pub(super) ln_j: Vec<f64>,
    pub(super) up: Vec<f64>,
    pub(super) down: Vec<f64>,
    pub(super) finer: OnceLock<Box<GridTables>>,
}

impl GridTables {
    /// The tables for a grid of `n` points: these, or those of a doubling of them (built
    /// once); a fresh set for any other n (not reached by the route: n = T_GRID·2^i).
    pub(super) fn with_n(&self, n: usize) -> std::borrow::Cow<'_, GridTables> {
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

    pub(super) fn new(n: usize, m: f64) -> Self {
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
pub(super) fn add_nakagami_mixture(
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
pub(super) fn out_last(fa: f64, fb: f64, j: usize, n: usize) -> f64 {
    if j == n - 1 { fa } else { fb }
}

/// Components of an amplitude mixture near t = 0 whose standard deviation is below this many
/// T-grid cells are represented by moments or cell masses instead of their density (see
/// [`add_nakagami_mixture`]): there the endpoint correction of the trapezoid rule would be a
/// large share of the component's mass (at m = 1 it is (dt/c)²/6 ≈ 1.3e-2 of it at 4 cells),
/// while the moment and cell-mass representations' errors do not depend on the width.
pub(super) const NARROW_CELLS: f64 = 4.0;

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
pub(super) fn add_narrow_component(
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
pub(super) const ENDPOINT_CORRECTION_TOLERANCE: f64 = 1e-3;

/// Trapezoid mass of grid values with step dt.
pub(super) fn trapezoid_mass(f: &[f64], dt: f64) -> f64 {
    let n = f.len();
    dt * (f.iter().sum::<f64>() - 0.5 * (f[0] + f[n - 1]))
}
