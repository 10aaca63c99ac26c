//! The interference's log-Laplace table Ψ(s) and its checked inversion: the tabulated
//! Laplace functional of the interferers of a PPP beyond the serving UAVs, Ψ at every Euler
//! abscissa in one pass, and F_I(y) by the Euler inversion whose convergence is checked and
//! extended by blocks ([`InterferenceTable::cdf`]). Shared by the uniform T grid and the ln t
//! strategy of the exact route, and by the channel route (one table per link state, summed:
//! [`InterferenceLaw`]).

use crate::network::{HeightLaw, Network};
use crate::{Error, Result};

mod copies;
mod euler;
#[cfg(test)]
mod tests;

#[cfg(test)]
pub(crate) use euler::{EULER_CHECK_TOLERANCE, LARGE_Z_CUT};
pub(crate) use euler::{InterferenceLaw, checked_inversion};

/// The interference beyond r_k = √(u_k/λπ) tabulated for its log-Laplace transform
/// Ψ(s) = πλ·E_h∫_{w₀}^{W} [1 − (1 + s·p(w))^{−m}] dw, p(w) = Ω w^{−α/2}/m, w = r² + h², and its
/// derivatives, for every |s| ≤ s_max at once. The height average is folded into one density
/// ρ(w) (the share of heights whose range [w₀(h), W(h)] covers w), so one sweep over w serves
/// every height: for a uniform height law with Hmin > 0 the exact ρ in closed form, piecewise
/// analytic between four kinks ([`Self::uniform_height_nodes`]); for other laws the step
/// function of the height law's quadrature nodes, composite Gauss–Legendre in x = ln w between
/// consecutive steps ([`Self::step_nodes`]; panels of width ≤ 1, 4–12 points by width). Either
/// up to the point where s_max·p < 1e-6, beyond which the integrand is replaced by its
/// two-term expansion in s·p, integrated in closed form (relative error ≤ (m + 1)(m + 2)/6·
/// 1e-12 per term: < 1e-12 for m ≤ 1.4, 1.7e-10 at m = 30, of terms that are themselves
/// small against Ψ). The powers
/// w^{−α/2} are computed once per table, not once per s.
pub(crate) struct InterferenceTable {
    /// (πλ·ρ·weight·dw, p) per node, in increasing w (so p decreasing).
    pub(crate) nodes: Vec<(f64, f64)>,
    /// Suffix sums Σ_{i ≥ n} jac_i·p_i^j, j = 1..=[`SERIES_TERMS`] (for the small-|s·p|
    /// expansions: two terms per s in [`Self::log_laplace_complex`], four in [`Self::cdf`]).
    suffix: Vec<[f64; SERIES_TERMS]>,
    /// Per height node: (weight, w_c, W) of the analytic tail, if any.
    tails: Vec<(f64, f64, f64)>,
    /// The analytic tails summed over the height nodes, which do not depend on s:
    /// Σ πλ·wt·∫w^{−α/2} and Σ πλ·wt·(m + 1)/(2m)·∫w^{−α} over [w_c, W], so that their part
    /// of Ψ(s) is sΩ·`tail_lin` − (sΩ)²·`tail_quad` (no powf per s).
    tail_lin: f64,
    tail_quad: f64,
    m: f64,
    omega: f64,
    alpha: f64,
    pil: f64,
    /// The |s| (1/W) the table was built for.
    s_max: f64,
}

impl InterferenceTable {
    /// The table for u_1 = λπr_k² (dimensionless) and every |s| ≤ s_max (1/W).
    ///
    /// # Errors
    /// [`Error::Divergent`] when an interferer can sit at zero distance (r_k = 0 with a zero
    /// height).
    pub(crate) fn new(net: &Network, u_1: f64, s_max: f64) -> Result<Self> {
        Self::build(net, u_1, s_max, true)
    }

    /// [`Self::new`]; `closed_rho` = false forces the step density of the height law's
    /// quadrature nodes also for uniform heights (the tests' comparison).
    pub(crate) fn build(net: &Network, u_1: f64, s_max: f64, closed_rho: bool) -> Result<Self> {
        let f = net.fading();
        let (m, omega, alpha) = (f.m, f.omega, net.alpha());
        let pil = std::f64::consts::PI * net.lambda();
        let r0sq = u_1 / net.lambda_pi();
        // s_max·Ω·w^{−α/2}/m = 1e-6  ⇔  w = (1e6·s_max·Ω/m)^{2/α}.
        let w_cut = (1e6 * s_max * omega / m).powf(2.0 / alpha);
        let closed = if closed_rho {
            Self::uniform_height_nodes(net, r0sq, w_cut, (pil, omega, m, alpha))
        } else {
            None
        };
        let (nodes, tails) = match closed {
            Some(v) => v,
            None => Self::step_nodes(net, r0sq, w_cut, (pil, omega, m, alpha))?,
        };
        let suffix = suffix_sums(&nodes);
        let (mut tail_lin, mut tail_quad) = (0.0, 0.0);
        for &(wt, wc, wend) in &tails {
            tail_lin += pil * wt * Self::power_integral(alpha / 2.0, wc, wend);
            tail_quad += pil * wt * ((m + 1.0) / (2.0 * m)) * Self::power_integral(alpha, wc, wend);
        }
        Ok(Self {
            nodes,
            suffix,
            tails,
            tail_lin,
            tail_quad,
            m,
            omega,
            alpha,
            pil,
            s_max,
        })
    }

