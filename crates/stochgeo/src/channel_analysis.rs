//! The exact route extended to the channels of [`crate::Channel`]: LoS/NLoS links, thermal
//! noise, N-antenna MRT and both association rules (`docs/model.md`, "Channels").
//!
//! Method (the structure of `exact.rs`, re-derived for mixtures):
//! 1. Condition on the k-th serving UAV: u_k = λπr_k² (nearest association) or
//!    v_k = Λ(G > g_k), the mean number of UAVs whose average path gain G = 10^{−η/10}d^{−α}
//!    exceeds the k-th largest g_k (strongest association). Both are Gamma(k, 1): the points
//!    {u} and {v} are unit-rate Poisson processes (for v by the mapping theorem: the path gains
//!    of a PPP with independent marks (h, state) form a PPP on (0, ∞)). Composite Gauss–
//!    Legendre over the Gamma(k) density, 50 nodes on 10 cubically graded panels, truncated at
//!    λπR² (fewer than k UAVs: outage); under the strongest association the panels are split
//!    where the conditional laws jump or kink (`Prepared::strongest_breaks`) and heights are
//!    integrated piecewise between the kinks of the (h, w) region (`Prepared::heights_for`).
//! 2. Given the conditioning variable the k − 1 inner serving UAVs are i.i.d. (uniform in u on
//!    [0, u_k], resp. distributed as the intensity restricted to G > g_k) and independent of the
//!    interferers. Each serving term is c·A with c = √G and A ~ Nakagami(N·m_ξ, N·Ω) (MRT: the
//!    serving gain is Gamma(N m_ξ, Ω/m_ξ)); its law is the exact mixture over (position,
//!    height, state). T's law is kept as exact cell masses (closed-form Gamma tails for integer
//!    N·m, P(M, ·) or mass-rescaled midpoints otherwise), split by the link states of the k
//!    terms: the two pure combinations (all LoS, all NLoS) on grids of their own, the mixed ones
//!    on one shared grid; the (k − 1)-fold convolutions are products of FFT spectra.
//! 3. The interference beyond is a PPP: log E e^{−sI} = −Ψ(s),
//!    Ψ(s) = πλ Σ_ξ E_h ∫ P_ξ(w, h)[1 − (1 + sΩG_ξ(w)/m_ξ)^{−m_ξ}] dw over the interferers' w
//!    range (w = r² + h²), P_ξ the LoS/NLoS probabilities at θ = atan(h/r) (links independent).
//!    Tabulated per height node and state (Gauss–Legendre in ln w); nodes with |s|p < 1e-6 are
//!    summed through the two-term expansion from suffix sums; the 27 Euler abscissae of one y
//!    are evaluated in one pass over the table (`Table::psi_euler`).
//! 4. P(SINR > γ | ·) = E_T F_I(T²/γ − σ²) with F_I by Euler inversion of e^{−Ψ(s)}/s on a log
//!    grid (cubic Hermite in between); F_I(y) = 0 for y ≤ 0, and the void probability
//!    e^{−Ψ(∞)} below the grid (within 1e-9·E[I] of 0). E_T on T's grids of n = 8 192 and 2n
//!    cells: the error is O(dt²) (each term rounded to its cell's midpoint), so the value is the
//!    Richardson extrapolation c₂ₙ + (c₂ₙ − cₙ)/3. The cells where F_I is constant (0, the
//!    void probability, the grid's clamped ends) are summed from prefix sums of the masses.
//!
//! Accuracy (conditional coverage, absolute): ~1e-6, dominated by the grids; self-checks
//! refuse (typed `Quadrature` errors) when T's cell masses miss more than 1e-7 of its law or the
//! Richardson estimate |c₂ₙ − cₙ|/3 exceeds 1e-4. Checked against `exact.rs` (the paper's
//! channel, and two identical link states through the state split) to 2e-5, the closed Laplace
//! route (k = 1, Rayleigh, noise) to 2e-5, grids four times finer to 1e-6 at the extension
//! figure's scenarios, and Monte Carlo within 4σ (`tests/tests/channel.rs`).
//! Only the exact route is extended; other routes, the plane, and zero heights (k > 1 or the
//! strongest association) return typed errors.

