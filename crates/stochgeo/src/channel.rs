//! Air-to-ground channels beyond the paper's single-exponent, interference-limited model:
//! probabilistic LoS/NLoS links (Al-Hourani, Kandeepan & Lardner, "Optimal LAP altitude for
//! maximum coverage", IEEE Wireless Commun. Lett. 3(6):569–572, 2014; frequency-dependent
//! excess losses and shadowing of Al-Hourani, Kandeepan & Jamalipour, IEEE GLOBECOM 2014), the
//! 3GPP TR 36.777 aerial models (UMa-AV, UMi-AV, RMa-AV), log-normal shadowing, a handset
//! above ground, thermal noise (SINR), N transmit antennas with MRT (and the interferers' true
//! projection gains), coherent or non-coherent CoMP, and the association rule of the set.
//!
//! [`Channel::paper`] (the [`Default`]) is exactly the model of the paper: every link has the
//! network's α and Nakagami m, no noise (SIR), one antenna, the k nearest UAVs by horizontal
//! distance, the user at height 0. Every channel is simulated by the engine's link model and
//! analysed, as far as the analysis knows its options (`exact_form.rs`: the equivalent network it
//! integrates), by the one exact pipeline (`exact`, its link model in `exact/model.rs`); see
//! `docs/model.md`, section "Channels".
//!
//! Received power of a link in state ξ ∈ {LoS, NLoS} at 3D distance d (m), d² = r² +
//! (h − h_u)² for a UAV at height h, horizontal distance r and a handset at height h_u:
//! P_t · G₁ · 10^{−η_ξ/10} · d^{−α_ξ} · 10^{−X/10} · g, with G₁ = (c/4πf)² the free-space gain at
//! 1 m, X the shadowing (dB) and g the small-scale power gain. Inside the library powers are
//! normalised by P_t·G₁, so the *path gain* of a link is 10^{−η_ξ/10}·d^{−α_ξ} (m^{−α_ξ}; for a
//! 3GPP scenario 10^{−PL_ξ/10} with PL_ξ relative to free space at 1 m) and the noise is
//! σ²/(P_t·G₁). The Nakagami spread Ω multiplies the small-scale gains of signal and
//! interference alike: it is dimensionless, and with noise Ω ≠ 1 acts as 10 log₁₀Ω dB of
//! transmit power.

mod environment;
mod noise;
mod options;
mod radius;
pub(crate) mod shadowing;
pub(crate) mod tgpp;

use crate::error::check;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

pub use environment::{EXCESS_LOSS_FREQUENCIES_HZ, Environment, LosProbability};
pub use noise::Noise;
pub use options::{Association, Combining, InterfererGain};
pub use shadowing::{ElevationSigma, MAX_SHADOWING_DB, Shadowing};
pub use tgpp::{AerialScenario, Branch};

/// Speed of light in vacuum (m/s).
pub const SPEED_OF_LIGHT: f64 = 299_792_458.0;

/// Thermal noise power spectral density at 290 K (dBm/Hz), the −174 dBm/Hz of link budgets.
pub const THERMAL_NOISE_DBM_PER_HZ: f64 = -174.0;

/// The largest number of transmit antennas per UAV accepted.
pub const MAX_ANTENNAS: usize = 64;

/// The largest handset height h_u accepted (m): a user on a 30-storey roof; the 3GPP aerial
/// scenarios bound it further by their terrestrial node's height.
pub const MAX_HANDSET_HEIGHT_M: f64 = 100.0;

/// The propagation parameters of one link state: path-loss exponent α, excess loss η (dB, on
/// top of the free-space reference at 1 m), Nakagami shape m. Construct with [`LinkState::new`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "LinkStateRaw")]
pub struct LinkState {
    alpha: f64,
    excess_loss_db: f64,
    m: f64,
}

#[derive(Deserialize)]
struct LinkStateRaw {
    alpha: f64,
    excess_loss_db: f64,
    m: f64,
}

impl TryFrom<LinkStateRaw> for LinkState {
    type Error = Error;
    fn try_from(r: LinkStateRaw) -> Result<Self> {
        Self::new(r.alpha, r.excess_loss_db, r.m)
    }
}

