//! How the links evolve between output times (`docs/model.md`, "Swarm serving a moving user"):
//! small-scale fading as a Gauss–Markov process with Clarke's correlation, LoS/NLoS blockage
//! as a spatially consistent state with an exponential correlation distance — each switchable
//! back to independent redraws.
//!
//! **Fading.** A Nakagami-m power gain X ~ Gamma(m, Ω/m) is the squared norm of 2m real
//! Gaussian components of variance Ω/(2m) (the serving gain of N antennas: 2Nm components).
//! Each component is a first-order Gauss–Markov process, z' = ρz + √(1 − ρ²)w, with
//! ρ = J₀(2π f_D Δt) over an output step Δt and f_D = v f_c / c the maximum Doppler shift of a
//! user at speed v (Clarke 1968; Jakes, *Microwave Mobile Communications*, 1974, §1.2): the
//! scatterers are local to the ground user, so the UAV's own motion shifts the Doppler
//! spectrum but does not spread it (the one-ring model). The power is then a Markov chain
//! whose transition, given X, is the scaled noncentral χ² with 2m degrees of freedom,
//! X' = (1 − ρ²)(Ω/m)·G, G ~ Gamma(m + N, 1), N ~ Poisson(ρ²X / ((1 − ρ²)Ω/m)) — exact for
//! every real m > 0 (the transition of the Cox–Ingersoll–Ross process, Cox, Ingersoll & Ross
//! 1985), with the Gamma(m, Ω/m) marginal kept and Corr(X_t, X_{t+j}) = ρ^{2j}. A change of
//! link state (LoS ↔ NLoS: a new dominant path) redraws the gains from the new state's law.
//!
//! **Blockage.** A link's state is LoS iff U < P_LoS(θ) for the link's current elevation θ
//! (the engine's rule); U = Φ(Z) with Z a Gaussian process over the user's displacement d,
//! Corr(Z, Z') = exp(−d/d_corr): the spatially consistent LoS/NLoS state of 3GPP TR 38.901
//! §7.6.3.3 with the exponential correlation of its Eq. (7.4-5) and d_corr = 50 m, its
//! correlation distance of the UMa LOS/NLOS state (Table 7.6.3.1-2). The blockers are near the
//! ground user, so the user's displacement is what moves the ray through them; a step of d
//! metres is one AR(1) step, z' = e^{−d/d_corr}z + √(1 − e^{−2d/d_corr})w (exact along a
//! straight path; along a path with turns the correlation is that of the path length, not of
//! the chord).

use montecarlo::{Link, LinkModel};
use rand::distr::Open01;
use rand::{Rng, RngExt};
use rand_distr::{Distribution, Gamma, Poisson, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::error::{Result, invalid};

/// Speed of light in vacuum (m/s).
pub const SPEED_OF_LIGHT: f64 = 299_792_458.0;

/// The correlation distance of the LOS/NLOS state of 3GPP TR 38.901 Table 7.6.3.1-2 for UMa
/// (m): the default of [`Blockage::Exponential`].
pub const UMA_LOS_CORRELATION_DISTANCE: f64 = 50.0;

/// Carrier frequency of the default fading process (Hz) when the channel has no link budget of
/// its own (the paper's channel states none; 2 GHz is the noise model's default carrier).
pub const DEFAULT_CARRIER_HZ: f64 = 2e9;

/// Smallest 1 − ρ² of a fading step that is simulated (dimensionless): a step with less is a
/// held link. Over the [`crate::MAX_OUTPUTS`] = 1e5 steps of the longest run such a link keeps
/// a correlation above 1 − 1e-7 — indistinguishable from a held one — while the Poisson mean
/// ρ²X/((1 − ρ²)Ω/m) stays far below the sampler's limit.
pub const MIN_DECORRELATION: f64 = 1e-12;

/// Accepted carrier frequencies (Hz): 1 MHz to 300 GHz.
const CARRIER_RANGE: (f64, f64) = (1e6, 3e11);
/// Accepted correlation distances (m): 1 cm to 100 km.
const DISTANCE_RANGE: (f64, f64) = (1e-2, 1e5);

/// How the small-scale fading of every link evolves over time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Fading {
    /// Independent blocks: every link's fading is redrawn whenever ⌊t / `coherence`⌋ changes
    /// (at the output times) and held in between — no correlation across blocks.
    Block {
        /// The block length T_c (s), > 0.
        coherence: f64,
    },
    /// Gauss–Markov fading with Clarke's correlation ρ = J₀(2π f_D Δt) per output step,
    /// f_D = v·`carrier_hz`/c (see the module documentation).
    GaussMarkov {
        /// Carrier frequency f_c (Hz), in [1e6, 3e11].
        carrier_hz: f64,
    },
}