    /// The nodes (πλ·ρ·weight·dw, p) and analytic tails (weight, w_c, W) of the table for any
    /// height law: ρ is the step function Σ_h wt_h·1{w₀(h) ≤ w < W(h)} of the height law's
    /// quadrature nodes (the heights enter only through where each height's range
    /// [w₀(h), W(h)] starts and ends); one sweep in x = ln w over the sorted steps integrates g
    /// once for all heights.
    #[allow(clippy::type_complexity)]
    fn step_nodes(
        net: &Network,
        r0sq: f64,
        w_cut: f64,
        (pil, omega, m, alpha): (f64, f64, f64, f64),
    ) -> Result<(Vec<(f64, f64)>, Vec<(f64, f64, f64)>)> {
        let big = net.radius();
        let mut steps: Vec<(f64, f64)> = Vec::new();
        let mut tails = Vec::new();
        for (h, wt) in net.heights().nodes() {
            let w0 = r0sq + h * h;
            if w0 <= 0.0 {
                return Err(Error::Divergent {
                    quantity: "interference Laplace transform",
                    reason: "interferer at zero distance".into(),
                });
            }
            let w_end = if big.is_finite() {
                big * big + h * h
            } else {
                f64::INFINITY
            };
            if w0 >= w_end {
                continue;
            }
            let w_c = w_cut.max(w0);
            steps.push((w0.min(w_c), wt));
            steps.push((w_end.min(w_c), -wt));
            if w_c < w_end {
                tails.push((wt, w_c, w_end));
            }
        }
        steps.sort_by(|x, y| x.0.total_cmp(&y.0));
        let mut nodes = Vec::new();
        let mut rho = 0.0;
        for i in 0..steps.len() {
            rho += steps[i].1;
            let Some(&(w_next, _)) = steps.get(i + 1) else {
                break;
            };
            let (x_a, x_b) = (steps[i].0.ln(), w_next.ln());
            // ρ returns to 0 (up to rounding) past the last range end.
            if x_b <= x_a || rho <= 1e-12 {
                continue;
            }
            // Panels of width ≤ 1 in x; short ones (between nearby steps) get fewer points.
            let panels = (x_b - x_a).ceil().max(1.0) as usize;
            let width = (x_b - x_a) / panels as f64;
            let order = if width < 0.05 {
                4
            } else if width < 0.25 {
                6
            } else if width < 0.5 {
                8
            } else {
                12
            };
            let gl = crate::numerics::cached_gauss_legendre(order);
            for k in 0..panels {
                let lo = x_a + k as f64 * width;
                for (x, gw) in gl.on(lo, lo + width) {
                    let w = x.exp();
                    nodes.push((pil * rho * gw * w, omega * w.powf(-alpha / 2.0) / m));
                }
            }
        }
        Ok((nodes, tails))
    }

