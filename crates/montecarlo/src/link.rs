//! The network's link model as the engine samples it (`docs/model.md`, "Channels"): per UAV a
//! link state (LoS with probability P_LoS, independently of everything else; the paper's
//! channel has one state), the state's path gain (10^{−η_ξ/10}·d^{−α_ξ}, or a 3GPP TR 36.777
//! path loss; d² = r² + (h − h_u)² with the handset height h_u), log-normal shadowing
//! 10^{−X/10}, X ~ N(0, σ_ξ²) dB, when the channel has it, a serving amplitude ‖h‖ (MRT over N
//! antennas: ‖h‖² ~ Gamma(N·m_ξ, Ω/m_ξ)) and an interference gain — Gamma(m_ξ, Ω/m_ξ) (the
//! default, the paper's law), or the true projection |hᴴw|² of the UAV's channel vector on the
//! MRT beam w towards its own user; the normalised noise σ², the association and combining
//! rules.
//!
//! [`LinkModel::drop`] is the engine's drop for any link model: the exact ordered PPP on the
//! disk (u_n = Σ E_i) with per UAV a height, an azimuth and [`LinkModel::draw_link`]. The paper
//! channel's batched and fast paths (`paper.rs`) draw the same law faster and are chosen by the
//! runner when the link model is the paper's.
//!
//! A link's state is a function of a uniform draw and the geometry ([`LinkModel::state_of`]),
//! and its gains and shadowing are drawn given the state ([`LinkModel::draw_state_link`]): a
//! process that correlates links over time supplies its own uniforms through the same calls.
//! [`LinkModel::drop_beyond`] continues a drop beyond the network's disk (for a user that
//! moves away from the disk's centre).
//!
//! Every option's default draws what the engine drew before it existed, in the same order:
//! with the paper's interferer law and no shadowing a link consumes (the state's uniform,) the
//! serving Gamma, the interference Gamma — so today's channels keep their bits.

use rand::{Rng, RngExt};
use rand_distr::{Distribution, Gamma, StandardNormal};
use stochgeo::{Association, Channel, Combining, HeightLaw, InterfererGain, Network};

use crate::realisation::{Link, Realisation, Uav, check_mean_count, ordered_points};
use crate::{Error, Result};

/// The fading laws of one link state.
#[derive(Clone, Debug)]
struct StateLaw {
    /// ‖h‖² ~ Gamma(N·m, Ω/m).
    serving: Gamma<f64>,
    /// |g|² ~ Gamma(m, Ω/m): the interference gain, and one antenna's power gain |h_n|².
    interference: Gamma<f64>,
    /// Gamma(m, 1/m): one entry's power of the interferer's own user's channel, whose
    /// direction is its MRT beam (the scale cancels in the unit beam).
    beam: Gamma<f64>,
    /// (N·m, m, Ω/m): the two shapes and the scale of the paper's gain laws.
    law: (f64, f64, f64),
}

/// The link model of a network, prepared once per run.
#[derive(Clone, Debug)]
pub struct LinkModel {
    lambda_pi: f64,
    u_max: f64,
    heights: HeightLaw,
    /// The channel: state probabilities, path gains and shadowing σ (one definition, the
    /// model's).
    channel: Channel,
    /// The network's α (the single state's exponent).
    alpha: f64,
    states: Vec<StateLaw>,
    noise: f64,
    association: Association,
    /// Antennas N when the interferers' gains are drawn as projections; `None` for the Gamma
    /// law.
    projection: Option<usize>,
}

