//! The interference's log-Laplace table Ψ(s) and its checked inversion: the tabulated
//! Laplace functional of the interferers of a PPP beyond the serving UAVs, Ψ at every Euler
//! abscissa in one pass, and F_I(y) by the Euler inversion whose convergence is checked and
//! extended by blocks ([`InterferenceTable::cdf`]). Shared by the uniform T grid and the ln t
//! strategy of the exact route, and by the channel route (one table per link state, summed:
//! [`InterferenceLaw`]).

use crate::network::{HeightLaw, Network};
use crate::numerics::{
    EULER_A, EULER_POINTS, add_integer_m_euler_terms_nodes_from, euler_abscissae,
    euler_combine_checked, euler_combine_long,
};
use crate::{Error, Result};
use num_complex::Complex64;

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
            let gl = crate::exact::gauss_legendre(order);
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
            let gl = crate::exact::gauss_legendre(order);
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

impl InterferenceTable {
    /// Ψ(s) for complex s (|s| ≤ s_max): the Laplace transform of I is e^{−Ψ(s)}.
    ///
    /// Nodes with |s|·p < 1e-6 — most of them when |s| ≪ s_max — are summed through the
    /// two-term expansion 1 − (1+z)^{−m} ≈ mz − m(m+1)z²/2 (relative error ≤ (m+1)(m+2)/6·1e-12
    /// per term, the cubic term's share) from the
    /// precomputed suffix sums of jac·p and jac·p², so the cost per s is the number of nodes
    /// that matter for that s.
    // The per-s form: the tests' reference for [`Self::cdf`] and [`checked_inversion`].
    #[cfg(test)]
    pub(crate) fn log_laplace_complex(&self, s: Complex64) -> Complex64 {
        let one = Complex64::new(1.0, 0.0);
        let m = self.m;
        let cut = 1e-6 / s.norm();
        let mut acc = Complex64::new(0.0, 0.0);
        // Integer m (any m the route accepts): 1 − (1+z)^{−m} = zr·Σ_{j<m} r^j, r = 1/(1+z).
        // On the Bromwich line Re z > 0, so |r| ≤ 1/√(1+|z|²) and |zr| ≤ 1: nothing over- or
        // underflows for any |s|, and no cancellation (the sum is ≈ m for small z, ≈ 1 for
        // large z); relative rounding ≈ m·ε. One complex reciprocal and m products a node,
        // instead of a complex logarithm and exponential.
        let integer_m = self.m.fract() == 0.0 && self.m <= 64.0 && s.re >= 0.0;
        let n_explicit = self.nodes.partition_point(|&(_, p)| p >= cut);
        let explicit = &self.nodes[..n_explicit];
        if integer_m {
            let mi = self.m as u32;
            for &(jac, p) in explicit {
                acc += crate::numerics::integer_m_term(s * p, mi) * jac;
            }
        } else {
            // General m: −expm1(−m·ln(1+z)) on the principal branch (Re(1+z) > 0 here).
            for &(jac, p) in explicit {
                let z = s * p;
                let l = (one + z).ln() * -self.m;
                // expm1 for complex l: e^l − 1, accurate for small |l| via the real expm1.
                let e = Complex64::new(
                    l.re.exp_m1() * l.im.cos() - 2.0 * (0.5 * l.im).sin().powi(2),
                    l.re.exp() * l.im.sin(),
                );
                acc -= e * jac;
            }
        }
        if let Some(&[s1, s2, ..]) = self.suffix.get(n_explicit) {
            acc += s * (m * s1) - s * s * (0.5 * m * (m + 1.0) * s2);
        }
        for &(wt, wc, wend) in &self.tails {
            let so = s * self.omega;
            acc += (so * Self::power_integral(self.alpha / 2.0, wc, wend)
                - so * so * ((m + 1.0) / (2.0 * m)) * Self::power_integral(self.alpha, wc, wend))
                * (self.pil * wt);
        }
        acc
    }
}

