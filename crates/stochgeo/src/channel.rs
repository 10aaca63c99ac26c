//! Air-to-ground channels beyond the paper's single-exponent, interference-limited model:
//! probabilistic LoS/NLoS links (Al-Hourani, Kandeepan & Lardner, "Optimal LAP altitude for
//! maximum coverage", IEEE Wireless Commun. Lett. 3(6):569–572, 2014), thermal noise (SINR),
//! N transmit antennas with MRT, and the association rule of the CoMP set.
//!
//! [`Channel::paper`] (the [`Default`]) is exactly the model of the paper: every link has the
//! network's α and Nakagami m, no noise (SIR), one antenna, the k nearest UAVs by horizontal
//! distance. Every channel is analysed by the one exact pipeline (`exact`, its link model in
//! `exact/model.rs`) and simulated by the engine's channel drop; see `docs/model.md`, section "Channels".
//!
//! Received power of a link in state ξ ∈ {LoS, NLoS} at 3D distance d (m):
//! P_t · G₁ · 10^{−η_ξ/10} · d^{−α_ξ} · g, with G₁ = (c/4πf)² the free-space gain at 1 m and g
//! the small-scale power gain. Inside the library powers are normalised by P_t·G₁, so the
//! *path gain* of a link is 10^{−η_ξ/10}·d^{−α_ξ} (m^{−α_ξ}) and the noise is σ²/(P_t·G₁).

use crate::error::check;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// Speed of light in vacuum (m/s).
pub const SPEED_OF_LIGHT: f64 = 299_792_458.0;

/// Thermal noise power spectral density at 290 K (dBm/Hz), the −174 dBm/Hz of link budgets.
pub const THERMAL_NOISE_DBM_PER_HZ: f64 = -174.0;

/// The four ITU-R environments of Al-Hourani, Kandeepan & Lardner, "Optimal LAP altitude for
/// maximum coverage", IEEE Wireless Commun. Lett. 3(6):569–572, 2014, Table I: the S-curve
/// parameters (a, b) of their Eq. (5), fitted to the ITU-R P.1410 building statistics, and the
/// mean excess losses η_LoS, η_NLoS (dB) of their ray tracing at 2 GHz. The same 16 numbers are
/// quoted by Bor-Yaliniz, El-Keyi & Yanikomeroglu (IEEE ICC 2016) and in public code
/// (`zhangxiaochen95/cross_layer_opt_with_grl`, `envs/chan_models.py`); see `docs/model.md`,
/// "Citation check".
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Environment {
    /// Suburban: a = 4.88, b = 0.43, η_LoS = 0.1 dB, η_NLoS = 21 dB.
    Suburban,
    /// Urban: a = 9.61, b = 0.16, η_LoS = 1 dB, η_NLoS = 20 dB.
    Urban,
    /// Dense urban: a = 12.08, b = 0.11, η_LoS = 1.6 dB, η_NLoS = 23 dB.
    DenseUrban,
    /// High-rise urban: a = 27.23, b = 0.08, η_LoS = 2.3 dB, η_NLoS = 34 dB.
    HighRiseUrban,
}

impl Environment {
    /// All four, from the most open to the densest.
    pub const ALL: [Self; 4] = [
        Self::Suburban,
        Self::Urban,
        Self::DenseUrban,
        Self::HighRiseUrban,
    ];

    /// (a, b, η_LoS dB, η_NLoS dB) of Al-Hourani et al. (2014), Table I; a and b are the
    /// S-curve parameters of P_LoS(θ) with θ in degrees.
    pub fn parameters(self) -> (f64, f64, f64, f64) {
        match self {
            Self::Suburban => (4.88, 0.43, 0.1, 21.0),
            Self::Urban => (9.61, 0.16, 1.0, 20.0),
            Self::DenseUrban => (12.08, 0.11, 1.6, 23.0),
            Self::HighRiseUrban => (27.23, 0.08, 2.3, 34.0),
        }
    }

