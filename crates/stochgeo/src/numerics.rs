//! Special functions and quadrature that the analysis needs, each with its method and accuracy.
//!
//! * [`upper_gamma`] Γ(s, x) for **any real s** (statrs stops at s > 0): Lentz continued fraction
//!   for x ≥ 1; for x < 1, Γ(s, 1) plus the term-wise integrated series of ∫ₓ¹ t^{s−1}e^{−t} dt
//!   (stable near non-positive integers, where it passes through E₁). ~1e-14 relative.
//! * [`gamma_q`], [`gamma_p`]: regularized incomplete gamma for 0 < s ≤ 1e8 (series and
//!   continued fraction in logarithms; NaN outside the domain, never a panic).
//! * [`pcf_d_scaled`]: e^{z²/4}·D_{−ν}(z) for ν > 0, z ≥ 0 from the integral representation
//!   D_{−ν}(z) = e^{−z²/4}/Γ(ν)·∫₀^∞ t^{ν−1}e^{−zt−t²/2} dt (Gradshteyn 9.241.2), adaptive
//!   Gauss–Kronrod; ~1e-12 relative.
//! * [`integrate`], [`integrate_to_infinity`]: adaptive Gauss–Kronrod (bilby, G10K21) with a
//!   convergence check; [`GaussLegendre`] fixed rules for smooth integrands.
//! * [`euler_inversion`]: Abate–Whitt Euler algorithm for numerical Laplace inversion.

use crate::{Error, Result};
use num_complex::Complex64;
use statrs::function::gamma as sg;
use std::sync::OnceLock;

mod euler;
pub use euler::{
    EULER_A, EULER_POINTS, EULER_TERMS, euler_abscissae, euler_combine, euler_inversion,
    euler_max_abs_s,
};
#[cfg(test)]
pub(crate) use euler::{
    add_integer_m_euler_terms, add_integer_m_euler_terms_nodes, integer_m_term,
};
pub(crate) use euler::{
    add_integer_m_euler_terms_nodes_from, euler_combine_checked, euler_combine_long,
};

/// Γ(s) for real s (statrs, reflection for s < 0.5; ~1e-15 relative). Above s = 150 it is
/// e^{ln Γ(s)} (~1e-13 relative, +∞ beyond s ≈ 171.6 where Γ leaves the double range).
/// NaN for NaN; ±∞ at the poles s = 0, −1, −2, … as statrs gives.
pub fn gamma(s: f64) -> f64 {
    if s.is_nan() {
        return f64::NAN;
    }
    if s > 150.0 {
        return ln_gamma(s).exp();
    }
    sg::gamma(s)
}

/// ln Γ(s) for s > 0 (statrs, ~1e-15 relative away from s = 1, 2); NaN for s ≤ 0 or NaN
/// (outside the documented domain), +∞ for s = +∞.
pub fn ln_gamma(s: f64) -> f64 {
    if s.is_nan() || s <= 0.0 {
        return f64::NAN;
    }
    sg::ln_gamma(s)
}

/// The largest shape s for which [`gamma_p`] and [`gamma_q`] are evaluated: the series and the
/// continued fraction need ≈ 8√s terms, and this bounds their work at [`INCOMPLETE_GAMMA_TERMS`].
pub const MAX_INCOMPLETE_GAMMA_SHAPE: f64 = 1e8;

/// The term budget of the incomplete-gamma series and continued fraction (≈ 8√s terms are
/// needed for 1e-16 at shape s, so 100 000 covers [`MAX_INCOMPLETE_GAMMA_SHAPE`]).
const INCOMPLETE_GAMMA_TERMS: u32 = 100_000;

/// P(s, x) by its power series for x < s + 1: x^s e^{−x}/Γ(s+1)·Σ_n x^n/((s+1)…(s+n)),
/// the prefactor in logarithms. Returns None when the term budget runs out.
fn gamma_p_series(s: f64, x: f64) -> Option<f64> {
    let ln_pre = s * x.ln() - x - ln_gamma(s + 1.0);
    let mut term = 1.0;
    let mut sum = 1.0;
    for n in 1..=INCOMPLETE_GAMMA_TERMS {
        term *= x / (s + f64::from(n));
        sum += term;
        if term < 1e-17 * sum {
            return Some((ln_pre + sum.ln()).exp());
        }
    }
    None
}

