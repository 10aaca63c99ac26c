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

/// The Euler inversion's damping parameter A (discretisation error ≈ e^{−A}).
pub const EULER_A: f64 = 20.0;

/// The number of transform terms beyond the first that the Euler inversion sums (n + m).
pub const EULER_TERMS: usize = 26;

/// The largest |s| at which [`euler_inversion`] evaluates the transform for f(t):
/// s_k = (A + 2kπi)/(2t), k ≤ [`EULER_TERMS`], so |s| ≤ (A/2 + π·EULER_TERMS)/t; one more π is
/// added as a margin. (The exact route sizes its Laplace table with this.)
pub fn euler_max_abs_s(t: f64) -> f64 {
    (EULER_A / 2.0 + std::f64::consts::PI * (EULER_TERMS as f64 + 1.0)) / t
}

/// Abate–Whitt Euler algorithm: f(t) from its Laplace transform f̂(s), t > 0.
///
/// f(t) ≈ e^{A/2}/t · [½Re f̂(A/2t) + Σ_{k≥1} (−1)^k Re f̂((A + 2kπi)/2t)] with the alternating
/// series accelerated by binomial (Euler) averaging of partial sums n..n+m. With A = 20
/// ([`EULER_A`]), n = 15, m = 11 ([`EULER_TERMS`] = n + m) the discretisation error is
/// ≈ e^{−A} ≈ 2e-9 times sup|f| and round-off ≈ e^{A/2}·ε ≈ 5e-12: use it for bounded f
/// (a CDF: f̂(s) = L(s)/s); ~1e-8 absolute. The transform is evaluated only at
/// |s| ≤ [`euler_max_abs_s`]`(t)`, which callers that tabulate f̂ must cover.
pub fn euler_inversion(fhat: impl Fn(Complex64) -> Complex64, t: f64) -> f64 {
    let s = euler_abscissae(t);
    let re: [f64; EULER_POINTS] = std::array::from_fn(|k| fhat(s[k]).re);
    euler_combine(&re, t)
}

/// The number of abscissae of [`euler_inversion`]: s_k for k = 0..=[`EULER_TERMS`].
pub const EULER_POINTS: usize = EULER_TERMS + 1;

/// The abscissae s_k = (A + 2kπi)/(2t), k = 0..=[`EULER_TERMS`] (units 1/[t]), at which
/// [`euler_inversion`] evaluates the transform for f(t), t > 0. For a fixed t they are affine
/// in k (real part A/2t, imaginary part kπ/t): callers that evaluate a transform at all of
/// them at once can share the work that does not depend on k (the exact route's table).
pub fn euler_abscissae(t: f64) -> [Complex64; EULER_POINTS] {
    let x = EULER_A / (2.0 * t);
    let h = std::f64::consts::PI / t;
    std::array::from_fn(|k| Complex64::new(x, h * k as f64))
}

/// f(t) from `re_fhat[k]` = Re f̂(s_k) at the abscissae of [`euler_abscissae`]`(t)`: the
/// alternating sum and the binomial averaging of [`euler_inversion`] (which is this applied to
/// f̂ at those points; the same arithmetic, so the same bits, and the same accuracy, ~1e-8
/// absolute for a bounded f).
pub fn euler_combine(re_fhat: &[f64; EULER_POINTS], t: f64) -> f64 {
    const A: f64 = EULER_A;
    const N: usize = 15;
    const M: usize = EULER_TERMS - N;
    let mut partial = [0.0f64; N + M + 1];
    alternating_partial_sums(re_fhat, &mut partial);
    (A / 2.0).exp() / t * binomial_average(&partial, N, M)
}

/// The partial sums S_k = ½·re[0] + Σ_{j=1}^{k} (−1)^j·re[j] of the Euler series, k < out.len()
/// (≤ re.len()).
fn alternating_partial_sums(re: &[f64], out: &mut [f64]) {
    let mut sum = 0.5 * re[0];
    for (k, slot) in out.iter_mut().enumerate() {
        if k > 0 {
            let term = re[k];
            sum += if k % 2 == 0 { term } else { -term };
        }
        *slot = sum;
    }
}

