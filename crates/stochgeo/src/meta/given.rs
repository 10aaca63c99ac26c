//! The conditional success probability of one drop, P_s(θ | Φ) = P(S > θ(I + σ²) | Φ): the
//! fading averaged out exactly given the geometry (positions, heights, link states) — the
//! quantity whose law over drops is the meta distribution. The Monte Carlo engine's meta
//! estimator calls it once per drop and scheme with the drop's path gains; nothing here is
//! sampled.
//!
//! The drop: serving terms X_i = √G_i‖h_i‖ with X_i² ~ Gamma(M_i, s_i) (M_i = N·m_ξ, the MRT
//! gain's shape; s_i = G_iΩ/m_ξ), S = (Σ X_i)²; interferers I_j ~ Gamma(m_j, p_j)
//! (p_j = G_jΩ/m_j), I = Σ I_j; noise σ² ≥ 0.
//!
//! **One serving term with an integer shape M** (no CoMP): closed form. S ~ Gamma(M, s), so
//! P_s = E[Q(M, κY)], Y = I + σ², κ = θ/s, and Q(M, x) = e^{−x}Σ_{n<M} x^n/n! gives
//! P_s = L(κ)·Σ_{n<M} ℓ_n, L the Laplace transform of Y and ℓ_n = (−κ)^n L^{(n)}(κ)/(n! L(κ)):
//! with x_j = κp_j/(1 + κp_j) and the power sums e_i = Σ_j m_j x_j^i (+ κσ² for i = 1),
//! ℓ_0 = 1, ℓ_n = (1/n)Σ_{i=1}^{n} e_i ℓ_{n−i} (the exponential of a series with non-negative
//! coefficients: no cancellation). Exact up to rounding (~M·1e-16 relative).
//!
//! **Otherwise**: P_s = E_T[F_I(T²/θ − σ²)] with F_I the drop's interference CDF by
//! Gil–Pelaez and one FFT (`gp.rs`, error ≤ ~4e-9 per value) and T's law on two nested
//! lattices with Richardson extrapolation (`lattice.rs`); without interferers P(T > √(θσ²))
//! with the largest term integrated analytically over the others' lattice; where the
//! Gil–Pelaez sum would exceed its budget (a few interferers of small total shape) F_I is inverted pointwise by the
//! toolkit's checked Euler inversion (`euler.rs`). The lattice starts at
//! [`START_CELLS`] cells and doubles (≤ [`MAX_CELLS`]) until the Richardson estimate of every
//! threshold is ≤ [`GRID_TOLERANCE`]; the extrapolated value is then accurate to ~1e-7
//! (measured against the closed form at k = 1 and against 16× finer lattices: the tests).

mod euler;
mod gp;
mod lattice;
#[cfg(test)]
mod tests;

use crate::{Error, Result};
use gp::{GpWork, interference_cdf};
use lattice::t_lattice;

/// One serving term of a drop: X² ~ Gamma(`shape`, `power_scale`), X = √G·‖h‖ the term's
/// amplitude (shape M = N·m_ξ, dimensionless; power scale s = G·Ω/m_ξ in W per unit transmit
/// power).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServingTerm {
    /// s = G·Ω/m_ξ (W per unit transmit power): E[X²] = M·s.
    pub power_scale: f64,
    /// M = N·m_ξ (dimensionless, > 0).
    pub shape: f64,
}

/// One interferer of a drop: its received power I_j ~ Gamma(`shape`, `scale`) (shape m_ξ;
/// scale p = G·Ω/m_ξ in W per unit transmit power).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InterferingTerm {
    /// p = G·Ω/m_ξ (W per unit transmit power): E[I_j] = m·p.
    pub scale: f64,
    /// m_ξ (dimensionless, > 0).
    pub shape: f64,
}

/// The lattice's first size (coarse cells; the fine lattice has twice as many).
pub const START_CELLS: usize = 1024;
/// The lattice's largest size (three doublings).
pub const MAX_CELLS: usize = 8192;
/// The largest Richardson estimate |S_f − S_c|/3 (the fine lattice's error) accepted.
pub const GRID_TOLERANCE: f64 = 2e-5;
/// The largest shape M of a single serving term for the closed form (the recursion is M²/2
/// products; beyond, the lattice).
pub const MAX_CLOSED_SHAPE: f64 = 1000.0;