/// ln Γ(s, x) by the continued fraction (modified Lentz) for x > 0 and any real s: the value
/// is e^{s ln x − x}·h with h the fraction, returned as a logarithm so that neither factor
/// over- or underflows. Converges in a few dozen terms for x ≥ max(1, s + 1). None when the
/// budget runs out.
fn ln_upper_gamma_cf(s: f64, x: f64) -> Option<f64> {
    const TINY: f64 = 1e-300;
    let mut b = x + 1.0 - s;
    let mut c = 1.0 / TINY;
    let mut d = 1.0 / b;
    let mut h = d;
    for i in 1..=INCOMPLETE_GAMMA_TERMS {
        let an = -f64::from(i) * (f64::from(i) - s);
        b += 2.0;
        d = an * d + b;
        if d.abs() < TINY {
            d = TINY;
        }
        c = b + an / c;
        if c.abs() < TINY {
            c = TINY;
        }
        d = 1.0 / d;
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() < 1e-16 {
            return Some(s * x.ln() - x + h.ln());
        }
    }
    None
}

/// An upper bound of ln Γ(s, x) for x ≥ s + 1, x > 0: Γ(s, x) ≤ x^{s−1}e^{−x}·x/(x − s + 1)
/// (the continued fraction's first convergent bounds it from above for x > s − 1).
fn ln_upper_gamma_bound(s: f64, x: f64) -> f64 {
    (s - 1.0) * x.ln() - x + (x / (x - s + 1.0)).ln()
}

/// (P, Q) for a valid (s, x), or NaN for both outside the domain.
fn gamma_pq(s: f64, x: f64) -> (f64, f64) {
    if !(s > 0.0 && s <= MAX_INCOMPLETE_GAMMA_SHAPE) || x.is_nan() || x < 0.0 {
        return (f64::NAN, f64::NAN);
    }
    if x == 0.0 {
        return (0.0, 1.0);
    }
    if x.is_infinite() {
        return (1.0, 0.0);
    }
    if x < s + 1.0 {
        match gamma_p_series(s, x) {
            // For s < 1 the mass sits near 0 and Q can be tiny here (Q(1e-9, 0.5) = 5.6e-10):
            // 1 − P would cancel, so Q comes from Γ(s, x)/Γ(s) directly.
            Some(p) if s < 1.0 && p > 0.5 => {
                let q = upper_gamma(s, x) / gamma(s);
                (1.0 - q, q)
            }
            Some(p) => (p, 1.0 - p),
            None => (f64::NAN, f64::NAN),
        }
    } else if ln_upper_gamma_bound(s, x) - ln_gamma(s) < -750.0 {
        // Q < e^{-750}: zero in double precision (and the fraction need not run).
        (1.0, 0.0)
    } else {
        match ln_upper_gamma_cf(s, x) {
            Some(lq) => {
                let q = (lq - ln_gamma(s)).exp();
                (1.0 - q, q)
            }
            None => (f64::NAN, f64::NAN),
        }
    }
}

/// Regularized upper incomplete gamma Q(s, x) = Γ(s, x)/Γ(s) for 0 < s ≤
/// [`MAX_INCOMPLETE_GAMMA_SHAPE`] and x ≥ 0 (x = +∞ gives 0).
///
/// Method (ours, not statrs, which panics for s ≤ 0 and loses 7e-6 relative at s = 1e-9):
/// P's power series for x < s + 1 and Q = 1 − P there (Q ≥ 0.13 for s ≥ 1; for s < 1, where Q
/// may be tiny, Q = Γ(s, x)/Γ(s) from [`upper_gamma`]), the continued fraction for Q with its
/// prefactor in logarithms otherwise (no under- or overflow before
/// the final exponential). ~1e-14 relative for moderate s, ~|ln Q|·1e-16 in general. Returns
/// NaN (documented) for s ≤ 0, s > [`MAX_INCOMPLETE_GAMMA_SHAPE`], non-finite s, x < 0 or NaN.
pub fn gamma_q(s: f64, x: f64) -> f64 {
    gamma_pq(s, x).1
}