    /// The optimal elevation angle (degrees) that Al-Hourani et al. (2014) report for this
    /// environment (their analysis of the coverage radius, Eq. (12) and Fig. 3): the angle
    /// θ = atan(h/R) of the altitude that maximises the coverage radius for any maximum path
    /// loss. Not confirmed by a stored independent source (`docs/model.md`, "Citation
    /// check"); the test derives the same angles from Table I to 0.001°.
    pub fn reported_optimal_elevation_deg(self) -> f64 {
        match self {
            Self::Suburban => 20.34,
            Self::Urban => 42.44,
            Self::DenseUrban => 54.62,
            Self::HighRiseUrban => 75.52,
        }
    }
}

impl fmt::Display for Environment {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Suburban => "suburban",
            Self::Urban => "urban",
            Self::DenseUrban => "dense-urban",
            Self::HighRiseUrban => "high-rise-urban",
        })
    }
}

impl FromStr for Environment {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|e| e.to_string() == s)
            .ok_or(Error::InvalidParameter {
                name: "environment",
                value: f64::NAN,
                valid: "one of suburban, urban, dense-urban, high-rise-urban",
            })
    }
}

/// The probability that a link is line-of-sight, as a function of its elevation angle θ
/// (degrees, 0 = horizon, 90 = overhead). Validated by [`LosProbability::validate`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum LosProbability {
    /// P_LoS(θ) = 1/(1 + a·exp(−b(θ − a))) (Al-Hourani et al. 2014, Eq. (5)); a > 0, b > 0.
    Sigmoid {
        /// a (dimensionless, of the order of degrees).
        a: f64,
        /// b (per degree).
        b: f64,
    },
    /// A user-supplied table: P_LoS at increasing angles (degrees), linear in between,
    /// constant beyond the first and last knots.
    Table {
        /// Strictly increasing angles in [0, 90] degrees, at least two.
        angles_deg: Vec<f64>,
        /// Probabilities in [0, 1] at those angles.
        probability: Vec<f64>,
    },
}

impl LosProbability {
    /// The Al-Hourani sigmoid of an environment.
    pub fn environment(env: Environment) -> Self {
        let (a, b, _, _) = env.parameters();
        Self::Sigmoid { a, b }
    }

    /// Validates the parameters.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the offending field.
    pub fn validate(&self) -> Result<()> {
        match self {
            Self::Sigmoid { a, b } => {
                check("LoS sigmoid a", *a, *a > 0.0, "> 0 and finite")?;
                check("LoS sigmoid b (per degree)", *b, *b > 0.0, "> 0 and finite")
            }
            Self::Table {
                angles_deg,
                probability,
            } => {
                if angles_deg.len() < 2 || angles_deg.len() != probability.len() {
                    return Err(Error::InvalidParameter {
                        name: "LoS table: number of knots",
                        value: angles_deg.len() as f64,
                        valid: ">= 2, equal lengths of angles and probabilities",
                    });
                }
                for (i, &t) in angles_deg.iter().enumerate() {
                    let ok = (0.0..=90.0).contains(&t) && (i == 0 || t > angles_deg[i - 1]);
                    check(
                        "LoS table angle (degrees)",
                        t,
                        ok,
                        "in [0, 90] and strictly increasing",
                    )?;
                }
                for &p in probability {
                    check(
                        "LoS table probability",
                        p,
                        (0.0..=1.0).contains(&p),
                        "in [0, 1]",
                    )?;
                }
                Ok(())
            }
        }
    }