impl Fading {
    pub(crate) fn validate(&self) -> Result<()> {
        match *self {
            Self::Block { coherence } if !(coherence > 0.0 && coherence.is_finite()) => Err(
                invalid("fading coherence interval (s)", coherence, "> 0 and finite"),
            ),
            Self::GaussMarkov { carrier_hz }
                if !(carrier_hz >= CARRIER_RANGE.0 && carrier_hz <= CARRIER_RANGE.1) =>
            {
                Err(invalid(
                    "carrier frequency (Hz)",
                    carrier_hz,
                    "in [1e6, 3e11] (1 MHz to 300 GHz)",
                ))
            }
            _ => Ok(()),
        }
    }

    /// The fading correlation ρ² of the power over one output step of `dt` (s) for a user at
    /// `speed` (m/s): J₀(2π f_D dt)² for [`Fading::GaussMarkov`], `None` for independent
    /// blocks. A user at rest has ρ² = 1 (a held channel).
    pub fn power_correlation(&self, speed: f64, dt: f64) -> Option<f64> {
        match *self {
            Self::Block { .. } => None,
            Self::GaussMarkov { carrier_hz } => {
                let fd = speed * carrier_hz / SPEED_OF_LIGHT;
                Some(bessel_j0(std::f64::consts::TAU * fd * dt).powi(2))
            }
        }
    }
}

/// How the LoS/NLoS state of every link evolves over time (one-state channels have none).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Blockage {
    /// A new uniform at every link update (the links' states independent over time).
    Independent,
    /// The spatially consistent state of 3GPP TR 38.901 §7.6.3.3: the uniform is Φ of a
    /// Gaussian process over the user's displacement with correlation exp(−d/`distance`).
    Exponential {
        /// The correlation distance d_corr (m), in [0.01, 1e5];
        /// [`UMA_LOS_CORRELATION_DISTANCE`] = 50 m for UMa.
        distance: f64,
    },
}

impl Blockage {
    pub(crate) fn validate(&self) -> Result<()> {
        match *self {
            Self::Exponential { distance }
                if !(distance >= DISTANCE_RANGE.0 && distance <= DISTANCE_RANGE.1) =>
            {
                Err(invalid(
                    "blockage correlation distance (m)",
                    distance,
                    "in [0.01, 1e5]",
                ))
            }
            _ => Ok(()),
        }
    }
}