impl InterferenceTable {
    /// Ψ(s_k) at every abscissa s_k = (A + 2kπi)/(2y), k = 0..=`EULER_TERMS`, of the Euler
    /// inversion for y > 0 (W), in one pass over the table (|s_k| must be ≤ the table's s_max,
    /// i.e. y ≥ the y the table was built for).
    ///
    /// The same sums as [`Self::log_laplace_complex`] at each s_k, with the work that does not
    /// depend on k shared: for a node p, z_k = s_k·p = x·p + i·k·(πp/y) is affine in k, so
    /// the node's scalars are formed once and the k-loop is straight-line arithmetic over
    /// arrays (vectorised by the compiler; for integer m under the SIMD dispatch of
    /// [`add_integer_m_euler_terms_nodes`], same bits on every instruction set). For integer
    /// m one cut serves all k: nodes with
    /// max_k |s_k|·p ≥ [`series_cut`] (≈ 1e-3) are explicit for every k, the rest are summed
    /// by the [`SERIES_TERMS`]-term expansion from the suffix sums (per-node relative error
    /// ≤ (m + 1)(m + 2)/6 · 1.02e-12, the bound of [`Self::log_laplace_complex`]'s two-term
    /// expansion below 1e-6); other m keep each s_k's own cut [`small_z_cut`]/|s_k| (their
    /// terms cost transcendentals; ≈ 1e-15 relative per node) and the same four-term sum
    /// beyond it, and sum the nodes with |z| ≥ [`LARGE_Z_CUT`] by the series in 1/z
    /// ([`Self::add_large_z_terms`]). For
    /// integer m the explicit term is z·r·Σ_{j<m} r^j, r = 1/(1+z), as in
    /// [`Self::log_laplace_complex`] (no cancellation, no over- or underflow; a node whose
    /// |1 + z_k|² could reach 1e300 is done per k with that function's scaling); for other m
    /// the same −expm1(−m·ln(1+z)) per (node, k), in real arithmetic (ln_1p, atan2, expm1,
    /// sin_cos: no complex ln; ≤ 6.2e-14 of |Ψ| from a reference with ln(1 + z) by its
    /// series at |z| < 0.01, 3.1e-12 from [`Self::log_laplace_complex`] itself, whose
    /// ln|1 + z| = ln(hypot) loses ε/|z| at small |z|). For integer m the rounding differs from
    /// [`Self::log_laplace_complex`] only in the order of a few products (relative ~1e-15).
    pub(crate) fn log_laplace_euler(&self, y: f64) -> [Complex64; EULER_POINTS] {
        self.log_laplace_euler_with(y, 0, true)
    }