    /// P_LoS at elevation angle θ (degrees).
    pub fn at_angle_deg(&self, theta: f64) -> f64 {
        match self {
            Self::Sigmoid { a, b } => 1.0 / (1.0 + a * (-b * (theta - a)).exp()),
            Self::Table {
                angles_deg,
                probability,
            } => {
                let n = angles_deg.len();
                if theta <= angles_deg[0] {
                    return probability[0];
                }
                if theta >= angles_deg[n - 1] {
                    return probability[n - 1];
                }
                let i = angles_deg.partition_point(|&t| t <= theta) - 1;
                let s = (theta - angles_deg[i]) / (angles_deg[i + 1] - angles_deg[i]);
                probability[i] * (1.0 - s) + probability[i + 1] * s
            }
        }
    }

    /// P_LoS of a UAV at horizontal distance r (m) and height h (m): θ = atan2(h, r) in degrees.
    pub fn at(&self, r: f64, h: f64) -> f64 {
        self.at_angle_deg(h.atan2(r).to_degrees())
    }
}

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
    /// A link state with exponent α > 0, excess loss η ≥ 0 dB and Nakagami m ≥ 0.5.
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
            (0.0..=200.0).contains(&excess_loss_db),
            "in [0, 200] dB",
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
    /// The linear excess gain 10^{−η/10} (dimensionless, ≤ 1).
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
    /// Each link is LoS with probability P_LoS(θ), NLoS otherwise, independently of every other
    /// link and of the fading (the standard independence assumption).
    LosNlos {
        /// P_LoS(θ).
        probability: LosProbability,
        /// The LoS state.
        los: LinkState,
        /// The NLoS state.
        nlos: LinkState,
    },
}

/// Thermal noise from a link budget: σ² = −174 dBm/Hz + 10 log₁₀ B + NF, against a transmit
/// power P_t and the free-space gain at 1 m, (c/4πf)². Construct with [`Noise::new`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "NoiseRaw")]
#[allow(clippy::struct_field_names)] // `noise_figure_db` is the link-budget term's own name
pub struct Noise {
    tx_power_dbm: f64,
    frequency_hz: f64,
    bandwidth_hz: f64,
    noise_figure_db: f64,
}

#[derive(Deserialize)]
#[allow(clippy::struct_field_names)] // the serialised keys of `Noise`
struct NoiseRaw {
    tx_power_dbm: f64,
    frequency_hz: f64,
    bandwidth_hz: f64,
    noise_figure_db: f64,
}

impl TryFrom<NoiseRaw> for Noise {
    type Error = Error;
    fn try_from(r: NoiseRaw) -> Result<Self> {
        Self::new(
            r.tx_power_dbm,
            r.frequency_hz,
            r.bandwidth_hz,
            r.noise_figure_db,
        )
    }
}

impl Noise {
    /// Transmit power (dBm), carrier frequency (Hz), bandwidth (Hz), noise figure (dB).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`]: P_t in [−50, 80] dBm, f in [1e6, 1e12] Hz, B in
    /// [1, 1e11] Hz, NF in [0, 40] dB.
    pub fn new(
        tx_power_dbm: f64,
        frequency_hz: f64,
        bandwidth_hz: f64,
        noise_figure_db: f64,
    ) -> Result<Self> {
        check(
            "transmit power (dBm)",
            tx_power_dbm,
            (-50.0..=80.0).contains(&tx_power_dbm),
            "in [-50, 80] dBm",
        )?;
        check(
            "carrier frequency (Hz)",
            frequency_hz,
            (1e6..=1e12).contains(&frequency_hz),
            "in [1e6, 1e12] Hz",
        )?;
        check(
            "bandwidth (Hz)",
            bandwidth_hz,
            (1.0..=1e11).contains(&bandwidth_hz),
            "in [1, 1e11] Hz",
        )?;
        check(
            "noise figure (dB)",
            noise_figure_db,
            (0.0..=40.0).contains(&noise_figure_db),
            "in [0, 40] dB",
        )?;
        Ok(Self {
            tx_power_dbm,
            frequency_hz,
            bandwidth_hz,
            noise_figure_db,
        })
    }
    /// Transmit power (dBm).
    pub fn tx_power_dbm(&self) -> f64 {
        self.tx_power_dbm
    }
    /// Carrier frequency (Hz).
    pub fn frequency_hz(&self) -> f64 {
        self.frequency_hz
    }
    /// Bandwidth (Hz).
    pub fn bandwidth_hz(&self) -> f64 {
        self.bandwidth_hz
    }
    /// Noise figure (dB).
    pub fn noise_figure_db(&self) -> f64 {
        self.noise_figure_db
    }
    /// Noise power −174 dBm/Hz + 10 log₁₀ B + NF (dBm).
    pub fn noise_power_dbm(&self) -> f64 {
        THERMAL_NOISE_DBM_PER_HZ + 10.0 * self.bandwidth_hz.log10() + self.noise_figure_db
    }
    /// Free-space path loss at 1 m, 20 log₁₀(4πf/c) (dB); 38.4 dB at 2 GHz.
    pub fn reference_loss_db(&self) -> f64 {
        20.0 * (4.0 * std::f64::consts::PI * self.frequency_hz / SPEED_OF_LIGHT).log10()
    }
    /// The noise normalised by P_t·G₁ (in the units of path gains, m^{−α}):
    /// 10^{(σ²_dBm − P_t,dBm + FSPL₁)/10}.
    pub fn normalized_power(&self) -> f64 {
        10f64.powf((self.noise_power_dbm() - self.tx_power_dbm + self.reference_loss_db()) / 10.0)
    }
}

