//! What a design optimises and what it must meet: objectives and constraints, each a function of
//! a [`stochgeo::Network`] through its analysis (never a new analysis).

use crate::{Error, Result};
use stochgeo::{MAX_THRESHOLD, MIN_THRESHOLD, Value};

/// Maximise or minimise.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sense {
    /// Larger is better.
    Maximise,
    /// Smaller is better.
    Minimise,
}

impl Sense {
    /// `maximise` or `minimise`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Maximise => "maximise",
            Self::Minimise => "minimise",
        }
    }
}

/// The objective of a design problem.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Objective {
    /// Maximise the coverage probability P(SINR > θ) at θ (dB) (`Eq: CP`; dimensionless).
    Coverage {
        /// θ (dB), within the analysis's −50…+60 dB.
        threshold_db: f64,
    },
    /// Maximise the ergodic rate E[ln(1 + SINR)] (nats, `Eq: ADR`).
    Rate,
    /// Maximise the area spectral efficiency λ·E[log₂(1 + SINR)] (bit/s/Hz/km²): the rate in
    /// bits times the density per km².
    AreaSpectralEfficiency,
    /// Minimise the density λ (per km²); needs `lambda` among the variables.
    MinimiseLambda,
    /// Minimise the transmit power (dBm); needs `channel.tx_power_dbm` among the variables.
    MinimiseTxPower,
    /// Maximise the single-UAV coverage radius (m) of Al-Hourani, Kandeepan & Lardner (2014):
    /// the largest horizontal distance at which the mean path loss of a UAV at the variable
    /// `height` stays below `max_path_loss_db` (`stochgeo::Channel::coverage_radius`; a
    /// LoS/NLoS channel with a link budget). No interference, no fading: the single-link
    /// optimum the network optimum is compared with.
    CoverageRadius {
        /// The largest tolerated mean path loss (dB).
        max_path_loss_db: f64,
    },
    /// Maximise the reliability of the meta distribution (the fraction of users whose
    /// conditional coverage at θ exceeds x). Refused: the meta distribution's moments are not
    /// implemented yet ([`Error::NotYet`]).
    Reliability {
        /// θ (dB).
        threshold_db: f64,
        /// The conditional coverage x each user must exceed (dimensionless).
        reliability: f64,
    },
}

impl Objective {
    /// Maximise or minimise.
    pub fn sense(&self) -> Sense {
        match self {
            Self::MinimiseLambda | Self::MinimiseTxPower => Sense::Minimise,
            _ => Sense::Maximise,
        }
    }

    /// The name used in files: `coverage`, `rate`, `area_spectral_efficiency`, `lambda`,
    /// `tx_power_dbm`, `coverage_radius`, `reliability`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Coverage { .. } => "coverage",
            Self::Rate => "rate",
            Self::AreaSpectralEfficiency => "area_spectral_efficiency",
            Self::MinimiseLambda => "lambda",
            Self::MinimiseTxPower => "tx_power_dbm",
            Self::CoverageRadius { .. } => "coverage_radius",
            Self::Reliability { .. } => "reliability",
        }
    }

    /// The objective's unit: "" (probability), `nats`, `bit/s/Hz/km²`, `per km²`, `dBm`, `m`.
    pub fn unit(&self) -> &'static str {
        match self {
            Self::Coverage { .. } | Self::Reliability { .. } => "",
            Self::Rate => "nats",
            Self::AreaSpectralEfficiency => "bit/s/Hz/km²",
            Self::MinimiseLambda => "per km²",
            Self::MinimiseTxPower => "dBm",
            Self::CoverageRadius { .. } => "m",
        }
    }

    /// A label for plots and reports, e.g. `coverage at 0 dB`.
    pub fn label(&self) -> String {
        match self {
            Self::Coverage { threshold_db } => format!("coverage at {} dB", Value(*threshold_db)),
            Self::Rate => "ergodic rate".into(),
            Self::AreaSpectralEfficiency => "area spectral efficiency".into(),
            Self::MinimiseLambda => "density λ".into(),
            Self::MinimiseTxPower => "transmit power".into(),
            Self::CoverageRadius { max_path_loss_db } => format!(
                "single-UAV coverage radius at {} dB path loss",
                Value(*max_path_loss_db)
            ),
            Self::Reliability { threshold_db, .. } => {
                format!("reliability at {} dB", Value(*threshold_db))
            }
        }
    }

    /// Checks the objective's own settings.
    ///
    /// # Errors
    /// [`Error::NotYet`] for [`Objective::Reliability`]; [`Error::Invalid`] for a threshold
    /// outside −50…+60 dB or a non-finite path loss.
    pub(crate) fn check(&self) -> Result<()> {
        match *self {
            Self::Coverage { threshold_db } => check_threshold("objective", threshold_db),
            Self::Reliability { .. } => Err(Error::NotYet {
                what: "the objective 'reliability' (meta distribution)".into(),
                reason: "the meta distribution's moments are not implemented; use coverage, rate or area_spectral_efficiency".into(),
            }),
            Self::CoverageRadius { max_path_loss_db } if !max_path_loss_db.is_finite() => {
                Err(Error::invalid(
                    "objective coverage_radius: max_path_loss_db (dB)",
                    Value(max_path_loss_db),
                    "finite",
                ))
            }
            _ => Ok(()),
        }
    }
}

