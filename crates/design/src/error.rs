//! The design crate's error type: every refusal names the parameter, its value and the valid
//! range; every failure during a run names the design point where it happened.

/// Errors of problem construction and optimisation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A setting of the problem (a bound, a target, a threshold, an option) is outside its
    /// domain.
    #[error("invalid {name} = {value}: must be {valid}")]
    Invalid {
        /// What was set, with its unit.
        name: String,
        /// The value as given.
        value: String,
        /// The valid range, in words.
        valid: String,
    },
    /// The network model refuses a value the problem would evaluate (a bound outside the
    /// builder's limits, a parameter the channel does not have).
    #[error("{at}: {source}")]
    Model {
        /// Which variable and bound, or which design point.
        at: String,
        /// The model's refusal.
        source: stochgeo::Error,
    },
    /// The chosen analysis cannot evaluate the objective or a constraint somewhere in the
    /// box (decided before any work, at the box's corners).
    #[error("analysis '{analysis}' cannot evaluate {what} at {at}: {source}")]
    Unsupported {
        /// The analysis's name.
        analysis: String,
        /// The objective or constraint.
        what: String,
        /// The corner of the box.
        at: String,
        /// The route's reason.
        source: stochgeo::Error,
    },
    /// A quantity the project does not compute yet.
    #[error("{what} is not implemented yet: {reason}")]
    NotYet {
        /// The objective or constraint asked for.
        what: String,
        /// What is missing.
        reason: String,
    },
    /// The analysis failed at a design point during the optimisation (it could not reach its
    /// stated accuracy there): the run stops, no optimum is reported.
    #[error("analysis '{analysis}' failed at {at}: {source}")]
    Evaluation {
        /// The analysis's name.
        analysis: String,
        /// The design point (variables with units).
        at: String,
        /// The route's error.
        source: stochgeo::Error,
    },
    /// A computed objective or constraint value is NaN or infinite.
    #[error("{what} is not finite ({value}) at {at}")]
    NonFinite {
        /// Which quantity.
        what: String,
        /// The value obtained.
        value: f64,
        /// The design point.
        at: String,
    },
    /// The optimiser (argmin) failed.
    #[error("optimiser {solver}: {message}")]
    Solver {
        /// The solver's name.
        solver: String,
        /// argmin's message.
        message: String,
    },
}

impl Error {
    /// An [`Error::Invalid`] from displayable parts.
    pub fn invalid(
        name: impl Into<String>,
        value: impl std::fmt::Display,
        valid: impl Into<String>,
    ) -> Self {
        Self::Invalid {
            name: name.into(),
            value: value.to_string(),
            valid: valid.into(),
        }
    }
}

/// Result alias of the design crate.
pub type Result<T> = std::result::Result<T, Error>;