    /// [`Self::log_laplace_euler`]; with `large_z` = false every non-integer-m node with
    /// |z| ≥ 1e-6 explicit (the tests' reference for [`Self::add_large_z_terms`] and
    /// [`small_z_cut`]).
    ///
    /// `block` b > 0 gives Ψ at the abscissae s_{27b+k} = (A + 2(27b + k)πi)/(2y) of a longer
    /// Euler sum ([`checked_inversion`]): the same sums with k offset (b = 0: the same bits).
    pub(crate) fn log_laplace_euler_with(
        &self,
        y: f64,
        block: usize,
        large_z: bool,
    ) -> [Complex64; EULER_POINTS] {
        const K: usize = EULER_POINTS;
        let off = (block * K) as f64;
        let (x, h) = (EULER_A / (2.0 * y), std::f64::consts::PI / y);
        let s: [Complex64; K] = if block == 0 {
            euler_abscissae(y)
        } else {
            std::array::from_fn(|k| Complex64::new(x, h * (k as f64 + off)))
        };
        let m = self.m;
        let cut = series_cut(m) / s[K - 1].norm();
        let n_explicit = self.nodes.partition_point(|&(_, p)| p >= cut);
        let explicit = &self.nodes[..n_explicit];
        let kf: [f64; K] = std::array::from_fn(|k| k as f64 + off);
        let (mut acc_re, mut acc_im) = ([0.0f64; K], [0.0f64; K]);
        let integer_m = m.fract() == 0.0 && m <= 64.0;
        // The explicit nodes per k: all of `explicit` for integer m (cheap, vectorised), the
        // per-s cut [`small_z_cut`]/|s_k| otherwise.
        let n_k: [usize; K] = if integer_m {
            [n_explicit; K]
        } else {
            std::array::from_fn(|k| {
                let cut_k = if large_z { small_z_cut(m) } else { 1e-6 } / s[k].norm();
                self.nodes.partition_point(|&(_, p)| p >= cut_k)
            })
        };
        if integer_m {
            // Nodes with |s_0|·p ≥ 2^{60/m} ([`large_z_saturation`]; then |z_k| ≥ that at
            // every k) give jac·(1 − (1 + z)^{−m}) = jac to below rounding: at m = 50 (the
            // geometric sum is m terms a pair) that is every |z| ≥ 2.3, i.e. nearly all
            // nodes at the small y of the rate's F_I tables.
            let sat = if large_z {
                let (s0, z_sat) = (s[0].norm(), large_z_saturation(m));
                explicit.partition_point(|&(_, p)| s0 * p >= z_sat)
            } else {
                0
            };
            let jac_sat: f64 = explicit[..sat].iter().map(|&(jac, _)| jac).sum();
            for a in &mut acc_re {
                *a += jac_sat;
            }
            // One call for the whole slice: the SIMD dispatch is paid once (same bits as a
            // call per node).
            add_integer_m_euler_terms_nodes_from(
                (&mut acc_re, &mut acc_im),
                (x, h, off),
                &explicit[sat..],
                m as u32,
            );
        } else {
            // Transcendental work per (node, k), each s_k with its own cut, as in
            // `log_laplace_complex` (one cut for all k made up to twice as many of these
            // evaluations in small disks, where the cut moves across much of the table).
            // Node j is explicit for s_k iff j < n_k[k], and n_k is nondecreasing in k (|s_k|
            // grows with k), so each node runs over a tail k₀..K of the abscissae.
            //
            // Real arithmetic instead of the complex ln and expm1 (4 libm calls a term
            // instead of 8: hypot, ln, atan2, expm1, exp, sin, cos, sin): with
            // z = a′ + i·b, a′ = x·p ≥ 0 and b = k·(πp/y), the principal
            // ln(1 + z) = ½·ln_1p(2a′ + a′² + b²) + i·atan2(b, 1 + a′) (Re(1 + z) ≥ 1: no branch
            // cut), ℓ = −m·ln(1 + z), and e^ℓ − 1 = expm1(ℓ_r)·cos ℓ_i − 2 sin²(ℓ_i/2)
            // + i·e^{ℓ_r}·sin ℓ_i, with cos ℓ_i = 1 − 2 sin²(ℓ_i/2) and sin ℓ_i = 2 sin(ℓ_i/2)
            // cos(ℓ_i/2) from one sin_cos. ln_1p of the exact-form argument keeps the relative
            // accuracy of ln|1 + z| for small |z| (the complex ln's ln(hypot) loses up to
            // ε/|z| of it), so this is at least as accurate as `log_laplace_complex` (checked
            // against it: `tests::non_integer_batched_log_laplace_matches_the_per_s_form`).
            // Overflow of 2a′ + a′² + b² (|z| ≳ 1e154) gives ℓ_r = −∞, i.e. the exact limit
            // (1 + z)^{−m} = 0.
            //
            // The large-|z| side (this block's cost where y is small: |s_k| ~ 10/y makes every
            // |z| large, and the rate's F_I tables reach y ~ 1e-20 and below): nodes with
            // |z| ≥ [`LARGE_Z_CUT`] are summed by the binomial series in 1/z, the rest of
            // them (|(1 + z)^{−m}| below 2^−60) as the plain jac. See
            // [`Self::add_large_z_terms`].
            let abs_s: [f64; K] = std::array::from_fn(|k| s[k].norm());
            let z_sat = if large_z {
                large_z_saturation(m)
            } else {
                f64::INFINITY
            };
            let z_big = if large_z { LARGE_Z_CUT } else { f64::INFINITY };
            let sat_k: [usize; K] = std::array::from_fn(|k| {
                self.nodes.partition_point(|&(_, p)| abs_s[k] * p >= z_sat)
            });
            let big_k: [usize; K] = std::array::from_fn(|k| {
                self.nodes
                    .partition_point(|&(_, p)| abs_s[k] * p >= z_big)
                    .max(sat_k[k])
                    .min(n_k[k])
            });
            self.add_large_z_terms((&mut acc_re, &mut acc_im), &s, &sat_k, &big_k);
            // Node j is explicit for s_k iff big_k[k] ≤ j < n_k[k]; both bounds are
            // nondecreasing in k, so each node runs over a range first..end of abscissae.
            let (mut first, mut end) = (0, 0);
            for (j, &(jac, p)) in self.nodes[..n_k[K - 1]].iter().enumerate().skip(big_k[0]) {
                while n_k[first] <= j {
                    first += 1;
                }
                while end < K && big_k[end] <= j {
                    end += 1;
                }
                let ar = x * p;
                let q0 = ar * (2.0 + ar);
                let a = 1.0 + ar;
                let bp = h * p;
                for k in first..end {
                    let b = bp * kf[k];
                    let lr = -0.5 * m * (q0 + b * b).ln_1p();
                    let li = -m * b.atan2(a);
                    let em1 = lr.exp_m1();
                    let (sh, ch) = (0.5 * li).sin_cos();
                    let two_sh2 = 2.0 * sh * sh;
                    acc_re[k] -= (em1 * (1.0 - two_sh2) - two_sh2) * jac;
                    acc_im[k] -= ((em1 + 1.0) * (2.0 * sh * ch)) * jac;
                }
            }
        }
        std::array::from_fn(|k| {
            let sums = self
                .suffix
                .get(n_k[k])
                .copied()
                .unwrap_or([0.0; SERIES_TERMS]);
            let sk = s[k];
            let so = sk * self.omega;
            // Σ_j c_j·s^j·Σ jac·p^j, c_j = (−1)^{j+1}(m)_j/j! ((m)_j the rising factorial).
            let (mut series, mut sj, mut c) = (Complex64::new(0.0, 0.0), sk, m);
            for (j, &sum) in sums.iter().enumerate() {
                series += sj * (c * sum);
                sj *= sk;
                c *= -(m + (j + 1) as f64) / (j + 2) as f64;
            }
            Complex64::new(acc_re[k], acc_im[k]) + series + so * self.tail_lin
                - so * so * self.tail_quad
        })
    }

