//! F_I(y | Φ), the CDF of the interference of one drop (a finite sum of independent Gamma
//! terms), on a uniform y grid by the Gil–Pelaez formula and one FFT.
//!
//! With φ(ω) = E e^{iωI} = Π_j (1 − iωp_j)^{−m_j} and the midpoint rule ω_k = (k + ½)h,
//! F̃(y) = ½ − (1/π) Σ_{k<K} Im[e^{−iω_k y} φ(ω_k)]/(k + ½).
//! * **Aliasing.** Without truncation the midpoint sum equals ½ − ½E[sq(h(I − y)/2)], sq the
//!   square wave sign(sin ·), which is sign(I − y) for |I − y| < L = 2π/h: the error is at
//!   most P(|I − y| ≥ L) ≤ P(I ≥ L) for 0 ≤ y < L. L is a Chernoff point:
//!   P(I ≥ L) ≤ e^{−uL}E e^{uI} ≤ [`ALIASING`] (u = c/p_max, c ∈ {¼, ½, ¾}, the far terms'
//!   −ln(1 − up) bounded by up/(1 − up_far)).
//! * **Truncation.** |φ| decreases in ω and d ln|φ|/d ln ω ≤ −ν(ω_K) =
//!   −Σ m_j ω_K²p_j²/(1 + ω_K²p_j²) beyond ω_K, so the tail is at most
//!   |φ(ω_K)|(1/(K + ½) + 1/ν(ω_K))/π; K is the first with this ≤ [`TRUNCATION`] (computed
//!   from the near terms alone: the far ones only make |φ| smaller and ν larger).
//! * **The sum** at y_n = nL/N is Im of one length-N FFT of φ_k/(k + ½) (hΔy = 2π/N).
//!   φ_k: the near terms (ω_max p_j ≥ [`SERIES_RADIUS`]) explicitly — integer m as products
//!   of (1 − iω_kp_j) with binary rescaling, no transcendental per term —, the far ones by
//!   their power sums, −Σ m ln(1 − iωp) = Σ_l (iω)^l P_l/l (remainder ≤ 1e-15 of ωP_1).
//! * **Interpolation.** Cubic Hermite (the toolkit's, fourth-order slopes) between the y_n:
//!   error ≤ Δ⁴B₄/384 + Δ⁵B₅/200, B_r = (1/π)∫ω^{r−1}|φ| ≥ sup|F^{(r)}|, estimated from the
//!   φ_k; N is chosen for ≤ [`INTERPOLATION`].
//! * Values within [`FLAT`] of 0 at the bottom and of 1 at the top are set to 0 and 1 (the
//!   toolkit's Hermite then sums them by prefix sums).
//!
//! Total error bound ≈ 4e-9 in F_I. Where the truncation needs more than [`MAX_TERMS`]
//! frequencies (few interferers of small total shape: |φ| ~ ω^{−Σm}) or the grid more than
//! [`MAX_GRID`] points, [`interference_cdf`] returns `None` and the caller inverts pointwise.

use num_complex::Complex64;

use super::InterferingTerm;
use crate::toolkit::fft::plans;
use crate::toolkit::interp::Hermite;

/// P(I ≥ L) the period L is chosen for.
pub(super) const ALIASING: f64 = 1e-10;
/// The truncation bound of the frequency sum.
pub(super) const TRUNCATION: f64 = 1e-10;
/// The interpolation bound between grid points.
pub(super) const INTERPOLATION: f64 = 1e-9;
/// Values within this of 0 (bottom) or 1 (top) are set to 0 or 1.
pub(super) const FLAT: f64 = 1e-9;
/// The largest ω·p of a term summed by the power series (its terms fall like this^l).
const SERIES_RADIUS: f64 = 0.3;
/// Most frequencies of one drop's sum (a bound on the work).
pub(super) const MAX_TERMS: usize = 1 << 14;
/// Most points of one drop's y grid.
const MAX_GRID: usize = 1 << 17;
/// The strongest terms whose decay bounds the truncation (a subset gives a valid bound).
const BOUND_TERMS: usize = 64;
/// Most terms of the far power series.
const MAX_SERIES_TERMS: usize = 64;

/// The interference CDF of one drop on [0, L): a Hermite interpolant and its error bound.
pub(super) struct InterferenceCdf {
    pub(super) hermite: Hermite,
    /// The bound on |F̃ − F_I| of the method (aliasing, truncation, interpolation, flats).
    pub(super) bound: f64,
}

/// Reusable buffers of [`interference_cdf`].
#[derive(Default)]
pub(super) struct GpWork {
    order: Vec<usize>,
    re: Vec<f64>,
    im: Vec<f64>,
    exp2: Vec<i32>,
    lnacc: Vec<Complex64>,
    fft: Vec<Complex64>,
    out: Vec<Complex64>,
    scratch: Vec<Complex64>,
    cdf: Vec<f64>,
}