/// How a drop's P_s was computed, and its numerical error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Evaluation {
    /// The closed form (one serving term of integer shape) or the lattice.
    pub closed_form: bool,
    /// Coarse cells of the accepted lattice (0 for the closed form).
    pub cells: usize,
    /// The error estimate: rounding for the closed form; the largest Richardson estimate
    /// plus the interference CDF's bound for the lattice (dimensionless, absolute).
    pub error_estimate: f64,
}

/// The fading average given a drop, prepared once per run: the thresholds (linear) and the
/// normalised noise σ² (W per unit transmit power).
///
/// ```
/// use uavcomp_stochgeo::meta::{ConditionalSuccess, ConditionalWork, InterferingTerm, ServingTerm};
/// let cs = ConditionalSuccess::new(&[1.0], 0.0).unwrap();
/// // One Rayleigh serving term (M = 1, E S = 1) against one Rayleigh interferer (E I = 0.5):
/// // P(S > I) = 1/(1 + 0.5).
/// let serving = [ServingTerm { power_scale: 1.0, shape: 1.0 }];
/// let interferers = [InterferingTerm { scale: 0.5, shape: 1.0 }];
/// let mut out = [0.0];
/// cs.evaluate(&serving, &interferers, &mut ConditionalWork::default(), &mut out).unwrap();
/// assert!((out[0] - 1.0 / 1.5).abs() < 1e-14);
/// ```
#[derive(Clone, Debug)]
pub struct ConditionalSuccess {
    thresholds: Vec<f64>,
    noise: f64,
}

/// Reusable buffers of [`ConditionalSuccess::evaluate`] (one per worker thread).
#[derive(Default)]
pub struct ConditionalWork {
    gp: GpWork,
    ell: Vec<f64>,
    e: Vec<f64>,
}

impl std::fmt::Debug for ConditionalWork {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("ConditionalWork")
    }
}

fn invalid(name: &'static str, value: f64, valid: &'static str) -> Error {
    Error::InvalidParameter { name, value, valid }
}

impl ConditionalSuccess {
    /// The fading average at linear thresholds θ > 0 (finite) with noise σ² ≥ 0.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a threshold that is not positive and finite, or a
    /// noise that is negative or not finite.
    pub fn new(thresholds: &[f64], noise: f64) -> Result<Self> {
        for &t in thresholds {
            if !(t.is_finite() && t > 0.0) {
                return Err(invalid("SIR threshold θ (linear)", t, "finite and > 0"));
            }
        }
        if !(noise.is_finite() && noise >= 0.0) {
            return Err(invalid(
                "normalised noise σ² (W per unit transmit power)",
                noise,
                "finite and >= 0",
            ));
        }
        Ok(Self {
            thresholds: thresholds.to_vec(),
            noise,
        })
    }

    /// The thresholds (linear).
    pub fn thresholds(&self) -> &[f64] {
        &self.thresholds
    }

    /// P_s(θ | Φ) at every threshold into `out` (same length as the thresholds), for the drop
    /// whose serving terms and interferers are given (at least one serving term).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for no serving term, a term whose scale or shape is not
    /// positive and finite, or `out` of the wrong length; [`Error::Quadrature`] when the
    /// lattice does not reach [`GRID_TOLERANCE`] within [`MAX_CELLS`], or its mass check
    /// fails; [`Error::Budget`] when the pointwise inversion would exceed its budget.
    pub fn evaluate(
        &self,
        serving: &[ServingTerm],
        interferers: &[InterferingTerm],
        work: &mut ConditionalWork,
        out: &mut [f64],
    ) -> Result<Evaluation> {
        self.check(serving, interferers, out)?;
        if let [one] = serving
            && one.shape.fract() == 0.0
            && one.shape <= MAX_CLOSED_SHAPE
            && self.closed(one, interferers, work, out)
        {
            return Ok(Evaluation {
                closed_form: true,
                cells: 0,
                error_estimate: 1e-15 * one.shape,
            });
        }
        self.general(serving, interferers, work, out, START_CELLS)
    }