    /// Adds Σ jac·(1 − (1 + z)^{−m}), z = s_k·p, over the nodes [0, `big_k[k]`) to each
    /// abscissa's sums (non-integer m): the nodes [0, `sat_k[k]`) as jac (|s_k|·p ≥
    /// [`large_z_saturation`]: |(1 + z)^{−m}| ≤ |z|^{−m} ≤ 2^−60, below the rounding of
    /// 1 − (1 + z)^{−m}), the nodes [`sat_k[k]`, `big_k[k]`) (|z| ≥ [`LARGE_Z_CUT`]) by the
    /// binomial series (1 + z)^{−m} = z^{−m}·(1 + 1/z)^{−m} = Σ_{j<J} b_j·z^{−m−j},
    /// b_j = (−1)^j·(m)_j/j!, J = [`LARGE_Z_TERMS`], with z^{−m−j} = (s_k/|s_0|)^{−m−j}·
    /// (|s_0|·p)^{−m−j} (principal branches: Re z > 0 and arg z = arg s_k, so
    /// Ln z = Ln(s_k/|s_0|) + ln(|s_0|·p) and Ln(1 + z) = Ln z + Ln(1 + 1/z)).
    ///
    /// Why: at small y every |z| is large and the explicit term costs four transcendental
    /// calls per node and abscissa; here it costs one power per node (shared by every
    /// abscissa) and one complex power per abscissa.
    ///
    /// Accuracy: the series' remainder after J terms is ≤ (m)_J/J!·|z|^{−J}/(1 −
    /// (m + J)/((J + 1)|z|)) of |z|^{−m}: at |z| ≥ 30, J = 12, ≤ 3.1e-19 of it at m = 0.5 and
    /// ≤ 2.5e-12 of 30^{−12} at m = 12.2, where the region ends (2^{60/m} < 30 above). No
    /// overflow: |s_k|/|s_0| ∈ [1, 8.2] and |s_0|·p ≥ 30/8.2 on every region, so each
    /// factor is ≤ 1 apart from (|s_k|/|s_0|)^{m+J} ≤ 8.2^{m+J}; the factors (|s_0|·p)^{−m−j}
    /// of nodes near saturation may underflow to 0, dropping terms below 2^−60 of jac.
    /// Checked against the per-s form with exact ln(1 + z)
    /// (`tests::non_integer_batched_log_laplace_matches_the_per_s_form`: |z| up to ~1e30) and
    /// against the all-explicit sum (`tests::large_z_series_matches_the_explicit_terms`).
    fn add_large_z_terms(
        &self,
        (acc_re, acc_im): (&mut [f64; EULER_POINTS], &mut [f64; EULER_POINTS]),
        s: &[Complex64; EULER_POINTS],
        sat_k: &[usize; EULER_POINTS],
        big_k: &[usize; EULER_POINTS],
    ) {
        const K: usize = EULER_POINTS;
        const J: usize = LARGE_Z_TERMS;
        let m = self.m;
        // The saturated nodes: their jac (one running sum over the union of the ranges).
        let mut jac_sum = 0.0;
        let mut next = 0;
        for k in 0..K {
            while next < sat_k[k] {
                jac_sum += self.nodes[next].0;
                next += 1;
            }
            acc_re[k] += jac_sum;
        }
        let (lo, hi) = (sat_k[0], big_k[K - 1]);
        if lo >= hi {
            return;
        }
        let s0 = s[0].norm();
        // e_j[l] = jac·(|s_0|·p)^{−m−j} for the union of the regions.
        let e: Vec<[f64; J]> = self.nodes[lo..hi]
            .iter()
            .map(|&(jac, p)| {
                let q = s0 * p;
                let r = 1.0 / q;
                let mut v = [0.0; J];
                v[0] = jac * (-m * q.ln()).exp();
                for j in 1..J {
                    v[j] = v[j - 1] * r;
                }
                v
            })
            .collect();
        let b: [f64; J] = {
            let mut b = [1.0; J];
            for j in 1..J {
                b[j] = -b[j - 1] * (m + (j - 1) as f64) / j as f64;
            }
            b
        };
        for k in 0..K {
            let (a, z) = (sat_k[k], big_k[k]);
            if a >= z {
                continue;
            }
            let mut sums = [0.0; J];
            let mut jac = 0.0;
            for (l, v) in e[a - lo..z - lo].iter().enumerate() {
                jac += self.nodes[a + l].0;
                for j in 0..J {
                    sums[j] += v[j];
                }
            }
            // (s_k/|s_0|)^{−m} and |s_0|/s_k.
            let ratio = s[k] / s0;
            let w = (ratio.ln() * -m).exp();
            let inv = ratio.inv();
            let (mut pow, mut series) = (w, Complex64::new(0.0, 0.0));
            for j in 0..J {
                series += pow * (b[j] * sums[j]);
                pow *= inv;
            }
            acc_re[k] += jac - series.re;
            acc_im[k] -= series.im;
        }
    }

