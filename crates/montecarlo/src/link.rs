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
//! [`LinkModel::drop_beyond`] continues a drop beyond the network's disk (for a user that
//! moves away from the disk's centre).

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
    /// (N·m, m, Ω/m): the two shapes and the scale.
    law: (f64, f64, f64),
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
                    law: (n * s.m(), s.m(), f.omega / s.m()),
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

    /// P_LoS at horizontal distance `r` (m) and height `h` (m) (dimensionless; 1 for a
    /// one-state channel, whose single state has index 0 like LoS).
    pub fn los_probability(&self, r: f64, h: f64) -> f64 {
        self.los.as_ref().map_or(1.0, |p| p.at(r, h))
    }

    /// The fading laws of state `state`: (N·m, m, Ω/m) — the serving gain ‖h‖² ~ Gamma(N·m,
    /// Ω/m) and the interference gain |g|² ~ Gamma(m, Ω/m) (shapes and the common scale).
    pub fn gain_law(&self, state: usize) -> (f64, f64, f64) {
        self.states[state].law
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
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::ChaCha8Rng;
    use stochgeo::Network;

    /// The continued drop leaves the drop's own points untouched and adds a PPP on the
    /// annulus: the added count has the Poisson mean and variance u_to − λπR² within 4σ, every
    /// added point lies in the annulus, and the drop stays sorted by u.
    #[test]
    fn drop_beyond_adds_a_poisson_annulus_and_keeps_the_drop() {
        let net = Network::builder().disk(500.0).build().unwrap();
        let m = LinkModel::new(&net).unwrap();
        let u_max = net.mean_count();
        let u_to = 4.0 * u_max;
        let (mut rng, mut again) = (ChaCha8Rng::seed_from_u64(5), ChaCha8Rng::seed_from_u64(5));
        let (mut d, mut plain) = (Realisation::new(), Realisation::new());
        let runs = 2000;
        let (mut s, mut s2) = (0.0, 0.0);
        for _ in 0..runs {
            m.drop(&mut rng, &mut d);
            m.drop(&mut again, &mut plain);
            let n0 = d.uavs().len();
            assert_eq!(d.uavs(), plain.uavs());
            m.drop_beyond(&mut rng, u_to, &mut d).unwrap();
            m.drop_beyond(&mut again, u_to, &mut plain).unwrap();
            let added = &d.uavs()[n0..];
            assert!(added.iter().all(|x| x.u > u_max && x.u <= u_to));
            assert!(d.uavs().windows(2).all(|w| w[0].u <= w[1].u) && d.sorted);
            let c = added.len() as f64;
            s += c;
            s2 += c * c;
        }
        let mean = s / f64::from(runs);
        let var = s2 / f64::from(runs) - mean * mean;
        let lam = u_to - u_max;
        let sigma = (lam / f64::from(runs)).sqrt();
        assert!((mean - lam).abs() < 4.0 * sigma, "{mean} vs {lam}");
        assert!((var / lam - 1.0).abs() < 0.15, "variance {var} vs {lam}");
        assert!(m.drop_beyond(&mut rng, f64::NAN, &mut d).is_err());
        assert!(m.drop_beyond(&mut rng, 2e6, &mut d).is_err());
        let n = d.uavs().len();
        m.drop_beyond(&mut rng, 0.5 * u_max, &mut d).unwrap();
        assert_eq!(d.uavs().len(), n);
    }
}
