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
//!    λπR² (fewer than k UAVs: outage).
//! 2. Given the conditioning variable the k − 1 inner serving UAVs are i.i.d. (uniform in u on
//!    [0, u_k], resp. distributed as the intensity restricted to G > g_k) and independent of the
//!    interferers. Each serving term is c·A with c = √G and A ~ Nakagami(N·m_ξ, N·Ω) (MRT: the
//!    serving gain is Gamma(N m_ξ, Ω/m_ξ)); its density is the exact mixture over (position,
//!    height, state); T's density on a grid by k − 1 FFT trapezoid convolutions.
//! 3. The interference beyond is a PPP: log E e^{−sI} = −Ψ(s),
//!    Ψ(s) = πλ Σ_ξ E_h ∫ P_ξ(w, h)[1 − (1 + sΩG_ξ(w)/m_ξ)^{−m_ξ}] dw over the interferers' w
//!    range (w = r² + h²), P_ξ the LoS/NLoS probabilities at θ = atan(h/r) (links independent).
//!    Tabulated per height node and state (Gauss–Legendre in ln w); nodes with |s|p < 1e-6 are
//!    summed through the two-term expansion from suffix sums.
//! 4. P(SINR > γ | ·) = E_T F_I(T²/γ − σ²) with F_I by Euler inversion of e^{−Ψ(s)}/s on a log
//!    grid (cubic Hermite in between); F_I(y) = 0 for y ≤ 0, and the void probability
//!    e^{−Ψ(∞)} below the grid (within 1e-9·E[I] of 0).
//!
//! Accuracy: reproduces the paper-channel exact route (`exact.rs`) to ~1e-5 and Monte Carlo
//! within 4σ over randomised channels (tests); dominated by the grids.
//! Only the exact route is extended; other routes, the plane, and zero heights (k > 1 or the
//! strongest association) return typed errors.

use crate::channel::{Association, LinkState, Propagation};
use crate::coverage::Analysis;
use crate::network::{HeightLaw, Network, Region};
use crate::numerics::{GaussLegendre, euler_inversion, ln_gamma};
use crate::{Error, Result};
use num_complex::Complex64;
use rayon::prelude::*;

/// Grid points of T's density.
const T_GRID: usize = 4096;
/// Minimum points of the F_I grid and points per unit of ln y.
const Y_GRID: usize = 96;
const Y_PER_UNIT: f64 = 6.0;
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
/// Below this |s|·p a node's 1 − (1 + sp)^{−m} is its two-term expansion (relative error
/// < 1e-12).
const SMALL_SP: f64 = 1e-6;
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

/// The interference Laplace functional given the conditioning variable.
struct Table {
    /// (jac, p, m) in decreasing p.
    nodes: Vec<(f64, f64, f64)>,
    /// Suffix sums of jac·m·p and jac·m(m+1)/2·p².
    suffix: Vec<(f64, f64)>,
    /// Expected number of interferers Σ jac.
    count: f64,
}

impl Table {
    fn new(mut nodes: Vec<(f64, f64, f64)>) -> Self {
        nodes.sort_by(|a, b| b.1.total_cmp(&a.1));
        let mut suffix = vec![(0.0, 0.0); nodes.len() + 1];
        for i in (0..nodes.len()).rev() {
            let (jac, p, m) = nodes[i];
            suffix[i] = (
                suffix[i + 1].0 + jac * m * p,
                suffix[i + 1].1 + jac * 0.5 * m * (m + 1.0) * p * p,
            );
        }
        let count = nodes.iter().map(|n| n.0).sum();
        Self {
            nodes,
            suffix,
            count,
        }
    }

    /// E[I] = Ψ′(0).
    fn mean(&self) -> f64 {
        self.suffix[0].0
    }