    /// F_I(y) (dimensionless) at y > 0 (W, ≥ the y the table was built for): the Euler
    /// inversion of e^{−Ψ(s)}/s, i.e. [`euler_inversion`] with Ψ from
    /// [`Self::log_laplace_euler`], accepted when the Euler sum's own truncation estimate
    /// ([`euler_combine_checked`]) is ≤ [`EULER_CHECK_TOLERANCE`]; else the same inversion
    /// with more terms ([`checked_inversion`]). Accuracy: that estimate plus the discretisation
    /// error ≈ 2e-9.
    ///
    /// Why the check: where I | u_k is concentrated about its mean (sd/mean ≲ 0.1: large m,
    /// small α, dense networks, large u_k) the 26-term sum had not converged near the top of
    /// the CDF's rise: values 1.0016 and 0.99995 where the truth is 1 − 1e-6 (α = 2.59,
    /// m = 39.92, λ = 93.6 /km², u_k = 16.5), which moved P(SIR > 5 dB) there by 5e-5 and,
    /// through y_q, let 1 − F_I ≤ 2e-8 pass on an overshoot.
    ///
    /// # Errors
    /// [`Error::Quadrature`] when even [`LONG_EULER_BLOCKS`] blocks do not reach the tolerance
    /// or would leave the table's |s| range by more than [`LONG_EULER_S_RANGE`].
    pub(crate) fn cdf(&self, y: f64) -> Result<f64> {
        checked_inversion(y, self.s_max, |block| {
            if block == 0 {
                self.log_laplace_euler(y)
            } else {
                self.log_laplace_euler_with(y, block, true)
            }
        })
    }

    /// A table from explicit nodes (πλ·weight·dw, p = Ω·G/m) in increasing w (so p
    /// decreasing) with Nakagami shape `m`, valid for every |s| (no analytic tail: every node
    /// is either explicit or summed by the series from the suffix sums): the tables of the
    /// channel route, one per link state ([`InterferenceLaw`]).
    pub(crate) fn from_nodes(mut nodes: Vec<(f64, f64)>, m: f64) -> Self {
        nodes.sort_by(|a, b| b.1.total_cmp(&a.1));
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
        Self {
            nodes,
            suffix,
            tails: Vec::new(),
            tail_lin: 0.0,
            tail_quad: 0.0,
            m,
            omega: 1.0,
            alpha: 1.0,
            pil: 0.0,
            s_max: f64::INFINITY,
        }
    }