    /// The lattice route (any drop), starting at `start` coarse cells.
    pub(crate) fn general(
        &self,
        serving: &[ServingTerm],
        interferers: &[InterferingTerm],
        work: &mut ConditionalWork,
        out: &mut [f64],
        start: usize,
    ) -> Result<Evaluation> {
        if interferers.is_empty() && self.noise == 0.0 {
            // S > 0 = θ·0 almost surely.
            out.fill(1.0);
            return Ok(Evaluation {
                closed_form: true,
                cells: 0,
                error_estimate: 0.0,
            });
        }
        if interferers.is_empty() {
            return self.noise_only(serving, out, start);
        }
        let cdf = interference_cdf(interferers, &mut work.gp);
        let mut cells = start;
        loop {
            let lat = t_lattice(serving, cells)?;
            let mut worst: f64 = 0.0;
            for (o, &theta) in out.iter_mut().zip(&self.thresholds) {
                let mut s = [0.0; 2];
                for (r, v) in s.iter_mut().enumerate() {
                    *v = match &cdf {
                        Some(c) => {
                            let x = |j: usize| lat.t[r][j] * lat.t[r][j] / theta - self.noise;
                            c.hermite
                                .weighted_sum(x, &lat.masses[r], &lat.cum[r], (0.0, 1.0))
                        }
                        None => euler::pointwise_sum(interferers, &lat, r, theta, self.noise)?,
                    };
                }
                let est = (s[1] - s[0]).abs() / 3.0;
                worst = worst.max(est);
                *o = s[1] + (s[1] - s[0]) / 3.0;
            }
            if worst <= GRID_TOLERANCE || cells >= MAX_CELLS {
                if worst > GRID_TOLERANCE {
                    return Err(Error::Quadrature {
                        what: "conditional success probability of a drop: the serving amplitude's lattice (Richardson estimate above 2e-5 at 8192 cells)",
                        value: out.first().copied().unwrap_or(f64::NAN),
                        error: worst,
                    });
                }
                let bound = cdf.as_ref().map_or(0.0, |c| c.bound) + lat.lost;
                for o in out.iter_mut() {
                    if !(*o >= -1e-6 && *o <= 1.0 + 1e-6) {
                        return Err(Error::Quadrature {
                            what: "conditional success probability of a drop: not a probability",
                            value: *o,
                            error: worst + bound,
                        });
                    }
                    *o = o.clamp(0.0, 1.0);
                }
                return Ok(Evaluation {
                    closed_form: false,
                    cells,
                    error_estimate: worst + bound,
                });
            }
            cells *= 2;
        }
    }

    fn check(
        &self,
        serving: &[ServingTerm],
        interferers: &[InterferingTerm],
        out: &[f64],
    ) -> Result<()> {
        if serving.is_empty() {
            return Err(invalid(
                "number of serving terms of a drop",
                0.0,
                ">= 1 (a drop without a serving UAV is an outage, P_s = 0)",
            ));
        }
        if out.len() != self.thresholds.len() {
            return Err(invalid(
                "length of the output of a drop's P_s",
                out.len() as f64,
                "the number of thresholds",
            ));
        }
        let ok = |x: f64| x.is_finite() && x > 0.0;
        for s in serving {
            if !ok(s.power_scale) {
                return Err(invalid(
                    "serving term's power scale G·Ω/m (W)",
                    s.power_scale,
                    "finite and > 0",
                ));
            }
            if !ok(s.shape) {
                return Err(invalid(
                    "serving term's shape N·m",
                    s.shape,
                    "finite and > 0",
                ));
            }
        }
        for t in interferers {
            if !t.scale.is_finite() || t.scale < 0.0 || !ok(t.shape) {
                return Err(invalid(
                    "interferer's scale G·Ω/m (W) or shape m",
                    if t.scale.is_finite() && t.scale >= 0.0 {
                        t.shape
                    } else {
                        t.scale
                    },
                    "scale finite and >= 0, shape finite and > 0",
                ));
            }
        }
        Ok(())
    }