impl LinkState {
    /// A link state with exponent α > 0, excess loss η in [−50, 200] dB and Nakagami m in
    /// [0.5, 50]. η is the loss at 1 m relative to free space; it is negative where a fit's
    /// intercept lies below free space (3GPP UMa-AV at a fixed height: η_LoS = −4.45 dB with
    /// α = 2.2, η_NLoS ≈ −17.5 dB with α ≈ 3.3–3.6).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the parameter.
    pub fn new(alpha: f64, excess_loss_db: f64, m: f64) -> Result<Self> {
        check(
            "link-state path-loss exponent α",
            alpha,
            alpha > 0.0,
            "> 0 and finite",
        )?;
        check(
            "link-state excess loss η (dB)",
            excess_loss_db,
            (-50.0..=200.0).contains(&excess_loss_db),
            "in [-50, 200] dB",
        )?;
        check(
            "link-state Nakagami m",
            m,
            (0.5..=50.0).contains(&m),
            "in [0.5, 50]",
        )?;
        Ok(Self {
            alpha,
            excess_loss_db,
            m,
        })
    }
    /// Path-loss exponent α (dimensionless).
    pub fn alpha(&self) -> f64 {
        self.alpha
    }
    /// Excess loss η (dB).
    pub fn excess_loss_db(&self) -> f64 {
        self.excess_loss_db
    }
    /// The linear excess gain 10^{−η/10} (dimensionless; > 1 where η < 0).
    pub fn excess_gain(&self) -> f64 {
        10f64.powf(-self.excess_loss_db / 10.0)
    }
    /// Nakagami shape m.
    pub fn m(&self) -> f64 {
        self.m
    }
    /// Path gain 10^{−η/10}·d^{−α} from the squared 3D distance d² (m²), in m^{−α}.
    pub fn path_gain(&self, d2: f64) -> f64 {
        self.excess_gain() * d2.powf(-self.alpha / 2.0)
    }
}

/// How links propagate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Propagation {
    /// The paper: every link has the network's α and Nakagami m, no excess loss.
    Single,
    /// Each link is LoS with probability P_LoS, NLoS otherwise, independently of every other
    /// link and of the fading (the standard independence assumption); each state a power law.
    LosNlos {
        /// P_LoS.
        probability: LosProbability,
        /// The LoS state.
        los: LinkState,
        /// The NLoS state.
        nlos: LinkState,
    },
    /// A 3GPP TR 36.777 aerial scenario: P_LoS (Table B-1) and the path loss of each state
    /// (Table B-2) depend on the UAV height as well as the distances
    /// ([`AerialScenario`]); states independent as for [`Propagation::LosNlos`]. The small-scale
    /// fading is Nakagami with the given m per state (our choice: the report specifies its own
    /// fast-fading model, which the paper's analysis cannot use).
    Aerial {
        /// The scenario.
        scenario: AerialScenario,
        /// Nakagami m of LoS links.
        m_los: f64,
        /// Nakagami m of NLoS links.
        m_nlos: f64,
    },
}

/// The air-to-ground channel of a [`crate::Network`]. [`Channel::paper`] is the default.
///
/// ```
/// use uavcomp_stochgeo::{
///     AerialScenario, Association, Channel, Combining, Environment, InterfererGain, Noise,
///     Shadowing,
/// };
/// let ch = Channel::environment(Environment::Urban)
///     .with_noise(Noise::new(30.0, 2e9, 10e6, 7.0).unwrap())
///     .with_antennas(4)
///     .with_association(Association::StrongestAverage);
/// assert!(!ch.is_paper());
/// assert!(Channel::paper().is_paper());
/// // 3GPP UMa-AV with its own shadowing, a 1.5 m handset, non-coherent CoMP, true MRT gains.
/// let aerial = Channel::aerial(AerialScenario::UmaAv)
///     .with_shadowing(Shadowing::Aerial)
///     .with_handset_height(1.5)
///     .with_combining(Combining::NonCoherent)
///     .with_interferer_gain(InterfererGain::Projection);
/// assert!(aerial.validate().is_ok());
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Channel {
    propagation: Propagation,
    noise: Option<Noise>,
    antennas: usize,
    association: Association,
    /// Omitted from the serialised form when none, so existing JSON is unchanged (and so for
    /// the keys below).
    #[serde(default, skip_serializing_if = "Shadowing::is_none")]
    shadowing: Shadowing,
    #[serde(default, skip_serializing_if = "Combining::is_coherent")]
    combining: Combining,
    #[serde(default, skip_serializing_if = "InterfererGain::is_gamma")]
    interferer_gain: InterfererGain,
    /// The handset height h_u (m).
    #[serde(default, skip_serializing_if = "is_zero")]
    handset_height: f64,
}