/// J₀(x), the Bessel function of the first kind of order 0 (dimensionless), to ≈ 2e-15
/// absolute. For |x| ≤ 100: the trapezoid rule on J₀(x) = (1/2π)∫₀^{2π} cos(x sin θ) dθ with
/// n ≥ max(64, e|x| + 1) nodes: by the Jacobi–Anger expansion its error is Σ_{k≠0} J_{kn}(x),
/// and |J_n(x)| ≤ (|x|/2)ⁿ/n! < 2⁻ⁿ/√(2πn) for n ≥ e|x|; what remains is the rounding of the
/// arguments x sin θ (≤ 100·2⁻⁵³ each). Beyond, Hankel's expansion
/// J₀(x) = √(2/(πx))(P cos χ − Q sin χ), χ = x − π/4, P = Σ (−1)^k a_{2k} x^{−2k},
/// Q = −Σ (−1)^k a_{2k+1} x^{−2k−1}, a_0 = 1, a_k = a_{k−1}(2k − 1)²/(8k) (Abramowitz &
/// Stegun 9.2.5, 9.2.9–10), summed while its terms fall below 1e-17 (for x > 100 the series
/// has reached that before its terms grow again, at k ≈ 2x), with cos χ and sin χ from cos x and
/// sin x so that the phase is not rounded.
pub fn bessel_j0(x: f64) -> f64 {
    let x = x.abs();
    if x <= 100.0 {
        let n = (std::f64::consts::E * x).ceil().max(63.0) as usize + 1;
        let s: f64 = (0..n)
            .map(|k| (x * (std::f64::consts::TAU * k as f64 / n as f64).sin()).cos())
            .sum();
        s / n as f64
    } else {
        let (mut p, mut q) = (1.0, 0.0);
        let mut a = 1.0;
        // Bounded: at most 40 terms (the 1e-17 test ends it after ≤ 9 for x > 100).
        for k in 1..40 {
            let kf = f64::from(k);
            a *= (2.0 * kf - 1.0).powi(2) / (8.0 * kf * x);
            let sign = if (k / 2) % 2 == 0 { 1.0 } else { -1.0 };
            if k % 2 == 0 {
                p += sign * a;
            } else {
                q -= sign * a;
            }
            if a < 1e-17 {
                break;
            }
        }
        // cos(x − π/4) = (cos x + sin x)/√2 and sin(x − π/4) = (sin x − cos x)/√2: x is exact,
        // x − π/4 would round to the ulp of x.
        let (sin, cos) = x.sin_cos();
        (p * (cos + sin) - q * (sin - cos)) / (std::f64::consts::PI * x).sqrt()
    }
}

/// Φ(z), the standard normal CDF by statrs' erfc, and its inverse by statrs' erfc_inv: the
/// round trip Φ(Φ⁻¹(p)) is within ≈ 2e-11 of p — a uniform that decides a link's state to
/// 2e-11, i.e. a state flipped with probability ≈ 2e-11 per link and update.
pub(crate) fn normal_cdf(z: f64) -> f64 {
    0.5 * statrs::function::erf::erfc(-z * std::f64::consts::FRAC_1_SQRT_2)
}

/// Φ⁻¹(p) for p in (0, 1) (see [`normal_cdf`] for the accuracy).
pub(crate) fn normal_quantile(p: f64) -> f64 {
    -std::f64::consts::SQRT_2 * statrs::function::erf::erfc_inv(2.0 * p)
}

/// One step of a Gamma(`shape`, `scale`) power gain `x` with power correlation `rho2` = ρ²
/// (see the module documentation): X' = (1 − ρ²)·scale·G, G ~ Gamma(shape + N, 1),
/// N ~ Poisson(ρ²x / ((1 − ρ²)·scale)). ρ² = 0 is a fresh draw; 1 − ρ² below
/// [`MIN_DECORRELATION`] holds the gain.
///
/// # Errors
/// [`Error::InvalidParameter`] for a shape, scale or ρ² the samplers refuse (not reachable
/// from a validated scenario).
pub fn gamma_markov_step<R: Rng + ?Sized>(
    rng: &mut R,
    x: f64,
    shape: f64,
    scale: f64,
    rho2: f64,
) -> Result<f64> {
    if !((0.0..=1.0).contains(&rho2) && shape > 0.0 && scale > 0.0 && x >= 0.0) {
        return Err(invalid(
            "fading step (ρ², shape, scale, gain)",
            rho2,
            "ρ² in [0, 1], shape > 0, scale > 0, gain >= 0",
        ));
    }
    let keep = 1.0 - rho2;
    if keep < MIN_DECORRELATION {
        return Ok(x);
    }
    let lambda = rho2 * x / (keep * scale);
    let n = if lambda > 0.0 {
        Poisson::new(lambda)
            .map_err(|_| invalid("fading step's Poisson mean", lambda, "finite, < 1.8e19"))?
            .sample(rng)
    } else {
        0.0
    };
    let g = Gamma::new(shape + n, 1.0)
        .map_err(|_| invalid("fading step's Gamma shape", shape + n, "> 0 and finite"))?
        .sample(rng);
    Ok(keep * scale * g)
}

/// One AR(1) step of the blockage's Gaussian `z` with correlation `r` in [0, 1]:
/// r·z + √(1 − r²)·w.
pub(crate) fn blockage_step<R: Rng + ?Sized>(rng: &mut R, z: f64, r: f64) -> f64 {
    let w: f64 = rng.sample(StandardNormal);
    r * z + (1.0 - r * r).sqrt() * w
}