/// Regularized lower incomplete gamma P(s, x) = 1 − Q(s, x), same domain, method and accuracy as
/// [`gamma_q`] (the smaller of P and Q is computed directly, the other as its complement).
pub fn gamma_p(s: f64, x: f64) -> f64 {
    gamma_pq(s, x).0
}

/// The non-regularized upper incomplete gamma Γ(s, x) = ∫ₓ^∞ t^{s−1}e^{−t} dt for any finite
/// real s and x > 0; x = 0 gives Γ(s) for s > 0 and +∞ for s ≤ 0 (the integral diverges);
/// x = +∞ gives 0. NaN (documented) for x < 0, NaN or non-finite s.
///
/// Method: for x ≥ max(1, s + 1) the continued fraction in logarithms (so Γ(50, 1000) =
/// 5.3e-288 and Γ(170, 1000) = 6.1e72 come out right: no Γ(s)·Q(s, x) product that under- or
/// overflows); for s ≥ 1 below that, e^{ln Γ(s) + ln Q(s, x)}; for s < 1 and x < 1, Γ(s, 1)
/// plus the term-wise integrated series of ∫ₓ¹ t^{s−1}e^{−t} dt (stable near non-positive
/// integers, where it passes through E₁). ~1e-14 relative (tested against quadrature and
/// mpmath); +∞ only where the value exceeds the double range.
pub fn upper_gamma(s: f64, x: f64) -> f64 {
    if !s.is_finite() || x.is_nan() || x < 0.0 {
        return f64::NAN;
    }
    if x.is_infinite() {
        return 0.0;
    }
    if x == 0.0 {
        return if s > 0.0 { gamma(s) } else { f64::INFINITY };
    }
    if x >= 1.0 && x >= s + 1.0 {
        if ln_upper_gamma_bound(s, x) < -750.0 {
            return 0.0;
        }
        return ln_upper_gamma_cf(s, x).map_or(f64::NAN, f64::exp);
    }
    if s >= 1.0 {
        return (ln_gamma(s) + gamma_q(s, x).ln()).exp();
    }
    if x >= 1.0 {
        return ln_upper_gamma_cf(s, x).map_or(f64::NAN, f64::exp);
    }
    // Γ(s, x) = Γ(s, 1) + Σ_k (−1)^k/k! ∫ₓ¹ t^{s+k−1} dt, with ∫ₓ¹ t^{c−1} dt = −expm1(c ln x)/c.
    let lx = x.ln();
    let mut sum = 0.0;
    let mut fact = 1.0;
    for k in 0..60 {
        if k > 0 {
            fact *= f64::from(k);
        }
        let c = s + f64::from(k);
        let integral = if c == 0.0 {
            -lx
        } else {
            -(c * lx).exp_m1() / c
        };
        let term = integral / fact;
        let term = if k % 2 == 0 { term } else { -term };
        sum += term;
        if k > 3 && term.abs() < 1e-17 * sum.abs() {
            break;
        }
    }
    ln_upper_gamma_cf(s, 1.0).map_or(f64::NAN, f64::exp) + sum
}

/// Exponential integral E₁(x) = Γ(0, x), x > 0.
pub fn exp_integral_e1(x: f64) -> f64 {
    upper_gamma(0.0, x)
}

/// The evaluation budget of every adaptive integration ([`integrate`] and the helpers built
/// on it): 200 000 integrand calls (≈ 9 500 G10K21 panels). The fast routes of the
/// [`crate::Evaluator`] use fixed rules and never nest adaptive ones; only the
/// [`crate::reference`] routes (the tests' oracles) do.
pub const MAX_QUADRATURE_EVALS: usize = 200_000;

