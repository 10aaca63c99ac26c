//! The serving crate's errors.

/// Errors of the serving scenario and the case studies.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// From the control crate.
    #[error(transparent)]
    Control(#[from] control::Error),
    /// From the network model.
    #[error(transparent)]
    Model(#[from] stochgeo::Error),
    /// From the Monte Carlo engine (sampling, estimators).
    #[error(transparent)]
    Engine(#[from] montecarlo::Error),
    /// An invalid scenario parameter.
    #[error("invalid {name} = {value}: must be {valid}")]
    InvalidParameter {
        /// Parameter name (with its unit).
        name: &'static str,
        /// Offending value.
        value: f64,
        /// Valid range in words.
        valid: &'static str,
    },
    /// A channel option the serving scenario does not simulate over time.
    #[error("the serving scenario cannot simulate the channel option {option}: {reason}")]
    Unsupported {
        /// The channel option.
        option: &'static str,
        /// Why, and what is supported.
        reason: &'static str,
    },
    /// No ergodic rate: served drops with an infinite SINR (no interferer, no noise) are too
    /// likely for the mean to be finite.
    #[error(
        "no ergodic rate: P(SINR = +inf) = {probability:.3e} > 1e-6 (drops with exactly k UAVs \
         and no noise); enlarge the region or the density, or add noise"
    )]
    NoRate {
        /// P(N ≤ k) of the network (dimensionless).
        probability: f64,
    },
}

/// Result alias.
pub type Result<T> = std::result::Result<T, Error>;

pub(crate) fn invalid(name: &'static str, value: f64, valid: &'static str) -> Error {
    Error::InvalidParameter { name, value, valid }
}