/// What the link updates need of the scenario, fixed per drop.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Dynamics {
    /// ρ² of one output step (Gauss–Markov), or `None` (independent blocks).
    pub(crate) rho2: Option<f64>,
    /// The blockage's correlation distance (m), or `None` (independent states).
    pub(crate) distance: Option<f64>,
}

/// A link's state and gains: ‖h‖² (serving power, MRT over N antennas) with its amplitude ‖h‖
/// (kept as drawn: the engine's drop holds amplitudes) and |g|² (interference).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Gains {
    state: usize,
    serving: f64,
    amplitude: f64,
    interference: f64,
}

impl Gains {
    fn fresh<R: Rng + ?Sized>(m: &LinkModel, rng: &mut R, state: usize) -> Self {
        let (serving, interference) = m.draw_gains(rng, state);
        Self {
            state,
            serving,
            amplitude: serving.sqrt(),
            interference,
        }
    }

    /// The gains after one step into `state`: a Markov step while the state holds and the
    /// fading is correlated, otherwise a fresh draw from the state's law.
    fn step<R: Rng + ?Sized>(
        &self,
        m: &LinkModel,
        rng: &mut R,
        state: usize,
        rho2: Option<f64>,
    ) -> Result<Self> {
        match rho2 {
            Some(r2) if state == self.state => {
                let law = m.gain_law(state);
                let serving = gamma_markov_step(rng, self.serving, law.0, law.2, r2)?;
                Ok(Self {
                    state,
                    serving,
                    amplitude: serving.sqrt(),
                    interference: gamma_markov_step(rng, self.interference, law.1, law.2, r2)?,
                })
            }
            _ => Ok(Self::fresh(m, rng, state)),
        }
    }

    fn link(&self) -> Link {
        Link {
            state: self.state,
            path_gain: 0.0,
            amplitude: self.amplitude,
            interference_gain: self.interference,
        }
    }
}

/// A UAV's link where it is in the interferer field: its blockage variable and gains.
#[derive(Clone, Copy, Debug, Default)]
struct FieldLink {
    /// The state's uniform U (0 for a one-state channel).
    u: f64,
    /// Z = Φ⁻¹(U) of the spatially consistent blockage (unused otherwise).
    z: f64,
    gains: Gains,
}

/// The link of a serving UAV somewhere else than its field position (flying with the swarm,
/// or hovering at its start while the field moves), tied to its field link for common random
/// numbers: the same blockage variable, and the field link's gains while both are in the same
/// state (`shared`).
#[derive(Clone, Copy, Debug)]
struct AltLink {
    owner: usize,
    gains: Gains,
    shared: bool,
}

/// The links of one drop: one per UAV in the field, plus per view the serving UAVs' links
/// elsewhere ([`AltLink`]), in a fixed order so that the random numbers are drawn in the same
/// order for every strategy (field links in UAV order, then each view's in set order).
#[derive(Clone, Debug, Default)]
pub(crate) struct Links {
    field: Vec<FieldLink>,
    alts: Vec<Vec<AltLink>>,
}

/// (squared horizontal distance (m²), height (m)) of a link.
pub(crate) type Geo = (f64, f64);

impl Links {
    /// The links of the engine's drop at t = 0: every field link is the drop's link; each view
    /// in `views` (serving sets, as field indices) shares its owners' links. With a spatially
    /// consistent blockage each link's uniform is drawn from its law given the drop's state
    /// (uniform on [0, P_LoS) for LoS, on [P_LoS, 1) for NLoS) at `geo`.
    pub(crate) fn from_drop<R: Rng + ?Sized>(
        m: &LinkModel,
        drop: &[Link],
        geo: &[Geo],
        views: &[&[usize]],
        dynamics: &Dynamics,
        rng: &mut R,
    ) -> Self {
        let spatial = dynamics.distance.is_some() && m.state_count() > 1;
        let field = drop
            .iter()
            .zip(geo)
            .map(|(l, &(r2, h))| {
                let gains = Gains {
                    state: l.state,
                    serving: l.amplitude * l.amplitude,
                    amplitude: l.amplitude,
                    interference: l.interference_gain,
                };
                let (u, z) = if spatial {
                    let p = m.los_probability(r2.sqrt(), h);
                    let v: f64 = rng.sample(Open01);
                    let u = if l.state == 0 {
                        p * v
                    } else {
                        p + (1.0 - p) * v
                    };
                    (u, normal_quantile(u))
                } else {
                    (0.0, 0.0)
                };
                FieldLink { u, z, gains }
            })
            .collect();
        let mut links = Self {
            field,
            alts: Vec::new(),
        };
        links.alts = views
            .iter()
            .map(|set| {
                set.iter()
                    .map(|&i| AltLink {
                        owner: i,
                        gains: links.field[i].gains,
                        shared: true,
                    })
                    .collect()
            })
            .collect();
        links
    }

