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

use crate::channel::{Association, LinkState, Propagation};
use crate::network::{HeightLaw, Network, Region};
use crate::numerics::{GaussLegendre, ln_gamma};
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
/// Gamma(M, 1) upper quantile used to bound the amplitude: P(X > M + 12√M + 40) < 1e-16.
fn gamma_upper_bound(m: f64) -> f64 {
    m + 12.0 * m.sqrt() + 40.0
}

/// The link states of the channel (1 for a single-state channel, 2 for LoS/NLoS).
struct States {
    laws: Vec<LinkState>,
}

impl States {
    fn new(net: &Network) -> Result<Self> {
        let f = net.fading();
        let laws = match net.channel().propagation() {
            Propagation::Single => vec![LinkState::new(net.alpha(), 0.0, f.m)?],
            Propagation::LosNlos { los, nlos, .. } => vec![*los, *nlos],
        };
        Ok(Self { laws })
    }
    /// P(state ξ) for a UAV at (r, h).
    fn prob(net: &Network, xi: usize, r: f64, h: f64) -> f64 {
        match net.channel().propagation() {
            Propagation::Single => 1.0,
            Propagation::LosNlos { probability, .. } => {
                let p = probability.at(r, h);
                if xi == 0 { p } else { 1.0 - p }
            }
        }
    }
}