use crate::channel::{Association, LinkState};
use crate::network::{HeightLaw, Network, Region};
use crate::numerics::{GaussLegendre, ln_gamma};
use crate::toolkit::amplitude::Scale;
use crate::toolkit::fft::Convolver;
use crate::toolkit::grids::{Y_GRID, y_points_per_unit};
use crate::toolkit::interp::Hermite;
use crate::toolkit::psi::{InterferenceLaw, InterferenceTable};
use crate::toolkit::rate::{
    RATE_TAIL_TOLERANCE, check_rate_tail, checked_probability, checked_rate, threshold_integral,
};
use crate::{Error, Result};
use num_complex::Complex64;
use rayon::prelude::*;

mod coverage;
mod serving;
pub(crate) use coverage::check_channel;
use serving::{
    AmplitudeLaw, GRID_REFINEMENTS, MAX_FINAL_GRID_ERROR, MAX_GRID_ERROR, MAX_Y_POINTS, Piece,
};

/// Cells of T's coarse grids (the fine ones have twice as many; `conditional_coverage`).
const T_GRID: usize = 8192;
/// Conditioning nodes: panels (graded as (i/P)³) × Gauss points.
const U_PANELS: usize = 10;
const U_POINTS: usize = 5;
/// Gauss points of the inner UAVs' u (nearest association).
const INNER_POINTS: usize = 32;
/// Panels in x = ln w: width ≤ 1, 8 Gauss points each.
const PANEL_WIDTH: f64 = 1.0;
const PANEL_POINTS: usize = 8;
/// Height nodes of the tables for a uniform height law.
const TABLE_HEIGHTS: usize = 10;
/// Gauss points per smooth height piece of the strongest association (`Prepared::heights_for`).
const STRONGEST_HEIGHT_POINTS: usize = 16;

/// The link states of the channel (1 for a single-state channel, 2 for LoS/NLoS), from the
/// link model ([`crate::Channel::states`]; probabilities by
/// [`crate::Channel::state_probability`]).
struct States {
    laws: Vec<LinkState>,
}

impl States {
    fn new(net: &Network) -> Self {
        Self {
            laws: net.channel().states(net.alpha(), net.fading().m),
        }
    }
    /// P(state ξ) for a UAV at (r, h).
    fn prob(net: &Network, xi: usize, r: f64, h: f64) -> f64 {
        net.channel().state_probability(xi, r, h)
    }
}

/// Gauss–Legendre nodes (x, weight) on [a, b] in panels of width ≤ [`PANEL_WIDTH`].
fn panels(gl: &GaussLegendre, a: f64, b: f64) -> Vec<(f64, f64)> {
    if b <= a {
        return Vec::new();
    }
    let n = ((b - a) / PANEL_WIDTH).ceil().max(1.0) as usize;
    let width = (b - a) / n as f64;
    (0..n)
        .flat_map(|i| {
            let lo = a + i as f64 * width;
            gl.on(lo, lo + width).collect::<Vec<_>>()
        })
        .collect()
}

/// The per-(height, state) density nodes of UAVs with w = r² + h² in [w_lo, w_hi]:
/// (w, state, weight πλ·wt_h·P_ξ·dw, path gain), integrated in ln w.
struct Prepared<'a> {
    net: &'a Network,
    states: States,
    heights: Vec<(f64, f64)>,
    gl: GaussLegendre,
    pil: f64,
    big_r2: f64,
    /// Cells of T's grids ([`T_GRID`]; the tests refine it).
    t_grid: usize,
    /// Intervals of heights on which the height density is smooth (empty for a fixed height):
    /// the strongest association splits them further where its w-ranges meet h² or R² + h².
    height_pieces: Vec<(f64, f64)>,
    gl_h: GaussLegendre,
}