/// How the typical user chooses its k serving UAVs (the CoMP set of `Scheme::Proposed`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Association {
    /// The paper: the k nearest by horizontal distance.
    #[default]
    NearestHorizontal,
    /// The k largest average received powers 10^{−η/10}d^{−α} (link state known, fading
    /// averaged).
    StrongestAverage,
}

impl fmt::Display for Association {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::NearestHorizontal => "nearest",
            Self::StrongestAverage => "strongest",
        })
    }
}

impl FromStr for Association {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "nearest" => Ok(Self::NearestHorizontal),
            "strongest" => Ok(Self::StrongestAverage),
            _ => Err(Error::InvalidParameter {
                name: "association",
                value: f64::NAN,
                valid: "nearest or strongest",
            }),
        }
    }
}

/// The largest number of transmit antennas per UAV accepted.
pub const MAX_ANTENNAS: usize = 64;

/// The air-to-ground channel of a [`crate::Network`]. [`Channel::paper`] is the default.
///
/// ```
/// use uavcomp_stochgeo::{Association, Channel, Environment, Noise};
/// let ch = Channel::environment(Environment::Urban)
///     .with_noise(Noise::new(30.0, 2e9, 10e6, 7.0).unwrap())
///     .with_antennas(4)
///     .with_association(Association::StrongestAverage);
/// assert!(!ch.is_paper());
/// assert!(Channel::paper().is_paper());
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Channel {
    propagation: Propagation,
    noise: Option<Noise>,
    antennas: usize,
    association: Association,
}

impl Default for Channel {
    fn default() -> Self {
        Self::paper()
    }
}

impl Channel {
    /// The paper's channel: single state (the network's α, m), SIR, one antenna, nearest.
    pub fn paper() -> Self {
        Self {
            propagation: Propagation::Single,
            noise: None,
            antennas: 1,
            association: Association::NearestHorizontal,
        }
    }