/// One scale of a serving term's mixture: the term is c·A, A ~ Nakagami(N m_ξ, NΩ).
#[derive(Clone, Copy)]
struct Scale {
    c: f64,
    w: f64,
    state: usize,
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
            states: States::new(net)?,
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

/// Per-state amplitude law: shape M = N·m, spread Ω_A = N·Ω.
struct AmplitudeLaw {
    shape: f64,
    spread: f64,
    ln_norm: f64,
    mean: f64,
}

impl AmplitudeLaw {
    fn new(m: f64, n: f64, omega: f64) -> Self {
        let shape = n * m;
        let spread = n * omega;
        let ln_norm = 2f64.ln() + shape * shape.ln() - ln_gamma(shape) - shape * spread.ln();
        let mean = (ln_gamma(shape + 0.5) - ln_gamma(shape)).exp() * (spread / shape).sqrt();
        Self {
            shape,
            spread,
            ln_norm,
            mean,
        }
    }
    /// The amplitude's upper bound (quantile 1 − 1e-16).
    fn bound(&self) -> f64 {
        (self.spread * gamma_upper_bound(self.shape) / self.shape).sqrt()
    }
}

/// Non-integer shapes: components spanning fewer cells than this get exact cell masses from
/// P(M, ·) at the cell edges; wider ones midpoint samples rescaled to their exact mass on the
/// grid (the midpoint rule's O(dt²) error is then a redistribution inside the component).
const NARROW_CELLS: f64 = 64.0;
/// Integer shapes up to this get exact cell masses from the closed upper tail (M terms a cell).
const MAX_CLOSED_SHAPE: f64 = 64.0;

/// The exact cell masses P(c·A ∈ [j·dt, (j+1)·dt)), j < n, of the mixture Σ w·law(c·A), A ~
/// Nakagami(M, Ω_A) (mass beyond n·dt is dropped and shows up in the caller's mass check).
///
/// Why masses and not point values of the density: LoS and NLoS scales differ by orders of
/// magnitude, so on a grid sized for the LoS terms an NLoS term may sit inside one cell; a
/// point-sampled density (the trapezoid convolution used before) then loses the product of the
/// half-cell masses at t = 0 in every convolution (12 % in the high-rise 3 km disk of the
/// extension figure), whereas cell masses keep every component's mass exactly.
fn mixture_masses(scales: &[Scale], laws: &[AmplitudeLaw], dt: f64, n: usize) -> Vec<f64> {
    let mut out = vec![0.0; n];
    for s in scales {
        let law = &laws[s.state];
        let (mm, om) = (law.shape, law.spread);
        let x1 = dt / s.c;
        // y = M·A²/Ω_A at the edge j·dt is a·j².
        let a = mm * x1 * x1 / om;
        let peak = (((2.0 * mm - 1.0).max(0.0) * om / (2.0 * mm)).sqrt() / x1) as usize;
        if mm.fract() == 0.0 && mm <= MAX_CLOSED_SHAPE {
            // Q(M, y) = Σ_{i<M} e^{−y} y^i/i! (each term ≤ 1: no overflow), with e^{−a j²} by
            // the recurrence e^{−a(j+1)²} = e^{−a j²}·e^{−a(2j+1)}.
            let e2 = (-2.0 * a).exp();
            let (mut g, mut r) = (1.0f64, (-a).exp());
            let mut q_prev = 1.0;
            for (j, o) in out.iter_mut().enumerate() {
                g *= r;
                r *= e2;
                let y = a * ((j + 1) as f64).powi(2);
                let (mut term, mut q) = (g, g);
                for i in 1..mm as usize {
                    term *= y / i as f64;
                    q += term;
                }
                let q = q.min(1.0);
                *o += s.w * (q_prev - q).max(0.0);
                q_prev = q;
                // Beyond the mode, the rest of the component (< 1e-18 of it) is dropped.
                if q < 1e-18 && j > peak {
                    break;
                }
            }
            continue;
        }
        let cdf = |t: f64| crate::numerics::gamma_p(mm, mm * (t / s.c).powi(2) / om);
        let span = s.c * law.bound() / dt;
        if span < NARROW_CELLS {
            let cells = (span.ceil() as usize + 2).min(n);
            let mut lo = 0.0;
            for (j, o) in out.iter_mut().enumerate().take(cells) {
                let hi = cdf((j + 1) as f64 * dt);
                *o += s.w * (hi - lo).max(0.0);
                lo = hi;
            }
            continue;
        }
        let vals: Vec<f64> = (0..n.min(span.ceil() as usize + 2))
            .map(|j| {
                let x = (j as f64 + 0.5) * x1;
                (law.ln_norm + (2.0 * mm - 1.0) * x.ln() - mm * x * x / om).exp()
            })
            .collect();
        let sum: f64 = vals.iter().sum();
        if sum > 0.0 {
            let scale = s.w * cdf(n as f64 * dt) / sum;
            for (o, v) in out.iter_mut().zip(vals) {
                *o += scale * v;
            }
        }
    }
    out
}

/// The cell masses on [0, n) of the linear convolution whose spectrum (zero-padded to the
/// convolver's L ≥ 2n) is `spec`: round-off negatives (~1e-16) clamped to 0. A product of
/// several spectra wraps around only the mass beyond L·dt, which the caller's mass check of
/// the masses on [0, n) bounds.
fn masses_from_spectrum(conv: &mut Convolver, mut spec: Vec<Complex64>, n: usize) -> Vec<f64> {
    let norm = 1.0 / conv.len() as f64;
    conv.inverse(&mut spec)[..n]
        .iter()
        .map(|z| (z.re * norm).max(0.0))
        .collect()
}

/// One part of T's law: cell masses on [j·dt, (j+1)·dt) of the sum of k amplitudes, each term
/// rounded to its cell's midpoint, so that cell j stands for t_j = (j + k/2)·dt.
struct Piece {
    masses: Vec<f64>,
    dt: f64,
}

/// State combinations of the serving set lighter than this are left out (their mass shows in
/// the mass check).
const MIN_PIECE_WEIGHT: f64 = 1e-15;

/// The largest 1 − Σ(cell masses) of T's law accepted (a self-check of the grids' span: with
/// exact cell masses nothing else loses mass). The coverage error it allows is of the same
/// order, far below the route's stated accuracy.
const MAX_MASS_DEFECT: f64 = 1e-7;

/// The largest Richardson estimate |c₂ₙ − cₙ|/3 of the fine grid's coverage error accepted
/// at a grid size (observed ≤ 2e-5 at n = 8 192 over the extension figure's scenarios; the
/// extrapolated value, one order higher, is then accurate to ~1e-6). Above it the grid is
/// refined ([`GRID_REFINEMENTS`]); 1e-4 was accepted without refinement before.
const MAX_GRID_ERROR: f64 = 1e-5;

/// How often [`Prepared::conditional_coverage`] doubles T's grid before its typed error
/// (8 192 → 65 536 coarse cells: heights near 0 with the strongest association need three).
const GRID_REFINEMENTS: usize = 3;

/// The most F_I inversions of one conditioning node's grid (a bound on the work: 128 points
/// per unit over 128 units of ln y).
const MAX_Y_POINTS: usize = 16_384;

impl Prepared<'_> {
    /// T's law given the conditional serving laws, as [`Piece`]s on their own grids.
    ///
    /// With two link states, the serving set is split by the states of its k terms: the two
    /// *pure* combinations (the k-th and all k − 1 inner terms in state ξ, weight
    /// p_ξ·q_ξ^{k−1}) each get a grid spanning that state alone, so that an all-NLoS set, tens of
    /// dB weaker than a LoS one, is resolved on its own scale; every *mixed* combination shares
    /// one grid spanning both states (in it, a LoS term sets the scale). On each grid the
    /// (k − 1)-fold convolution is a product of spectra: mixed = Σ_s p_s F_s·(Q^{k−1} −
    /// (q_s G_s)^{k−1}), Q = q₀G₀ + q₁G₁ (binomial over the inner states, pure term removed).
    fn serving_law(
        &self,
        kth: &[Scale],
        inner: &[Scale],
        laws: &[AmplitudeLaw],
        cells: usize,
    ) -> Result<[Vec<Piece>; 2]> {
        let kin = self.net.k() - 1;
        let ns = laws.len();
        // Span of a grid: mean + 16 sd of T, and at least twice the largest single term's bound.
        let t_max = |kg: &[Scale], ig: &[Scale]| {
            let moments = |sc: &[Scale]| {
                sc.iter().fold((0.0, 0.0, 0.0f64), |(m1, m2, b), s| {
                    let l = &laws[s.state];
                    (
                        m1 + s.w * s.c * l.mean,
                        m2 + s.w * s.c * s.c * l.spread,
                        b.max(s.c * l.bound()),
                    )
                })
            };
            let (km1, km2, kb) = moments(kg);
            let (im1, im2, ib) = moments(ig);
            let n = kin as f64;
            let mean = km1 + n * im1;
            let var = (km2 - km1 * km1).max(0.0) + n * (im2 - im1 * im1).max(0.0);
            (mean + 16.0 * var.sqrt()).max(2.0 * kb.max(if kin > 0 { ib } else { 0.0 }))
        };
        // Scales of one state, normalised, with their total weight.
        let split = |sc: &[Scale], xi: usize| {
            let v: Vec<Scale> = sc.iter().filter(|s| s.state == xi).copied().collect();
            let w: f64 = v.iter().map(|s| s.w).sum();
            let v = if w > 0.0 {
                v.into_iter().map(|s| Scale { w: s.w / w, ..s }).collect()
            } else {
                Vec::new()
            };
            (v, w)
        };
        let kth_by: Vec<(Vec<Scale>, f64)> = (0..ns).map(|xi| split(kth, xi)).collect();
        let inner_by: Vec<(Vec<Scale>, f64)> = (0..ns)
            .map(|xi| {
                if kin > 0 {
                    split(inner, xi)
                } else {
                    (Vec::new(), 1.0)
                }
            })
            .collect();
        // Both resolutions at once: the coarse grid (cells) has twice the fine grid's step over
        // the same span, so a component's coarse cell masses are sums of fine pairs.
        let mut spectra = [Convolver::new(cells), Convolver::new(2 * cells)];
        let masses = |sc: &[Scale], dt_fine: f64| {
            let fine = mixture_masses(sc, laws, dt_fine, 2 * cells);
            let coarse: Vec<f64> = fine.chunks(2).map(|c| c[0] + c[1]).collect();
            [coarse, fine]
        };
        let powk = |z: Complex64| z.powu(kin as u32);
        let mut pieces: [Vec<Piece>; 2] = [Vec::new(), Vec::new()];
        let mut pure_weight = 0.0;
        for xi in 0..ns {
            let ((kg, p), (ig, q)) = (&kth_by[xi], &inner_by[xi]);
            let w = if ns == 1 { 1.0 } else { p * q.powi(kin as i32) };
            pure_weight += w;
            if w < MIN_PIECE_WEIGHT {
                continue;
            }
            let dt_fine = t_max(kg, ig) / (2 * cells) as f64;
            let f = masses(kg, dt_fine);
            let g = (kin > 0).then(|| masses(ig, dt_fine));
            for r in 0..2 {
                let mut spec = spectra[r].spectrum(&f[r]);
                match &g {
                    Some(g) => {
                        let g = spectra[r].spectrum(&g[r]);
                        for (x, y) in spec.iter_mut().zip(&g) {
                            *x *= powk(*y) * w;
                        }
                    }
                    None => spec.iter_mut().for_each(|x| *x *= w),
                }
                let n = cells * (r + 1);
                pieces[r].push(Piece {
                    masses: masses_from_spectrum(&mut spectra[r], spec, n),
                    dt: dt_fine * (2 - r) as f64,
                });
            }
        }
        if ns == 2 && kin > 0 && 1.0 - pure_weight >= MIN_PIECE_WEIGHT {
            let dt_fine = t_max(kth, inner) / (2 * cells) as f64;
            let fm: Vec<[Vec<f64>; 2]> = kth_by.iter().map(|(s, _)| masses(s, dt_fine)).collect();
            let gm: Vec<[Vec<f64>; 2]> = inner_by.iter().map(|(s, _)| masses(s, dt_fine)).collect();
            let (p, q) = ([kth_by[0].1, kth_by[1].1], [inner_by[0].1, inner_by[1].1]);
            for r in 0..2 {
                let f: Vec<Vec<Complex64>> =
                    fm.iter().map(|m| spectra[r].spectrum(&m[r])).collect();
                let g: Vec<Vec<Complex64>> =
                    gm.iter().map(|m| spectra[r].spectrum(&m[r])).collect();
                let spec = (0..f[0].len())
                    .map(|i| {
                        let (g0, g1) = (g[0][i] * q[0], g[1][i] * q[1]);
                        let all = powk(g0 + g1);
                        f[0][i] * p[0] * (all - powk(g0)) + f[1][i] * p[1] * (all - powk(g1))
                    })
                    .collect();
                let n = cells * (r + 1);
                pieces[r].push(Piece {
                    masses: masses_from_spectrum(&mut spectra[r], spec, n),
                    dt: dt_fine * (2 - r) as f64,
                });
            }
        }
        for ps in &pieces {
            let mass: f64 = ps.iter().map(|p| p.masses.iter().sum::<f64>()).sum();
            // A deficit means a grid too short (or a left-out combination); an excess, round-off.
            if !(1.0 - mass < MAX_MASS_DEFECT && mass - 1.0 < 1e-9) {
                return Err(Error::Quadrature {
                    what: "channel route: mass of the serving amplitude's law on its grids",
                    value: mass,
                    error: (1.0 - mass).abs(),
                });
            }
        }
        Ok(pieces)
    }

