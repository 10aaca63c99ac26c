//! The UAVs of one link state in a region of (r, w) as a quadrature in w = r² + h² (m²): the
//! populations of a link model that the exact route conditions on — the interferers beyond
//! the k-th serving UAV, the inner serving UAVs, the UAVs stronger than a path gain — each
//! with its height average folded into one density in w.
//!
//! The PPP of UAVs has intensity λπ·d(r²)·f_H(h)dh, and a UAV at (r, h) is in state ξ with
//! probability P_ξ(r, h) independently of everything else, so the UAVs of state ξ with
//! r ∈ [r_a, r_b] and w ∈ [w_a, w_b] have intensity λπ·ρ_ξ(w)·dw in w with
//! ρ_ξ(w) = ∫ f_H(h)·P_ξ(√(w − h²), h)·1{r_a² + h² ≤ w ≤ r_b² + h²} dh
//! (for a fixed height H: P_ξ(√(w − H²), H) on its w range). Any integral over the
//! population of a function of w (Ψ(s), counts, the inner UAVs' scale mixture) is then one
//! integral in w, whatever the height law.

use crate::channel::LinkState;
use crate::network::{HeightLaw, Network};
use crate::numerics::cached_gauss_legendre;

/// Gauss–Legendre points per smooth height piece of the height average ρ_ξ(w).
///
/// Why this value: the integrand f_H(h)·P_ξ(√(w − h²), h) is analytic on each piece (the
/// moving end where r = r_a is mapped so that r is smooth in the variable: see
/// [`Populations::density`]); against nested adaptive quadrature of the counts Λ_ξ(G > g)
/// (`tests::counts_match_nested_adaptive_quadrature`) 16 points left ≤ 2e-12 relative.
const HEIGHT_POINTS: usize = 16;

/// The largest panel width in ln w on a piece where the h-range of ρ_ξ moves with w (a
/// ramp, in the variable v = √(w − c)) and where it does not (in ln w): the rules of the
/// paper channel's table (`InterferenceTable::uniform_height_nodes`).
const RAMP_WIDTH: f64 = 0.5;
const FLAT_WIDTH: f64 = 1.0;

/// The heights as the population quadrature sees them.
#[derive(Clone, Debug)]
enum Heights {
    /// Every UAV at this height (m).
    Fixed(f64),
    /// Intervals (m) on which the height density is a polynomial (uniform: one; tabulated:
    /// the knot intervals), with the density itself from the height law.
    Pieces(Vec<(f64, f64)>),
}

/// The populations of a network's link model: its states, heights, disk and density.
#[derive(Clone, Debug)]
pub(crate) struct Populations {
    states: Vec<LinkState>,
    channel: crate::Channel,
    heights: Heights,
    law: HeightLaw,
    /// πλ (per m²).
    pil: f64,
    /// The disk radius R (m).
    radius: f64,
}

/// One population: UAVs of state `state` with r in [`r.0`, `r.1`] and w in [`w.0`, `w.1`]
/// (m, m²; `w.1` may be +∞).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Region {
    pub(crate) state: usize,
    pub(crate) r: (f64, f64),
    pub(crate) w: (f64, f64),
}

impl Populations {
    /// The populations of `net` (a disk: the caller has refused the plane).
    pub(crate) fn new(net: &Network) -> Self {
        let heights = match net.heights() {
            HeightLaw::Uniform { min, max } if max > min => Heights::Pieces(vec![(*min, *max)]),
            HeightLaw::Uniform { min, .. } => Heights::Fixed(*min),
            HeightLaw::Fixed(h) => Heights::Fixed(*h),
            HeightLaw::Tabulated(t) => {
                Heights::Pieces(t.heights().windows(2).map(|w| (w[0], w[1])).collect())
            }
        };
        Self {
            states: net.channel().states(net.alpha(), net.fading().m),
            channel: net.channel().clone(),
            heights,
            law: net.heights().clone(),
            pil: std::f64::consts::PI * net.lambda(),
            radius: net.radius(),
        }
    }

    /// The link states (index ξ of [`Region::state`]).
    pub(crate) fn states(&self) -> &[LinkState] {
        &self.states
    }