/// ln E e^{uI} of the terms (p, m) with an upper bound for the far ones (index ≥ `near` in
/// `order`): −ln(1 − x) ≤ x/(1 − x).
fn ln_mgf(terms: &[InterferingTerm], order: &[usize], near: usize, u: f64) -> f64 {
    let mut acc = 0.0;
    for &j in &order[..near] {
        let t = &terms[j];
        acc -= t.shape * (-u * t.scale).ln_1p();
    }
    if near < order.len() {
        let pmax = terms[order[near]].scale;
        let far: f64 = order[near..]
            .iter()
            .map(|&j| terms[j].shape * terms[j].scale)
            .sum();
        acc += u * far / (1.0 - u * pmax);
    }
    acc
}

/// ln|φ_near(ω)| and ν(ω) of the first `near` terms of `order`.
fn near_decay(terms: &[InterferingTerm], order: &[usize], near: usize, w: f64) -> (f64, f64) {
    let (mut ln_abs, mut nu) = (0.0, 0.0);
    for &j in &order[..near] {
        let t = &terms[j];
        let q = (w * t.scale).powi(2);
        ln_abs -= 0.5 * t.shape * q.ln_1p();
        nu += t.shape * q / (1.0 + q);
    }
    (ln_abs, nu)
}

/// Multiplies (re, im)·2^{e} in place so that max(|re|, |im|) ∈ [1, 2), adding the shift
/// to `exp2` (exact: powers of two).
#[inline]
fn rescale(re: &mut f64, im: &mut f64, exp2: &mut i32) {
    let big = re.abs().max(im.abs());
    if big == 0.0 || !big.is_finite() {
        return;
    }
    let e = ((big.to_bits() >> 52) & 0x7ff) as i32 - 1023;
    let scale = f64::from_bits(((1023 - e) as u64) << 52);
    *re *= scale;
    *im *= scale;
    *exp2 += e;
}