impl<'a> Prepared<'a> {
    fn new(net: &'a Network) -> Result<Self> {
        let Region::Disk { radius } = net.region() else {
            return Err(Error::InvalidParameter {
                name: "region for the channel analysis",
                value: f64::INFINITY,
                valid: "a disk (the LoS/NLoS, noise and antenna route is implemented on a disk)",
            });
        };
        let heights = match net.heights() {
            HeightLaw::Uniform { min, max } if max > min => GaussLegendre::new(TABLE_HEIGHTS)
                .on(*min, *max)
                .map(|(h, w)| (h, w / (max - min)))
                .collect(),
            other => other.nodes(),
        };
        let height_pieces = match net.heights() {
            HeightLaw::Uniform { min, max } if max > min => vec![(*min, *max)],
            HeightLaw::Tabulated(t) => t.heights().windows(2).map(|w| (w[0], w[1])).collect(),
            _ => Vec::new(),
        };
        Ok(Self {
            net,
            states: States::new(net),
            heights,
            gl: GaussLegendre::new(PANEL_POINTS),
            pil: std::f64::consts::PI * net.lambda(),
            big_r2: radius * radius,
            t_grid: T_GRID,
            height_pieces,
            gl_h: GaussLegendre::new(STRONGEST_HEIGHT_POINTS),
        })
    }

    /// Height quadrature nodes (h, weight·f_H(h)) for integrands over the UAVs of one state
    /// with w = r² + h² in [lo, hi] (strongest association: lo, hi are w*(ξ, g) or 0, ∞).
    ///
    /// Why not the fixed nodes of `heights`: as a function of h, the mass of UAVs with w in
    /// [max(lo, h²), min(hi, R² + h²)] switches branch (kinks) or vanishes (a step) where h² or
    /// R² + h² crosses lo or hi, and the k-th strongest's density in h, f_H(h)·P_ξ(√(w* − h²), h),
    /// stops at h = √w* with a square-root edge. Ten fixed Gauss nodes across such a step
    /// were the 1–2 % disagreement with simulation of the strongest association with a height
    /// spread. Here each smooth piece of f_H is split at √lo, √hi, √(lo − R²), √(hi − R²),
    /// pieces with an empty w-range are dropped, and each remaining piece gets
    /// [`STRONGEST_HEIGHT_POINTS`] Gauss points; a piece that ends at √lo or √hi (r → 0 there)
    /// is mapped by h = d − (d − c)(1 − s)², under which r = √(d² − h²) is smooth in s.
    /// A fixed height returns its one node (the fixed-height route is unchanged).
    fn heights_for(&self, lo: f64, hi: f64) -> Vec<(f64, f64)> {
        if self.height_pieces.is_empty() {
            return self.heights.clone();
        }
        let r2 = self.big_r2;
        // Breakpoints √x, flagged when r = 0 there (x = lo or hi, not x − R²).
        let cuts: Vec<(f64, bool)> = [(lo, true), (hi, true), (lo - r2, false), (hi - r2, false)]
            .into_iter()
            .filter(|&(x, _)| x.is_finite() && x > 0.0)
            .map(|(x, edge)| (x.sqrt(), edge))
            .collect();
        let mut out = Vec::new();
        for &(a, b) in &self.height_pieces {
            let mut pts: Vec<(f64, bool)> = vec![(a, false), (b, false)];
            pts.extend(cuts.iter().copied().filter(|&(c, _)| c > a && c < b));
            pts.sort_by(|x, y| x.0.total_cmp(&y.0));
            for pair in pts.windows(2) {
                let ((c, _), (d, d_edge)) = (pair[0], pair[1]);
                if d <= c {
                    continue;
                }
                let m = 0.5 * (c + d);
                if lo.max(m * m) > hi.min(r2 + m * m) {
                    continue;
                }
                for (s, ws) in self.gl_h.on(0.0, 1.0) {
                    let (h, jac) = if d_edge {
                        (d - (d - c) * (1.0 - s).powi(2), 2.0 * (d - c) * (1.0 - s))
                    } else {
                        (c + (d - c) * s, d - c)
                    };
                    let wt = ws * jac * self.net.heights().pdf(h);
                    if wt > 0.0 {
                        out.push((h, wt));
                    }
                }
            }
        }
        out
    }

