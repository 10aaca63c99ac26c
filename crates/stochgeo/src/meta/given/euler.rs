//! The pointwise fallback for F_I(y | Φ) where the Gil–Pelaez sum would exceed its budget (a
//! few interferers of small total shape, whose characteristic function decays like
//! ω^{−Σm}): the toolkit's checked Euler inversion of L_I(s)/s at every lattice point in the
//! band where F_I is neither certainly 0 nor certainly 1, with
//! L_I(s) = Π_j (1 + s p_j)^{−m_j} (principal logarithms: Re s > 0).

use num_complex::Complex64;

use super::InterferingTerm;
use super::lattice::TLattice;
use crate::numerics::{EULER_A, EULER_POINTS};
use crate::toolkit::psi::checked_inversion;
use crate::{Error, Result};

/// Most pointwise inversions of one drop (a bound on the work: each costs 27 complex
/// logarithms per interferer, more where the Euler sum is extended).
pub(super) const MAX_POINTWISE: usize = 40_000;

/// Below this Chernoff bound F_I is taken as 0, above 1 − this as 1.
const NEGLIGIBLE: f64 = 1e-12;

/// Σ_j w_j·F_I(t_j²/θ − σ²) over lattice `r` of `lat`.
///
/// # Errors
/// [`Error::Budget`] beyond [`MAX_POINTWISE`] inversions; the inversion's error.
pub(super) fn pointwise_sum(
    terms: &[InterferingTerm],
    lat: &TLattice,
    r: usize,
    theta: f64,
    noise: f64,
) -> Result<f64> {
    let total_shape: f64 = terms.iter().map(|t| t.shape).sum();
    let p_max = terms.iter().map(|t| t.scale).fold(0.0, f64::max);
    let ln_laplace =
        |u: f64| -> f64 { terms.iter().map(|t| -t.shape * (u * t.scale).ln_1p()).sum() };
    let ln_mgf = |u: f64| -> f64 {
        terms
            .iter()
            .map(|t| -t.shape * (-u * t.scale).ln_1p())
            .sum()
    };
    let u_up = 0.5 / p_max;
    let (mut sum, mut count, mut saturated) = (0.0, 0usize, false);
    for (j, &w) in lat.masses[r].iter().enumerate() {
        let y = lat.t[r][j] * lat.t[r][j] / theta - noise;
        if y <= 0.0 || w == 0.0 {
            continue;
        }
        if saturated {
            sum += w;
            continue;
        }
        // Lower tail: P(I ≤ y) ≤ e^{uy} L_I(u), u = Σm/y.
        let u_lo = total_shape / y;
        if (u_lo * y + ln_laplace(u_lo)).exp() <= NEGLIGIBLE {
            continue;
        }
        // Upper tail: P(I > y) ≤ e^{−uy} E e^{uI}.
        if (ln_mgf(u_up) - u_up * y).exp() <= NEGLIGIBLE {
            saturated = true;
            sum += w;
            continue;
        }
        count += 1;
        if count > MAX_POINTWISE {
            return Err(Error::Budget {
                what: "conditional success probability of a drop: pointwise inversions of the interference CDF (MAX_POINTWISE)",
                budget: MAX_POINTWISE,
            });
        }
        let f = checked_inversion(y, f64::INFINITY, |block| {
            let (x, h) = (EULER_A / (2.0 * y), std::f64::consts::PI / y);
            let off = (block * EULER_POINTS) as f64;
            std::array::from_fn(|k| {
                let s = Complex64::new(x, h * (k as f64 + off));
                terms
                    .iter()
                    .map(|t| (Complex64::new(1.0, 0.0) + s * t.scale).ln() * t.shape)
                    .sum()
            })
        })?;
        sum += w * f.clamp(0.0, 1.0);
    }
    Ok(sum)
}