/// Adaptive Gauss–Kronrod (G10K21) on a finite interval to relative tolerance `rtol` (and an
/// absolute floor `atol`), at most [`MAX_QUADRATURE_EVALS`] integrand calls.
///
/// # Errors
/// [`Error::Quadrature`] if the tolerance is not met within the budget or the integrand is not
/// finite somewhere (a NaN or ±∞ value is never replaced by 0).
pub fn integrate(
    what: &'static str,
    f: impl Fn(f64) -> f64,
    a: f64,
    b: f64,
    rtol: f64,
    atol: f64,
) -> Result<f64> {
    if a == b {
        return Ok(0.0);
    }
    let r = bilby::AdaptiveIntegrator::default()
        .with_pair(bilby::GKPair::G10K21)
        .with_rel_tol(rtol)
        .with_abs_tol(atol)
        .with_max_evals(MAX_QUADRATURE_EVALS)
        .integrate(a, b, f)
        .map_err(|_| Error::Quadrature {
            what,
            value: f64::NAN,
            error: f64::NAN,
        })?;
    if r.value.is_finite()
        && (r.is_converged() || r.error_estimate <= 10.0 * (rtol * r.value.abs()).max(atol))
    {
        Ok(r.value)
    } else {
        Err(Error::Quadrature {
            what,
            value: r.value,
            error: r.error_estimate,
        })
    }
}

/// Runs `body` with an integrand wrapper that records the first error of a fallible integrand
/// `f` (and feeds NaN to the rule from then on); that first error wins over the rule's own.
fn keep_first_error<T>(
    f: impl Fn(f64) -> Result<f64>,
    body: impl FnOnce(&dyn Fn(f64) -> f64) -> Result<T>,
) -> Result<T> {
    let first = std::cell::RefCell::new(None);
    let g = |x: f64| {
        if first.borrow().is_some() {
            return f64::NAN;
        }
        match f(x) {
            Ok(v) => v,
            Err(e) => {
                *first.borrow_mut() = Some(e);
                f64::NAN
            }
        }
    };
    let out = body(&g);
    match first.into_inner() {
        Some(e) => Err(e),
        None => out,
    }
}

/// [`integrate`] of an integrand that can fail: the first error of `f` is returned as is.
///
/// # Errors
/// The first error of `f`, else as [`integrate`].
pub fn try_integrate(
    what: &'static str,
    f: impl Fn(f64) -> Result<f64>,
    a: f64,
    b: f64,
    rtol: f64,
    atol: f64,
) -> Result<f64> {
    keep_first_error(f, |g| integrate(what, g, a, b, rtol, atol))
}

/// ∫ₐ^∞ f(x) dx by the map x = a + L·t/(1−t) onto [0, 1), `scale` = L the length scale of f.
/// Where the map sends t beyond the double range (x = ∞) the integrand is taken as 0 (f must
/// decay faster than 1/x², as every integrand of this crate does), and so is a term where f
/// is exactly 0 (no 0·∞ from the Jacobian); any other non-finite value is an error.
///
/// # Errors
/// As [`integrate`].
pub fn integrate_to_infinity(
    what: &'static str,
    f: impl Fn(f64) -> f64,
    a: f64,
    scale: f64,
    rtol: f64,
    atol: f64,
) -> Result<f64> {
    let g = |t: f64| {
        if t >= 1.0 {
            return 0.0;
        }
        let u = 1.0 - t;
        let x = a + scale * t / u;
        if x.is_infinite() {
            return 0.0;
        }
        let fx = f(x);
        if fx == 0.0 { 0.0 } else { fx * scale / (u * u) }
    };
    integrate(what, g, 0.0, 1.0, rtol, atol)
}

/// [`integrate_to_infinity`] of an integrand that can fail (the first error is returned).
///
/// # Errors
/// The first error of `f`, else as [`integrate`].
pub fn try_integrate_to_infinity(
    what: &'static str,
    f: impl Fn(f64) -> Result<f64>,
    a: f64,
    scale: f64,
    rtol: f64,
    atol: f64,
) -> Result<f64> {
    keep_first_error(f, |g| integrate_to_infinity(what, g, a, scale, rtol, atol))
}

/// ∫_{−∞}^{∞} f(s) ds as two [`integrate_to_infinity`] halves split at `center`.
///
/// # Errors
/// As [`integrate`].
pub fn integrate_real_line(
    what: &'static str,
    f: impl Fn(f64) -> f64,
    center: f64,
    scale: f64,
    rtol: f64,
    atol: f64,
) -> Result<f64> {
    let right = integrate_to_infinity(what, |t| f(center + t), 0.0, scale, rtol, atol)?;
    let left = integrate_to_infinity(what, |t| f(center - t), 0.0, scale, rtol, atol)?;
    Ok(left + right)
}