    /// P(SINR > γ | u) for each threshold: the Richardson-extrapolated value of T's grids of
    /// n and 2n cells, accepted when the estimate |c₂ₙ − cₙ|/3 of the fine grid's error is
    /// ≤ [`MAX_GRID_ERROR`] at every threshold; otherwise n doubles, up to
    /// [`GRID_REFINEMENTS`] times, then a typed error.
    ///
    /// # Errors
    /// [`Error::Quadrature`] when the grid does not converge; the conditional laws' errors.
    fn conditional_coverage(&self, u: f64, thresholds: &[f64]) -> Result<Vec<f64>> {
        let conditional = self.conditional(u)?;
        let mut cells = self.t_grid;
        let mut worst = f64::NAN;
        for _ in 0..=GRID_REFINEMENTS {
            let (values, err) = self.coverage_on_grid(&conditional, thresholds, cells)?;
            if err <= MAX_GRID_ERROR {
                return Ok(values);
            }
            worst = err;
            cells *= 2;
        }
        Err(Error::Quadrature {
            what: "channel route: coverage on T's grid (Richardson error estimate after the refinements)",
            value: u,
            error: worst,
        })
    }

    /// One attempt of [`Self::conditional_coverage`] on T's grids of `cells` and 2·`cells`:
    /// the extrapolated values and the largest error estimate.
    fn coverage_on_grid(
        &self,
        (kth, inner, table): &(Vec<Scale>, Vec<Scale>, InterferenceLaw),
        thresholds: &[f64],
        cells: usize,
    ) -> Result<(Vec<f64>, f64)> {
        let ch = self.net.channel();
        let n_ant = ch.antennas() as f64;
        let omega = self.net.fading().omega;
        let sigma2 = ch.normalized_noise();
        let laws: Vec<AmplitudeLaw> = self
            .states
            .laws
            .iter()
            .map(|s| AmplitudeLaw::new(s.m(), n_ant, omega))
            .collect();
        // T's law on grids of n and 2n cells: the coverage converges as dt² (cell-midpoint
        // rounding of each term, a variance k·dt²/12), so c₂ₙ + (c₂ₙ − cₙ)/3 removes the leading
        // term and |c₂ₙ − cₙ|/3 estimates the error of c₂ₙ (checked below).
        let [coarse, fine] = self.serving_law(kth, inner, &laws, cells)?;
        let half_k = 0.5 * self.net.k() as f64;
        // The first cell of each piece below which its mass is < 1e-14 (skipped).
        let first = |p: &Piece| {
            let mut cum = 0.0;
            p.masses
                .iter()
                .position(|&m| {
                    cum += m;
                    cum > 1e-14
                })
                .unwrap_or(0)
        };
        let t_lo = coarse
            .iter()
            .chain(&fine)
            .map(|p| (first(p) as f64 + half_k) * p.dt)
            .fold(f64::INFINITY, f64::min);
        let t_max = coarse
            .iter()
            .chain(&fine)
            .map(|p| (p.masses.len() as f64 + half_k) * p.dt)
            .fold(0.0, f64::max);
        let pos: Vec<f64> = thresholds.iter().copied().filter(|&g| g > 0.0).collect();
        if pos.is_empty() {
            return Ok((vec![1.0; thresholds.len()], 0.0));
        }
        let (gmin, gmax) = pos
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &g| (a.min(g), b.max(g)));
        let void = (-table.count()).exp();
        let (e_i, var_i) = table.moments();
        let y_floor = 1e-9 * e_i;
        let y_lo = (t_lo * t_lo / gmax - sigma2).max(y_floor);
        let y_hi = (t_max * t_max / gmin - sigma2).max(y_lo * std::f64::consts::E);
        // Trim the grid to where F_I moves: decades around E[I] until F_I is within 1e-9 of
        // its void probability (below) or of 1 (above); F_I is monotone, so beyond those the
        // clamped ends are within 1e-9 (at most 12 extra inversions each way).
        let (mut y_lo, mut y_hi) = (y_lo, y_hi);
        if e_i > 0.0 {
            let mut y = e_i;
            for _ in 0..12 {
                y *= 10.0;
                if y >= y_hi || table.cdf(y)? > 1.0 - 1e-9 {
                    y_hi = y_hi.min(y);
                    break;
                }
            }
            let mut y = e_i;
            for _ in 0..12 {
                y /= 10.0;
                if y <= y_lo || table.cdf(y)? < void + 1e-9 {
                    y_lo = y_lo.max(y);
                    break;
                }
            }
            y_hi = y_hi.max(y_lo * std::f64::consts::E);
        }
        // Without interferers (E[I] = 0: e.g. the strongest association's far conditioning
        // counts) F_I = 1 on y > 0 and the sums below never read the grid: a placeholder.
        let (ly_lo, ly_hi) = if e_i > 0.0 {
            (y_lo.ln(), y_hi.ln())
        } else {
            (0.0, 1.0)
        };
        // The exact route's lattice rule: ≥ 8 points per unit of ln y, more where I is
        // concentrated about its mean (the Hermite error grows like (step/width)⁴).
        let per_unit = y_points_per_unit(e_i, var_i);
        let span = (ly_hi - ly_lo) * per_unit;
        if !(span.is_finite() && span <= MAX_Y_POINTS as f64) {
            return Err(Error::Quadrature {
                what: "channel route: the F_I grid in ln y would exceed its point budget",
                value: span,
                error: f64::NAN,
            });
        }
        let ny = span.ceil().max(Y_GRID as f64) as usize;
        let dy = (ly_hi - ly_lo) / (ny - 1) as f64;
        let cdf: Vec<f64> = if e_i > 0.0 {
            (0..ny)
                .map(|i| {
                    let v = table.cdf((ly_lo + i as f64 * dy).exp())?;
                    checked_probability("channel route: F_I on its grid", v)
                })
                .collect::<Result<_>>()?
        } else {
            vec![1.0; ny]
        };
        // E_T F_I(T²/g − σ²) per piece. y_j = t_j²/g − σ² increases with j, so the cells split
        // into runs where F_I is one constant — 0 (y ≤ 0), the void probability (y < y_floor),
        // the clamped ends of the grid — summed from prefix sums of the masses, and the run
        // inside the grid, the only one that needs the interpolant (cubic Hermite with the
        // slopes computed once: the values of `interp`, to rounding).
        let cdf_at = Hermite::new(ly_lo, dy, &cdf);
        let (below, above) = (cdf[0], cdf[ny - 1]);
        let prefix: Vec<Vec<f64>> = [&coarse, &fine]
            .iter()
            .flat_map(|ps| ps.iter())
            .map(|p| {
                let mut acc = 0.0;
                std::iter::once(0.0)
                    .chain(p.masses.iter().map(|&m| {
                        acc += m;
                        acc
                    }))
                    .collect()
            })
            .collect();
        let sum = |pieces: &[Piece], pre: &[Vec<f64>], g: f64| -> f64 {
            pieces
                .iter()
                .zip(pre)
                .map(|(p, pre)| {
                    let y_of = |j: usize| {
                        let t = (j as f64 + half_k) * p.dt;
                        t * t / g - sigma2
                    };
                    let n = p.masses.len();
                    // The first cell at or after `from` where `reached(y_j)` holds (y_j
                    // increases with j, so `reached` switches once).
                    let first_at = |from: usize, reached: &dyn Fn(f64) -> bool| {
                        let (mut lo, mut hi) = (from, n);
                        while lo < hi {
                            let mid = lo + (hi - lo) / 2;
                            if reached(y_of(mid)) {
                                hi = mid;
                            } else {
                                lo = mid + 1;
                            }
                        }
                        lo
                    };
                    let lowest = first(p);
                    let a = first_at(lowest, &|y| y > 0.0);
                    let base = if e_i <= 0.0 {
                        pre[n] - pre[a]
                    } else {
                        let b = first_at(a, &|y| y >= y_floor);
                        let c = first_at(b, &|y| y >= y_lo);
                        let d = first_at(c, &|y| y >= y_hi);
                        let run = |lo: usize, hi: usize| pre[hi] - pre[lo];
                        let inside: f64 = (c..d)
                            .map(|j| p.masses[j] * cdf_at.eval(y_of(j).ln()).clamp(0.0, 1.0))
                            .sum();
                        void * run(a, b) + below * run(b, c) + inside + above * run(d, n)
                    };
                    if sigma2 <= 0.0 {
                        return base;
                    }
                    // With noise F_I(t²/g − σ²) jumps at t* = √(gσ²), from 0 to at least the
                    // void probability (to 1 without interferers). Counted per cell at its
                    // lattice point, the jump gives an O(dt) sawtooth in g (T's cells are a
                    // lattice), which the Richardson step then misjudges; as in the rest of
                    // the sum, each cell's mass stands for a uniform spread over
                    // [t_j − dt/2, t_j + dt/2), so the cell holding t* counts only its share
                    // above t* (at F's value at the cell's top): second order in dt again.
                    let t_star = (g * sigma2).sqrt();
                    let cell = (t_star / p.dt - half_k + 0.5).floor();
                    if !(cell >= lowest as f64 && cell < n as f64) {
                        return base;
                    }
                    let cj = cell as usize;
                    let value_at = |y: f64| {
                        if y <= 0.0 {
                            0.0
                        } else if e_i <= 0.0 {
                            1.0
                        } else if y < y_floor {
                            void
                        } else if y < y_lo {
                            below
                        } else if y >= y_hi {
                            above
                        } else {
                            cdf_at.eval(y.ln()).clamp(0.0, 1.0)
                        }
                    };
                    let top = (cell + half_k + 0.5) * p.dt;
                    let share = ((top - t_star) / p.dt).clamp(0.0, 1.0);
                    let counted = p.masses[cj] * value_at(y_of(cj));
                    base - counted + p.masses[cj] * value_at(top * top / g - sigma2) * share
                })
                .sum()
        };
        let (pre_coarse, pre_fine) = prefix.split_at(coarse.len());
        let mut worst: f64 = 0.0;
        let values = thresholds
            .iter()
            .map(|&g| {
                if g <= 0.0 {
                    return 1.0;
                }
                let (c1, c2) = (sum(&coarse, pre_coarse, g), sum(&fine, pre_fine, g));
                let err = (c2 - c1).abs() / 3.0;
                worst = if err.is_nan() {
                    f64::NAN
                } else {
                    worst.max(err)
                };
                c2 + (c2 - c1) / 3.0
            })
            .collect();
        Ok((values, worst))
    }

    /// Conditioning nodes (u, weight) on [0, min(k + 12√k + 20, λπR²)]: [`U_PANELS`] panels
    /// graded as (i/P)³, [`U_POINTS`] Gauss points each; under the strongest association a
    /// panel is split at every breakpoint of [`Self::strongest_breaks`].
    ///
    fn u_nodes(&self) -> Vec<(f64, f64)> {
        let kf = self.net.k() as f64;
        let u_top = (kf + 12.0 * kf.sqrt() + 20.0).min(self.net.mean_count());
        let gl = GaussLegendre::new(U_POINTS);
        let edge = |i: usize| u_top * (i as f64 / U_PANELS as f64).powi(3);
        let breaks = self.strongest_breaks(u_top);
        let mut out = Vec::new();
        for p in 0..U_PANELS {
            let (a, b) = (edge(p), edge(p + 1));
            let mut pts = vec![a];
            pts.extend(breaks.iter().copied().filter(|&v| v > a && v < b));
            pts.push(b);
            for w in pts.windows(2) {
                out.extend(gl.on(w[0], w[1]));
            }
        }
        out
    }

    /// Under the strongest association, the conditioning counts v in (0, u_top) at which the
    /// conditional laws given v are not smooth (sorted; empty for the nearest association).
    ///
    /// Why: the k-th strongest's state law and the serving/interferer laws given g = g(v) are
    /// integrals over the (h, w) region of each state cut by w = w*(g). That region changes
    /// shape when w* passes h² or R² + h² at an end (or knot) of the height law: the
    /// LoS-or-NLoS weight of the k-th strongest then jumps (fixed height) or kinks (a spread).
    /// Where the states' gain ranges do not overlap — high-rise urban, where NLoS links are
    /// ~30 dB down — the k-th strongest switches from LoS to NLoS at v = Λ_LoS(disk), inside
    /// the Gamma(k) mass, and 5 Gauss points across that step were the 1–2 % disagreement with
    /// simulation recorded in docs/reproduction.md. The breakpoints are
    /// v = Λ(G > G_ξ(w)) for w ∈ {h², R² + h²}, h the ends and knots of the height law.
    fn strongest_breaks(&self, u_top: f64) -> Vec<f64> {
        if self.net.channel().association() != Association::StrongestAverage {
            return Vec::new();
        }
        let (hmin, hmax) = self.net.heights().range();
        let mut hs = vec![hmin, hmax];
        hs.extend(self.height_pieces.iter().map(|p| p.0));
        let mut out: Vec<f64> = Vec::new();
        for xi in 0..self.states.laws.len() {
            for &h in &hs {
                for w in [h * h, self.big_r2 + h * h] {
                    if w <= 0.0 {
                        continue;
                    }
                    let v = self.count_stronger(self.gain(xi, w));
                    if v > 0.0 && v < u_top {
                        out.push(v);
                    }
                }
            }
        }
        out.sort_by(f64::total_cmp);
        out.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * b.abs());
        out
    }

    /// E over the conditioning variable ~ Gamma(k, 1) on [0, min(top, λπR²)].
    fn coverage_curve(&self, thresholds: &[f64]) -> Result<Vec<f64>> {
        let kf = self.net.k() as f64;
        let lg = ln_gamma(kf);
        let u_nodes = self.u_nodes();
        let per_node: Vec<Result<Vec<f64>>> = u_nodes
            .par_iter()
            .map(|&(u, _)| self.conditional_coverage(u, thresholds))
            .collect();
        let mut total = vec![0.0; thresholds.len()];
        for (&(u, w), c) in u_nodes.iter().zip(per_node) {
            let d = ((kf - 1.0) * u.ln() - u - lg).exp();
            for (t, ci) in total.iter_mut().zip(c?) {
                *t += w * d * ci;
            }
        }
        Ok(total.into_iter().map(|x| x.clamp(0.0, 1.0)).collect())
    }
}

