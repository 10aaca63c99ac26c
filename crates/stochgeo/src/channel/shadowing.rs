//! Log-normal shadowing: per link and state a Gaussian X ~ N(0, σ_ξ²) in dB on top of the
//! state's mean path loss, independent across links and of the fading (no spatial
//! correlation). The path gain of a link becomes G·10^{−X/10}.
//!
//! σ_ξ comes from one of three sources: a constant per state; Al-Hourani, Kandeepan &
//! Jamalipour (IEEE GLOBECOM 2014), σ_ξ(θ) = a·exp(b·θ) in the elevation angle
//! ([`crate::Environment::shadowing_at`]); or the 3GPP TR 36.777 σ_SF(h_UT) of an aerial
//! scenario (Table B-3, [`crate::AerialScenario::shadowing_db`]).

use crate::error::check;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// The largest shadowing σ accepted (dB): beyond every published fit (Al-Hourani's NLoS
/// σ(0°) at 5.8 GHz is 41 dB) and small enough that 10^{X/10} stays finite at 8σ.
pub const MAX_SHADOWING_DB: f64 = 60.0;

/// σ(θ) = a·exp(b·θ) (dB), θ the elevation angle in degrees: an elevation-dependent
/// shadowing standard deviation (Al-Hourani, Kandeepan & Jamalipour, GLOBECOM 2014).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ElevationSigmaRaw")]
pub struct ElevationSigma {
    a_db: f64,
    b_per_deg: f64,
}

#[derive(Deserialize)]
struct ElevationSigmaRaw {
    a_db: f64,
    b_per_deg: f64,
}

impl TryFrom<ElevationSigmaRaw> for ElevationSigma {
    type Error = Error;
    fn try_from(r: ElevationSigmaRaw) -> Result<Self> {
        Self::new(r.a_db, r.b_per_deg)
    }
}

impl ElevationSigma {
    /// σ(θ) = a·exp(b·θ) with a in [0, 60] dB and b in [−1, 0] per degree (σ falls towards
    /// the zenith).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the coefficient.
    pub fn new(a_db: f64, b_per_deg: f64) -> Result<Self> {
        check(
            "shadowing fit a (dB) of σ(θ) = a·exp(b·θ)",
            a_db,
            (0.0..=MAX_SHADOWING_DB).contains(&a_db),
            "in [0, 60] dB",
        )?;
        check(
            "shadowing fit b (per degree) of σ(θ) = a·exp(b·θ)",
            b_per_deg,
            (-1.0..=0.0).contains(&b_per_deg),
            "in [-1, 0] per degree",
        )?;
        Ok(Self { a_db, b_per_deg })
    }
    /// a (dB).
    pub fn a_db(&self) -> f64 {
        self.a_db
    }
    /// b (per degree).
    pub fn b_per_deg(&self) -> f64 {
        self.b_per_deg
    }
    /// σ (dB) at the elevation angle θ (degrees).
    pub fn at_deg(&self, theta: f64) -> f64 {
        self.a_db * (self.b_per_deg * theta).exp()
    }
}

/// The shadowing of a channel's links. [`Shadowing::None`] (the default) is the model without
/// shadowing (a deterministic mean path loss per state, as Al-Hourani's WCL 2014 letter and
/// the paper).
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Shadowing {
    /// No shadowing.
    #[default]
    None,
    /// A constant σ per state (dB; a single-state channel uses `los_db`).
    Constant {
        /// σ of LoS links (or of the single state), dB.
        los_db: f64,
        /// σ of NLoS links, dB.
        nlos_db: f64,
    },
    /// Elevation-dependent σ_ξ(θ) per state (Al-Hourani et al., GLOBECOM 2014).
    Elevation {
        /// σ_LoS(θ).
        los: ElevationSigma,
        /// σ_NLoS(θ).
        nlos: ElevationSigma,
    },
    /// The σ_SF(h_UT) of the channel's 3GPP aerial scenario (TR 36.777, Table B-3).
    Aerial,
}

impl Shadowing {
    /// True for [`Shadowing::None`].
    pub fn is_none(&self) -> bool {
        *self == Self::None
    }

    /// Validates the constants (the fits validate at construction; [`Shadowing::Aerial`]
    /// needs an aerial propagation, checked by the channel).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a constant σ outside [0, 60] dB.
    pub fn validate(&self) -> Result<()> {
        if let Self::Constant { los_db, nlos_db } = self {
            for (name, s) in [
                ("shadowing σ of LoS links (dB)", los_db),
                ("shadowing σ of NLoS links (dB)", nlos_db),
            ] {
                check(
                    name,
                    *s,
                    (0.0..=MAX_SHADOWING_DB).contains(s),
                    "in [0, 60] dB",
                )?;
            }
        }
        Ok(())
    }
}
