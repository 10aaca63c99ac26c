//! The network's link model as the engine samples it (`docs/model.md`, "Channels"): per UAV a
//! link state (LoS with probability P_LoS(atan(h/r)), independently of everything else; the
//! paper's channel has one state), the state's path gain 10^{−η_ξ/10}·d^{−α_ξ}, a serving
//! amplitude ‖h‖ with ‖h‖² ~ Gamma(N·m_ξ, Ω/m_ξ) (MRT over N antennas) and an interference gain
//! ~ Gamma(m_ξ, Ω/m_ξ); the normalised noise σ² and the association rule.
//!
//! [`LinkModel::drop`] is the engine's drop for any link model: the exact ordered PPP on the
//! disk (u_n = Σ E_i) with per UAV a height, an azimuth and [`LinkModel::draw_link`]. The paper
//! channel's batched and fast paths (`paper.rs`) draw the same law faster and are chosen by the
//! runner when the link model is the paper's.
//!
//! A link's state is a function of a uniform draw and the geometry ([`LinkModel::state_of`]),
//! and its gains are drawn given the state ([`LinkModel::draw_gains`]): a process that
//! correlates links over time supplies its own uniforms and gains through the same two calls.

use rand::{Rng, RngExt};
use rand_distr::{Distribution, Gamma};
use stochgeo::{Association, HeightLaw, LinkState, LosProbability, Network, Propagation};

use crate::realisation::{Link, Realisation, Uav, check_mean_count, ordered_points};
use crate::{Error, Result};

/// The fading laws of one link state.
#[derive(Clone, Debug)]
struct StateLaw {
    state: LinkState,
    /// ‖h‖² ~ Gamma(N·m, Ω/m).
    serving: Gamma<f64>,
    /// |g|² ~ Gamma(m, Ω/m).
    interference: Gamma<f64>,
}

/// The link model of a network, prepared once per run.
#[derive(Clone, Debug)]
pub struct LinkModel {
    lambda_pi: f64,
    u_max: f64,
    heights: HeightLaw,
    /// P_LoS(θ) of a two-state channel; `None` for a single state.
    los: Option<LosProbability>,
    states: Vec<StateLaw>,
    noise: f64,
    association: Association,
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
        let (los, laws) = match ch.propagation() {
            Propagation::Single => (None, vec![LinkState::new(net.alpha(), 0.0, f.m)?]),
            Propagation::LosNlos {
                probability,
                los,
                nlos,
            } => (Some(probability.clone()), vec![*los, *nlos]),
        };
        let gamma = |shape: f64, scale: f64| {
            Gamma::new(shape, scale).map_err(|_| Error::InvalidParameter {
                name: "Gamma fading law (shape N·m, scale Ω/m)",
                value: shape,
                valid: "shape > 0 and scale > 0",
            })
        };
        let states = laws
            .into_iter()
            .map(|s| {
                Ok(StateLaw {
                    state: s,
                    serving: gamma(n * s.m(), f.omega / s.m())?,
                    interference: gamma(s.m(), f.omega / s.m())?,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            lambda_pi: net.lambda_pi(),
            u_max,
            heights: net.heights().clone(),
            los,
            states,
            noise: ch.normalized_noise(),
            association: ch.association(),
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

    /// Number of link states (1 or 2).
    pub fn state_count(&self) -> usize {
        self.states.len()
    }

    /// Whether the state needs a uniform draw (two states).
    fn random_state(&self) -> bool {
        self.los.is_some()
    }

    /// The state of a link at horizontal distance `r` (m) and height `h` (m) for a uniform `x`
    /// in [0, 1): LoS (0) when x < P_LoS(atan(h/r)), NLoS (1) otherwise; 0 for one state.
    pub fn state_of(&self, x: f64, r: f64, h: f64) -> usize {
        match &self.los {
            None => 0,
            Some(p) => usize::from(x >= p.at(r, h)),
        }
    }

    /// Path gain of state `state` at squared 3D distance `d2` (m²), in m^{−α}.
    pub fn path_gain(&self, state: usize, d2: f64) -> f64 {
        self.states[state].state.path_gain(d2)
    }

    /// The serving power gain ‖h‖² and interference gain |g|² of a link in `state`, drawn
    /// from `rng` in that order (dimensionless).
    pub fn draw_gains<R: Rng + ?Sized>(&self, rng: &mut R, state: usize) -> (f64, f64) {
        let st = &self.states[state];
        let serving = st.serving.sample(rng);
        (serving, st.interference.sample(rng))
    }

    /// A link at squared horizontal distance `r2` (m²) and height `h` (m): the state's uniform
    /// (two states only), then [`Self::draw_gains`], from `rng`.
    pub fn draw_link<R: Rng + ?Sized>(&self, rng: &mut R, r2: f64, h: f64) -> Link {
        let x = if self.random_state() {
            rng.random::<f64>()
        } else {
            0.0
        };
        let state = self.state_of(x, r2.sqrt(), h);
        let (serving, interference_gain) = self.draw_gains(rng, state);
        Link {
            state,
            path_gain: self.path_gain(state, r2 + h * h),
            amplitude: serving.sqrt(),
            interference_gain,
        }
    }

    /// Fills `drop` with one realisation of the network around the user at the origin
    /// (nearest horizontally first): the ordered PPP on the disk, per UAV its height, azimuth
    /// and [`Self::draw_link`].
    pub fn drop<R: Rng + ?Sized>(&self, rng: &mut R, drop: &mut Realisation) {
        drop.clear();
        let uavs = &mut drop.uavs;
        ordered_points(rng, self.u_max, usize::MAX, |rng, u| {
            let h = self.heights.sample(rng);
            let phi = std::f64::consts::TAU * rng.random::<f64>();
            let link = self.draw_link(rng, u / self.lambda_pi, h);
            uavs.push(Uav { u, h, phi, link });
        });
    }
}