/// [`integrate_real_line`] of an integrand that can fail (the first error is returned).
///
/// # Errors
/// The first error of `f`, else as [`integrate`].
pub fn try_integrate_real_line(
    what: &'static str,
    f: impl Fn(f64) -> Result<f64>,
    center: f64,
    scale: f64,
    rtol: f64,
    atol: f64,
) -> Result<f64> {
    keep_first_error(f, |g| {
        integrate_real_line(what, g, center, scale, rtol, atol)
    })
}

/// A Chebyshev interpolant of a smooth function on [a, b], with its degree chosen so that the
/// trailing coefficients fall below `rtol` of the largest (doubling from 16 up to 512).
///
/// Method: values at the n Chebyshev points of the first kind, coefficients by the direct
/// cosine sum (O(n²), done once), evaluation by Clenshaw's recurrence. For a function analytic
/// in a Bernstein ellipse of parameter ρ the error falls like ρ^{−n}; the tail test makes the
/// accuracy self-checking (~`rtol` relative to the function's scale).
#[derive(Clone, Debug)]
pub struct Chebyshev {
    a: f64,
    b: f64,
    coef: Vec<f64>,
}

impl Chebyshev {
    /// Fits `f` on [a, b] to `rtol`.
    ///
    /// # Errors
    /// [`Error::Quadrature`] if 512 coefficients do not reach the tolerance or f is not finite.
    pub fn fit(
        what: &'static str,
        f: impl Fn(f64) -> f64,
        a: f64,
        b: f64,
        rtol: f64,
    ) -> Result<Self> {
        let mut n = 16;
        loop {
            let nf = n as f64;
            let vals: Vec<f64> = (0..n)
                .map(|k| {
                    let x = (std::f64::consts::PI * (k as f64 + 0.5) / nf).cos();
                    f(0.5 * (a + b) + 0.5 * (b - a) * x)
                })
                .collect();
            if let Some(v) = vals.iter().find(|v| !v.is_finite()) {
                return Err(Error::Quadrature {
                    what,
                    value: *v,
                    error: f64::NAN,
                });
            }
            let coef: Vec<f64> = (0..n)
                .map(|j| {
                    let sum: f64 = vals
                        .iter()
                        .enumerate()
                        .map(|(k, v)| {
                            v * (std::f64::consts::PI * j as f64 * (k as f64 + 0.5) / nf).cos()
                        })
                        .sum();
                    if j == 0 { sum / nf } else { 2.0 * sum / nf }
                })
                .collect();
            let scale = coef.iter().fold(0.0f64, |m, c| m.max(c.abs()));
            let tail = coef[n - 3..].iter().fold(0.0f64, |m, c| m.max(c.abs()));
            if tail <= rtol * scale {
                return Ok(Self { a, b, coef });
            }
            if n >= 512 {
                return Err(Error::Quadrature {
                    what,
                    value: scale,
                    error: tail,
                });
            }
            n *= 2;
        }
    }

    /// The interpolant at x ∈ [a, b] (Clenshaw).
    pub fn eval(&self, x: f64) -> f64 {
        let t = (2.0 * x - self.a - self.b) / (self.b - self.a);
        let (mut b1, mut b2) = (0.0, 0.0);
        for &c in self.coef[1..].iter().rev() {
            let b0 = 2.0 * t * b1 - b2 + c;
            b2 = b1;
            b1 = b0;
        }
        t * b1 - b2 + self.coef[0]
    }

    /// Number of coefficients.
    pub fn len(&self) -> usize {
        self.coef.len()
    }

    /// Never empty (at least 16 coefficients); for clippy's `len_without_is_empty`.
    pub fn is_empty(&self) -> bool {
        self.coef.is_empty()
    }
}

/// A fixed Gauss–Legendre rule on [−1, 1] (nodes from bilby's Newton iteration, exact for
/// polynomials of degree 2n − 1).
#[derive(Clone, Debug)]
pub struct GaussLegendre {
    nodes: Vec<f64>,
    weights: Vec<f64>,
}