    /// The nodes and analytic tails of the table for a uniform height law on [a, b],
    /// 0 < a < b, or `None` for any other law (which keeps [`Self::step_nodes`]).
    ///
    /// Method. With F(h) = clamp((h − a)/(b − a), 0, 1) the height CDF, the share of heights
    /// whose range [r₀² + h², R² + h²] covers w is, in closed form,
    /// ρ(w) = F(√(w − r₀²)) − F(√(w − R²)) (the second term 0 below R², and on the plane):
    /// continuous, analytic between the kinks r₀² + a², r₀² + b², R² + a², R² + b². Between
    /// consecutive kinks (and the cut w_c, beyond which the two-term expansion is integrated)
    /// the piece is cut into panels in ln w (where ρ = 1 the step table's rule: width ≤ 1,
    /// 4–12 Gauss–Legendre points by width; on a ramp width ≤ ½, 12 points, 8 below 0.05),
    /// integrated in v = √(w − c) on a ramp (c = R² on
    /// [R² + a², …), c = r₀² on [r₀² + a², r₀² + b²): w = c + v², dw = 2v dv, and the ramp's
    /// √(w − c) = v is linear, so its branch point at w = c, a² from the piece's start, is
    /// gone; what remains are g's singularities, w = 0 (v = ±i√c) and the poles where
    /// 1 + s·p(w) = 0, as far in the panel's scale as in ln w) and in x = ln w where ρ = 1.
    /// This replaces the 24-node height rule (2 × 24 steps, between which the panels are short:
    /// 232–284 nodes at the paper's defaults) by the exact height average (68–152 nodes);
    /// pieces beyond w_c with ρ = 1 are analytic tails, the others stay nodes (beyond every
    /// s's cut: summed by the suffix sums). The error is measured, not assumed (test
    /// `uniform_height_table_matches_a_direct_double_quadrature`: ≤ 2.1e-15 relative at
    /// α = 2.8, 7.7e-12 at α = 5 where the step table had 2.0e-11).
    #[allow(clippy::type_complexity)]
    fn uniform_height_nodes(
        net: &Network,
        r0sq: f64,
        w_cut: f64,
        (pil, omega, m, alpha): (f64, f64, f64, f64),
    ) -> Option<(Vec<(f64, f64)>, Vec<(f64, f64, f64)>)> {
        let HeightLaw::Uniform { min: a, max: b } = *net.heights() else {
            return None;
        };
        if !(a > 0.0 && b > a && r0sq >= 0.0) {
            return None;
        }
        let big = net.radius();
        let e_sq = big * big; // R² (∞ on the plane)
        let f_h = |h: f64| ((h - a) / (b - a)).clamp(0.0, 1.0);
        let (a2, b2) = (a * a, b * b);
        let mut kinks = vec![r0sq + a2, r0sq + b2, w_cut];
        if e_sq.is_finite() {
            kinks.extend([e_sq + a2, e_sq + b2]);
        }
        kinks.sort_by(f64::total_cmp);
        // The support ends at R² + b² (∞ on the plane).
        let w_end = e_sq + b2;
        let mut nodes = Vec::new();
        let mut tails = Vec::new();
        let piece = |lo: f64, hi: f64, nodes: &mut Vec<(f64, f64)>| {
            // The branch point c of the piece: the ramp variable is v = √(w − c) (c = R² on
            // [R² + a², …), c = r₀² on [r₀² + a², r₀² + b²)); where ρ = 1, x = ln w.
            let c = if lo >= e_sq + a2 {
                Some(e_sq)
            } else if lo < r0sq + b2 {
                Some(r0sq)
            } else {
                None
            };
            let rho = |v: f64, w: f64| {
                let h_in = if c == Some(r0sq) {
                    v
                } else {
                    (w - r0sq).sqrt()
                };
                let h_out = if c == Some(e_sq) {
                    v
                } else if w > e_sq {
                    (w - e_sq).sqrt()
                } else {
                    0.0
                };
                f_h(h_in) - f_h(h_out)
            };
            // Panels in ln w: where ρ = 1 the step table's (width ≤ 1, 4–12 points by width);
            // on a ramp width ≤ 1/2 with 12 points (8 below 0.05): in v the poles of g are
            // nearer in the panel's scale than in ln w when c ≫ v² (a pole at angle θ in ln w
            // is at ~√(2θ/Δ) half-widths of a panel of width Δ, against 2θ/Δ in ln w).
            let (x_a, x_b) = (lo.ln(), hi.ln());
            if x_b <= x_a {
                return;
            }
            let max_width = if c.is_some() { 0.5 } else { 1.0 };
            let panels = ((x_b - x_a) / max_width).ceil().max(1.0) as usize;
            let width = (x_b - x_a) / panels as f64;
            let order = if c.is_some() {
                if width < 0.05 { 8 } else { 12 }
            } else if width < 0.05 {
                4
            } else if width < 0.25 {
                6
            } else if width < 0.5 {
                8
            } else {
                12
            };
            let gl = crate::numerics::cached_gauss_legendre(order);
            // The panel ends in w (the first and last exactly the piece's).
            let edge = |k: usize| match k {
                0 => lo,
                k if k == panels => hi,
                k => (x_a + k as f64 * width).exp(),
            };
            for k in 0..panels {
                let (w_a, w_b) = (edge(k), edge(k + 1));
                match c {
                    Some(c) => {
                        for (v, gv) in gl.on((w_a - c).max(0.0).sqrt(), (w_b - c).sqrt()) {
                            let w = c + v * v;
                            // dw = 2v dv.
                            let jac = pil * rho(v, w) * gv * 2.0 * v;
                            nodes.push((jac, omega * w.powf(-alpha / 2.0) / m));
                        }
                    }
                    None => {
                        for (x, gw) in gl.on(w_a.ln(), w_b.ln()) {
                            let w = x.exp();
                            let jac = pil * rho(0.0, w) * gw * w;
                            nodes.push((jac, omega * w.powf(-alpha / 2.0) / m));
                        }
                    }
                }
            }
        };
        // The pieces between consecutive kinks from r₀² + a² (below it ρ = 0) to the end.
        let mut lo = r0sq + a2;
        for &k in kinks.iter().chain(std::iter::once(&w_end)) {
            if k <= lo {
                continue;
            }
            let hi = k.min(w_end);
            let flat = lo >= r0sq + b2 && hi <= e_sq + a2;
            if lo >= w_cut && flat {
                // ρ = 1 beyond the cut: the analytic tail.
                tails.push((1.0, lo, hi));
            } else if hi.is_finite() {
                piece(lo, hi, &mut nodes);
            }
            lo = hi;
            if lo >= w_end {
                break;
            }
        }
        Some((nodes, tails))
    }

