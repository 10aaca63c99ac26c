//! The law of a serving amplitude c·A, A ~ Nakagami(M, Ω_A), and of sums of such terms on a
//! lattice of cells [j·dt, (j+1)·dt): per-law constants, exact cell masses of scale mixtures,
//! and the cell masses of a convolution from a product of the toolkit convolver's spectra.
//! Used by the meta distribution's per-drop success probability (T's law given the drop).
//!
//! Accuracy: integer shapes ≤ [`MAX_CLOSED_SHAPE`] and narrow components get exact cell masses
//! (closed upper tail / P(M, ·) at the cell edges, rounding only); wide non-integer components
//! get midpoint samples rescaled to their exact mass on the grid (an O(dt²) redistribution
//! inside the component, which the callers' Richardson extrapolation removes).

use crate::numerics::ln_gamma;
use crate::toolkit::fft::Convolver;
use num_complex::Complex64;

/// Gamma(M, 1) upper quantile used to bound the amplitude: P(X > M + 12√M + 40) < 1e-16.
pub(crate) fn gamma_upper_bound(m: f64) -> f64 {
    m + 12.0 * m.sqrt() + 40.0
}

/// One scale of a serving term's mixture: the term is c·A with probability w, A ~ the
/// amplitude law of link state `state` (c in √W per unit transmit power, w dimensionless).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Scale {
    /// The amplitude's scale c (√W per unit transmit power).
    pub(crate) c: f64,
    /// The mixture weight w (dimensionless).
    pub(crate) w: f64,
    /// The index of the link state's [`AmplitudeLaw`].
    pub(crate) state: usize,
}

/// Per-state amplitude law: shape M = N·m, spread Ω_A = N·Ω.
pub(crate) struct AmplitudeLaw {
    pub(crate) shape: f64,
    pub(crate) spread: f64,
    pub(crate) ln_norm: f64,
    pub(crate) mean: f64,
}

impl AmplitudeLaw {
    pub(crate) fn new(m: f64, n: f64, omega: f64) -> Self {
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
    pub(crate) fn bound(&self) -> f64 {
        (self.spread * gamma_upper_bound(self.shape) / self.shape).sqrt()
    }
}

/// Non-integer shapes: components spanning fewer cells than this get exact cell masses from
/// P(M, ·) at the cell edges; wider ones midpoint samples rescaled to their exact mass on the
/// grid (the midpoint rule's O(dt²) error is then a redistribution inside the component).
pub(crate) const NARROW_CELLS: f64 = 64.0;
/// Integer shapes up to this get exact cell masses from the closed upper tail (M terms a cell).
pub(crate) const MAX_CLOSED_SHAPE: f64 = 64.0;

/// The exact cell masses P(c·A ∈ [j·dt, (j+1)·dt)), j < n, of the mixture Σ w·law(c·A), A ~
/// Nakagami(M, Ω_A) (mass beyond n·dt is dropped and shows up in the caller's mass check).
///
/// Why masses and not point values of the density: LoS and NLoS scales differ by orders of
/// magnitude, so on a grid sized for the LoS terms an NLoS term may sit inside one cell; a
/// point-sampled density (the trapezoid convolution used before) then loses the product of the
/// half-cell masses at t = 0 in every convolution (12 % in the high-rise 3 km disk of the
/// extension figure), whereas cell masses keep every component's mass exactly.
pub(crate) fn mixture_masses(
    scales: &[Scale],
    laws: &[AmplitudeLaw],
    dt: f64,
    n: usize,
) -> Vec<f64> {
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
pub(crate) fn masses_from_spectrum(
    conv: &mut Convolver,
    mut spec: Vec<Complex64>,
    n: usize,
) -> Vec<f64> {
    let norm = 1.0 / conv.len() as f64;
    conv.inverse(&mut spec)[..n]
        .iter()
        .map(|z| (z.re * norm).max(0.0))
        .collect()
}

#[cfg(test)]
mod tests;
