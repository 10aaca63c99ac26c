//! The channel's rules beyond propagation: how the user associates with its CoMP set, how the
//! set's signals combine, and how an interferer's beamformed gain is drawn.

use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// How the typical user chooses its k serving UAVs (the CoMP set of `Scheme::Proposed`, and
/// the one UAV of `Scheme::WithoutComp`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Association {
    /// The paper: the k nearest by horizontal distance.
    #[default]
    NearestHorizontal,
    /// The k largest average received powers: the path gains 10^{−η/10}d^{−α} (with
    /// shadowing, the shadowed path gains: shadowing is large-scale and known to the network),
    /// link state known, small-scale fading averaged. With k = 1 (`without` CoMP) the single
    /// strongest UAV, not the nearest.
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

/// How the CoMP set's signals add at the user.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Combining {
    /// Coherent joint transmission (the paper, `Eq: SIR`): phase-aligned amplitudes add,
    /// S = (Σ √G_i‖h_i‖)².
    #[default]
    Coherent,
    /// Non-coherent joint transmission (no phase synchronisation across UAVs): powers add,
    /// S = Σ G_i‖h_i‖².
    NonCoherent,
}

impl Combining {
    /// True for the default, [`Combining::Coherent`].
    pub fn is_coherent(&self) -> bool {
        *self == Self::Coherent
    }
}

impl fmt::Display for Combining {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Coherent => "coherent",
            Self::NonCoherent => "non-coherent",
        })
    }
}

impl FromStr for Combining {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "coherent" => Ok(Self::Coherent),
            "non-coherent" => Ok(Self::NonCoherent),
            _ => Err(Error::InvalidParameter {
                name: "combining",
                value: f64::NAN,
                valid: "coherent or non-coherent",
            }),
        }
    }
}

/// The law of an interfering UAV's power gain at the user, with N antennas and MRT towards
/// its own user.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InterfererGain {
    /// |g|² ~ Gamma(m, Ω/m), the paper's (and its analysis') law: exact for N = 1 or m = 1, an
    /// approximation otherwise.
    #[default]
    Gamma,
    /// The physics: |h_jᴴw_j|², the projection of the interferer's channel vector h_j
    /// (N i.i.d. Nakagami-m entries with uniform phases) on the unit MRT beam w_j = g_j/‖g_j‖
    /// towards its own user, g_j an independent vector of the same law.
    Projection,
}

impl InterfererGain {
    /// True for the default, [`InterfererGain::Gamma`].
    pub fn is_gamma(&self) -> bool {
        *self == Self::Gamma
    }
}

impl fmt::Display for InterfererGain {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Gamma => "gamma",
            Self::Projection => "projection",
        })
    }
}

impl FromStr for InterfererGain {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "gamma" => Ok(Self::Gamma),
            "projection" => Ok(Self::Projection),
            _ => Err(Error::InvalidParameter {
                name: "interferer gain",
                value: f64::NAN,
                valid: "gamma or projection",
            }),
        }
    }
}
