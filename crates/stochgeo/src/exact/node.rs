//! One conditioning node of the exact route, the same strategy sequence for every channel:
//! the uniform T grid (densities of the per-state scale mixtures, k − 1 FFT convolutions,
//! the memoised F_I lattice, the sums) with its refusals — refine the grid, widen it — and
//! the ln t grid (`exact::logt`) where the uniform grid refuses.

use super::density::{
    ENDPOINT_CORRECTION_TOLERANCE, GridTables, add_nakagami_mixture, convolve_repeatedly,
    trapezoid_mass,
};
use super::lattice::{InterferenceGrid, InterferenceSamples, NOISE_FLOOR_RATIO};
use super::model::{Conditional, Model, StateScales};
use super::sums::{
    NoisySum, TBody, cover_given_uk, ln_t_squared, logistic_convolution, noisy_rate_kernel,
    rate_body, signal_tail_bound,
};
use super::{
    ATOM_SKIP, MAX_T_GRID, RATE_LOW_THRESHOLD, RATE_TRUNCATION_TOLERANCE, RESOLUTION_TOLERANCE,
    T_GRID, TRUNCATION_TOLERANCE, Want,
};
use crate::toolkit::interp::{Hermite, interp};
use crate::toolkit::psi::UPPER_POINT_TAIL;
use crate::toolkit::rate::checked_finite;
use crate::{Error, Result};

/// The number of T-grid cells from t = 0 in which the coverage functional F_I(t²/γ_min) must
/// see no more than [`RESOLUTION_TOLERANCE`] of T's mass: there the densities are held as
/// moments or cell masses and φ may vary within a cell (it varies on the scale of
/// t·(relative spread of I)/2, ≥ a few cells at 32 cells for spreads ≥ 0.2).
const LOW_CELLS: usize = 32;

/// What one grid attempt of the exact route found.
pub(super) enum GridOutcome {
    Done(Vec<f64>),
    /// The amplitude densities are not resolved: refine the grid.
    Refine,
    /// The mass beyond t_max matters at some threshold: widen the grid.
    Widen,
}

/// The per-state grid tables of T's densities (one set per serving amplitude law).
pub(super) type Tables = Vec<GridTables>;