    /// The path gain G_ξ(w) = 10^{−η_ξ/10}·w^{−α_ξ/2} of state ξ at w (m²).
    pub(crate) fn gain(&self, state: usize, w: f64) -> f64 {
        self.states[state].path_gain(w)
    }

    /// w*_ξ(g): the w (m²) at which state ξ's path gain is g.
    pub(crate) fn w_star(&self, state: usize, g: f64) -> f64 {
        let s = &self.states[state];
        (s.excess_gain() / g).powf(2.0 / s.alpha())
    }

    /// P(state ξ) at horizontal distance r and height h (m).
    pub(crate) fn probability(&self, state: usize, r: f64, h: f64) -> f64 {
        self.channel.state_probability(state, r, h)
    }

    /// The range of heights (m).
    pub(crate) fn height_range(&self) -> (f64, f64) {
        self.law.range()
    }

    /// The disk radius R (m).
    pub(crate) fn radius(&self) -> f64 {
        self.radius
    }

    /// πλ (per m²).
    pub(crate) fn pil(&self) -> f64 {
        self.pil
    }

    /// The heights where the height density is not smooth (its ends and knots, m).
    pub(crate) fn height_knots(&self) -> Vec<f64> {
        match &self.heights {
            Heights::Fixed(h) => vec![*h],
            Heights::Pieces(p) => {
                let mut v: Vec<f64> = p.iter().map(|x| x.0).collect();
                v.extend(p.last().map(|x| x.1));
                v
            }
        }
    }

    /// ρ_ξ(w) of the population `reg` at w (m²; dimensionless per unit of w, so that
    /// λπ·ρ·dw counts UAVs): see the module documentation.
    ///
    /// Method: for a fixed height, P_ξ at r = √(w − H²); otherwise, on each height piece,
    /// [`HEIGHT_POINTS`]-point Gauss–Legendre over the heights whose r = √(w − h²) lies in
    /// [r_a, r_b], i.e. h ∈ [√(w − r_b²), √(w − r_a²)]. At the upper end r = r_a, and
    /// r = √(w − h²) has a square-root branch point in h there; the map
    /// h = d − (d − c)(1 − s)² makes r smooth in s (r² = (d − h)(d + h) with d − h ∝ (1 − s)²),
    /// so the rule converges geometrically for the analytic P_ξ of the link models.
    pub(crate) fn density(&self, reg: &Region, w: f64) -> f64 {
        if !(w >= reg.w.0 && w <= reg.w.1) {
            return 0.0;
        }
        let (ra2, rb2) = (reg.r.0 * reg.r.0, reg.r.1 * reg.r.1);
        match &self.heights {
            Heights::Fixed(h) => {
                let r2 = w - h * h;
                if r2 < ra2 || r2 > rb2 {
                    return 0.0;
                }
                self.probability(reg.state, r2.max(0.0).sqrt(), *h)
            }
            Heights::Pieces(pieces) => {
                let gl = cached_gauss_legendre(HEIGHT_POINTS);
                let top = (w - ra2).max(0.0).sqrt();
                let bottom = (w - rb2).max(0.0).sqrt();
                let mut sum = 0.0;
                for &(a, b) in pieces {
                    let (c, d) = (a.max(bottom), b.min(top));
                    if d <= c {
                        continue;
                    }
                    let moving_top = d == top;
                    for (s, ws) in gl.on(0.0, 1.0) {
                        let (h, jac) = if moving_top {
                            let q = 1.0 - s;
                            (d - (d - c) * q * q, 2.0 * (d - c) * q)
                        } else {
                            (c + (d - c) * s, d - c)
                        };
                        let r = (w - h * h).max(0.0).sqrt();
                        sum += ws * jac * self.law.pdf(h) * self.probability(reg.state, r, h);
                    }
                }
                sum
            }
        }
    }

    /// The w range (m²) of the population: [max(w_a, r_a² + Hmin²), min(w_b, r_b² + Hmax²)].
    fn w_range(&self, reg: &Region) -> (f64, f64) {
        let (hmin, hmax) = self.height_range();
        let lo = reg.w.0.max(reg.r.0 * reg.r.0 + hmin * hmin);
        let hi = reg.w.1.min(reg.r.1 * reg.r.1 + hmax * hmax);
        (lo, hi)
    }