    /// E[I] = Ψ′(0) (W) and Var I = −Ψ″(0) (W²) of a table without analytic tails
    /// ([`Self::from_nodes`]): m·Σ jac·p and m(m + 1)·Σ jac·p².
    pub(crate) fn node_moments(&self) -> (f64, f64) {
        self.suffix.first().map_or((0.0, 0.0), |s| {
            (self.m * s[0], self.m * (self.m + 1.0) * s[1])
        })
    }

    /// The mean number of interferers Σ jac of a table without analytic tails (its void
    /// probability is e^{−this}).
    pub(crate) fn node_count(&self) -> f64 {
        self.nodes.iter().map(|n| n.0).sum()
    }
}

/// F_I(y) (dimensionless) at y > 0 from Ψ at the Euler abscissae, `psi(b)` giving Ψ at the
/// 27 abscissae of block b (b = 0: the default sum's): the default 26-term Euler inversion of
/// e^{−Ψ(s)}/s, accepted when its own truncation estimate ([`euler_combine_checked`]) is
/// ≤ [`EULER_CHECK_TOLERANCE`]; else longer sums of [`LONG_EULER_BLOCKS`] blocks (n + 12
/// terms, n = 27·blocks − 13), the first whose estimate is ≤ the tolerance, as long as their
/// largest |s| stays within [`LONG_EULER_S_RANGE`]·`s_max` (the table's range). Accuracy: the
/// estimate plus the discretisation error ≈ 2e-9.
///
/// Why the check: where I | u_k is concentrated about its mean (sd/mean ≲ 0.1: large m,
/// small α, dense networks, large u_k) the 26-term sum had not converged near the top of
/// the CDF's rise: values 1.0016 and 0.99995 where the truth is 1 − 1e-6 (α = 2.59,
/// m = 39.92, λ = 93.6 /km², u_k = 16.5), which moved P(SIR > 5 dB) there by 5e-5.
///
/// # Errors
/// [`Error::Quadrature`] when even the longest sum does not reach the tolerance or would leave
/// the table's |s| range.
pub(crate) fn checked_inversion(
    y: f64,
    s_max: f64,
    psi: impl Fn(usize) -> [Complex64; EULER_POINTS],
) -> Result<f64> {
    const M: usize = 12;
    let s = euler_abscissae(y);
    let psi0 = psi(0);
    let first: [f64; EULER_POINTS] = std::array::from_fn(|k| ((-psi0[k]).exp() / s[k]).re);
    let (value, mut estimate) = euler_combine_checked(&first, y);
    if estimate <= EULER_CHECK_TOLERANCE {
        return Ok(value);
    }
    let mut re: Vec<f64> = first.to_vec();
    let (x, h) = (EULER_A / (2.0 * y), std::f64::consts::PI / y);
    for &blocks in &LONG_EULER_BLOCKS {
        let terms = blocks * EULER_POINTS - 1;
        let top = (x * x + (h * terms as f64).powi(2)).sqrt();
        if top > LONG_EULER_S_RANGE * s_max {
            break;
        }
        for b in re.len() / EULER_POINTS..blocks {
            let psi = psi(b);
            let off = (b * EULER_POINTS) as f64;
            re.extend((0..EULER_POINTS).map(|k| {
                let s = Complex64::new(x, h * (k as f64 + off));
                ((-psi[k]).exp() / s).re
            }));
        }
        let (value, est) = euler_combine_long(&re, y, terms - M, M);
        estimate = est;
        if est <= EULER_CHECK_TOLERANCE {
            return Ok(value);
        }
    }
    Err(Error::Quadrature {
        what: "interference CDF F_I(y | u_k) (Euler inversion): the alternating series has not converged within 270 terms (interference concentrated about its mean)",
        value: y,
        error: estimate,
    })
}

/// The interference of a multi-state link model: Ψ(s) = Σ_ξ Ψ_ξ(s), one table per link
/// state with its own Nakagami m (links independent given the geometry, so the Laplace
/// functionals multiply), and F_I by the same checked inversion as one table
/// ([`checked_inversion`]).
pub(crate) struct InterferenceLaw {
    tables: Vec<InterferenceTable>,
}

impl InterferenceLaw {
    /// The law of the sum of the tables' interferences (at least one table).
    pub(crate) fn new(tables: Vec<InterferenceTable>) -> Self {
        Self { tables }
    }