/// The binomial (Euler) average 2^{−m}·Σ_{j=0}^{m} C(m, j)·S_{n+j} of the partial sums
/// `partial` (S_0, S_1, …; needs n + m + 1 of them).
fn binomial_average(partial: &[f64], n: usize, m: usize) -> f64 {
    let mut avg = 0.0;
    let mut binom = 1.0;
    for j in 0..=m {
        if j > 0 {
            binom *= (m + 1 - j) as f64 / j as f64;
        }
        avg += binom * partial[n + j];
    }
    avg / 2f64.powi(m as i32)
}

/// [`euler_combine`] (the same bits) and an estimate of its truncation error from the
/// differences of the binomial averages over the partial sums N..N + M, N − 1.., N − 2..,
/// N − 3.. (n = 15, m = 11; [`convergence_estimate`]), times e^{A/2}/t — Abate & Whitt's
/// check of the Euler sum's convergence. It does
/// not contain the discretisation error (≈ e^{−A}·sup|f| ≈ 2e-9). Small where f̂ decays fast
/// along the Bromwich line; large (1e-4…1e-2 for a CDF) where f has a feature narrower than
/// ~1/10 of t, e.g. the CDF of an interference concentrated about its mean.
pub(crate) fn euler_combine_checked(re_fhat: &[f64; EULER_POINTS], t: f64) -> (f64, f64) {
    const N: usize = 15;
    const M: usize = EULER_TERMS - N;
    let mut partial = [0.0f64; N + M + 1];
    alternating_partial_sums(re_fhat, &mut partial);
    let scale = (EULER_A / 2.0).exp() / t;
    // The same expression as `euler_combine`'s: the same bits.
    let value = scale * binomial_average(&partial, N, M);
    (value, convergence_estimate(&partial, N, M, scale, value))
}

/// The largest of the last three differences of successive binomial averages
/// |E_n − E_{n−1}|, |E_{n−1} − E_{n−2}|, |E_{n−2} − E_{n−3}| (times `scale`): one difference alone
/// can pass through 0 where the error oscillates (it missed 1–20 of ~500 points with errors
/// above 1e-6 per case of concentrated interference; three missed none).
fn convergence_estimate(partial: &[f64], n: usize, m: usize, scale: f64, value: f64) -> f64 {
    let e: [f64; 3] = std::array::from_fn(|j| scale * binomial_average(partial, n - 1 - j, m));
    (value - e[0])
        .abs()
        .max((e[0] - e[1]).abs())
        .max((e[1] - e[2]).abs())
}

/// The Euler inversion with `n` + `m` transform terms beyond the first (Re f̂ at s_k =
/// (A + 2kπi)/(2t), k = 0..=n + m, in `re_fhat`) and its truncation estimate as in
/// [`euler_combine_checked`]. For features of f narrower than the
/// 26-term default resolves; the same discretisation error e^{−A}. `re_fhat` holds
/// n + m + 1 values and n ≥ 3 (the callers' contract, checked by a debug assertion).
pub(crate) fn euler_combine_long(re_fhat: &[f64], t: f64, n: usize, m: usize) -> (f64, f64) {
    debug_assert!(n >= 3 && re_fhat.len() == n + m + 1);
    let mut partial = vec![0.0; re_fhat.len()];
    alternating_partial_sums(re_fhat, &mut partial);
    let scale = (EULER_A / 2.0).exp() / t;
    let value = scale * binomial_average(&partial, n, m);
    (value, convergence_estimate(&partial, n, m, scale, value))
}

/// 1 − (1 + z)^{−m} for integer m ≥ 1 and Re z ≥ 0 as z·r·Σ_{j<m} r^j, r = 1/(1 + z):
/// |r| ≤ 1 and |z·r| ≤ 1, no cancellation (the sum is ≈ m for small z, ≈ 1 for large z),
/// relative rounding ≈ m·ε; |1 + z|² is scaled first beyond 1e300 (|z| ≳ 1e150). The
/// Nakagami-m interferer's term of the log-Laplace functional of a PPP, Ψ(s) = Σ jac·this(s·p).
pub(crate) fn integer_m_term(z: Complex64, mi: u32) -> Complex64 {
    let one = Complex64::new(1.0, 0.0);
    let d = one + z;
    let n2 = d.norm_sqr();
    let r = if n2 < 1e300 {
        d.conj() / n2
    } else {
        let a = d.norm().recip();
        d.conj() * a * a
    };
    let mut geo = one;
    let mut pow = one;
    for _ in 1..mi {
        pow *= r;
        geo += pow;
    }
    z * r * geo
}