    /// An Al-Hourani environment: P_LoS the sigmoid of Table I, both states free-space
    /// exponent α = 2 (their model: FSPL + η_ξ), excess losses η_LoS, η_NLoS of Table I,
    /// Nakagami m = 2 in LoS (the paper's LoS value) and m = 1 (Rayleigh) in NLoS; SIR, one
    /// antenna, nearest association until changed.
    pub fn environment(env: Environment) -> Self {
        let (_, _, el, en) = env.parameters();
        Self {
            propagation: Propagation::LosNlos {
                probability: LosProbability::environment(env),
                los: LinkState {
                    alpha: 2.0,
                    excess_loss_db: el,
                    m: 2.0,
                },
                nlos: LinkState {
                    alpha: 2.0,
                    excess_loss_db: en,
                    m: 1.0,
                },
            },
            ..Self::paper()
        }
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

    /// Replaces the LoS and NLoS states (no effect on a single-state channel).
    pub fn with_states(mut self, los_state: LinkState, nlos_state: LinkState) -> Self {
        if let Propagation::LosNlos { los, nlos, .. } = &mut self.propagation {
            *los = los_state;
            *nlos = nlos_state;
        }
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

    /// Validates the channel on its own (the link model is a leaf: it knows nothing of the
    /// region; the network's builder adds the checks that need one, e.g. α > 2 for every
    /// state on the infinite plane).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`]: antennas outside 1..=64, a bad LoS law, a bad link state.
    pub fn validate(&self) -> Result<()> {
        if !(1..=MAX_ANTENNAS).contains(&self.antennas) {
            return Err(Error::InvalidParameter {
                name: "transmit antennas N",
                value: self.antennas as f64,
                valid: "in 1..=64",
            });
        }
        if let Propagation::LosNlos {
            probability,
            los,
            nlos,
        } = &self.propagation
        {
            probability.validate()?;
            for s in [los, nlos] {
                LinkState::new(s.alpha, s.excess_loss_db, s.m)?;
            }
        }
        Ok(())
    }

    /// The link states of the channel, in a fixed order (index ξ of
    /// [`Self::state_probability`]): one for a single-state channel, built from the network's
    /// exponent `alpha` and Nakagami `m` with no excess loss; LoS then NLoS otherwise.
    pub fn states(&self, alpha: f64, m: f64) -> Vec<LinkState> {
        match &self.propagation {
            Propagation::Single => vec![LinkState {
                alpha,
                excess_loss_db: 0.0,
                m,
            }],
            Propagation::LosNlos { los, nlos, .. } => vec![*los, *nlos],
        }
    }

    /// P(state ξ) (dimensionless) of a link to a UAV at horizontal distance r and height h
    /// (m), ξ indexing [`Self::states`]: 1 for the single state; P_LoS(θ) for ξ = 0 and
    /// 1 − P_LoS(θ) for ξ = 1 of a LoS/NLoS channel; 0 for any other index.
    pub fn state_probability(&self, xi: usize, r: f64, h: f64) -> f64 {
        match (&self.propagation, xi) {
            (Propagation::Single, 0) => 1.0,
            (Propagation::LosNlos { probability, .. }, 0) => probability.at(r, h),
            (Propagation::LosNlos { probability, .. }, 1) => 1.0 - probability.at(r, h),
            _ => 0.0,
        }
    }

    /// Whether the state probabilities depend on the geometry (r, h): false for the single
    /// state, true for LoS/NLoS.
    pub fn is_state_mixture(&self) -> bool {
        matches!(self.propagation, Propagation::LosNlos { .. })
    }

    /// The link states with their probabilities for a UAV at horizontal distance r and height
    /// h (m): `[(P, state)]`, one entry (probability 1) for a single-state channel, whose state
    /// is built from the network's `alpha` and `m` with no excess loss.
    pub fn states_at(&self, r: f64, h: f64, alpha: f64, m: f64) -> [(f64, LinkState); 2] {
        match &self.propagation {
            Propagation::Single => [
                (
                    1.0,
                    LinkState {
                        alpha,
                        excess_loss_db: 0.0,
                        m,
                    },
                ),
                (
                    0.0,
                    LinkState {
                        alpha,
                        excess_loss_db: 0.0,
                        m,
                    },
                ),
            ],
            Propagation::LosNlos {
                probability,
                los,
                nlos,
            } => {
                let p = probability.at(r, h);
                [(p, *los), (1.0 - p, *nlos)]
            }
        }
    }

    /// The mean path loss in dB of Al-Hourani et al. (2014), Eq. (4)–(6), for a UAV at height
    /// h and horizontal distance r (m): FSPL(1 m) + P_LoS·(10α_LoS log₁₀d + η_LoS) +
    /// (1 − P_LoS)(10α_NLoS log₁₀d + η_NLoS) (dB). With α = 2 this is their
    /// 20 log₁₀(4πfd/c) + P_LoS η_LoS + P_NLoS η_NLoS.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] without noise (no carrier frequency) or for a single-state
    /// channel.
    pub fn mean_path_loss_db(&self, h: f64, r: f64) -> Result<f64> {
        let (Some(noise), Propagation::LosNlos { los, nlos, .. }) = (self.noise, &self.propagation)
        else {
            return Err(Error::InvalidParameter {
                name: "channel for the mean path loss",
                value: f64::NAN,
                valid: "a LoS/NLoS channel with a link budget (noise: carrier frequency)",
            });
        };
        let d = h.hypot(r);
        let [(p, _), _] = self.states_at(r, h, 2.0, 1.0);
        let l = |s: &LinkState| 10.0 * s.alpha * d.log10() + s.excess_loss_db;
        Ok(noise.reference_loss_db() + p * l(los) + (1.0 - p) * l(nlos))
    }

    /// The single-UAV coverage radius of Al-Hourani et al. (2014): the largest horizontal
    /// distance R (m) at which the mean path loss ([`Self::mean_path_loss_db`]) of a UAV at
    /// height h (m) is at most `max_path_loss_db`; 0 if even r = 0 exceeds it.
    ///
    /// Method: the path loss is scanned outward on a geometric grid (factor 1.01) to its first
    /// crossing, then bisected to 1e-9 relative (80 halvings). Bounded loops: the scan stops at
    /// 1e7 m.
    ///
    /// # Errors
    /// As [`Self::mean_path_loss_db`]; h ≤ 0.
    pub fn coverage_radius(&self, h: f64, max_path_loss_db: f64) -> Result<f64> {
        check("UAV altitude h (m)", h, h > 0.0, "> 0 and finite")?;
        let over =
            |r: f64| -> Result<bool> { Ok(self.mean_path_loss_db(h, r)? > max_path_loss_db) };
        if over(0.0)? {
            return Ok(0.0);
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        while !over(hi)? {
            lo = hi;
            hi *= 1.01;
            if hi > 1e7 {
                return Err(Error::InvalidParameter {
                    name: "maximum path loss (dB)",
                    value: max_path_loss_db,
                    valid: "reached within 1e7 m",
                });
            }
        }
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if over(mid)? {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        Ok(lo)
    }

    /// The altitude (m) maximising [`Self::coverage_radius`], with that radius (m): golden-
    /// section search on [1, 10 000] m (120 steps, to ~1e-9 relative), after a coarse scan
    /// (the radius is unimodal in h in Al-Hourani's analysis).
    ///
    /// # Errors
    /// As [`Self::coverage_radius`].
    pub fn optimal_altitude(&self, max_path_loss_db: f64) -> Result<(f64, f64)> {
        let f = |h: f64| self.coverage_radius(h, max_path_loss_db);
        let mut best = (1.0, f(1.0)?);
        let mut h = 1.0;
        while h < 10_000.0 {
            h *= 1.05;
            let r = f(h)?;
            if r > best.1 {
                best = (h, r);
            }
        }
        let (mut a, mut b) = (best.0 / 1.05, best.0 * 1.05);
        let g = (5f64.sqrt() - 1.0) / 2.0;
        for _ in 0..120 {
            let (c, d) = (b - g * (b - a), a + g * (b - a));
            if f(c)? > f(d)? {
                b = d;
            } else {
                a = c;
            }
        }
        let h = 0.5 * (a + b);
        Ok((h, f(h)?))
    }
}

#[cfg(test)]
mod tests;