    /// E[I] (W) and Var I (W²): the sums of the tables' ([`InterferenceTable::node_moments`]).
    pub(crate) fn moments(&self) -> (f64, f64) {
        self.tables.iter().fold((0.0, 0.0), |(m, v), t| {
            let (tm, tv) = t.node_moments();
            (m + tm, v + tv)
        })
    }

    /// The mean number of interferers (the void probability is e^{−this}).
    pub(crate) fn count(&self) -> f64 {
        self.tables.iter().map(InterferenceTable::node_count).sum()
    }

    /// F_I(y) at y > 0 (W) by [`checked_inversion`] of the summed Ψ.
    ///
    /// # Errors
    /// As [`checked_inversion`].
    pub(crate) fn cdf(&self, y: f64) -> Result<f64> {
        let s_max = self
            .tables
            .iter()
            .map(|t| t.s_max)
            .fold(f64::INFINITY, f64::min);
        checked_inversion(y, s_max, |block| {
            let mut sum = [Complex64::new(0.0, 0.0); EULER_POINTS];
            for t in &self.tables {
                let psi = t.log_laplace_euler_with(y, block, true);
                for (a, b) in sum.iter_mut().zip(psi) {
                    *a += b;
                }
            }
            sum
        })
    }
}

/// The |z| = |s|·p at and above which [`InterferenceTable::cdf`] (non-integer m) sums a node
/// by the binomial series in 1/z ([`InterferenceTable::add_large_z_terms`]): with
/// [`LARGE_Z_TERMS`] terms the remainder is ≤ (m)_12/12!·30^{−12}/(1 − (m + 12)/390) of
/// |z|^{−m} (3.1e-19 at m = 0.5).
pub(crate) const LARGE_Z_CUT: f64 = 30.0;

/// The number of terms of the large-|z| series of [`InterferenceTable::add_large_z_terms`].
const LARGE_Z_TERMS: usize = 12;

/// The |z| below which [`InterferenceTable::cdf`] (non-integer m) sums a node by the
/// [`SERIES_TERMS`]-term expansion from the suffix sums: ζ = max(1e-6, (1.2e-13/((m + 1)
/// (m + 2)(m + 3)(m + 4)))^{1/4}).
///
/// Why this value: the remainder after four terms is ≤ (m)_5/5!·ζ⁵/(1 − ζ(m + 5)/6) per
/// node, relative to the node's term (≈ m·ζ) ≤ (m + 1)(m + 2)(m + 3)(m + 4)/120·ζ⁴·
/// (1 + 2ζ(m + 5)/6) ≈ 1e-15: 2.8e-4 at m = 0.5, 5.8e-5 at m = 10, 1.8e-5 at m = 30 (the
/// integer-m [`series_cut`] keeps the looser bound of the earlier two-term rule).
pub(crate) fn small_z_cut(m: f64) -> f64 {
    (1.2e-13 / ((m + 1.0) * (m + 2.0) * (m + 3.0) * (m + 4.0)))
        .powf(0.25)
        .max(1e-6)
}

/// |z| = 2^{60/m}: at and above it |(1 + z)^{−m}| ≤ 2^−60 and a node's term
/// 1 − (1 + z)^{−m} is 1 to below its rounding ([`InterferenceTable::add_large_z_terms`]).
fn large_z_saturation(m: f64) -> f64 {
    (60.0 * std::f64::consts::LN_2 / m).exp()
}

/// The largest truncation estimate of the Euler sum ([`euler_combine_checked`]) at which
/// [`InterferenceTable::cdf`] accepts a value (dimensionless, absolute in F_I): of the order of
/// the exact route's stated accuracy (~1e-6); at the paper's parameters only points near the
/// top of the CDF's rise at large u_k (weight ≲ 1e-3) exceed it.
pub(crate) const EULER_CHECK_TOLERANCE: f64 = 1e-6;

/// The numbers of 27-abscissa blocks of [`checked_inversion`]'s Euler sums, in
/// order (54, 108, 270 terms; each block costs about one default inversion). Two blocks
/// first: at the paper's network the check's share of the whole curve fell from ~15 % with
/// three blocks first to ~5–7 % (criterion, noisy machine).
const LONG_EULER_BLOCKS: [usize; 3] = [2, 4, 10];

/// How far beyond the table's own s_max [`checked_inversion`] may evaluate Ψ: the
/// table's nodes beyond w_cut are a two-term expansion in s·p < 1e-6 at s_max, whose relative
/// error (m + 1)(m + 2)/6·(s·p)² stays ≤ 1e-10·(m + 1)(m + 2)/6 at 10·s_max.
const LONG_EULER_S_RANGE: f64 = 10.0;