    /// The closed form for one serving term of integer shape; `false` (nothing written)
    /// where a sum is not finite (the caller takes the lattice).
    fn closed(
        &self,
        one: &ServingTerm,
        interferers: &[InterferingTerm],
        work: &mut ConditionalWork,
        out: &mut [f64],
    ) -> bool {
        let mm = one.shape as usize;
        let (ell, e) = (&mut work.ell, &mut work.e);
        for (o, &theta) in out.iter_mut().zip(&self.thresholds) {
            let kappa = theta / one.power_scale;
            e.clear();
            e.resize(mm, 0.0);
            let mut ln_l = -kappa * self.noise;
            for t in interferers {
                let z = kappa * t.scale;
                ln_l -= t.shape * z.ln_1p();
                if mm > 1 {
                    let x = z / (1.0 + z);
                    let mut xp = t.shape;
                    for v in e.iter_mut().skip(1) {
                        xp *= x;
                        *v += xp;
                    }
                }
            }
            if mm > 1 {
                e[1] += kappa * self.noise;
            }
            ell.clear();
            ell.push(1.0);
            let mut sum = 1.0;
            for n in 1..mm {
                let v: f64 = (1..=n).map(|i| e[i] * ell[n - i]).sum::<f64>() / n as f64;
                ell.push(v);
                sum += v;
            }
            let p = (ln_l + sum.ln()).exp();
            if !(p.is_finite() && sum.is_finite()) {
                return false;
            }
            *o = p.min(1.0);
        }
        true
    }

    /// P(T > v), v = √(θσ²), for a drop without interferer (noise σ² > 0): one term
    /// analytic, P(X_1 > v − R) = Q(M_1, (v − R)²/s_1) (1 for R ≥ v), the others R = Σ_{i≥2} X_i
    /// on the lattices (a smooth function of R: the O(dt²) expansion holds); X_1 is the term of
    /// the largest power scale. One term: Q(M, θσ²/s) exactly.
    fn noise_only(
        &self,
        serving: &[ServingTerm],
        out: &mut [f64],
        start: usize,
    ) -> Result<Evaluation> {
        let first = (0..serving.len())
            .max_by(|&a, &b| serving[a].power_scale.total_cmp(&serving[b].power_scale))
            .unwrap_or(0);
        let x1 = serving[first];
        if serving.len() == 1 {
            for (o, &theta) in out.iter_mut().zip(&self.thresholds) {
                *o = crate::numerics::gamma_q(x1.shape, theta * self.noise / x1.power_scale);
            }
            return Ok(Evaluation {
                closed_form: true,
                cells: 0,
                error_estimate: 1e-14,
            });
        }
        let rest: Vec<ServingTerm> = serving
            .iter()
            .enumerate()
            .filter(|&(i, _)| i != first)
            .map(|(_, s)| *s)
            .collect();
        let mut cells = start;
        loop {
            let lat = t_lattice(&rest, cells)?;
            let mut worst: f64 = 0.0;
            for (o, &theta) in out.iter_mut().zip(&self.thresholds) {
                let v = (theta * self.noise).sqrt();
                let s: [f64; 2] = [0, 1].map(|r| {
                    lat.t[r]
                        .iter()
                        .zip(&lat.masses[r])
                        .map(|(&t, &w)| {
                            if t >= v {
                                w
                            } else {
                                w * crate::numerics::gamma_q(
                                    x1.shape,
                                    (v - t).powi(2) / x1.power_scale,
                                )
                            }
                        })
                        .sum()
                });
                worst = worst.max((s[1] - s[0]).abs() / 3.0);
                *o = (s[1] + (s[1] - s[0]) / 3.0).clamp(0.0, 1.0);
            }
            if worst <= GRID_TOLERANCE {
                return Ok(Evaluation {
                    closed_form: false,
                    cells,
                    error_estimate: worst + lat.lost,
                });
            }
            if cells >= MAX_CELLS {
                return Err(Error::Quadrature {
                    what: "conditional success probability of a noise-limited drop: the serving amplitude's lattice (Richardson estimate above 2e-5 at 8192 cells)",
                    value: out.first().copied().unwrap_or(f64::NAN),
                    error: worst,
                });
            }
            cells *= 2;
        }
    }
}