/// Adds jac·[`integer_m_term`](s_k·p, m) to (`re`[k], `im`[k]) at every Euler abscissa
/// s_k = x + i·k·h ([`euler_abscissae`]: x = A/2t, h = π/t) in one pass: z_k = s_k·p is affine
/// in k, so r_k = 1/(1 + z_k) = (a − i·b·k)/(a² + b²k²) with a = 1 + x·p, b = h·p, and the
/// k-loops are straight-line arithmetic over arrays (vectorised by the compiler). The same
/// sums as [`integer_m_term`] per k up to the order of a few products (relative ~1e-15); a node
/// whose |1 + z_k|² could reach 1e300 is done per k by [`integer_m_term`] (its scaling).
/// One node; [`add_integer_m_euler_terms_nodes`] does a slice of nodes with the same bits.
#[cfg(test)]
pub(crate) fn add_integer_m_euler_terms(
    acc: (&mut [f64; EULER_POINTS], &mut [f64; EULER_POINTS]),
    xh: (f64, f64),
    node: (f64, f64),
    mi: u32,
) {
    add_integer_m_euler_terms_nodes(acc, xh, std::slice::from_ref(&node), mi);
}

/// [`add_integer_m_euler_terms`] for every node (jac, p) of `nodes`, in order (the sums
/// in `re`, `im` accumulate node by node, so the bits equal those of calling it per node).
///
/// Why a slice: the baseline x86-64 target has only 2-lane SSE2 vectors; under pulp's
/// run-time dispatch (detected once per slice, not per node) the same loops are compiled for
/// AVX2 (4 lanes) or AVX-512 (8 lanes) where the CPU has them, over [`EULER_LANES`] = 32
/// lanes (the 27 abscissae padded: no remainder loops). Rust never contracts a·b + c into an
/// FMA, and the lane operations (+, −, ×, ÷) are IEEE-correctly rounded whatever the vector
/// width, so every instruction set gives the same bits (tested:
/// `tests::euler_terms_paths_agree_bitwise`): results do not depend on the CPU.
#[cfg(test)]
pub(crate) fn add_integer_m_euler_terms_nodes(
    acc: (&mut [f64; EULER_POINTS], &mut [f64; EULER_POINTS]),
    xh: (f64, f64),
    nodes: &[(f64, f64)],
    mi: u32,
) {
    euler_terms_on(pulp::Arch::new(), acc, (xh.0, xh.1, 0.0), nodes, mi);
}

/// [`add_integer_m_euler_terms_nodes`] at the abscissae s_{off+k} = x + i(off + k)·h,
/// k = 0..[`EULER_POINTS`] (a later block of a longer Euler sum; `off` = 0 gives the same bits
/// as [`add_integer_m_euler_terms_nodes`]: k + 0.0 is exact).
pub(crate) fn add_integer_m_euler_terms_nodes_from(
    acc: (&mut [f64; EULER_POINTS], &mut [f64; EULER_POINTS]),
    (x, h, off): (f64, f64, f64),
    nodes: &[(f64, f64)],
    mi: u32,
) {
    euler_terms_on(pulp::Arch::new(), acc, (x, h, off), nodes, mi);
}

/// [`add_integer_m_euler_terms_nodes`] on the instruction set `arch` (the tests run each).
fn euler_terms_on(
    arch: pulp::Arch,
    (re, im): (&mut [f64; EULER_POINTS], &mut [f64; EULER_POINTS]),
    xh: (f64, f64, f64),
    nodes: &[(f64, f64)],
    mi: u32,
) {
    arch.dispatch(EulerTerms {
        re,
        im,
        xh,
        nodes,
        mi,
    });
}

/// The arguments of [`euler_terms_nodes`] as a pulp operation: `with_simd` is monomorphised
/// per instruction set `S`, so each gets its own copy of the loops compiled with its features
/// (a plain closure was compiled once, without them).
struct EulerTerms<'a> {
    re: &'a mut [f64; EULER_POINTS],
    im: &'a mut [f64; EULER_POINTS],
    xh: (f64, f64, f64),
    nodes: &'a [(f64, f64)],
    mi: u32,
}