impl GaussLegendre {
    /// An `n`-point rule (n ≥ 1).
    pub fn new(n: usize) -> Self {
        let gl = bilby::GaussLegendre::new(n.max(1)).expect("n >= 1");
        let r = gl.rule();
        Self {
            nodes: r.nodes.clone(),
            weights: r.weights.clone(),
        }
    }

    /// Nodes and weights mapped to [a, b].
    pub fn on(&self, a: f64, b: f64) -> impl Iterator<Item = (f64, f64)> + '_ {
        let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
        self.nodes
            .iter()
            .zip(&self.weights)
            .map(move |(x, w)| (c + h * x, h * w))
    }

    /// ∫ₐᵇ f.
    pub fn integrate(&self, a: f64, b: f64, f: impl Fn(f64) -> f64) -> f64 {
        self.on(a, b).map(|(x, w)| w * f(x)).sum()
    }
}

/// ln|Γ(x + iy)| for x > 0 by Stirling's series (four terms) after shifting the argument by 8:
/// absolute error < 1e-11 (tested against |Γ(1 + iy)|² = πy/sinh πy). It sizes quadrature steps.
pub fn ln_abs_gamma_complex(x: f64, y: f64) -> f64 {
    // ln Π_{j<8} |z + j| as one logarithm of a product (each factor < 1e8 for the steps used).
    let mut prod = 1.0;
    for j in 0..8 {
        let xr = x + f64::from(j);
        prod *= xr * xr + y * y;
    }
    let w = Complex64::new(x + 8.0, y);
    let w2 = w * w;
    let series = (1.0 / 12.0 - (1.0 / 360.0 - (1.0 / 1260.0 - 1.0 / (1680.0 * w2)) / w2) / w2) / w;
    let st = (w - 0.5) * w.ln() - w + 0.5 * std::f64::consts::TAU.ln() + series;
    st.re - 0.5 * prod.ln()
}