    /// [`Self::nodes`] for the strongest association: UAVs of state ξ with w in
    /// [lo(ξ), hi(ξ)], on the heights of [`Self::heights_for`] (states outer, heights inner;
    /// for a fixed height the same nodes in the same order as `nodes`).
    fn nodes_by_state(&self, range: impl Fn(usize) -> (f64, f64)) -> Vec<(f64, usize, f64, f64)> {
        if self.height_pieces.is_empty() {
            return self.nodes(|_, xi| range(xi));
        }
        let mut out = Vec::new();
        for xi in 0..self.states.laws.len() {
            let (lo0, hi0) = range(xi);
            for (h, wt) in self.heights_for(lo0, hi0) {
                self.push_nodes(&mut out, (h, wt), xi, (lo0, hi0));
            }
        }
        out
    }

    /// Appends the nodes (w, ξ, mass, G) of one height node (h, weight) and state ξ with w in
    /// [lo, hi] clipped to the disk's range [h², R² + h²]: Gauss–Legendre panels in ln w.
    fn push_nodes(
        &self,
        out: &mut Vec<(f64, usize, f64, f64)>,
        (h, wt): (f64, f64),
        xi: usize,
        (lo, hi): (f64, f64),
    ) {
        let h2 = h * h;
        let (lo, hi) = (lo.max(h2), hi.min(self.big_r2 + h2));
        if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) || lo <= 0.0 {
            return;
        }
        for (x, gw) in panels(&self.gl, lo.ln(), hi.ln()) {
            let w = x.exp();
            let r = (w - h2).max(0.0).sqrt();
            let mass = self.pil * wt * States::prob(self.net, xi, r, h) * gw * w;
            if mass > 0.0 {
                out.push((w, xi, mass, self.gain(xi, w)));
            }
        }
    }

    fn gain(&self, xi: usize, w: f64) -> f64 {
        self.states.laws[xi].path_gain(w)
    }

    /// Nodes (w, ξ, mass, G) of UAVs with w in [lo(h, ξ), hi(h, ξ)] per height and state.
    fn nodes(&self, range: impl Fn(f64, usize) -> (f64, f64)) -> Vec<(f64, usize, f64, f64)> {
        let mut out = Vec::new();
        for &(h, wt) in &self.heights {
            for xi in 0..self.states.laws.len() {
                self.push_nodes(&mut out, (h, wt), xi, range(h, xi));
            }
        }
        out
    }

    /// The interference law from interferer nodes: one Ψ table per link state, with that
    /// state's Nakagami m and p = Ω·G/m ([`InterferenceTable::from_nodes`]), summed.
    fn table(&self, nodes: &[(f64, usize, f64, f64)]) -> InterferenceLaw {
        let omega = self.net.fading().omega;
        let tables = self
            .states
            .laws
            .iter()
            .enumerate()
            .map(|(xi, law)| {
                let m = law.m();
                let own: Vec<(f64, f64)> = nodes
                    .iter()
                    .filter(|n| n.1 == xi)
                    .map(|&(_, _, mass, g)| (mass, omega * g / m))
                    .collect();
                InterferenceTable::from_nodes(own, m)
            })
            .collect();
        InterferenceLaw::new(tables)
    }

    /// w*(ξ, g): the w at which state ξ's path gain equals g.
    fn w_star(&self, xi: usize, g: f64) -> f64 {
        let s = &self.states.laws[xi];
        (s.excess_gain() / g).powf(2.0 / s.alpha())
    }

    /// Λ(G > g): the mean number of UAVs with average path gain above g.
    fn count_stronger(&self, g: f64) -> f64 {
        self.nodes_by_state(|xi| (0.0, self.w_star(xi, g)))
            .iter()
            .map(|n| n.2)
            .sum()
    }

    /// The conditional law given the conditioning variable `u` (u_k or v_k).
    fn conditional(&self, u: f64) -> Result<(Vec<Scale>, Vec<Scale>, InterferenceLaw)> {
        let k = self.net.k();
        match self.net.channel().association() {
            Association::NearestHorizontal => {
                let lp = self.net.lambda_pi();
                let rk2 = u / lp;
                let mut kth = Vec::new();
                for &(h, wt) in &self.heights {
                    for xi in 0..self.states.laws.len() {
                        let p = States::prob(self.net, xi, rk2.sqrt(), h);
                        if p > 0.0 {
                            let c = self.gain(xi, rk2 + h * h).sqrt();
                            kth.push(Scale {
                                c,
                                w: wt * p,
                                state: xi,
                            });
                        }
                    }
                }
                let mut inner = Vec::new();
                if k > 1 {
                    for (v, wv) in GaussLegendre::new(INNER_POINTS).on(0.0, u) {
                        for &(h, wt) in &self.heights {
                            let r2 = v / lp;
                            for xi in 0..self.states.laws.len() {
                                let p = States::prob(self.net, xi, r2.sqrt(), h);
                                if p > 0.0 {
                                    let c = self.gain(xi, r2 + h * h).sqrt();
                                    inner.push(Scale {
                                        c,
                                        w: wv / u * wt * p,
                                        state: xi,
                                    });
                                }
                            }
                        }
                    }
                }
                let interferers = self.nodes(|h, _| (rk2 + h * h, f64::INFINITY));
                Ok((kth, inner, self.table(&interferers)))
            }
            Association::StrongestAverage => {
                let g = self.gain_for_count(u)?;
                let kth = self.kth_strongest_near(g)?;
                let mut inner = Vec::new();
                if k > 1 {
                    let nodes = self.nodes_by_state(|xi| (0.0, self.w_star(xi, g)));
                    let mass: f64 = nodes.iter().map(|n| n.2).sum();
                    inner = nodes
                        .iter()
                        .map(|&(_, xi, m, gain)| Scale {
                            c: gain.sqrt(),
                            w: m / mass,
                            state: xi,
                        })
                        .collect();
                }
                let interferers = self.nodes_by_state(|xi| (self.w_star(xi, g), f64::INFINITY));
                Ok((kth, inner, self.table(&interferers)))
            }
        }
    }

    /// The law of the k-th strongest UAV given its average path gain g (all its scales are √g):
    /// per state ξ the weight dΛ_ξ/d ln g ∝ E_h[P_ξ(√(w* − h²), h)]·w*/α_ξ over the heights
    /// with h² ≤ w* ≤ R² + h², normalised (the mapping theorem's density of the points of
    /// gain g, split by state).
    ///
    /// # Errors
    /// [`Error::Quadrature`] when no state has mass at g.
    fn kth_strongest(&self, g: f64) -> Result<Vec<Scale>> {
        self.kth_strongest_weights(g)?.ok_or(Error::Quadrature {
            what: "law of the k-th strongest UAV's state",
            value: g,
            error: f64::NAN,
        })
    }

    /// [`Self::kth_strongest`] at g, or where the path-gain density vanishes at g (the end of
    /// a state's gain range: a fixed height with the states' gain ranges apart, where the
    /// conditioning count v maps onto the edge of the gap between them and the NLoS UAVs
    /// straight overhead have P_NLoS ≈ 0) its one-sided limit: the state law at the nearest of
    /// g·(1 ∓ δ), δ = 1e-9, 1e-7, …, 1e-3, with positive density. The state law is piecewise
    /// continuous in g, so this is the value at g's side of the edge; the serving scale stays
    /// √g.
    ///
    /// # Errors
    /// [`Error::Quadrature`] when no state has mass within 1e-3 of g.
    fn kth_strongest_near(&self, g: f64) -> Result<Vec<Scale>> {
        if let Some(kth) = self.kth_strongest_weights(g)? {
            return Ok(kth);
        }
        for delta in [1e-9, 1e-7, 1e-5, 1e-3] {
            for side in [1.0 - delta, 1.0 + delta] {
                if let Some(mut kth) = self.kth_strongest_weights(g * side)? {
                    for s in &mut kth {
                        s.c = g.sqrt();
                    }
                    return Ok(kth);
                }
            }
        }
        self.kth_strongest(g)
    }

    /// The weights of [`Self::kth_strongest`], `None` when every state's density vanishes at g.
    fn kth_strongest_weights(&self, g: f64) -> Result<Option<Vec<Scale>>> {
        let mut kth = Vec::new();
        if self.height_pieces.is_empty() {
            for &(h, wt) in &self.heights {
                let h2 = h * h;
                for xi in 0..self.states.laws.len() {
                    let ws = self.w_star(xi, g);
                    if ws < h2 || ws > self.big_r2 + h2 {
                        continue;
                    }
                    let p = States::prob(self.net, xi, (ws - h2).sqrt(), h);
                    // dΛ/d ln g ∝ P_ξ(w*)·(2/α_ξ)·w*.
                    let w = wt * p * ws / self.states.laws[xi].alpha();
                    if w > 0.0 {
                        kth.push(Scale {
                            c: g.sqrt(),
                            w,
                            state: xi,
                        });
                    }
                }
            }
        } else {
            // The same density with a height spread: per state, E_h over the heights
            // with h² ≤ w* ≤ R² + h² (one weight per state: the scale is √g for all).
            for xi in 0..self.states.laws.len() {
                let ws = self.w_star(xi, g);
                let w: f64 = self
                    .heights_for(ws, ws)
                    .into_iter()
                    .filter(|&(h, _)| h * h <= ws && ws <= self.big_r2 + h * h)
                    .map(|(h, wt)| {
                        let r = (ws - h * h).max(0.0).sqrt();
                        wt * States::prob(self.net, xi, r, h)
                    })
                    .sum::<f64>()
                    * ws
                    / self.states.laws[xi].alpha();
                if w > 0.0 {
                    kth.push(Scale {
                        c: g.sqrt(),
                        w,
                        state: xi,
                    });
                }
            }
        }
        let total: f64 = kth.iter().map(|s| s.w).sum();
        if total.is_nan() {
            return Err(Error::Quadrature {
                what: "law of the k-th strongest UAV's state",
                value: total,
                error: f64::NAN,
            });
        }
        if total <= 0.0 {
            return Ok(None);
        }
        for s in &mut kth {
            s.w /= total;
        }
        Ok(Some(kth))
    }

    /// g_k with Λ(G > g_k) = v, by bisection in ln g (100 halvings, bounded).
    ///
    /// # Errors
    /// v above the total mean count (the conditioning nodes stop at λπR², so only through
    /// rounding of the quadrature).
    fn gain_for_count(&self, v: f64) -> Result<f64> {
        let (hmin, hmax) = self.net.heights().range();
        let laws = &self.states.laws;
        let g_hi = laws
            .iter()
            .map(|s| s.path_gain(hmin * hmin))
            .fold(0.0, f64::max);
        let g_lo = laws
            .iter()
            .map(|s| s.path_gain(self.big_r2 + hmax * hmax))
            .fold(f64::INFINITY, f64::min);
        let (mut lo, mut hi) = (g_lo.ln() - 1e-9, g_hi.ln() + 1e-9);
        let total = self.count_stronger(lo.exp());
        if v > total * (1.0 + 1e-9) {
            return Err(Error::InvalidParameter {
                name: "conditioning count v_k of the strongest association",
                value: v,
                valid: "<= Λ(G > 0), the mean number of UAVs on the disk",
            });
        }
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if self.count_stronger(mid.exp()) > v {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Ok((0.5 * (lo + hi)).exp())
    }
}

#[cfg(test)]
mod tests;