    /// The quadrature of the population `reg`: nodes (w, mass) in increasing w, mass =
    /// λπ·ρ_ξ(w)·(weight × dw) (a count of UAVs), so that Σ mass·g(w) ≈ E Σ_{UAVs} g(w).
    ///
    /// Method: the w range is cut where ρ_ξ is not smooth (w = r_a² + h², r_b² + h² at every
    /// end and knot h of the height law, and the population's own w limits), each piece into
    /// panels in ln w (width ≤ [`RAMP_WIDTH`] where an end of the h-range moves with w, ≤
    /// [`FLAT_WIDTH`] where it does not), Gauss–Legendre nodes (12, or 8 on panels narrower
    /// than 0.05) in the variable v = √(w − c) on a ramp (c = r_a² or r_b², the branch point
    /// of the moving end √(w − c); for a fixed height c = H², where r = v itself and
    /// P_ξ(r, H) is analytic in r) and in ln w elsewhere — the rules of the paper channel's
    /// table, whose error is measured there (`InterferenceTable::uniform_height_nodes`).
    pub(crate) fn nodes(&self, reg: &Region) -> Vec<(f64, f64)> {
        let (lo, hi) = self.w_range(reg);
        if !(hi > lo && lo > 0.0 && hi.is_finite()) {
            return Vec::new();
        }
        let (ra2, rb2) = (reg.r.0 * reg.r.0, reg.r.1 * reg.r.1);
        let mut kinks = vec![lo, hi];
        for h in self.height_knots() {
            for c in [ra2, rb2] {
                let k = c + h * h;
                if k > lo && k < hi {
                    kinks.push(k);
                }
            }
        }
        kinks.sort_by(f64::total_cmp);
        kinks.dedup();
        let (hmin, hmax) = self.height_range();
        let mut out = Vec::new();
        for pair in kinks.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            if b <= a {
                continue;
            }
            // The branch point of the piece's moving h-limit, if any.
            let mid = 0.5 * (a + b);
            let c = match self.heights {
                Heights::Fixed(h) => Some(h * h),
                Heights::Pieces(_) => {
                    if mid > rb2 + hmin * hmin && mid < rb2 + hmax * hmax {
                        Some(rb2)
                    } else if mid > ra2 + hmin * hmin && mid < ra2 + hmax * hmax {
                        Some(ra2)
                    } else {
                        None
                    }
                }
            };
            self.push_piece(&mut out, reg, (a, b), c);
        }
        out
    }

    /// The nodes of one smooth piece [a, b] of w (m²), ramp variable √(w − c) if `c`.
    fn push_piece(
        &self,
        out: &mut Vec<(f64, f64)>,
        reg: &Region,
        (a, b): (f64, f64),
        c: Option<f64>,
    ) {
        let (x_a, x_b) = (a.ln(), b.ln());
        let max_width = if c.is_some() { RAMP_WIDTH } else { FLAT_WIDTH };
        let panels = ((x_b - x_a) / max_width).ceil().max(1.0) as usize;
        let width = (x_b - x_a) / panels as f64;
        let gl = cached_gauss_legendre(if width < 0.05 { 8 } else { 12 });
        let edge = |k: usize| match k {
            0 => a,
            k if k == panels => b,
            k => (x_a + k as f64 * width).exp(),
        };
        for k in 0..panels {
            let (w_a, w_b) = (edge(k), edge(k + 1));
            match c {
                Some(c) => {
                    for (v, gv) in gl.on((w_a - c).max(0.0).sqrt(), (w_b - c).max(0.0).sqrt()) {
                        let w = c + v * v;
                        let mass = self.pil * self.density(reg, w) * gv * 2.0 * v;
                        if mass > 0.0 {
                            out.push((w, mass));
                        }
                    }
                }
                None => {
                    for (x, gx) in gl.on(w_a.ln(), w_b.ln()) {
                        let w = x.exp();
                        let mass = self.pil * self.density(reg, w) * gx * w;
                        if mass > 0.0 {
                            out.push((w, mass));
                        }
                    }
                }
            }
        }
    }

    /// The mean number of UAVs of the population (Σ of its node masses).
    pub(crate) fn count(&self, reg: &Region) -> f64 {
        self.nodes(reg).iter().map(|n| n.1).sum()
    }
}