/// What the channel route needs beyond the exact route's domain (checked by the evaluator):
/// heights above 0 where the serving path gains would be unbounded.
///
/// # Errors
/// [`Error::InvalidParameter`] for zero heights with k > 1 or the strongest association.
pub(crate) fn check_channel(net: &Network) -> Result<()> {
    let hmin = net.heights().range().0;
    let zero_h = hmin == 0.0;
    if zero_h && (net.k() > 1 || net.channel().association() == Association::StrongestAverage) {
        return Err(Error::InvalidParameter {
            name: "Hmin (m) for the channel route",
            value: 0.0,
            valid: "> 0 when k > 1 or with the strongest association (unbounded path gains)",
        });
    }
    Ok(())
}

/// The top of the rate's threshold integral in t = ln(1 + x): 20 (SIR, 87 dB), or with noise
/// ln(1 + T_max²/σ²) rounded up (clamped to [1, 60]), T_max the sum of k amplitude bounds
/// (quantile 1 − 1e-16) at the largest path gain (overhead at Hmin): SINR ≤ T²/σ².
fn rate_top(net: &Network) -> Result<u32> {
    let sigma2 = net.channel().normalized_noise();
    if sigma2 == 0.0 {
        return Ok(20);
    }
    let laws = States::new(net)?.laws;
    let hmin = net.heights().range().0.max(1e-3);
    let g_max = laws
        .iter()
        .map(|s| s.path_gain(hmin * hmin))
        .fold(0.0, f64::max);
    let n = net.channel().antennas() as f64;
    let b = laws
        .iter()
        .map(|s| AmplitudeLaw::new(s.m(), n, net.fading().omega).bound())
        .fold(0.0, f64::max);
    let t = net.k() as f64 * g_max.sqrt() * b;
    Ok((t * t / sigma2).ln_1p().clamp(1.0, 60.0).ceil() as u32)
}