/// Serde's test for the default handset height.
#[allow(clippy::trivially_copy_pass_by_ref)] // serde's `skip_serializing_if` passes a reference
fn is_zero(h: &f64) -> bool {
    *h == 0.0
}

impl Default for Channel {
    fn default() -> Self {
        Self::paper()
    }
}

impl Channel {
    /// The paper's channel: single state (the network's α, m), SIR, one antenna, nearest, no
    /// shadowing, coherent CoMP, Gamma interferer gains, the user at height 0.
    pub fn paper() -> Self {
        Self {
            propagation: Propagation::Single,
            noise: None,
            antennas: 1,
            association: Association::NearestHorizontal,
            shadowing: Shadowing::None,
            combining: Combining::Coherent,
            interferer_gain: InterfererGain::Gamma,
            handset_height: 0.0,
        }
    }

    /// An Al-Hourani environment: P_LoS the sigmoid of Table I, both states free-space
    /// exponent α = 2 (their model: FSPL + η_ξ), excess losses η_LoS, η_NLoS of Table I (their
    /// 2 GHz ray tracing, used at any carrier), Nakagami m = 2 in LoS (the paper's LoS value)
    /// and m = 1 (Rayleigh) in NLoS; SIR, one antenna, nearest association until changed.
    pub fn environment(env: Environment) -> Self {
        let (_, _, el, en) = env.parameters();
        Self::los_nlos(
            LosProbability::environment(env),
            LinkState {
                alpha: 2.0,
                excess_loss_db: el,
                m: 2.0,
            },
            LinkState {
                alpha: 2.0,
                excess_loss_db: en,
                m: 1.0,
            },
        )
    }

    /// [`Self::environment`] with the excess losses at the carrier `frequency_hz` (Al-Hourani,
    /// Kandeepan & Jamalipour, GLOBECOM 2014: 700 MHz, 2 GHz, 5.8 GHz, linear in between;
    /// [`Environment::excess_losses_at`]). At 2 GHz exactly [`Self::environment`].
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a frequency outside [7e8, 5.8e9] Hz.
    pub fn environment_at(env: Environment, frequency_hz: f64) -> Result<Self> {
        let (el, en) = env.excess_losses_at(frequency_hz)?;
        let mut ch = Self::environment(env);
        if let Propagation::LosNlos { los, nlos, .. } = &mut ch.propagation {
            los.excess_loss_db = el;
            nlos.excess_loss_db = en;
        }
        Ok(ch)
    }

    /// A LoS/NLoS channel with any P_LoS and states.
    pub fn los_nlos(probability: LosProbability, los: LinkState, nlos: LinkState) -> Self {
        Self {
            propagation: Propagation::LosNlos {
                probability,
                los,
                nlos,
            },
            ..Self::paper()
        }
    }

    /// A 3GPP TR 36.777 aerial scenario ([`Propagation::Aerial`]) with Nakagami m = 2 in LoS
    /// and m = 1 in NLoS (as the Al-Hourani presets), no shadowing until
    /// [`Shadowing::Aerial`] is set, the handset at height 0 until set.
    pub fn aerial(scenario: AerialScenario) -> Self {
        Self {
            propagation: Propagation::Aerial {
                scenario,
                m_los: 2.0,
                m_nlos: 1.0,
            },
            ..Self::paper()
        }
    }