    /// Ψ(s), complex s with Re s > 0.
    fn psi(&self, s: Complex64) -> Complex64 {
        let one = Complex64::new(1.0, 0.0);
        let cut = SMALL_SP / s.norm();
        let n = self.nodes.partition_point(|&(_, p, _)| p >= cut);
        let mut acc = Complex64::new(0.0, 0.0);
        for &(jac, p, m) in &self.nodes[..n] {
            let z = s * p;
            let zp = one + z;
            if m.fract() == 0.0 && m <= 20.0 {
                // 1 − (1+z)^{−m} = z·Σ_{i<m}(1+z)^i/(1+z)^m: no cancellation.
                let mut geo = Complex64::new(0.0, 0.0);
                let mut pow = one;
                for _ in 0..m as usize {
                    geo += pow;
                    pow *= zp;
                }
                acc += z * geo / pow * jac;
            } else {
                let l = zp.ln() * -m;
                let e = Complex64::new(
                    l.re.exp_m1() * l.im.cos() - 2.0 * (0.5 * l.im).sin().powi(2),
                    l.re.exp() * l.im.sin(),
                );
                acc -= e * jac;
            }
        }
        let (s1, s2) = self.suffix[n];
        acc + s * s1 - s * s * s2
    }

    /// F_I(y) = P(I ≤ y) for y > 0 (Euler inversion, ~1e-8 absolute).
    fn cdf(&self, y: f64) -> f64 {
        if self.nodes.is_empty() {
            return 1.0;
        }
        euler_inversion(|s| (-self.psi(s)).exp() / s, y).clamp(0.0, 1.0)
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
        Ok(Self {
            net,
            states: States::new(net)?,
            heights,
            gl: GaussLegendre::new(PANEL_POINTS),
            pil: std::f64::consts::PI * net.lambda(),
            big_r2: radius * radius,
        })
    }

    fn gain(&self, xi: usize, w: f64) -> f64 {
        self.states.laws[xi].path_gain(w)
    }