impl Network {
    /// Coverage P(SINR > γ) at linear thresholds for a non-default channel (exact route; the
    /// evaluator has checked the domain).
    ///
    /// # Errors
    /// The plane, numerical self-checks.
    pub(crate) fn channel_coverage(&self, thresholds: &[f64]) -> Result<Vec<f64>> {
        Prepared::new(self)?.coverage_curve(thresholds)
    }

    /// Ergodic rate E[ln(1 + SINR)] (nats) for a non-default channel: the toolkit's threshold
    /// integral R = ∫₀^{τ_end} P(SINR > e^τ − 1) dτ ([`threshold_integral`]: panels graded
    /// towards τ = 0, unit panels above, all thresholds in one pass) with its tail check:
    /// τ_end = 20 (SIR, 87 dB), extended to 50 when P(SINR > e^20 − 1) > 1e-6, or with noise
    /// the largest SINR on T's grid ([`rate_top`]); refused when the coverage at τ_end is still
    /// above 1e-6. Accuracy: that of the coverage times τ_end plus ≤ 1e-7 nats of quadrature.
    ///
    /// # Errors
    /// As [`Self::channel_coverage`]; [`Error::Quadrature`] when the tail is not resolved.
    pub(crate) fn channel_ergodic_rate(&self) -> Result<f64> {
        let prep = Prepared::new(self)?;
        let t_top = rate_top(self)?;
        let curve = |th: &[f64]| prep.coverage_curve(th);
        let (mut rate, mut tail) = threshold_integral(t_top, curve)?;
        if tail > RATE_TAIL_TOLERANCE && t_top < 50 {
            (rate, tail) = threshold_integral(50, curve)?;
        }
        check_rate_tail(
            "channel ergodic rate: P(SINR > e^τ_end − 1) is above 1e-6, the tail is not resolved",
            tail,
        )?;
        checked_rate("channel ergodic rate", rate)
    }
}

#[cfg(test)]
mod tests;