    /// Replaces the LoS and NLoS states (no effect on a single-state or aerial channel).
    pub fn with_states(mut self, los_state: LinkState, nlos_state: LinkState) -> Self {
        if let Propagation::LosNlos { los, nlos, .. } = &mut self.propagation {
            *los = los_state;
            *nlos = nlos_state;
        }
        self
    }

    /// Replaces the Nakagami m of the LoS and NLoS states of a LoS/NLoS or aerial channel (no
    /// effect on a single state, whose m is the network's); validated by [`Self::validate`].
    pub fn with_fading_m(mut self, m_los: f64, m_nlos: f64) -> Self {
        match &mut self.propagation {
            Propagation::Single => {}
            Propagation::LosNlos { los, nlos, .. } => {
                los.m = m_los;
                nlos.m = m_nlos;
            }
            Propagation::Aerial {
                m_los: l,
                m_nlos: n,
                ..
            } => {
                *l = m_los;
                *n = m_nlos;
            }
        }
        self
    }

    /// The channel with its propagation replaced, every other option kept (the exact
    /// route's equivalent form of a 3GPP channel, `exact_form.rs`).
    pub(crate) fn with_propagation(mut self, p: Propagation) -> Self {
        self.propagation = p;
        self
    }

    /// Adds thermal noise (SINR instead of SIR).
    pub fn with_noise(mut self, noise: Noise) -> Self {
        self.noise = Some(noise);
        self
    }

    /// N transmit antennas per UAV with MRT (validated by [`Channel::validate`]).
    pub fn with_antennas(mut self, n: usize) -> Self {
        self.antennas = n;
        self
    }

    /// The association rule.
    pub fn with_association(mut self, a: Association) -> Self {
        self.association = a;
        self
    }

    /// Log-normal shadowing per link and state ([`Shadowing`]).
    pub fn with_shadowing(mut self, s: Shadowing) -> Self {
        self.shadowing = s;
        self
    }

    /// How the CoMP set's signals combine ([`Combining`]).
    pub fn with_combining(mut self, c: Combining) -> Self {
        self.combining = c;
        self
    }

    /// The law of the interferers' beamformed gains ([`InterfererGain`]).
    pub fn with_interferer_gain(mut self, g: InterfererGain) -> Self {
        self.interferer_gain = g;
        self
    }

    /// The handset height h_u (m, in [0, 100], at most the lowest UAV height; for a 3GPP
    /// scenario at most its terrestrial node's height): θ = atan((h − h_u)/r),
    /// d² = r² + (h − h_u)².
    pub fn with_handset_height(mut self, h_u: f64) -> Self {
        self.handset_height = h_u;
        self
    }

    /// True for exactly the paper's channel (the existing code paths).
    pub fn is_paper(&self) -> bool {
        *self == Self::paper()
    }

    /// The propagation model.
    pub fn propagation(&self) -> &Propagation {
        &self.propagation
    }
    /// The noise, if any (SINR).
    pub fn noise(&self) -> Option<Noise> {
        self.noise
    }
    /// The normalised noise power σ²/(P_t G₁) (m^{−α}; 0 for SIR).
    pub fn normalized_noise(&self) -> f64 {
        self.noise.map_or(0.0, |n| n.normalized_power())
    }
    /// Transmit antennas per UAV.
    pub fn antennas(&self) -> usize {
        self.antennas
    }
    /// Association rule.
    pub fn association(&self) -> Association {
        self.association
    }
    /// The shadowing.
    pub fn shadowing(&self) -> Shadowing {
        self.shadowing
    }
    /// How the CoMP set's signals combine.
    pub fn combining(&self) -> Combining {
        self.combining
    }
    /// The law of the interferers' gains.
    pub fn interferer_gain(&self) -> InterfererGain {
        self.interferer_gain
    }
    /// The handset height h_u (m).
    pub fn handset_height(&self) -> f64 {
        self.handset_height
    }

