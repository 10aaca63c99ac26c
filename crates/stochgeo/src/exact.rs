//! The approximation-free routes: the interference's Laplace functional beyond the serving
//! UAVs, tabulated; its numerical inversion; the law of the coherent signal amplitude by
//! numerical convolution; the coverage probability of the k-UAV CoMP scheme.

use crate::distance::unit_gamma_density;
use crate::network::Network;
use crate::numerics::{GaussLegendre, euler_inversion, euler_max_abs_s, gamma_p, ln_gamma};
use crate::{Error, Result};
use num_complex::Complex64;
use rayon::prelude::*;

/// The interference beyond r_k = √(u_k/λπ) tabulated for its log-Laplace transform
/// Ψ(s) = πλ·E_h∫_{w₀}^{W} [1 − (1 + s·p(w))^{−m}] dw, p(w) = Ω w^{−α/2}/m, w = r² + h², and its
/// derivatives, for every |s| ≤ s_max at once. The height average is folded into a step
/// density ρ(w) (the share of height nodes whose range [w₀(h), W(h)] covers w), so one sweep
/// in x = ln w serves every height: composite Gauss–Legendre between consecutive steps
/// (panels of width ≤ 1, 4–12 points by width) up to the point where s_max·p < 1e-6, beyond
/// which the integrand is replaced by its two-term expansion in s·p, integrated in closed form
/// (relative error < 1e-12). The powers w^{−α/2} are computed once per table, not once per s.
pub(crate) struct InterferenceTable {
    /// (πλ·ρ·weight·dw, p) per node, in increasing w (so p decreasing).
    nodes: Vec<(f64, f64)>,
    /// Suffix sums of jac·p and jac·p² (for the small-|s·p| expansion).
    suffix: Vec<(f64, f64)>,
    /// Per height node: (weight, w_c, W) of the analytic tail, if any.
    tails: Vec<(f64, f64, f64)>,
    m: f64,
    omega: f64,
    alpha: f64,
    pil: f64,
}