    /// Nodes (w, ξ, mass, G) of UAVs with w in [lo(h, ξ), hi(h, ξ)] per height and state.
    fn nodes(&self, range: impl Fn(f64, usize) -> (f64, f64)) -> Vec<(f64, usize, f64, f64)> {
        let mut out = Vec::new();
        for &(h, wt) in &self.heights {
            let h2 = h * h;
            for xi in 0..self.states.laws.len() {
                let (lo, hi) = range(h, xi);
                let (lo, hi) = (lo.max(h2), hi.min(self.big_r2 + h2));
                if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) || lo <= 0.0 {
                    continue;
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
        }
        out
    }

    /// The interference table from interferer nodes.
    fn table(&self, nodes: &[(f64, usize, f64, f64)]) -> Table {
        let omega = self.net.fading().omega;
        Table::new(
            nodes
                .iter()
                .map(|&(_, xi, mass, g)| {
                    let m = self.states.laws[xi].m();
                    (mass, omega * g / m, m)
                })
                .collect(),
        )
    }

    /// w*(ξ, g): the w at which state ξ's path gain equals g.
    fn w_star(&self, xi: usize, g: f64) -> f64 {
        let s = &self.states.laws[xi];
        (s.excess_gain() / g).powf(2.0 / s.alpha())
    }

    /// Λ(G > g): the mean number of UAVs with average path gain above g.
    fn count_stronger(&self, g: f64) -> f64 {
        self.nodes(|_, xi| (0.0, self.w_star(xi, g)))
            .iter()
            .map(|n| n.2)
            .sum()
    }

    /// The conditional law given the conditioning variable `u` (u_k or v_k).
    fn conditional(&self, u: f64) -> Result<(Vec<Scale>, Vec<Scale>, Table)> {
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
                let mut kth = Vec::new();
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
                let total: f64 = kth.iter().map(|s| s.w).sum();
                if total.is_nan() || total <= 0.0 {
                    return Err(Error::Quadrature {
                        what: "law of the k-th strongest UAV's state",
                        value: total,
                        error: f64::NAN,
                    });
                }
                for s in &mut kth {
                    s.w /= total;
                }
                let mut inner = Vec::new();
                if k > 1 {
                    let nodes = self.nodes(|_, xi| (0.0, self.w_star(xi, g)));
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
                let interferers = self.nodes(|_, xi| (self.w_star(xi, g), f64::INFINITY));
                Ok((kth, inner, self.table(&interferers)))
            }
        }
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
    /// j^{2M−1} on the grid when 2M − 1 ≤ 60 (the recurrence route).
    pow_j: Option<Vec<f64>>,
    mean: f64,
}

impl AmplitudeLaw {
    fn new(m: f64, n: f64, omega: f64) -> Self {
        let shape = n * m;
        let spread = n * omega;
        let ln_norm = 2f64.ln() + shape * shape.ln() - ln_gamma(shape) - shape * spread.ln();
        let pow_j = (2.0 * shape - 1.0 <= 60.0).then(|| {
            (0..T_GRID)
                .map(|j| (j as f64).powf(2.0 * shape - 1.0))
                .collect()
        });
        let mean = (ln_gamma(shape + 0.5) - ln_gamma(shape)).exp() * (spread / shape).sqrt();
        Self {
            shape,
            spread,
            ln_norm,
            pow_j,
            mean,
        }
    }
    /// The amplitude's upper bound (quantile 1 − 1e-16).
    fn bound(&self) -> f64 {
        (self.spread * gamma_upper_bound(self.shape) / self.shape).sqrt()
    }
}

/// Components spanning fewer grid cells than this are discretised by exact cell masses.
const NARROW_CELLS: f64 = 48.0;
/// Rayleigh components (M = 1) spanning fewer cells than this are discretised by cell masses
/// (beyond, the trapezoid's O(dt²) endpoint error is below 2e-6 of their weight).
const RAYLEIGH_CELLS: f64 = 2000.0;

/// Density on the grid t_j = j·dt of the mixture Σ w·(1/c)f_A(t/c).
fn mixture_density(scales: &[Scale], laws: &[AmplitudeLaw], dt: f64) -> Vec<f64> {
    let mut out = vec![0.0; T_GRID];
    for s in scales {
        let law = &laws[s.state];
        let (mm, om) = (law.shape, law.spread);
        let x1 = dt / s.c;
        let peak = (((2.0 * mm - 1.0).max(0.0) * om / (2.0 * mm)).sqrt() / x1) as usize;
        let span = s.c * law.bound() / dt;
        if mm == 1.0 && span < RAYLEIGH_CELLS {
            // M = 1 (a Rayleigh amplitude, f_A(0+) has slope ≠ 0, so point samples make the
            // trapezoid rule O(dt²) wrong): exact cell masses from the closed upper tail
            // Q(M, y) = e^{−y}Σ_{i<M} y^i/i! at the cell edges (j + ½)dt, y = a(j + ½)²,
            // e^{−y} by the recurrence e^{−a(j+3/2)²} = e^{−a(j+½)²}·e^{−a(2j+2)}.
            let a = mm * x1 * x1 / om;
            let mut g = (-0.25 * a).exp();
            let mut r = (-2.0 * a).exp();
            let e2 = r;
            let mut q_prev = 1.0;
            for (j, o) in out.iter_mut().enumerate() {
                let y = a * (j as f64 + 0.5).powi(2);
                let (mut term, mut poly) = (1.0, 1.0);
                for i in 1..mm as usize {
                    term *= y / i as f64;
                    poly += term;
                }
                let q = (g * poly).min(1.0);
                let tw = if j == 0 { 0.5 * dt } else { dt };
                *o += s.w * (q_prev - q).max(0.0) / tw;
                q_prev = q;
                g *= r;
                r *= e2;
                if q < 1e-300 && j > peak {
                    break;
                }
            }
            continue;
        }
        if span < NARROW_CELLS {
            // A component narrower than the grid resolves (an NLoS term beside LoS ones):
            // exact cell masses F_A((t_j + dt/2)/c) − F_A((t_j − dt/2)/c) over the trapezoid
            // weight, so that its mass is kept whatever its width.
            let cdf = |t: f64| crate::numerics::gamma_p(mm, mm * (t / s.c).powi(2) / om);
            let cells = (span.ceil() as usize + 2).min(T_GRID);
            let mut lo = 0.0;
            for (j, o) in out.iter_mut().enumerate().take(cells) {
                let hi = (j as f64 + 0.5) * dt;
                let tw = if j == 0 { 0.5 * dt } else { dt };
                *o += s.w * (cdf(hi) - cdf(lo)) / tw;
                lo = hi;
            }
            continue;
        }
        if let Some(pow_j) = &law.pow_j {
            // f(t_j) = pre·j^{2M−1}·E^{j²}, E^{(j+1)²} = E^{j²}·E^{2j+1}: three products a point.
            let pre = s.w * (law.ln_norm + (2.0 * mm - 1.0) * x1.ln()).exp() / s.c;
            let e = (-mm * x1 * x1 / om).exp();
            let e2 = e * e;
            let (mut g, mut r) = (1.0, e);
            for (j, (o, pj)) in out.iter_mut().zip(pow_j).enumerate() {
                *o += pre * pj * g;
                g *= r;
                r *= e2;
                if g < 1e-300 && j > peak {
                    break;
                }
            }
        } else {
            for (j, o) in out.iter_mut().enumerate().skip(1) {
                let x = j as f64 * x1;
                let l = law.ln_norm + (2.0 * mm - 1.0) * x.ln() - mm * x * x / om;
                *o += s.w / s.c * l.exp();
                if l < -700.0 && j > peak {
                    break;
                }
            }
        }
    }
    out
}

/// Trapezoid convolution of densities on the same grid, by FFT (zero-padded to 2n):
/// c_i = dt·(Σ_{j≤i} f_j g_{i−j} − ½f_0 g_i − ½f_i g_0), negatives (rounding) clamped to 0.
fn convolve(f: &[f64], g: &[f64], dt: f64) -> Vec<f64> {
    use rustfft::FftPlanner;
    let n = f.len();
    let len = (2 * n).next_power_of_two();
    let mut planner = FftPlanner::<f64>::new();
    let fwd = planner.plan_fft_forward(len);
    let inv = planner.plan_fft_inverse(len);
    let pad = |v: &[f64]| {
        let mut out: Vec<Complex64> = v.iter().map(|&x| Complex64::new(x, 0.0)).collect();
        out.resize(len, Complex64::new(0.0, 0.0));
        out
    };
    let (mut a, mut b) = (pad(f), pad(g));
    fwd.process(&mut a);
    fwd.process(&mut b);
    for (x, y) in a.iter_mut().zip(&b) {
        *x *= y;
    }
    inv.process(&mut a);
    let norm = 1.0 / len as f64;
    (0..n)
        .map(|i| ((a[i].re * norm - 0.5 * (f[0] * g[i] + f[i] * g[0])) * dt).max(0.0))
        .collect()
}

/// Cubic Hermite (Catmull–Rom) interpolation on a uniform grid, clamped outside.
fn interp(x0: f64, dx: f64, f: &[f64], x: f64) -> f64 {
    let n = f.len();
    let s = (x - x0) / dx;
    if s <= 0.0 {
        return f[0];
    }
    if s >= (n - 1) as f64 {
        return f[n - 1];
    }
    let i = s.floor() as usize;
    let t = s - i as f64;
    let slope = |j: usize| {
        let (a, b) = (j.saturating_sub(1), (j + 1).min(n - 1));
        (f[b] - f[a]) / (b - a) as f64
    };
    let (p0, p1, m0, m1) = (f[i], f[i + 1], slope(i), slope(i + 1));
    let (t2, t3) = (t * t, t * t * t);
    (2.0 * t3 - 3.0 * t2 + 1.0) * p0
        + (t3 - 2.0 * t2 + t) * m0
        + (-2.0 * t3 + 3.0 * t2) * p1
        + (t3 - t2) * m1
}

/// The largest 1 − ∫f_T accepted on the grid (a self-check of the grid's span and step).
/// 1e-4: the coverage error it allows is of the same order, far below any Monte Carlo
/// interval of the tests and figures (the paper-channel check stays at 2e-5); 1e-5 rejected the
/// suburban 3 km disk of the extension figure (deficit 1.3e-5).
const MAX_MASS_DEFECT: f64 = 1e-4;

impl Prepared<'_> {
    /// P(SINR > γ | u) for each threshold.
    fn conditional_coverage(&self, u: f64, thresholds: &[f64]) -> Result<Vec<f64>> {
        let (kth, inner, table) = self.conditional(u)?;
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
        // Span of T: mean + 16 sd, and at least twice the largest single term's bound.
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
        let (km1, km2, kb) = moments(&kth);
        let (im1, im2, ib) = moments(&inner);
        let kin = (self.net.k() - 1) as f64;
        let mean = km1 + kin * im1;
        let var = (km2 - km1 * km1).max(0.0) + kin * (im2 - im1 * im1).max(0.0);
        let t_max = (mean + 16.0 * var.sqrt()).max(2.0 * kb.max(if kin > 0.0 { ib } else { 0.0 }));
        let dt = t_max / (T_GRID - 1) as f64;
        let mut f_t = mixture_density(&kth, &laws, dt);
        if kin > 0.0 {
            let g = mixture_density(&inner, &laws, dt);
            for _ in 0..self.net.k() - 1 {
                f_t = convolve(&f_t, &g, dt);
            }
        }
        let tw = |j: usize| {
            if j == 0 || j == T_GRID - 1 {
                0.5 * dt
            } else {
                dt
            }
        };
        let mass: f64 = (0..T_GRID).map(|j| tw(j) * f_t[j]).sum();
        // A deficit means T's grid is too short; an excess of more than 1e-3 a grid too coarse.
        let mass_ok = 1.0 - mass < MAX_MASS_DEFECT && mass - 1.0 < 1e-3;
        if !mass_ok {
            return Err(Error::Quadrature {
                what: "channel route: mass of the serving amplitude's density on its grid",
                value: mass,
                error: (1.0 - mass).abs(),
            });
        }
        let mut cum = 0.0;
        let mut j_lo = 0;
        for j in 0..T_GRID {
            cum += tw(j) * f_t[j];
            if cum > 1e-14 {
                j_lo = j.saturating_sub(1);
                break;
            }
        }
        let pos: Vec<f64> = thresholds.iter().copied().filter(|&g| g > 0.0).collect();
        if pos.is_empty() {
            return Ok(vec![1.0; thresholds.len()]);
        }
        let (gmin, gmax) = pos
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &g| (a.min(g), b.max(g)));
        let void = (-table.count).exp();
        let e_i = table.mean();
        let y_floor = 1e-9 * e_i;
        let t_lo = (j_lo as f64 * dt).max(dt);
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
                if y >= y_hi || table.cdf(y) > 1.0 - 1e-9 {
                    y_hi = y_hi.min(y);
                    break;
                }
            }
            let mut y = e_i;
            for _ in 0..12 {
                y /= 10.0;
                if y <= y_lo || table.cdf(y) < void + 1e-9 {
                    y_lo = y_lo.max(y);
                    break;
                }
            }
            y_hi = y_hi.max(y_lo * std::f64::consts::E);
        }
        let (ly_lo, ly_hi) = (y_lo.ln(), y_hi.ln());
        let ny = ((ly_hi - ly_lo) * Y_PER_UNIT).ceil().max(Y_GRID as f64) as usize;
        let dy = (ly_hi - ly_lo) / (ny - 1) as f64;
        let cdf: Vec<f64> = if e_i > 0.0 {
            (0..ny)
                .map(|i| table.cdf((ly_lo + i as f64 * dy).exp()))
                .collect()
        } else {
            vec![1.0; ny]
        };
        let f_i = |y: f64| {
            if y <= 0.0 {
                0.0
            } else if e_i <= 0.0 {
                1.0
            } else if y < y_floor {
                void
            } else {
                interp(ly_lo, dy, &cdf, y.ln()).clamp(0.0, 1.0)
            }
        };
        Ok(thresholds
            .iter()
            .map(|&g| {
                if g <= 0.0 {
                    return 1.0;
                }
                (j_lo..T_GRID)
                    .map(|j| {
                        let t = j as f64 * dt;
                        tw(j) * f_t[j] * f_i(t * t / g - sigma2)
                    })
                    .sum::<f64>()
            })
            .collect())
    }

    /// E over the conditioning variable ~ Gamma(k, 1) on [0, min(top, λπR²)].
    fn coverage_curve(&self, thresholds: &[f64]) -> Result<Vec<f64>> {
        let kf = self.net.k() as f64;
        let u_top = (kf + 12.0 * kf.sqrt() + 20.0).min(self.net.mean_count());
        let gl = GaussLegendre::new(U_POINTS);
        let lg = ln_gamma(kf);
        let edge = |i: usize| u_top * (i as f64 / U_PANELS as f64).powi(3);
        let u_nodes: Vec<(f64, f64)> = (0..U_PANELS)
            .flat_map(|p| gl.on(edge(p), edge(p + 1)).collect::<Vec<_>>())
            .collect();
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

pub(crate) fn check_route(net: &Network, analysis: Analysis) -> Result<()> {
    if analysis != Analysis::Exact {
        return Err(Error::InvalidParameter {
            name: "analysis route for a non-default channel",
            value: f64::NAN,
            valid: "exact (the only route extended to LoS/NLoS, noise, antennas, association)",
        });
    }
    let zero_h = net.heights().range().0 == 0.0;
    if zero_h && (net.k() > 1 || net.channel().association() == Association::StrongestAverage) {
        return Err(Error::InvalidParameter {
            name: "Hmin (m) for the channel route",
            value: 0.0,
            valid: "> 0 when k > 1 or with the strongest association (unbounded path gains)",
        });
    }
    Ok(())
}

impl Network {
    /// Coverage P(SINR > γ) at linear thresholds for a non-default channel (exact route).
    ///
    /// # Errors
    /// A route other than `Exact`, the plane, zero heights (k > 1 or strongest association),
    /// numerical self-checks.
    pub(crate) fn channel_coverage(
        &self,
        analysis: Analysis,
        thresholds: &[f64],
    ) -> Result<Vec<f64>> {
        check_route(self, analysis)?;
        Prepared::new(self)?.coverage_curve(thresholds)
    }

    /// Ergodic rate E[ln(1 + SINR)] (nats) for a non-default channel: R = ∫₀^∞ P(SINR >
    /// e^t − 1) dt on composite Gauss–Legendre (6 points per unit of t) up to t = 20 (SIR,
    /// 87 dB) or to the largest SINR on T's grid (noise), all thresholds in one pass.
    ///
    /// # Errors
    /// As [`Self::channel_coverage`]; without noise, the project's convention for
    /// interference-free drops (P(N ≤ k) above [`crate::MAX_INTERFERENCE_FREE_PROBABILITY`]).
    pub(crate) fn channel_ergodic_rate(&self, analysis: Analysis) -> Result<f64> {
        check_route(self, analysis)?;
        let sigma2 = self.channel().normalized_noise();
        if sigma2 == 0.0 {
            let p = self.at_most_probability(self.k());
            if p > crate::MAX_INTERFERENCE_FREE_PROBABILITY {
                return Err(Error::Divergent {
                    quantity: "ergodic rate (SIR)",
                    reason: format!(
                        "P(N ≤ k) = {p:e} > 1e-6: drops without interferer have SIR = ∞; add noise or enlarge the disk"
                    ),
                });
            }
        }
        let prep = Prepared::new(self)?;
        let t_top = if sigma2 > 0.0 {
            // SINR ≤ T²/σ² and T is bounded by the sum of k amplitude bounds at the largest
            // path gain (overhead at Hmin): a safe end of the integral.
            let hmin = self.heights().range().0.max(1e-3);
            let g_max = prep
                .states
                .laws
                .iter()
                .map(|s| s.path_gain(hmin * hmin))
                .fold(0.0, f64::max);
            let n = self.channel().antennas() as f64;
            let b = prep
                .states
                .laws
                .iter()
                .map(|s| AmplitudeLaw::new(s.m(), n, self.fading().omega).bound())
                .fold(0.0, f64::max);
            let t = self.k() as f64 * g_max.sqrt() * b;
            (t * t / sigma2).ln_1p().clamp(1.0, 60.0).ceil() as u32
        } else {
            20
        };
        let gl = GaussLegendre::new(6);
        let nodes: Vec<(f64, f64)> = (0..t_top)
            .flat_map(|p| gl.on(f64::from(p), f64::from(p + 1)).collect::<Vec<_>>())
            .collect();
        let th: Vec<f64> = nodes.iter().map(|&(t, _)| t.exp_m1()).collect();
        let p = prep.coverage_curve(&th)?;
        Ok(nodes.iter().zip(p).map(|(&(_, w), p)| w * p).sum())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The channel route forced onto the paper's channel against `exact.rs`'s route
    /// (`Network::exact_coverage_curve`), which folds heights into one step density and uses
    /// other grids: an independent implementation of the same law.
    #[test]
    fn paper_channel_through_the_channel_route_matches_exact_rs() {
        for (k, m) in [(1usize, 2.0), (4, 2.0), (2, 1.5)] {
            let net = Network::builder()
                .comp_size(k)
                .nakagami(m, 1.0)
                .disk(1500.0)
                .build()
                .unwrap();
            let th = [0.1, 1.0, 4.0];
            let a = Prepared::new(&net).unwrap().coverage_curve(&th).unwrap();
            let b = net.exact_coverage_curve(&th).unwrap();
            for i in 0..th.len() {
                assert!(
                    (a[i] - b[i]).abs() < 2e-5,
                    "k = {k}, m = {m}, γ = {}: {} vs {}",
                    th[i],
                    a[i],
                    b[i]
                );
            }
        }
    }

    /// k = 1, Rayleigh in both states (m = 1), fixed height, LoS/NLoS with different α and η,
    /// noise: P(SINR > γ | r, ξ) = e^{−κσ²}·e^{−Ψ(κ)} with κ = γ/(Ω G_ξ) exactly, and Ψ by
    /// adaptive quadrature of its definition (no table, no grid, no inversion).
    #[test]
    fn rayleigh_los_nlos_with_noise_matches_the_closed_laplace_route() {
        use crate::channel::{Channel, Environment, LosProbability, Noise};
        let los = LinkState::new(2.5, 1.0, 1.0).unwrap();
        let nlos = LinkState::new(3.5, 20.0, 1.0).unwrap();
        let prob = LosProbability::environment(Environment::Urban);
        let ch = Channel::los_nlos(prob.clone(), los, nlos)
            .with_noise(Noise::new(10.0, 2e9, 10e6, 7.0).unwrap());
        let h = 100.0;
        let radius = 1000.0;
        let net = Network::builder()
            .comp_size(1)
            .nakagami(1.0, 1.0)
            .heights(HeightLaw::Fixed(h))
            .disk(radius)
            .channel(ch.clone())
            .build()
            .unwrap();
        let sigma2 = ch.normalized_noise();
        let lp = net.lambda_pi();
        let pil = std::f64::consts::PI * net.lambda();
        let th = [0.1, 1.0, 5.0];
        let got = net.channel_coverage(Analysis::Exact, &th).unwrap();
        let psi = |s: f64, w0: f64| {
            let f = |x: f64| {
                let w = x.exp();
                let pl = prob.at((w - h * h).max(0.0).sqrt(), h);
                let term = |st: &LinkState| {
                    let z = s * st.path_gain(w);
                    z / (1.0 + z)
                };
                pil * w * (pl * term(&los) + (1.0 - pl) * term(&nlos))
            };
            crate::numerics::integrate(
                "psi",
                f,
                w0.ln(),
                (radius * radius + h * h).ln(),
                1e-12,
                0.0,
            )
            .unwrap()
        };
        for (&g, &p) in th.iter().zip(&got) {
            let f = |u: f64| {
                let r2 = u / lp;
                let w0 = r2 + h * h;
                let pl = prob.at(r2.sqrt(), h);
                let cond = |st: &LinkState| {
                    let kappa = g / st.path_gain(w0);
                    (-kappa * sigma2 - psi(kappa, w0)).exp()
                };
                (-u).exp() * (pl * cond(&los) + (1.0 - pl) * cond(&nlos))
            };
            let want =
                crate::numerics::integrate("t", f, 0.0, net.mean_count(), 1e-10, 0.0).unwrap();
            assert!((p - want).abs() < 2e-5, "γ = {g}: {p} vs {want}");
        }
    }
}