    /// ∫_{a}^{b} w^{−e} dw for e > 0 (b may be ∞ only for e > 1), ln(b/a) at e = 1.
    pub(crate) fn power_integral(e: f64, a: f64, b: f64) -> f64 {
        if (e - 1.0).abs() < 1e-12 {
            return (b / a).ln();
        }
        let tail = |w: f64| {
            if w.is_infinite() {
                0.0
            } else {
                w.powf(1.0 - e)
            }
        };
        (a.powf(1.0 - e) - tail(b)) / (e - 1.0)
    }

    /// Ψ^{(j)}(s) for j = 0..=jmax.
    pub(crate) fn log_laplace(&self, s: f64, jmax: usize) -> Vec<f64> {
        let m = self.m;
        // The exact route has integer m (checked upstream): 1 − (1+z)^{−m} = z·Σ_{i<m}(1+z)^i/(1+z)^m
        // without cancellation and without transcendental calls.
        let mi = m as i32;
        let mut out = vec![0.0; jmax + 1];
        for &(jac, p) in &self.nodes {
            let z = s * p;
            let zp = 1.0 + z;
            let mut geo = 0.0;
            let mut pow = 1.0;
            for _ in 0..mi {
                geo += pow;
                pow *= zp;
            }
            let base = 1.0 / pow;
            out[0] += jac * z * geo * base;
            let mut pj = 1.0;
            let mut rising = 1.0;
            let mut pw = base;
            for (j, slot) in out.iter_mut().enumerate().skip(1) {
                pj *= p;
                rising *= m + (j - 1) as f64;
                pw /= 1.0 + z;
                let sign = if j % 2 == 0 { -1.0 } else { 1.0 };
                *slot += jac * sign * rising * pj * pw;
            }
        }
        // Tails: 1 − (1+ε)^{−m} ≈ mε − m(m+1)ε²/2 and (1+ε)^{−m−j} ≈ 1 − (m+j)ε, ε = s·p.
        let a2 = self.alpha / 2.0;
        for &(wt, wc, wend) in &self.tails {
            let c = self.pil * wt;
            let so = s * self.omega;
            out[0] += c
                * (so * Self::power_integral(a2, wc, wend)
                    - (m + 1.0) / (2.0 * m) * so * so * Self::power_integral(self.alpha, wc, wend));
            let q = self.omega / m;
            let mut rising = 1.0;
            for (j, slot) in out.iter_mut().enumerate().skip(1) {
                rising *= m + (j - 1) as f64;
                let sign = if j % 2 == 0 { -1.0 } else { 1.0 };
                let jf = j as f64;
                let lead = q.powi(j as i32) * Self::power_integral(jf * a2, wc, wend);
                let next = (m + jf)
                    * s
                    * q.powi(j as i32 + 1)
                    * Self::power_integral((jf + 1.0) * a2, wc, wend);
                *slot += c * sign * rising * (lead - next);
            }
        }
        out
    }
}

/// The number of terms of the small-|z| expansion 1 − (1 + z)^{−m} = Σ_j c_j z^j,
/// c_j = (−1)^{j+1}(m)_j/j!, that [`InterferenceTable::cdf`] sums from the suffix sums
/// beyond its cut (`series_cut`).
pub(super) const SERIES_TERMS: usize = 4;

/// The suffix sums Σ_{i ≥ n} jac_i·p_i^j, j = 1..=[`SERIES_TERMS`], of nodes (jac, p), for the
/// small-|s·p| series of every table.
pub(super) fn suffix_sums(nodes: &[(f64, f64)]) -> Vec<[f64; SERIES_TERMS]> {
    let mut suffix = vec![[0.0; SERIES_TERMS]; nodes.len()];
    let mut acc = [0.0; SERIES_TERMS];
    for i in (0..nodes.len()).rev() {
        let (jac, p) = nodes[i];
        let mut pj = jac;
        for a in &mut acc {
            pj *= p;
            *a += pj;
        }
        suffix[i] = acc;
    }
    suffix
}

/// The bound 1 − F_I(y_q | u_k) ≤ 2e-8 that defines the interference upper point y_q
/// (`Network::interference_upper_point`; the ln t fallback's search uses the same test).
pub(crate) const UPPER_POINT_TAIL: f64 = 2e-8;