/// The largest trapezoid step h ≤ `h_max` in s = ln y for which the aliasing error of the
/// Gamma(`shape`, 1) density, 2|Γ(shape + 2πi/h)|/Γ(shape) (exact: the error of the rule is
/// 2 Re Σ_{k≥1} Γ(shape + 2πik/h)/Γ(shape)), is below `tol`; found by bisection in ln h to
/// 0.5 % (the lower end is returned, so the bound holds).
pub fn log_gamma_step(shape: f64, h_max: f64, tol: f64) -> f64 {
    let lg = ln_gamma(shape);
    let ok = |h: f64| {
        let t = std::f64::consts::TAU / h;
        std::f64::consts::LN_2 + ln_abs_gamma_complex(shape, t) - lg < tol.ln()
    };
    if ok(h_max) {
        return h_max;
    }
    let mut lo = 0.5 * h_max;
    while !ok(lo) && lo > 1e-6 {
        lo *= 0.5;
    }
    let mut hi = 2.0 * lo;
    while hi / lo > 1.005 {
        let mid = (lo * hi).sqrt();
        if ok(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// A fixed rule for expectations over Y ~ Gamma(shape, 1): the trapezoid rule in s = ln y,
/// E[g(Y)] ≈ Σ_j w_j g(y_j), y_j = e^{s_j}, w_j = h·y_j^{shape}e^{−y_j}/Γ(shape).
///
/// Why: in s the Gamma density is entire and decays exponentially on both sides, and
/// functions such as Q(ν, c√y) or ln(1 + a/y), singular at y = 0 in y, are analytic in a strip
/// around the real s-axis; the trapezoid rule then converges geometrically. The step comes
/// from the exact aliasing error of the density ([`log_gamma_step`]); callers cap it further
/// for their integrand's own strip. The nodes run from the density's peak at s = ln(shape)
/// outward until a term falls below `tol` of the running total. Accuracy (tested against
/// independent routes in `coverage.rs`): ~`tol` relative for the weights (Σ w_j = 1), ~1e-11
/// for the integrals of Theorem 3. An integrand that tilts the density by y^j raises the
/// aliasing error by ≈ (2π/h)^j (tested on the moments). For shape < 0.5 the left tail is
/// long: prefer other rules.
#[derive(Clone, Debug)]
pub struct LogGammaRule {
    /// (y_j, w_j).
    pub nodes: Vec<(f64, f64)>,
    /// The step h in ln y.
    pub step: f64,
    complete: bool,
}

/// The node budget of a [`LogGammaRule`] (both tails together): a shape-ν density needs about
/// ln(1/tol)/(ν·h) nodes on its left tail, so 20 000 covers ν ≥ 0.005 at h = 0.25, tol = 1e-13.
pub const MAX_LOG_RULE_NODES: usize = 20_000;

impl LogGammaRule {
    /// The rule for Gamma(`shape`, 1) with step at most `h_max` in ln y and tolerance `tol`.
    pub fn new(shape: f64, h_max: f64, tol: f64) -> Self {
        Self::with_tail(shape, h_max, tol, tol)
    }

    /// As [`Self::new`], the nodes running on until a weight falls below `tail_tol` of the
    /// total: for integrands that grow towards y = 0 (e.g. y^{−0.4}) the density's own
    /// truncation point is too early.
    pub fn with_tail(shape: f64, h_max: f64, tol: f64, tail_tol: f64) -> Self {
        let h = log_gamma_step(shape, h_max, tol);
        let s0 = shape.ln();
        let lg = ln_gamma(shape);
        let term = |s: f64| h * (shape * s - s.exp() - lg).exp();
        let mut nodes = Vec::with_capacity(64);
        let mut total = 0.0;
        let mut complete = true;
        for dir in [1.0, -1.0] {
            let mut j = if dir > 0.0 { 0.0 } else { 1.0 };
            loop {
                let sj = s0 + dir * j * h;
                let w = term(sj);
                total += w;
                nodes.push((sj.exp(), w));
                if w < 0.01 * tail_tol * total {
                    break;
                }
                if nodes.len() >= MAX_LOG_RULE_NODES {
                    complete = false;
                    break;
                }
                j += 1.0;
            }
        }
        Self {
            nodes,
            step: h,
            complete,
        }
    }

    /// Whether the nodes reached the tail tolerance within [`MAX_LOG_RULE_NODES`] (shapes
    /// below ≈ 0.005 do not: their left tail is too long). [`Self::mean_of`] refuses an
    /// incomplete rule; callers that use `nodes` directly must check it.
    pub fn is_complete(&self) -> bool {
        self.complete
    }

    /// E[g(Y)] by the rule, for a g that can fail.
    ///
    /// # Errors
    /// The first error of g (in node order); [`Error::Quadrature`] named `what` when the rule
    /// is incomplete (see [`Self::is_complete`]) or the sum is not finite.
    pub fn mean_of(&self, what: &'static str, g: impl Fn(f64) -> Result<f64>) -> Result<f64> {
        if !self.complete {
            return Err(Error::Quadrature {
                what,
                value: f64::NAN,
                error: f64::NAN,
            });
        }
        let mut v = 0.0;
        for &(y, w) in &self.nodes {
            v += w * g(y)?;
        }
        if v.is_finite() {
            Ok(v)
        } else {
            Err(Error::Quadrature {
                what,
                value: v,
                error: f64::NAN,
            })
        }
    }
}

/// e^{z²/4}·D_{−ν}(z), ν > 0, z ≥ 0 finite: the scaled parabolic cylinder function, via
/// (1/Γ(ν))∫₀^∞ t^{ν−1}e^{−zt−t²/2} dt (Gradshteyn 9.241.2), adaptive Gauss–Kronrod; for
/// ν < 1 the singular part ∫₀¹ t^{ν−1} dt = 1/ν is taken exactly (so ν → 0 gives 1).
/// ~1e-12 relative (tested against mpmath down to ν = 1e-6). Unscaled D_p for other orders
/// follows from the recurrence D_{p+1}(z) = z·D_p(z) − p·D_{p−1}(z).
///
/// # Errors
/// [`Error::InvalidParameter`] for ν ≤ 0 or z < 0; [`Error::Quadrature`] on failure.
pub fn pcf_d_scaled(nu: f64, z: f64) -> Result<f64> {
    crate::error::check("order ν of D_{−ν}", nu, nu > 0.0, "> 0")?;
    crate::error::check("argument z of D_{−ν}(z)", z, z >= 0.0, ">= 0 and finite")?;
    if nu < 1.0 {
        // t^{ν−1} is nearly 1/t for small ν and defeats adaptive quadrature at t = 0; split
        // off its exact part: ∫₀¹ t^{ν−1} dt = 1/ν, so
        // Γ(ν)·value = ∫₀¹ t^{ν−1}·expm1(−zt − t²/2) dt + 1/ν + ∫₁^∞ t^{ν−1}e^{−zt−t²/2} dt,
        // the first integrand ~ −z t^ν (or −t^{ν+1}/2) at 0, bounded.
        let near = integrate(
            "parabolic cylinder D (t < 1)",
            |t: f64| {
                if t <= 0.0 {
                    0.0
                } else {
                    ((nu - 1.0) * t.ln()).exp() * (-z * t - 0.5 * t * t).exp_m1()
                }
            },
            0.0,
            1.0,
            1e-14,
            1e-16,
        )?;
        let far = integrate_to_infinity(
            "parabolic cylinder D (t > 1)",
            |t: f64| ((nu - 1.0) * t.ln() - z * t - 0.5 * t * t).exp(),
            1.0,
            1.0 / (1.0 + z),
            1e-14,
            1e-300,
        )?;
        return Ok((near + far) / gamma(nu) + 1.0 / gamma(nu + 1.0));
    }
    // Integrand peak: (ν−1)/t = z + t.
    let lg = ln_gamma(nu);
    let tpk = if nu > 1.0 {
        0.5 * (-z + (z * z + 4.0 * (nu - 1.0)).sqrt())
    } else {
        0.0
    };
    let log_at = |t: f64| (nu - 1.0) * t.ln() - z * t - 0.5 * t * t - lg;
    let shift = if tpk > 0.0 { log_at(tpk) } else { 0.0 };
    let f = |t: f64| {
        if t <= 0.0 {
            0.0
        } else {
            (log_at(t) - shift).exp()
        }
    };
    let mut total = 0.0;
    if tpk > 0.0 {
        total += integrate("parabolic cylinder D", f, 0.0, tpk, 1e-13, 0.0)?;
    }
    // Beyond the peak the integrand decays like e^{−zt−t²/2}: length scale 1/(1+z).
    total += integrate_to_infinity("parabolic cylinder D", f, tpk, 1.0 / (1.0 + z), 1e-13, 0.0)?;
    Ok(total * shift.exp())
}

/// D_p(z) for real p and z ≥ 0: `pcf_d_scaled` for p < 0, e^{−z²/4} for p = 0, and upward
/// recurrence from the two orders just below for p > 0.
///
/// # Errors
/// As [`pcf_d_scaled`].
pub fn pcf_d(p: f64, z: f64) -> Result<f64> {
    let scale = (-z * z / 4.0).exp();
    if p < 0.0 {
        return Ok(pcf_d_scaled(-p, z)? * scale);
    }
    // Start from orders p0−1 < 0 and p0 ≤ 0 with p0 = p − floor(p), then recur upward.
    let frac = p - p.floor();
    let (mut dm1, mut d0) = if frac == 0.0 {
        (pcf_d_scaled(1.0, z)? * scale, scale)
    } else {
        (
            pcf_d_scaled(2.0 - frac, z)? * scale,
            pcf_d_scaled(1.0 - frac, z)? * scale,
        )
    };
    let mut order = if frac == 0.0 { 0.0 } else { frac - 1.0 };
    while order < p - 1e-12 {
        let next = z * d0 - order * dm1;
        dm1 = d0;
        d0 = next;
        order += 1.0;
    }
    Ok(d0)
}

/// The Gauss–Legendre rule of order `n` ≤ 32 (every order the routes use: 4, 6, 8, 12 in
/// the Ψ table's panels, the u_k rule's 6, the inner UAVs' 10 and 32), computed once per process: bilby
/// finds the nodes by Newton iteration on every construction, ≈ 2 % of the route when each
/// table and each u_k node built its own.
pub(crate) fn cached_gauss_legendre(n: usize) -> &'static GaussLegendre {
    static RULES: [OnceLock<GaussLegendre>; 33] = [const { OnceLock::new() }; 33];
    RULES[n].get_or_init(|| GaussLegendre::new(n))
}

#[cfg(test)]
mod tests;