impl Model<'_> {
    /// The grid tables for the route's first T grid, one per link state.
    pub(super) fn tables(&self) -> Tables {
        self.laws
            .iter()
            .map(|l| GridTables::new(T_GRID, l.m))
            .collect()
    }

    /// The values of `want` at the conditioning node x given its conditional laws `cond`
    /// (see [`super::model`]): the uniform T grid, refined (n doubles, ≤ 3 times, to
    /// [`MAX_T_GRID`]) where the densities are not resolved and widened (t_max doubles, ≤ 8
    /// times) where the mass beyond it matters; the ln t grid where the uniform grid refuses,
    /// else a typed error.
    ///
    /// # Errors
    /// [`Error::Quadrature`] when neither grid reaches its accuracy; the tables' errors.
    pub(super) fn node(
        &self,
        want: Want<'_>,
        tabs: &Tables,
        cond: &Conditional,
    ) -> Result<Vec<f64>> {
        self.node_from(want, tabs, cond, T_GRID)
    }

    /// [`Self::node`] with the first uniform grid of `n0` points (the tests compare grids).
    pub(super) fn node_from(
        &self,
        want: Want<'_>,
        tabs: &Tables,
        cond: &Conditional,
        n0: usize,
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
        let (mean, var) = self.grid_signal_moments(cond);
        let t_mom = mean + 14.0 * var.max(0.0).sqrt();
        let y_q = self.upper_point(&cond.interference, 6)?;
        let t_cover = (gmax * (y_q + self.sigma2)).sqrt();
        let mut t_max = t_mom.min(t_cover);
        let fallback = |outcome: GridOutcome, t_max: f64| -> Result<Vec<f64>> {
            // The uniform grid refuses: the grid in ln t where it reaches its accuracy
            // (`exact::logt`, coverage and rate), else this typed error.
            let fallback = match want {
                Want::Coverage(th) => super::logt::coverage_given_uk(self, cond, th, y_q),
                Want::Rate { x_max } => super::logt::rate_given_uk(self, cond, x_max, y_q),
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
        if self.atoms_unresolvable(cond, t_max) {
            return fallback(GridOutcome::Refine, t_max);
        }
        let mut n = n0;
        let mut fi = InterferenceGrid::new();
        // At most three refinements of the grid and eight widenings of t_max.
        let (mut refined, mut widened) = (0, 0);
        loop {
            let may_widen = t_max < t_cover && widened < 8;
            match self.on_grid(
                want,
                (gmin, gmax, y_q),
                (t_max, may_widen, (mean, var)),
                n,
                tabs,
                cond,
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
                    // [`MAX_T_GRID`] the node goes to the ln t grid (`exact::logt`).
                    if matches!(want, Want::Rate { .. }) {
                        n *= 2;
                    }
                }
                outcome => return fallback(outcome, t_max),
            }
        }
    }

    /// Mean and variance of T given the node for the quadrature nodes the grid uses (the
    /// discretised law, finite even where the exact variance is not, e.g. at zero heights):
    /// T = X + Y₁ + … + Y_{k−1}, each a scale mixture over the states' amplitude laws.
    pub(crate) fn grid_signal_moments(&self, cond: &Conditional) -> (f64, f64) {
        let moments = |sc: &StateScales| {
            let mut first = true;
            let (mut m1, mut m2) = (0.0, 0.0);
            for (s, law) in sc.iter().zip(&self.laws) {
                let c1: f64 = s.iter().map(|&(c, w)| w * c).sum();
                let c2: f64 = s.iter().map(|&(c, w)| w * c * c).sum();
                let (a, b) = (law.mean() * c1, law.omega * c2);
                if first {
                    (m1, m2) = (a, b);
                    first = false;
                } else if !s.is_empty() {
                    m1 += a;
                    m2 += b;
                }
            }
            (m1, m2 - m1.powi(2))
        };
        let (mk, vk) = moments(&cond.kth);
        if !cond.has_inner() {
            return (mk, vk);
        }
        let km1 = (self.net.k() - 1) as f64;
        let (mi, vi) = moments(&cond.inner);
        (mk + km1 * mi, vk + km1 * vi)
    }

    /// Whether the k-th and the inner UAVs' amplitude mixtures both hold so much within half
    /// of the finest T cell any attempt from `t_max` can reach (t_max/([`MAX_T_GRID`] − 1))
    /// that the product exceeds [`ATOM_SKIP`]: then every uniform attempt would be refused
    /// for the atoms its convolutions drop at t = 0, and [`Self::node`] goes to the ln t grid
    /// at once. False for k = 1.
    pub(super) fn atoms_unresolvable(&self, cond: &Conditional, t_max: f64) -> bool {
        if !cond.has_inner() {
            return false;
        }
        let half_cell = 0.5 * t_max / (MAX_T_GRID - 1) as f64;
        // The k-th UAV's mixture first (a component per height node): when it holds less
        // than ATOM_SKIP the product does too, and the inner mixture is not summed.
        let kth_mass = self.mass_below(&cond.kth, half_cell);
        kth_mass > ATOM_SKIP && kth_mass * self.mass_below(&cond.inner, half_cell) > ATOM_SKIP
    }

    /// The coverage's truncation check before any inversion: whether the bracket half-width
    /// ½·lost·(1 − F_I(y_end)) at the largest threshold (y_end = t_max²/γ_max − σ², where it
    /// is widest) must exceed [`TRUNCATION_TOLERANCE`], from an upper bound on F_I alone.
    ///
    /// Method: Cantelli's inequality, P(I ≤ μ − a) ≤ σ²/(σ² + a²) for a > 0, with the exact
    /// conditional mean and variance of I (no inversion). When even that bound leaves the
    /// half-width above the tolerance, the check after the inversions would (up to the
    /// ~1e-6 interpolation of F_I) ask for a wider grid too, and this attempt's table and
    /// inversions would be thrown away: at the paper's defaults 37 of the 72 u_k nodes of a
    /// 16-threshold curve widen once, and the bound catches 36 of them (F_I(y_end) there is
    /// 1e-6…0.1, the bound 0.03…0.4). Only the choice of t_max changes, never an accepted
    /// attempt's checks, so a bound that fired wrongly would cost time, not accuracy.
    fn coverage_must_widen(&self, cond: &Conditional, lost: f64, y_end: f64) -> Result<bool> {
        if 0.5 * lost <= TRUNCATION_TOLERANCE {
            return Ok(false);
        }
        let (mean, var) = self.interference_moments(&cond.interference)?;
        if !(mean > 0.0 && var.is_finite() && y_end < mean) {
            return Ok(false);
        }
        let a = mean - y_end;
        let upper = var / (var + a * a);
        Ok(0.5 * lost * (1.0 - upper) > TRUNCATION_TOLERANCE)
    }

    /// T's density on a grid of `n` points, step dt, with the mixtures' resolution checks:
    /// `None` when the grid must be refined, else (f_T, the narrow components' mass, the
    /// atoms' products the convolutions dropped at t = 0).
    fn t_density(
        &self,
        tabs: &Tables,
        n: usize,
        dt: f64,
        cond: &Conditional,
    ) -> Option<(Vec<f64>, f64, f64)> {
        let tabs: Vec<_> = tabs.iter().map(|t| t.with_n(n)).collect();
        // Σ over the states of a per-state mixture's densities on the grid: (grid values,
        // exact mass, endpoint defect, narrow mass).
        let mixture = |sc: &StateScales| {
            let mut out = vec![0.0; n];
            let (mut exact, mut defect, mut narrow) = (0.0, 0.0, 0.0);
            let mut first = true;
            for ((s, law), tab) in sc.iter().zip(&self.laws).zip(&tabs) {
                if s.is_empty() && !first {
                    continue;
                }
                let (e, d, w) =
                    add_nakagami_mixture(&mut out, tab, (law.m, law.omega, law.mean()), dt, s);
                if first {
                    (exact, defect, narrow) = (e, d, w);
                    first = false;
                } else {
                    exact += e;
                    defect += d;
                    narrow += w;
                }
            }
            (out, exact, defect, narrow)
        };
        let (mut f_t, exact_k, defect_k, narrow_k) = mixture(&cond.kth);
        if (trapezoid_mass(&f_t, dt) - exact_k).abs() > RESOLUTION_TOLERANCE
            || defect_k > ENDPOINT_CORRECTION_TOLERANCE
        {
            return None;
        }
        let mut narrow_mass = narrow_k;
        let mut dropped = 0.0;
        if cond.has_inner() {
            let (g_in, exact_in, defect_in, narrow_in) = mixture(&cond.inner);
            if (trapezoid_mass(&g_in, dt) - exact_in).abs() > RESOLUTION_TOLERANCE
                || defect_in > ENDPOINT_CORRECTION_TOLERANCE
            {
                return None;
            }
            narrow_mass += narrow_in;
            // T's mass within a cell of t = 0 that the convolutions drop (their doc comment):
            // beyond the tolerance this grid's T law is wrong, not just coarse. The first step
            // leaves node 0 empty (c_0 = 0, up to rounding), so its product of the two atoms
            // is all of it: checked before the k − 1 FFT convolutions are paid for.
            if (0.5 * dt * f_t[0]) * (0.5 * dt * g_in[0]) > RESOLUTION_TOLERANCE {
                return None;
            }
            let (sum, atom_loss) = convolve_repeatedly(f_t, &g_in, self.net.k() - 1, dt);
            if atom_loss > RESOLUTION_TOLERANCE {
                return None;
            }
            f_t = sum;
            dropped = atom_loss;
        }
        Some((f_t, narrow_mass, dropped))
    }

    /// One attempt of [`Self::node`] on a grid of `n` points over [0, t_max].
    #[allow(clippy::too_many_arguments)]
    pub(super) fn on_grid(
        &self,
        want: Want<'_>,
        (gmin, gmax, y_q): (f64, f64, f64),
        (t_max, may_widen, t_moments): (f64, bool, (f64, f64)),
        n: usize,
        tabs: &Tables,
        cond: &Conditional,
        fi: &mut InterferenceGrid,
    ) -> Result<GridOutcome> {
        let s2 = self.sigma2;
        let dt = t_max / (n - 1) as f64;
        let Some((f_t, narrow_mass, dropped)) = self.t_density(tabs, n, dt, cond) else {
            return Ok(GridOutcome::Refine);
        };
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
        if lost > signal_tail_bound(t_moments, t_max) + self.net.k() as f64 * RESOLUTION_TOLERANCE {
            return Ok(GridOutcome::Refine);
        }
        // `lost` holds the atoms' products the convolutions dropped at t = 0 (≤ the tolerance
        // checked above), which the rate's bracket of the mass beyond t_max puts up to
        // ln(1 + x_max) nats from their true place (SINR ≈ 0), and which no widening
        // recovers: where that could exceed the rate's tolerance (LoS/NLoS mixtures, whose
        // NLoS terms sit within a few cells of t = 0), refine.
        if let Want::Rate { x_max } = want
            && dropped * x_max.ln_1p() > RATE_TRUNCATION_TOLERANCE
        {
            return Ok(GridOutcome::Refine);
        }
        let t_lo = (j_lo as f64 * dt).max(dt);
        // The rate's truncation check before any inversion: G(ln t_max²) ≥ ln(1 + min(t_max²/
        // (y_q + σ²), x_max))·F_I(y_q) with F_I(y_q) ≥ 1 − 2e-8, so the bracket's half-width is
        // at most ½·lost·(ln(1 + x_max) − that); when even this bound exceeds the tolerance
        // while t_max may still grow, widen now — the check after the inversions would
        // (nearly always) ask for it, and the F_I table of this attempt would be thrown away
        // (at the paper's defaults 45 of the 72 u_k nodes widen once). Only the choice of t_max
        // changes; every attempt keeps all its checks, so the accuracy argument is unchanged.
        if let Want::Rate { x_max } = want
            && may_widen
            && y_q.is_finite()
        {
            let g_lower =
                (t_max * t_max / (y_q + s2)).min(x_max).ln_1p() * (1.0 - UPPER_POINT_TAIL);
            if 0.5 * lost * (x_max.ln_1p() - g_lower) > RATE_TRUNCATION_TOLERANCE {
                return Ok(GridOutcome::Widen);
            }
        }
        if matches!(want, Want::Coverage(_))
            && may_widen
            && self.coverage_must_widen(cond, lost, t_max * t_max / gmax - s2)?
        {
            return Ok(GridOutcome::Widen);
        }
        // F_I on the log-y grid ([`InterferenceGrid`]: memoised across this node's attempts).
        // With noise the coverage reads F_I down to y → 0 (t → √(γσ²)): the lattice reaches
        // down to NOISE_FLOOR_RATIO·σ² (or T's own lowest y, if lower).
        let y_range = if s2 > 0.0 {
            let low = t_lo * t_lo / gmax - s2;
            let floor = NOISE_FLOOR_RATIO * s2;
            let low = if low > 0.0 { low.min(floor) } else { floor };
            (
                low.ln(),
                (t_max * t_max / gmin - s2)
                    .max(low * std::f64::consts::E)
                    .ln(),
            )
        } else {
            ((t_lo * t_lo / gmax).ln(), (t_max * t_max / gmin).ln())
        };
        let InterferenceSamples {
            y_lo,
            dy,
            shift,
            cdf,
        } = fi.samples((self, cond), want, y_range, y_q)?;
        // ln t_j², and the upper end of the mass on the grid (the points above j_hi hold
        // < 1e-16 of it: skipped in the sums, error ≤ 1e-16).
        let ln_t2 = ln_t_squared(&tabs[0].with_n(n), dt);
        let mut j_hi = n;
        let mut tail = 0.0;
        for j in (j_lo..n).rev() {
            tail += tw[j] * f_t[j];
            if tail > 1e-16 {
                j_hi = (j + 2).min(n);
                break;
            }
        }
        // P(SIR > g | ·) and the half-width of its truncation bracket.
        let cdf_at = Hermite::new(y_lo, dy, &cdf);
        let body = TBody::new(&tw, &f_t, &ln_t2, j_lo..j_hi);
        let void = self.void_probability(&cond.interference);
        let noisy = NoisySum {
            cdf_at: &cdf_at,
            lattice: (y_lo, dy, cdf.len(), cdf[0], cdf[cdf.len() - 1]),
            body: &body,
            grid: (dt, n),
            sigma2: s2,
            void,
        };
        // (value, half-width); with noise refused (Refine) where F_I held below its lattice
        // could move the value by more than the resolution tolerance.
        let cover = |g: f64| -> Option<(f64, f64)> {
            if s2 > 0.0 {
                let (v, half, below) = noisy.cover(g, (t_max, y_q), lost);
                (below <= RESOLUTION_TOLERANCE).then_some((v, half))
            } else {
                Some(cover_given_uk(&cdf_at, &body, g, (t_max, y_q), lost))
            }
        };
        let finite = |v: f64, what: &'static str| checked_finite(what, v);
        let thresholds = match want {
            Want::Coverage(thresholds) => {
                // With narrow components (moments or cell masses, exact only to second order
                // in dt against a φ that varies on a scale ≫ dt), the coverage functional
                // φ(t) = F_I(t²/γ − σ²) must be resolved where they sit: in the first
                // [`LOW_CELLS`] cells, where φ may rise within a cell when the thresholds
                // and I's spread span more than the grid's range, T must hold no mass that φ
                // sees. (Without narrow components the grid is the densities' trapezoid rule,
                // accepted by the mass check as before.)
                let ln_g = gmin.ln();
                let seen: f64 = (0..LOW_CELLS.min(n))
                    .map(|j| {
                        let t = (j + 1) as f64 * dt;
                        let phi = if s2 > 0.0 {
                            let y = t * t / gmin - s2;
                            if y > 0.0 {
                                interp(y_lo, dy, &cdf, y.ln()).clamp(0.0, 1.0)
                            } else {
                                0.0
                            }
                        } else {
                            let at = 2.0 * t.ln() - ln_g;
                            interp(y_lo, dy, &cdf, at).clamp(0.0, 1.0)
                        };
                        tw[j] * f_t[j].abs() * phi
                    })
                    .sum();
                if narrow_mass > RESOLUTION_TOLERANCE && seen > RESOLUTION_TOLERANCE {
                    return Ok(GridOutcome::Refine);
                }
                thresholds
            }
            Want::Rate { x_max } => {
                let Some((end, end_half)) = cover(x_max) else {
                    return Ok(GridOutcome::Refine);
                };
                let g = if s2 > 0.0 {
                    noisy_rate_kernel(&cdf, (y_lo, dy, shift), s2, x_max)
                } else {
                    logistic_convolution(&cdf, dy, shift)
                };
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
            let Some((v, half)) = cover(g) else {
                return Ok(GridOutcome::Refine);
            };
            if half > TRUNCATION_TOLERANCE {
                return Ok(GridOutcome::Widen);
            }
            out.push(finite(v, "exact conditional coverage")?);
        }
        Ok(GridOutcome::Done(out))
    }
}