impl pulp::WithSimd for EulerTerms<'_> {
    type Output = ();
    // `inline(always)` is what compiles the loops inside pulp's target-feature function (out
    // of line they run without AVX: measured, see docs/performance.md).
    #[allow(clippy::inline_always)]
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        euler_terms_nodes(self.re, self.im, self.xh, self.nodes, self.mi);
    }
}

/// [`EULER_POINTS`] rounded up to a multiple of 8 (f64 lanes of an AVX-512 vector): the
/// length of the k-loops of [`euler_terms_body`]; lanes k ≥ [`EULER_POINTS`] are computed and
/// dropped (|b·k| grows by at most 31/26 over the last used lane, far from overflow under the
/// 1e300 guard, and their values never reach the sums).
const EULER_LANES: usize = EULER_POINTS.div_ceil(8) * 8;

/// The node loop of [`add_integer_m_euler_terms_nodes`]: the sums are carried in padded
/// [`EULER_LANES`] arrays (so that the accumulation loop has no remainder either; the padded
/// lanes start at 0 and are dropped) and copied back once. Each sum is still re[k] + node₁ +
/// node₂ + … in node order, so the bits equal those of one call per node.
/// `inline(always)` so that each instruction set of the dispatch compiles its own copy.
#[allow(clippy::inline_always)]
#[inline(always)]
fn euler_terms_nodes(
    re: &mut [f64; EULER_POINTS],
    im: &mut [f64; EULER_POINTS],
    xh: (f64, f64, f64),
    nodes: &[(f64, f64)],
    mi: u32,
) {
    let (mut sr, mut si) = ([0.0f64; EULER_LANES], [0.0f64; EULER_LANES]);
    sr[..EULER_POINTS].copy_from_slice(re);
    si[..EULER_POINTS].copy_from_slice(im);
    for &node in nodes {
        euler_terms_body(&mut sr, &mut si, xh, node, mi);
    }
    re.copy_from_slice(&sr[..EULER_POINTS]);
    im.copy_from_slice(&si[..EULER_POINTS]);
}

/// One node of [`add_integer_m_euler_terms`] on padded sums (lanes k ≥ [`EULER_POINTS`]
/// receive junk that is dropped); `inline(always)` for the callers' target features.
#[allow(clippy::inline_always)]
#[inline(always)]
fn euler_terms_body(
    re: &mut [f64; EULER_LANES],
    im: &mut [f64; EULER_LANES],
    (x, h, off): (f64, f64, f64),
    (jac, p): (f64, f64),
    mi: u32,
) {
    const K: usize = EULER_POINTS;
    const L: usize = EULER_LANES;
    let zr = x * p;
    let a = 1.0 + zr;
    let b = h * p;
    let top = b * ((K - 1) as f64 + off);
    if a * a + top * top >= 1e300 {
        for k in 0..K {
            let v = integer_m_term(Complex64::new(x, h * (k as f64 + off)) * p, mi) * jac;
            re[k] += v.re;
            im[k] += v.im;
        }
        return;
    }
    let (mut rr, mut ri) = ([0.0f64; L], [0.0f64; L]);
    let mut zi = [0.0f64; L];
    for k in 0..L {
        let bk = b * (k as f64 + off);
        let inv = 1.0 / (a * a + bk * bk);
        zi[k] = bk;
        rr[k] = a * inv;
        ri[k] = -bk * inv;
    }
    // geo_k = Σ_{j<m} r_k^j.
    let (mut gr, mut gi) = ([1.0f64; L], [0.0f64; L]);
    let (mut pr, mut pi) = ([1.0f64; L], [0.0f64; L]);
    for _ in 1..mi {
        for k in 0..L {
            let (nr, ni) = (pr[k] * rr[k] - pi[k] * ri[k], pr[k] * ri[k] + pi[k] * rr[k]);
            pr[k] = nr;
            pi[k] = ni;
            gr[k] += nr;
            gi[k] += ni;
        }
    }
    // += jac·(z_k·r_k)·geo_k.
    for k in 0..L {
        let (qr, qi) = (zr * rr[k] - zi[k] * ri[k], zr * ri[k] + zi[k] * rr[k]);
        re[k] += (qr * gr[k] - qi * gi[k]) * jac;
        im[k] += (qr * gi[k] + qi * gr[k]) * jac;
    }
}

#[cfg(test)]
mod tests;