    /// One update of every link at the geometry of the update instant: `field[i]` the field
    /// link of UAV i, `alts[v][s]` the s-th serving UAV of view v; `moved` the user's
    /// displacement since the last update (m). Field links first (state, then gains), then each
    /// view's links: the state from the owner's uniform at the link's own geometry; gains
    /// shared with the owner when the states agree, a fresh draw or a Markov step otherwise
    /// (with correlated fading a link that has its own gains keeps them while its state holds,
    /// so its fading is one process).
    ///
    /// # Errors
    /// A sampler's refusal (not reachable from a validated scenario).
    pub(crate) fn update<R: Rng + ?Sized>(
        &mut self,
        m: &LinkModel,
        field: &[Geo],
        alts: &[Vec<Geo>],
        moved: f64,
        dynamics: &Dynamics,
        rng: &mut R,
    ) -> Result<()> {
        let two = m.state_count() > 1;
        let r = dynamics.distance.map(|d| (-moved / d).exp());
        for (l, &(r2, h)) in self.field.iter_mut().zip(field) {
            if two {
                match r {
                    Some(r) => {
                        l.z = blockage_step(rng, l.z, r);
                        l.u = normal_cdf(l.z);
                    }
                    None => l.u = rng.random::<f64>(),
                }
            }
            let state = m.state_of(l.u, r2.sqrt(), h);
            l.gains = l.gains.step(m, rng, state, dynamics.rho2)?;
        }
        for (view, geo) in self.alts.iter_mut().zip(alts) {
            for (a, &(r2, h)) in view.iter_mut().zip(geo) {
                let owner = &self.field[a.owner];
                let state = m.state_of(owner.u, r2.sqrt(), h);
                let agree = state == owner.gains.state;
                // Independent blocks share whenever the states agree; correlated fading only
                // where that does not cut a link's own process short.
                let share =
                    agree && (dynamics.rho2.is_none() || a.shared || a.gains.state != state);
                if share {
                    a.gains = owner.gains;
                } else {
                    a.gains = a.gains.step(m, rng, state, dynamics.rho2)?;
                }
                a.shared = share;
            }
        }
        Ok(())
    }

    /// Independent links at this geometry (new uniforms and gains for every link, the views'
    /// links shared where the states agree), as at a block change of independent links.
    pub(crate) fn fresh<R: Rng + ?Sized>(
        &mut self,
        m: &LinkModel,
        field: &[Geo],
        alts: &[Vec<Geo>],
        rng: &mut R,
    ) -> Result<()> {
        let independent = Dynamics {
            rho2: None,
            distance: None,
        };
        self.update(m, field, alts, 0.0, &independent, rng)
    }

    /// The field link of UAV `i` (its path gain left at 0 for the caller's geometry).
    pub(crate) fn field_link(&self, i: usize) -> Link {
        self.field[i].gains.link()
    }

    /// The link of the s-th serving UAV of view `v`.
    pub(crate) fn alt_link(&self, v: usize, s: usize) -> Link {
        self.alts[v][s].gains.link()
    }

    /// The serving power gain ‖h‖² of the s-th serving UAV of view `v`.
    pub(crate) fn alt_serving_gain(&self, v: usize, s: usize) -> f64 {
        self.alts[v][s].gains.serving
    }
}

#[cfg(test)]
mod tests;