impl InterferenceTable {
    pub(crate) fn new(net: &Network, u_1: f64, s_max: f64) -> Result<Self> {
        let f = net.fading();
        let (m, omega, alpha) = (f.m, f.omega, net.alpha());
        let pil = std::f64::consts::PI * net.lambda();
        let r0sq = u_1 / net.lambda_pi();
        let big = net.radius();
        // s_max·Ω·w^{−α/2}/m = 1e-6  ⇔  w = (1e6·s_max·Ω/m)^{2/α}.
        let w_cut = (1e6 * s_max * omega / m).powf(2.0 / alpha);
        // The heights enter only through where each height's range [w₀(h), W(h)] starts and
        // ends: Ψ = πλ∫ g(w)·ρ(w) dw with ρ the step function Σ_h wt_h·1{w₀(h) ≤ w < W(h)}.
        // One sweep in x = ln w over the sorted steps integrates g once for all heights.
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
        let mut rules: Vec<(usize, crate::numerics::GaussLegendre)> = Vec::new();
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
            let gl = match rules.iter().position(|(o, _)| *o == order) {
                Some(j) => &rules[j].1,
                None => {
                    rules.push((order, crate::numerics::GaussLegendre::new(order)));
                    &rules[rules.len() - 1].1
                }
            };
            for k in 0..panels {
                let lo = x_a + k as f64 * width;
                for (x, gw) in gl.on(lo, lo + width) {
                    let w = x.exp();
                    nodes.push((pil * rho * gw * w, omega * w.powf(-alpha / 2.0) / m));
                }
            }
        }
        let mut suffix = vec![(0.0, 0.0); nodes.len()];
        let (mut s1, mut s2) = (0.0, 0.0);
        for i in (0..nodes.len()).rev() {
            let (jac, p) = nodes[i];
            s1 += jac * p;
            s2 += jac * p * p;
            suffix[i] = (s1, s2);
        }
        Ok(Self {
            nodes,
            suffix,
            tails,
            m,
            omega,
            alpha,
            pil,
        })
    }

    /// ∫_{a}^{b} w^{−e} dw for e > 0 (b may be ∞ only for e > 1), ln(b/a) at e = 1.
    fn power_integral(e: f64, a: f64, b: f64) -> f64 {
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
    /// two-term expansion 1 − (1+z)^{−m} ≈ mz − m(m+1)z²/2 (relative error < 1e-12) from the
    /// precomputed suffix sums of jac·p and jac·p², so the cost per s is the number of nodes
    /// that matter for that s.
    pub(crate) fn log_laplace_complex(&self, s: Complex64) -> Complex64 {
        let one = Complex64::new(1.0, 0.0);
        let m = self.m;
        let cut = 1e-6 / s.norm();
        let mut acc = Complex64::new(0.0, 0.0);
        let integer_m = self.m.fract() == 0.0 && self.m <= 20.0;
        let n_explicit = self.nodes.partition_point(|&(_, p)| p >= cut);
        let explicit = &self.nodes[..n_explicit];
        if integer_m {
            // Integer m: 1 − (1+z)^{−m} = z·Σ_{i<m}(1+z)^i/(1+z)^m, no cancellation, no powf.
            let mi = self.m as i32;
            for &(jac, p) in explicit {
                let z = s * p;
                let zp = one + z;
                let mut geo = Complex64::new(0.0, 0.0);
                let mut pow = one;
                for _ in 0..mi {
                    geo += pow;
                    pow *= zp;
                }
                acc += z * geo / pow * jac;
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
        if let Some(&(s1, s2)) = self.suffix.get(n_explicit) {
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

/// Grid sizes of the exact route (accuracy in the tests: ~1e-6 against the k = 1 closed
/// route; see `Network::exact_coverage_curve`).
const T_GRID: usize = 2048;
const Y_GRID: usize = 96;
const U_PANELS: usize = 12;
const U_POINTS: usize = 6;

/// Cubic Hermite interpolation (Catmull–Rom slopes) of samples `f` on the uniform grid `x`,
/// clamped to the end values outside.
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

/// `times` successive trapezoid convolutions f ← f ∗ g of densities on the same uniform grid
/// (step dt): c_i = dt·(Σ_{j≤i} f_j g_{i−j} − ½ f_0 g_i − ½ f_i g_0). Each full sum is done by
/// FFT (zero-padded to 2n, O(n log n); absolute rounding ~1e-16 of the peak, negatives clamped
/// to 0), with the plans and g's spectrum computed once for all steps.
fn convolve_repeatedly(mut f: Vec<f64>, g: &[f64], times: usize, dt: f64) -> Vec<f64> {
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
    let mut g_hat = pad(g);
    fwd.process(&mut g_hat);
    let norm = 1.0 / len as f64;
    for _ in 0..times {
        let mut a = pad(&f);
        fwd.process(&mut a);
        for (x, y) in a.iter_mut().zip(&g_hat) {
            *x *= y;
        }
        inv.process(&mut a);
        f = (0..n)
            .map(|i| {
                let full = a[i].re * norm;
                ((full - 0.5 * (f[0] * g[i] + f[i] * g[0])) * dt).max(0.0)
            })
            .collect();
    }
    f
}

/// The largest T grid the exact route refines to (from [`T_GRID`], doubling) when the grid
/// does not resolve the amplitude densities to [`RESOLUTION_TOLERANCE`].
const MAX_T_GRID: usize = 16_384;

/// The largest |grid mass − exact mass| of the single-UAV amplitude mixtures on the T grid
/// (both known: the exact mass below t_max is Σ w·P(m, m t_max²/(Ωc²))): the trapezoid
/// rule's O(dt²) error, of the order of the route's stated accuracy (~1e-6).
const RESOLUTION_TOLERANCE: f64 = 1e-6;

/// The largest half-width of the interval in which the coverage contribution of the T mass
/// beyond the grid lies ([lost·F_I(t_max²/γ), lost]); the midpoint is used. Of the order of
/// the route's accuracy: the "lost" mass also holds the grid's ~1e-6 trapezoid error.
const TRUNCATION_TOLERANCE: f64 = 1e-6;

/// Relative level below the peak at which an amplitude density is no longer added to the
/// grid (its remaining mass is below 1e-25 × 2 048 of the peak's: negligible).
const DENSITY_FLOOR: f64 = 1e-25;

/// Shared per-curve tables of the T grid: ln j and ((j+1)/j)^{2m−1}.
struct GridTables {
    n: usize,
    ln_j: Vec<f64>,
    up: Vec<f64>,
}

impl GridTables {
    fn new(n: usize, m: f64) -> Self {
        let e = 2.0 * m - 1.0;
        let ln_j = (0..n).map(|j| (j as f64).ln()).collect();
        let up = (0..n)
            .map(|j| {
                if j == 0 {
                    0.0
                } else {
                    (e * (1.0 / j as f64).ln_1p()).exp()
                }
            })
            .collect();
        Self { n, ln_j, up }
    }
}

/// Adds the mixture Σ w·f_c(t_j) of Nakagami amplitude densities c·‖h‖ to `out` on the grid
/// t_j = j·dt, f_c(t) = f(t/c)/c, f(x) = 2m^m/(Γ(m)Ω^m)·x^{2m−1}e^{−mx²/Ω}, and returns the
/// exact mass of the mixture below t_max = (n − 1)·dt.
///
/// Method: each density is evaluated in logarithms at its peak j* ≈ c√(Ω(2m−1)/(2m))/dt and
/// continued outward by the exact ratio f(t_{j+1})/f(t_j) = ((j+1)/j)^{2m−1}·e^{−β(2j+1)},
/// β = m(dt/c)²/Ω (shared tables, two multiplications a point, relative drift ~ j·1e-16),
/// until it falls below [`DENSITY_FLOOR`] of the peak. Nothing over- or underflows for any
/// m ≤ 50 and any scale (the former j^{2m−1} powers overflowed at m = 50).
fn add_nakagami_mixture(
    out: &mut [f64],
    tabs: &GridTables,
    m: f64,
    omega: f64,
    dt: f64,
    scales: &[(f64, f64)],
) -> f64 {
    let n = tabs.n;
    let e = 2.0 * m - 1.0;
    let ln_norm = 2f64.ln() + m * m.ln() - ln_gamma(m) - m * omega.ln();
    let t_max = (n - 1) as f64 * dt;
    let mut exact_mass = 0.0;
    for &(c, w) in scales {
        if w == 0.0 {
            continue;
        }
        exact_mass += w * gamma_p(m, m * (t_max / c).powi(2) / omega);
        let x1 = dt / c;
        let beta = m * x1 * x1 / omega;
        let ln_pre = w.ln() + ln_norm + e * x1.ln() - c.ln();
        let ln_term = |j: usize| ln_pre + e * tabs.ln_j[j] - beta * (j * j) as f64;
        if e == 0.0 {
            out[0] += ln_pre.exp();
        }
        let j_star = ((e / (2.0 * beta)).sqrt().round() as usize).clamp(1, n - 1);
        let peak = ln_term(j_star).exp();
        if peak == 0.0 {
            continue;
        }
        let floor = (peak * DENSITY_FLOOR).max(1e-300);
        // Upward from the peak.
        let (mut t, mut ej) = (peak, (-beta * (2 * j_star + 1) as f64).exp());
        let e2 = (-2.0 * beta).exp();
        for j in j_star..n {
            out[j] += t;
            t *= tabs.up[j] * ej;
            ej *= e2;
            if t < floor {
                break;
            }
        }
        // Downward: f(t_{j}) = f(t_{j+1}) / (((j+1)/j)^{2m−1}·e^{−β(2j+1)}).
        let (mut t, mut ej) = (peak, (-beta * (2 * j_star - 1) as f64).exp());
        let inv_e2 = (2.0 * beta).exp();
        for j in (1..j_star).rev() {
            t /= tabs.up[j] * ej;
            ej *= inv_e2;
            out[j] += t;
            if t < floor {
                break;
            }
        }
    }
    exact_mass
}

/// Trapezoid mass of grid values with step dt.
fn trapezoid_mass(f: &[f64], dt: f64) -> f64 {
    let n = f.len();
    dt * (f.iter().sum::<f64>() - 0.5 * (f[0] + f[n - 1]))
}

impl Network {
    /// The exact coverage probability of the k-UAV CoMP scheme at each linear threshold
    /// (thresholds ≤ 0 give 1; any positive value is accepted here, the evaluator limits
    /// what users pass).
    ///
    /// Method: condition on u_k = λπr_k² (composite Gauss–Legendre over the Gamma(k) law, 72
    /// nodes on 12 cubically graded panels of [0, k + 12√k + 20], truncated at λπR² on a disk:
    /// the short-drop convention). Given u_k, the k − 1 inner UAVs are i.i.d. with u uniform on
    /// [0, u_k], independent of the interferers beyond r_k, so
    /// P(SIR > γ | u_k) = E_T[F_I(T²/γ | u_k)] where
    /// * the density of T = Σ d_i^{−α/2}‖h_i‖ is built on a grid of ≥ 2 048 points over
    ///   [0, t_max]: each term's density is the exact Nakagami scale mixture (32 × 24 Gauss
    ///   nodes over (u, h)), built in logarithms, then k − 1 trapezoid convolutions by FFT.
    ///   The grid doubles (to 16 384) until the single-UAV mixtures' grid mass matches their
    ///   exact mass to 1e-9, else a typed error;
    /// * t_max = min(mean + 14 sd of T, √(γ_max·y_q)) with y_q a point where
    ///   1 − F_I(y_q) ≤ 2e-8: beyond it every threshold is (almost) covered, so heavy-tailed T
    ///   (heights near 0) never stretches the grid; the mass of T beyond t_max contributes
    ///   lost·(1 + F_I(t_max²/γ))/2, its error bound ≤ 1e-7 is checked;
    /// * F_I(y | u_k) is the Abate–Whitt Euler inversion of e^{−Ψ(s)}/s, Ψ the log-Laplace
    ///   functional of the interference beyond r_k (tabulated, complex s, up to
    ///   [`euler_max_abs_s`] of the smallest y), on a log grid of y (≥ 96 points, ≥ 6 per
    ///   unit of ln y), interpolated by cubic Hermite splines.
    ///
    /// The u_k nodes run in parallel on the caller's rayon pool (summed in node order: the
    /// value does not depend on the thread count).
    ///
    /// No Gamma fit and no independence assumption is involved. Accuracy: ~1e-6 absolute
    /// (against the independent k = 1 route, which uses no grid and no inversion), dominated
    /// by the grids.
    ///
    /// # Errors
    /// [`Error::Quadrature`] when the grid cannot resolve the densities or the truncation
    /// bound fails; the interference table's errors.
    pub(crate) fn exact_coverage_curve(&self, thresholds: &[f64]) -> Result<Vec<f64>> {
        let kf = self.k() as f64;
        let u_top = (kf + 12.0 * kf.sqrt() + 20.0).min(self.mean_count());
        let gl = GaussLegendre::new(U_POINTS);
        let lg = ln_gamma(kf);
        let mut total = vec![0.0; thresholds.len()];
        // Panels graded as (i/P)³: at high thresholds P(SIR > γ | u_k) falls by orders of
        // magnitude within u_k < 1, and uniform panels would miss it.
        let edge = |i: usize| u_top * (i as f64 / U_PANELS as f64).powi(3);
        let u_nodes: Vec<(f64, f64)> = (0..U_PANELS)
            .flat_map(|p| gl.on(edge(p), edge(p + 1)).collect::<Vec<_>>())
            .collect();
        let tabs = GridTables::new(T_GRID, self.fading().m);
        // The u_k nodes are independent: rayon on the caller's pool, results summed in node
        // order so that the value does not depend on the thread count.
        let per_node: Vec<Result<Vec<f64>>> = u_nodes
            .par_iter()
            .map(|&(u, _)| self.exact_conditional_coverage(u, thresholds, &tabs))
            .collect();
        for (&(u, w), c) in u_nodes.iter().zip(per_node) {
            let d = unit_gamma_density(kf, lg, u);
            for (t, ci) in total.iter_mut().zip(c?) {
                *t += w * d * ci;
            }
        }
        Ok(total.into_iter().map(|x| x.clamp(0.0, 1.0)).collect())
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

    /// A point y with 1 − F_I(y | u) ≤ 2e-8 (by inversion, from mean + 10 sd outward), or ∞.
    fn interference_upper_point(&self, u: f64) -> Result<f64> {
        let (mean, var) = self.interference_mean_var_given(u)?;
        if mean <= 0.0 {
            return Ok(f64::INFINITY);
        }
        let sd = var.sqrt();
        let y0 = mean + 10.0 * sd;
        let table = InterferenceTable::new(self, u, euler_max_abs_s(y0))?;
        let mut y = y0;
        for _ in 0..6 {
            let cdf = euler_inversion(|s| (-table.log_laplace_complex(s)).exp() / s, y);
            if 1.0 - cdf <= 2e-8 {
                return Ok(y);
            }
            y = mean + 2.0 * (y - mean);
        }
        Ok(f64::INFINITY)
    }

    fn exact_conditional_coverage(
        &self,
        u: f64,
        thresholds: &[f64],
        tabs: &GridTables,
    ) -> Result<Vec<f64>> {
        let pos: Vec<f64> = thresholds.iter().copied().filter(|&g| g > 0.0).collect();
        if pos.is_empty() {
            return Ok(vec![1.0; thresholds.len()]);
        }
        let (gmin, gmax) = pos.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &g| {
            (lo.min(g), hi.max(g))
        });
        let lp = self.lambda_pi();
        let a = self.alpha();
        let nodes = self.heights().nodes();
        let c_of = |v: f64, h: f64| lp.powf(a / 4.0) * (v + lp * h * h).powf(-a / 4.0);
        let kth: Vec<(f64, f64)> = nodes.iter().map(|&(h, w)| (c_of(u, h), w)).collect();
        let inner: Vec<(f64, f64)> = if self.k() > 1 {
            GaussLegendre::new(32)
                .on(0.0, u)
                .flat_map(|(v, wv)| nodes.iter().map(move |&(h, wh)| (v, h, wv / u * wh)))
                .map(|(v, h, w)| (c_of(v, h), w))
                .collect()
        } else {
            Vec::new()
        };
        let (mean, var) = self.grid_signal_moments(&kth, &inner);
        let t_mom = mean + 14.0 * var.max(0.0).sqrt();
        let t_cover = (gmax * self.interference_upper_point(u)?).sqrt();
        let mut t_max = t_mom.min(t_cover);
        let mut n = T_GRID;
        // At most three refinements of the grid and four widenings of t_max.
        let (mut refined, mut widened) = (0, 0);
        loop {
            match self.conditional_on_grid(
                u,
                thresholds,
                (gmin, gmax),
                t_max,
                n,
                tabs,
                &kth,
                &inner,
            )? {
                GridOutcome::Done(v) => return Ok(v),
                GridOutcome::Refine if n < MAX_T_GRID && refined < 3 => {
                    n *= 2;
                    refined += 1;
                }
                GridOutcome::Widen if t_max < t_cover && widened < 4 => {
                    t_max = (2.0 * t_max).min(t_cover);
                    widened += 1;
                }
                outcome => {
                    return Err(Error::Quadrature {
                        what: match outcome {
                            GridOutcome::Refine => {
                                "exact coverage: the T grid cannot resolve the amplitude densities within 16 384 points"
                            }
                            _ => {
                                "exact coverage: the signal mass beyond the T grid is not resolved"
                            }
                        },
                        value: t_max,
                        error: f64::NAN,
                    });
                }
            }
        }
    }

    /// One attempt of [`Self::exact_conditional_coverage`] on a grid of `n` points over
    /// [0, t_max].
    fn conditional_on_grid(
        &self,
        u: f64,
        thresholds: &[f64],
        (gmin, gmax): (f64, f64),
        t_max: f64,
        n: usize,
        tabs: &GridTables,
        kth: &[(f64, f64)],
        inner: &[(f64, f64)],
    ) -> Result<GridOutcome> {
        let f = self.fading();
        let (m, omega) = (f.m, f.omega);
        let own;
        let tabs = if tabs.n == n {
            tabs
        } else {
            own = GridTables::new(n, m);
            &own
        };
        let dt = t_max / (n - 1) as f64;
        let mut f_t = vec![0.0; n];
        let exact_k = add_nakagami_mixture(&mut f_t, tabs, m, omega, dt, kth);
        if (trapezoid_mass(&f_t, dt) - exact_k).abs() > RESOLUTION_TOLERANCE {
            return Ok(GridOutcome::Refine);
        }
        if !inner.is_empty() {
            let mut g_in = vec![0.0; n];
            let exact_in = add_nakagami_mixture(&mut g_in, tabs, m, omega, dt, inner);
            if (trapezoid_mass(&g_in, dt) - exact_in).abs() > RESOLUTION_TOLERANCE {
                return Ok(GridOutcome::Refine);
            }
            f_t = convolve_repeatedly(f_t, &g_in, self.k() - 1, dt);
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
        let t_lo = (j_lo as f64 * dt).max(dt);
        let (y_lo, y_hi) = ((t_lo * t_lo / gmax).ln(), (t_max * t_max / gmin).ln());
        // At least Y_GRID points, and ≥ 6 per unit of ln y.
        let ny = ((y_hi - y_lo) * 6.0).ceil().max(Y_GRID as f64) as usize;
        let dy = (y_hi - y_lo) / (ny - 1) as f64;
        let table = InterferenceTable::new(self, u, euler_max_abs_s(y_lo.exp()))?;
        let cdf: Vec<f64> = (0..ny)
            .map(|i| {
                let y = (y_lo + i as f64 * dy).exp();
                euler_inversion(|s| (-table.log_laplace_complex(s)).exp() / s, y).clamp(0.0, 1.0)
            })
            .collect();
        let mut out = Vec::with_capacity(thresholds.len());
        for &g in thresholds {
            if g <= 0.0 {
                out.push(1.0);
                continue;
            }
            let f_end = interp(y_lo, dy, &cdf, (t_max * t_max / g).ln()).clamp(0.0, 1.0);
            if 0.5 * lost * (1.0 - f_end) > TRUNCATION_TOLERANCE {
                return Ok(GridOutcome::Widen);
            }
            let body: f64 = (j_lo..n)
                .map(|j| {
                    let t = j as f64 * dt;
                    let y = if t > 0.0 {
                        (t * t / g).ln()
                    } else {
                        f64::NEG_INFINITY
                    };
                    tw[j] * f_t[j] * interp(y_lo, dy, &cdf, y).clamp(0.0, 1.0)
                })
                .sum();
            let v = body + 0.5 * lost * (1.0 + f_end);
            if !v.is_finite() {
                return Err(Error::Quadrature {
                    what: "exact conditional coverage",
                    value: v,
                    error: f64::NAN,
                });
            }
            out.push(v);
        }
        Ok(GridOutcome::Done(out))
    }
}

/// What one grid attempt of the exact route found.
enum GridOutcome {
    Done(Vec<f64>),
    /// The amplitude densities are not resolved: refine the grid.
    Refine,
    /// The mass beyond t_max matters at some threshold: widen the grid.
    Widen,
}