/// F_I of the drop's interferers `terms` (at least one) on a uniform grid of [0, L), as a
/// Hermite interpolant, or `None` where the frequency sum or the grid would exceed its
/// budget (the caller inverts pointwise then).
pub(super) fn interference_cdf(
    terms: &[InterferingTerm],
    work: &mut GpWork,
) -> Option<InterferenceCdf> {
    let n = terms.len();
    let order = &mut work.order;
    order.clear();
    order.extend(0..n);
    order.sort_unstable_by(|&a, &b| terms[b].scale.total_cmp(&terms[a].scale));
    let p_max = terms[order[0]].scale;
    // The period: the smallest Chernoff point of three u. The near set for the bound: the
    // terms within a factor 64 of p_max (the rest are summed by the bound x/(1 − x)).
    let chern_near = order.partition_point(|&j| terms[j].scale * 64.0 >= p_max);
    let period = [0.25, 0.5, 0.75]
        .iter()
        .map(|&c| {
            let u = c / p_max;
            (ln_mgf(terms, order, chern_near, u) - ALIASING.ln()) / u
        })
        .fold(f64::INFINITY, f64::min);
    let h = std::f64::consts::TAU / period;
    // ω_max: the truncation bound from the near terms, by doubling then bisection.
    let bound_at = |w: f64, near: usize| -> (f64, f64) {
        let (ln_abs, nu) = near_decay(terms, order, near, w);
        let k = (w / h - 0.5).max(0.0);
        (
            ln_abs.exp() * (1.0 / (k + 0.5) + 1.0 / nu.max(1e-300)) / std::f64::consts::PI,
            k,
        )
    };
    // The bound from the strongest terms alone (the others only lower |φ| and raise ν).
    let near_bound = n.min(BOUND_TERMS);
    let mut hi = 1.0 / p_max;
    loop {
        let (b, k) = bound_at(hi, near_bound);
        if b <= TRUNCATION {
            break;
        }
        if k > MAX_TERMS as f64 {
            return None;
        }
        hi *= 2.0;
    }
    let mut lo = hi / 2.0;
    for _ in 0..12 {
        let mid = 0.5 * (lo + hi);
        if bound_at(mid, near_bound).0 <= TRUNCATION {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let w_max = hi;
    let kk = ((w_max / h - 0.5).ceil().max(1.0)) as usize;
    if kk > MAX_TERMS {
        return None;
    }
    // The near (explicit) terms and the far power sums.
    let near = order.partition_point(|&j| w_max * terms[j].scale >= SERIES_RADIUS);
    let far_pmax = order.get(near).map_or(0.0, |&j| terms[j].scale);
    let far_mean: f64 = order[near..]
        .iter()
        .map(|&j| terms[j].shape * terms[j].scale)
        .sum();
    let rho = w_max * far_pmax;
    let series_terms = if near == n || far_mean == 0.0 {
        0
    } else {
        // ρ^L·ω_max·P_1 ≤ 1e-15.
        let need = ((1e-15f64).ln() - (w_max * far_mean).ln()) / rho.ln();
        (need.ceil().max(1.0) as usize).min(MAX_SERIES_TERMS)
    };
    let mut power = vec![0.0; series_terms];
    for &j in &order[near..] {
        let t = &terms[j];
        let mut pl = t.shape;
        for v in &mut power {
            pl *= t.scale;
            *v += pl;
        }
    }
    // φ_k for k < K.
    let (re, im, exp2, lnacc) = (&mut work.re, &mut work.im, &mut work.exp2, &mut work.lnacc);
    re.clear();
    re.resize(kk, 1.0);
    im.clear();
    im.resize(kk, 0.0);
    exp2.clear();
    exp2.resize(kk, 0);
    lnacc.clear();
    lnacc.resize(kk, Complex64::new(0.0, 0.0));
    for &j in &order[..near] {
        let t = &terms[j];
        let integer = t.shape.fract() == 0.0 && t.shape <= 64.0;
        if integer {
            let mi = t.shape as u32;
            for k in 0..kk {
                let b = -(k as f64 + 0.5) * h * t.scale;
                // (1 + ib)^m by repeated products.
                let (mut zr, mut zi) = (1.0, b);
                for _ in 1..mi {
                    let nr = zr - zi * b;
                    zi += zr * b;
                    zr = nr;
                }
                let (ar, ai) = (re[k], im[k]);
                re[k] = ar * zr - ai * zi;
                im[k] = ar * zi + ai * zr;
                // |(1 + ib)^m| ≤ (1 + b²)^{m/2}, far below overflow for the m ≤ 64 and the
                // b = ω_max p of a truncation at 1e-10; rescaled after every term.
                rescale(&mut re[k], &mut im[k], &mut exp2[k]);
            }
        } else {
            for (k, l) in lnacc.iter_mut().enumerate() {
                let b = (k as f64 + 0.5) * h * t.scale;
                // m·ln(1 − ib) = m(½ ln(1 + b²) − i atan b).
                *l += Complex64::new(0.5 * b.mul_add(b, 0.0).ln_1p(), -b.atan()) * t.shape;
            }
        }
    }
    let fft = &mut work.fft;
    let mut len = (2 * kk).next_power_of_two().max(64);
    // |φ_k| and the derivative bounds B₄, B₅ for the grid size.
    let mut phi = Vec::with_capacity(kk);
    let (mut b4, mut b5) = (0.0, 0.0);
    for k in 0..kk {
        let w = (k as f64 + 0.5) * h;
        let mut far = Complex64::new(0.0, 0.0);
        let iw = Complex64::new(0.0, w);
        let mut pw = iw;
        for (l, &p) in power.iter().enumerate() {
            far += pw * (p / (l + 1) as f64);
            pw *= iw;
        }
        let acc = Complex64::new(re[k], im[k]);
        let ln_prod = Complex64::new(
            acc.norm().ln() + f64::from(exp2[k]) * std::f64::consts::LN_2,
            acc.arg(),
        );
        let z = (far - ln_prod - lnacc[k]).exp();
        let a = z.norm();
        b4 += w.powi(3) * a;
        b5 += w.powi(4) * a;
        phi.push(z);
    }
    b4 *= h / std::f64::consts::PI;
    b5 *= h / std::f64::consts::PI;
    loop {
        let dy = period / len as f64;
        let err = dy.powi(4) * b4 / 384.0 + dy.powi(5) * b5 / 200.0;
        if err <= INTERPOLATION {
            break;
        }
        len *= 2;
        if len > MAX_GRID {
            return None;
        }
    }
    fft.clear();
    fft.resize(len, Complex64::new(0.0, 0.0));
    for (k, z) in phi.iter().enumerate() {
        fft[k] = z / (k as f64 + 0.5);
    }
    let (fwd, _) = plans(len);
    work.out.clear();
    work.out.resize(len, Complex64::new(0.0, 0.0));
    work.scratch.clear();
    work.scratch
        .resize(fwd.get_outofplace_scratch_len(), Complex64::new(0.0, 0.0));
    fwd.process_outofplace_with_scratch(fft, &mut work.out, &mut work.scratch);
    let cdf = &mut work.cdf;
    cdf.clear();
    cdf.extend(work.out.iter().enumerate().map(|(i, x)| {
        let rot = Complex64::from_polar(1.0, -std::f64::consts::PI * i as f64 / len as f64);
        0.5 - (rot * x).im / std::f64::consts::PI
    }));
    for v in cdf.iter_mut() {
        if v.abs() < FLAT {
            *v = 0.0;
        } else {
            break;
        }
    }
    for v in cdf.iter_mut().rev() {
        if (1.0 - *v).abs() < FLAT {
            *v = 1.0;
        } else {
            break;
        }
    }
    Some(InterferenceCdf {
        hermite: Hermite::new(0.0, period / len as f64, cdf),
        bound: ALIASING + TRUNCATION + INTERPOLATION + FLAT + 1e-13 * kk as f64,
    })
}