/// A constraint every accepted design must meet.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Constraint {
    /// P(SINR > θ) ≥ `at_least`.
    Coverage {
        /// θ (dB), within −50…+60 dB.
        threshold_db: f64,
        /// The target probability, in (0, 1].
        at_least: f64,
    },
    /// E[ln(1 + SINR)] ≥ `at_least_nats` (nats).
    Rate {
        /// The target rate (nats), > 0 and finite.
        at_least_nats: f64,
    },
}

impl Constraint {
    /// A label: `coverage at 0 dB ≥ 0.9`, `rate ≥ 1.2 nats`.
    pub fn label(&self) -> String {
        match *self {
            Self::Coverage {
                threshold_db,
                at_least,
            } => format!(
                "coverage at {} dB ≥ {}",
                Value(threshold_db),
                Value(at_least)
            ),
            Self::Rate { at_least_nats } => format!("rate ≥ {} nats", Value(at_least_nats)),
        }
    }

    /// The target.
    pub fn target(&self) -> f64 {
        match *self {
            Self::Coverage { at_least, .. } => at_least,
            Self::Rate { at_least_nats } => at_least_nats,
        }
    }

    /// How far `value` falls short of the target, in the target's relative terms for the
    /// rate and in probability for the coverage (both dimensionless); 0 if met.
    pub fn shortfall(&self, value: f64) -> f64 {
        match *self {
            Self::Coverage { at_least, .. } => (at_least - value).max(0.0),
            Self::Rate { at_least_nats } => ((at_least_nats - value) / at_least_nats).max(0.0),
        }
    }

    /// Checks the settings.
    ///
    /// # Errors
    /// [`Error::Invalid`] naming the constraint: thresholds outside −50…+60 dB, a coverage
    /// target outside (0, 1], a rate target ≤ 0 or non-finite.
    pub(crate) fn check(&self, i: usize) -> Result<()> {
        match *self {
            Self::Coverage {
                threshold_db,
                at_least,
            } => {
                check_threshold(&format!("constraint {i}"), threshold_db)?;
                if at_least > 0.0 && at_least <= 1.0 {
                    Ok(())
                } else {
                    Err(Error::invalid(
                        format!("constraint {i}: coverage target at_least"),
                        Value(at_least),
                        "in (0, 1]",
                    ))
                }
            }
            Self::Rate { at_least_nats } => {
                if at_least_nats > 0.0 && at_least_nats.is_finite() {
                    Ok(())
                } else {
                    Err(Error::invalid(
                        format!("constraint {i}: rate target at_least (nats)"),
                        Value(at_least_nats),
                        "> 0 and finite",
                    ))
                }
            }
        }
    }
}

/// The thresholds the analysis accepts: −50…+60 dB (`stochgeo::MIN_THRESHOLD`…`MAX_THRESHOLD`).
fn check_threshold(what: &str, threshold_db: f64) -> Result<()> {
    let lin = db_to_linear(threshold_db);
    if threshold_db.is_finite() && (MIN_THRESHOLD..=MAX_THRESHOLD).contains(&lin) {
        Ok(())
    } else {
        Err(Error::invalid(
            format!("{what}: threshold_db (dB)"),
            Value(threshold_db),
            "within -50 … +60 dB (the analysis's thresholds)",
        ))
    }
}

/// 10^(x/10).
pub(crate) fn db_to_linear(db: f64) -> f64 {
    10f64.powf(db / 10.0)
}