/// The number of terms of the small-|z| expansion 1 − (1 + z)^{−m} = Σ_j c_j z^j,
/// c_j = (−1)^{j+1}(m)_j/j!, that [`InterferenceTable::cdf`] sums from the suffix sums
/// beyond its cut ([`series_cut`]).
const SERIES_TERMS: usize = 4;

/// The |z| = |s|·p below which [`InterferenceTable::cdf`] (integer m) replaces a node's term
/// by the [`SERIES_TERMS`]-term expansion: ζ = 10⁻³·(20/((m + 3)(m + 4)))^{1/4}.
///
/// Why this value: the remainder after four terms is at most (m)_5/5!·ζ⁵/(1 − ζ(m + 5)/6)
/// per node, i.e. relative to the node's term (≈ m·z) ≤ (m + 1)(m + 2)(m + 3)(m + 4)/120 ·
/// ζ⁴·(1 + 2ζ(m + 5)/6), the same bound as that of the two-term expansion below 10⁻⁶ used
/// before ((m + 1)(m + 2)/6 · 10⁻¹², i.e. ≤ 2e-12 at m = 2) up to the
/// factor 1 + 2ζ(m + 5)/6 ≤ 1.02. The cut moves by (10³·ζ)^{2/α} in w: at m = 2, α = 2.8,
/// ≈ 5 units of ln w, a quarter of the explicit nodes of the paper's tables.
fn series_cut(m: f64) -> f64 {
    1e-3 * (20.0 / ((m + 3.0) * (m + 4.0))).powf(0.25)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::euler_inversion;

    /// Nodes (jac, p) of a smooth interferer density in ln w with p spanning the explicit terms,
    /// the series cut and the expansion.
    fn nodes(scale: f64, count: usize) -> Vec<(f64, f64)> {
        (0..count)
            .map(|i| {
                let x = i as f64 / (count - 1) as f64;
                (0.02 + 0.01 * x, scale * 10f64.powf(2.0 - 12.0 * x))
            })
            .collect()
    }

    /// The law of two per-state tables (m = 2 and m = 1.5, the second 20 dB weaker) against
    /// the independent per-s route: Ψ summed from each table's `log_laplace_complex` and the
    /// plain Euler inversion, where that inversion has converged; and a one-table law equal
    /// to the table's own checked inversion, bit for bit.
    #[test]
    fn multi_state_law_matches_the_per_s_inversion() {
        let los = InterferenceTable::from_nodes(nodes(1.0, 300), 2.0);
        let nlos = InterferenceTable::from_nodes(nodes(0.01, 300), 1.5);
        let (m0, v0) = los.node_moments();
        // Moments against the nodes directly: E[I] = Σ jac·m·p, Var = Σ jac·m(m+1)p².
        let direct: (f64, f64) = nodes(1.0, 300).iter().fold((0.0, 0.0), |(a, b), &(j, p)| {
            (a + j * 2.0 * p, b + j * 6.0 * p * p)
        });
        assert!((m0 / direct.0 - 1.0).abs() < 1e-13 && (v0 / direct.1 - 1.0).abs() < 1e-13);
        let single =
            InterferenceLaw::new(vec![InterferenceTable::from_nodes(nodes(1.0, 300), 2.0)]);
        let law = InterferenceLaw::new(vec![los, nlos]);
        let (mean, _) = law.moments();
        let mut compared = 0;
        for r in [0.05, 0.2, 0.5, 1.0, 2.0, 5.0, 20.0] {
            let y = r * mean;
            assert_eq!(
                single.cdf(y).unwrap().to_bits(),
                single.tables[0].cdf(y).unwrap().to_bits()
            );
            let got = law.cdf(y).unwrap();
            let fhat = |s: Complex64| {
                let psi: Complex64 = law.tables.iter().map(|t| t.log_laplace_complex(s)).sum();
                (-psi).exp() / s
            };
            let reference = euler_inversion(fhat, y);
            assert!(
                (got - reference).abs() < 1e-9,
                "F_I({y}) = {got} vs {reference}"
            );
            assert!((0.0..=1.0 + 1e-9).contains(&got));
            compared += 1;
        }
        assert_eq!(compared, 7);
        // The void probability e^{−count} bounds F_I from below.
        assert!(law.cdf(1e-6 * mean).unwrap() >= (-law.count()).exp() - 1e-9);
    }
}