    /// Validates the channel on its own (the link model is a leaf: it knows nothing of the
    /// region or the heights; the network's builder adds the checks that need them:
    /// [`Self::check_geometry`], and α > 2 for every state on the infinite plane).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`]: antennas outside 1..=64, a bad LoS law, a bad link state
    /// or Nakagami m, a bad shadowing σ or 3GPP shadowing without a 3GPP scenario, a handset
    /// height outside [0, 100] m (or above a 3GPP scenario's terrestrial node).
    pub fn validate(&self) -> Result<()> {
        if !(1..=MAX_ANTENNAS).contains(&self.antennas) {
            return Err(Error::InvalidParameter {
                name: "transmit antennas N",
                value: self.antennas as f64,
                valid: "in 1..=64",
            });
        }
        match &self.propagation {
            Propagation::Single => {}
            Propagation::LosNlos {
                probability,
                los,
                nlos,
            } => {
                probability.validate()?;
                for s in [los, nlos] {
                    LinkState::new(s.alpha, s.excess_loss_db, s.m)?;
                }
            }
            Propagation::Aerial { m_los, m_nlos, .. } => {
                for m in [m_los, m_nlos] {
                    check(
                        "link-state Nakagami m",
                        *m,
                        (0.5..=50.0).contains(m),
                        "in [0.5, 50]",
                    )?;
                }
            }
        }
        self.shadowing.validate()?;
        if self.shadowing == Shadowing::Aerial
            && !matches!(self.propagation, Propagation::Aerial { .. })
        {
            return Err(Error::InvalidParameter {
                name: "shadowing 'aerial' (the 3GPP σ_SF): channel's 3GPP scenario",
                value: f64::NAN,
                valid: "a 3GPP aerial channel (uma-av, umi-av, rma-av)",
            });
        }
        let h_u = self.handset_height;
        check(
            "handset height h_u (m)",
            h_u,
            (0.0..=MAX_HANDSET_HEIGHT_M).contains(&h_u),
            "in [0, 100] m",
        )?;
        if let Propagation::Aerial { scenario, .. } = self.propagation {
            check(
                "handset height h_u (m) for a 3GPP aerial scenario",
                h_u,
                h_u <= scenario.base_station_height(),
                "at most the report's terrestrial antenna height: 25 m (UMa-AV), 10 m (UMi-AV), 35 m (RMa-AV)",
            )?;
        }
        Ok(())
    }

    /// The checks that need the network's heights and region (called by the network's
    /// builder): the handset at most as high as the lowest UAV, Hmin ≥ h_u; a 3GPP scenario's
    /// height range for every UAV height and its largest horizontal distance for the disk.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the height or radius and the valid range.
    pub fn check_geometry(&self, hmin: f64, hmax: f64, radius: f64) -> Result<()> {
        check(
            "lowest UAV height Hmin (m) above the handset",
            hmin,
            hmin >= self.handset_height,
            ">= the handset height h_u (UAVs fly above the user)",
        )?;
        if let Propagation::Aerial { scenario, .. } = self.propagation {
            scenario.check_height(hmin)?;
            scenario.check_height(hmax)?;
            check(
                "disk radius R (m) for a 3GPP aerial scenario",
                radius,
                radius <= scenario.max_horizontal_distance(),
                "at most the scenario's largest d_2D: 4000 m (UMa-AV, UMi-AV), 10000 m (RMa-AV); not the infinite plane",
            )?;
        }
        Ok(())
    }

    /// The power-law link states of the channel, in a fixed order (index ξ of
    /// [`Self::state_probability`]): one for a single-state channel, built from the network's
    /// exponent `alpha` and Nakagami `m` with no excess loss; LoS then NLoS for a LoS/NLoS
    /// channel. **Empty** for a 3GPP aerial channel, whose exponent and intercept depend on the
    /// UAV height ([`Self::path_gain`] gives its path gains; the exact analysis reduces a
    /// fixed-height aerial network to power-law states in `exact_form.rs`).
    pub fn states(&self, alpha: f64, m: f64) -> Vec<LinkState> {
        match &self.propagation {
            Propagation::Single => vec![LinkState {
                alpha,
                excess_loss_db: 0.0,
                m,
            }],
            Propagation::LosNlos { los, nlos, .. } => vec![*los, *nlos],
            Propagation::Aerial { .. } => Vec::new(),
        }
    }