impl LinkModel {
    /// The link model of `net` (any channel, the paper's included).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a network on the infinite plane (nothing to sample) or
    /// with λπR² above [`crate::MAX_MEAN_UAVS`], or a fading law Gamma refuses (not reachable
    /// from a validated network).
    pub fn new(net: &Network) -> Result<Self> {
        let u_max = check_mean_count(net)?;
        let ch = net.channel();
        let f = net.fading();
        let n = ch.antennas() as f64;
        let gamma = |shape: f64, scale: f64| {
            Gamma::new(shape, scale).map_err(|_| Error::InvalidParameter {
                name: "Gamma fading law (shape N·m, scale Ω/m)",
                value: shape,
                valid: "shape > 0 and scale > 0",
            })
        };
        let states = (0..ch.state_count())
            .map(|xi| {
                let m = ch.state_m(xi, f.m);
                Ok(StateLaw {
                    serving: gamma(n * m, f.omega / m)?,
                    interference: gamma(m, f.omega / m)?,
                    beam: gamma(m, 1.0 / m)?,
                    law: (n * m, m, f.omega / m),
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            lambda_pi: net.lambda_pi(),
            u_max,
            heights: net.heights().clone(),
            channel: ch.clone(),
            alpha: net.alpha(),
            states,
            noise: ch.normalized_noise(),
            association: ch.association(),
            projection: (ch.interferer_gain() == InterfererGain::Projection)
                .then_some(ch.antennas()),
        })
    }

    /// λπ (per m²): u = λπr² maps a horizontal distance r (m) to the unit-rate coordinate.
    pub fn lambda_pi(&self) -> f64 {
        self.lambda_pi
    }

    /// The normalised noise σ² (m^{−α}, the unit of path gains; 0 for SIR).
    pub fn noise(&self) -> f64 {
        self.noise
    }

    /// The association rule of the CoMP set.
    pub fn association(&self) -> Association {
        self.association
    }

    /// How the CoMP set's signals combine.
    pub fn combining(&self) -> Combining {
        self.channel.combining()
    }

    /// Number of link states (1 or 2).
    pub fn state_count(&self) -> usize {
        self.states.len()
    }

    /// Whether the state needs a uniform draw (two states).
    fn random_state(&self) -> bool {
        self.states.len() > 1
    }

    /// The state of a link at horizontal distance `r` (m) and height `h` (m) for a uniform `x`
    /// in [0, 1): LoS (0) when x < P_LoS (the channel's, at θ = atan((h − h_u)/r) or the 3GPP
    /// scenario's), NLoS (1) otherwise; 0 for one state.
    pub fn state_of(&self, x: f64, r: f64, h: f64) -> usize {
        if self.random_state() {
            usize::from(x >= self.channel.state_probability(0, r, h))
        } else {
            0
        }
    }

    /// P_LoS at horizontal distance `r` (m) and height `h` (m) (dimensionless; 1 for a
    /// one-state channel, whose single state has index 0 like LoS): the channel's
    /// [`Channel::state_probability`] of state 0.
    pub fn los_probability(&self, r: f64, h: f64) -> f64 {
        if self.random_state() {
            self.channel.state_probability(0, r, h)
        } else {
            1.0
        }
    }

    /// The paper's fading laws of state `state`: (N·m, m, Ω/m) — the serving gain ‖h‖² ~
    /// Gamma(N·m, Ω/m) and the interference gain |g|² ~ Gamma(m, Ω/m) (shapes and the common
    /// scale). With projection interferer gains ([`Self::projection_gains`]) the interference
    /// gain is not Gamma(m, Ω/m); the serving gain's law holds either way.
    pub fn gain_law(&self, state: usize) -> (f64, f64, f64) {
        self.states[state].law
    }

    /// Whether the interferers' gains are drawn as projections of channel vectors on MRT beams
    /// ([`InterfererGain::Projection`]) rather than from Gamma(m, Ω/m).
    pub fn projection_gains(&self) -> bool {
        self.projection.is_some()
    }

    /// Path gain of state `state` for a UAV at squared horizontal distance `r2` (m²) and height
    /// `h` (m), without shadowing (m^{−α}): [`Channel::path_gain`].
    pub fn path_gain(&self, state: usize, r2: f64, h: f64) -> f64 {
        self.channel.path_gain(self.alpha, state, r2, h)
    }

    /// The serving power gain ‖h‖² and interference gain of a link in `state`, drawn from
    /// `rng` (dimensionless). The paper's law: ‖h‖² ~ Gamma(N·m, Ω/m), then |g|² ~ Gamma(m,
    /// Ω/m). By projection: per antenna n = 1…N the channel entry's power |h_n|² ~ Gamma(m,
    /// Ω/m), the beam entry's power b_n² ~ Gamma(m, 1/m) and the phase difference ψ_n ~ U(0, 2π)
    /// (uniform, independent phases), then ‖h‖² = Σ|h_n|² and the interference gain
    /// |Σ |h_n| b_n e^{iψ_n}|² / Σ b_n² = |hᴴw|², w = b/‖b‖.
    pub fn draw_gains<R: Rng + ?Sized>(&self, rng: &mut R, state: usize) -> (f64, f64) {
        let st = &self.states[state];
        let Some(n) = self.projection else {
            let serving = st.serving.sample(rng);
            return (serving, st.interference.sample(rng));
        };
        let (mut norm2, mut beam2, mut re, mut im) = (0.0, 0.0, 0.0, 0.0);
        for _ in 0..n {
            let a2 = st.interference.sample(rng);
            let b2 = st.beam.sample(rng);
            let (sin, cos) = (std::f64::consts::TAU * rng.random::<f64>()).sin_cos();
            let ab = (a2 * b2).sqrt();
            norm2 += a2;
            beam2 += b2;
            re += ab * cos;
            im += ab * sin;
        }
        (norm2, (re * re + im * im) / beam2)
    }

    /// The shadowing factor 10^{−X/10} (dimensionless) of a link in `state` at horizontal
    /// distance `r` (m) and height `h` (m), X = σ_ξ·Z dB with Z ~ N(0, 1) drawn from `rng`
    /// (σ_ξ from [`Channel::shadowing_db`]); exactly 1 without drawing when the channel has no
    /// shadowing.
    pub fn draw_shadowing<R: Rng + ?Sized>(
        &self,
        rng: &mut R,
        state: usize,
        r: f64,
        h: f64,
    ) -> f64 {
        if self.channel.shadowing().is_none() {
            return 1.0;
        }
        let z: f64 = rng.sample(StandardNormal);
        10f64.powf(-self.channel.shadowing_db(state, r, h) * z / 10.0)
    }

    /// The link of a UAV in `state` at squared horizontal distance `r2` (m²) and height `h`
    /// (m): [`Self::draw_gains`], then [`Self::draw_shadowing`], from `rng`; the path gain is
    /// the shadowed one.
    pub fn draw_state_link<R: Rng + ?Sized>(
        &self,
        rng: &mut R,
        state: usize,
        r2: f64,
        h: f64,
    ) -> Link {
        let (serving, interference_gain) = self.draw_gains(rng, state);
        let shadowing = self.draw_shadowing(rng, state, r2.sqrt(), h);
        let geometric = self.path_gain(state, r2, h);
        Link {
            state,
            path_gain: geometric * shadowing,
            amplitude: serving.sqrt(),
            interference_gain,
            shadowing,
        }
    }

    /// A link at squared horizontal distance `r2` (m²) and height `h` (m): the state's uniform
    /// (two states only), then [`Self::draw_state_link`], from `rng`.
    pub fn draw_link<R: Rng + ?Sized>(&self, rng: &mut R, r2: f64, h: f64) -> Link {
        let x = if self.random_state() {
            rng.random::<f64>()
        } else {
            0.0
        };
        let state = self.state_of(x, r2.sqrt(), h);
        self.draw_state_link(rng, state, r2, h)
    }

    /// Fills `drop` with one realisation of the network around the user at the origin
    /// (nearest horizontally first): the ordered PPP on the disk, per UAV its height, azimuth
    /// and [`Self::draw_link`].
    pub fn drop<R: Rng + ?Sized>(&self, rng: &mut R, drop: &mut Realisation) {
        drop.clear();
        self.push_points(rng, 0.0, self.u_max, drop);
    }

    /// Appends to `drop` the network's PPP beyond its disk: the points with λπR² < u ≤ `u_to`
    /// (u = λπr², r the horizontal distance in m), in increasing u, each with a height, an
    /// azimuth and [`Self::draw_link`] — the drop of a larger disk, continued independently of
    /// the points inside (a PPP's points on disjoint sets are independent), so that a drop
    /// already drawn keeps its bits. An engine drop stays sorted. Nothing is appended when
    /// `u_to` ≤ λπR².
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] when `u_to` is not finite or above [`crate::MAX_MEAN_UAVS`].
    pub fn drop_beyond<R: Rng + ?Sized>(
        &self,
        rng: &mut R,
        u_to: f64,
        drop: &mut Realisation,
    ) -> Result<()> {
        if !(u_to.is_finite() && u_to <= crate::MAX_MEAN_UAVS) {
            return Err(Error::InvalidParameter {
                name: "mean UAV count of the extended disk λπr²",
                value: u_to,
                valid: "finite and <= 1e6 (MAX_MEAN_UAVS)",
            });
        }
        if u_to > self.u_max {
            self.push_points(rng, self.u_max, u_to, drop);
        }
        Ok(())
    }

    /// The ordered PPP on (`u_from`, `u_to`] pushed onto `drop` (u = u_from + Σ E_i).
    fn push_points<R: Rng + ?Sized>(
        &self,
        rng: &mut R,
        u_from: f64,
        u_to: f64,
        drop: &mut Realisation,
    ) {
        let uavs = &mut drop.uavs;
        ordered_points(rng, u_to - u_from, usize::MAX, |rng, du| {
            let u = u_from + du;
            let h = self.heights.sample(rng);
            let phi = std::f64::consts::TAU * rng.random::<f64>();
            let link = self.draw_link(rng, u / self.lambda_pi, h);
            uavs.push(Uav { u, h, phi, link });
        });
    }
}

#[cfg(test)]
mod tests;