    /// The number of link states (1 or 2).
    pub fn state_count(&self) -> usize {
        if self.is_state_mixture() { 2 } else { 1 }
    }

    /// The Nakagami m of state ξ (the network's `m` for the single state).
    pub fn state_m(&self, xi: usize, m: f64) -> f64 {
        match (&self.propagation, xi) {
            (Propagation::Single, _) => m,
            (Propagation::LosNlos { los, .. }, 0) => los.m,
            (Propagation::LosNlos { nlos, .. }, _) => nlos.m,
            (Propagation::Aerial { m_los, .. }, 0) => *m_los,
            (Propagation::Aerial { m_nlos, .. }, _) => *m_nlos,
        }
    }

    /// P(state ξ) (dimensionless) of a link to a UAV at horizontal distance r and height h
    /// (m), ξ indexing the states: 1 for the single state; P_LoS for ξ = 0 and 1 − P_LoS for
    /// ξ = 1 of a LoS/NLoS channel (at the elevation θ = atan((h − h_u)/r)) or of a 3GPP
    /// scenario (at d_2D = r, h_UT = h); 0 for any other index.
    pub fn state_probability(&self, xi: usize, r: f64, h: f64) -> f64 {
        let p_los = match &self.propagation {
            Propagation::Single => return if xi == 0 { 1.0 } else { 0.0 },
            Propagation::LosNlos { probability, .. } => probability.at(r, h - self.handset_height),
            Propagation::Aerial { scenario, .. } => scenario.los_probability(r, h),
        };
        match xi {
            0 => p_los,
            1 => 1.0 - p_los,
            _ => 0.0,
        }
    }

    /// The path gain (m^{−α}, without shadowing) of state ξ for a UAV at squared horizontal
    /// distance r² (m²) and height h (m): 10^{−η_ξ/10}·d^{−α_ξ}, d² = r² + (h − h_u)² (the
    /// single state: exponent `alpha`, the network's, and η = 0); for a 3GPP scenario
    /// 10^{−PL_ξ(d, h)/10} ([`AerialScenario::path_loss_db`], relative to free space at 1 m).
    pub fn path_gain(&self, alpha: f64, xi: usize, r2: f64, h: f64) -> f64 {
        let dh = h - self.handset_height;
        let d2 = r2 + dh * dh;
        match &self.propagation {
            Propagation::Single => d2.powf(-alpha / 2.0),
            Propagation::LosNlos { los, nlos, .. } => {
                (if xi == 0 { los } else { nlos }).path_gain(d2)
            }
            Propagation::Aerial { scenario, .. } => {
                10f64.powf(-scenario.path_loss_db(xi == 0, d2.sqrt(), h) / 10.0)
            }
        }
    }

    /// The shadowing standard deviation σ_ξ (dB) of state ξ for a UAV at horizontal distance
    /// r and height h (m): 0 without shadowing; the constant of the state; Al-Hourani's
    /// σ_ξ(θ), θ = atan((h − h_u)/r) in degrees; the 3GPP σ_SF(h).
    pub fn shadowing_db(&self, xi: usize, r: f64, h: f64) -> f64 {
        match self.shadowing {
            Shadowing::None => 0.0,
            Shadowing::Constant { los_db, nlos_db } => {
                if xi == 0 {
                    los_db
                } else {
                    nlos_db
                }
            }
            Shadowing::Elevation { los, nlos } => {
                let theta = (h - self.handset_height).atan2(r).to_degrees();
                (if xi == 0 { los } else { nlos }).at_deg(theta)
            }
            Shadowing::Aerial => match self.propagation {
                Propagation::Aerial { scenario, .. } => scenario.shadowing_db(xi == 0, h),
                // Refused by `validate`: 3GPP shadowing needs a 3GPP scenario.
                _ => 0.0,
            },
        }
    }

    /// Whether the state probabilities depend on the geometry (r, h): false for the single
    /// state, true for LoS/NLoS and 3GPP channels.
    pub fn is_state_mixture(&self) -> bool {
        !matches!(self.propagation, Propagation::Single)
    }
}

#[cfg(test)]
mod tests;
