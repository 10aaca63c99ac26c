//! The stochgeo crate's error type.

/// Errors of the network model and its analysis. Messages name the parameter, the value and the
/// valid range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A parameter is outside its domain.
    #[error("invalid {name} = {value}: must be {valid}")]
    InvalidParameter {
        /// Parameter name with unit, e.g. "density λ (per m²)".
        name: &'static str,
        /// The offending value.
        value: f64,
        /// The valid range, in words.
        valid: &'static str,
    },
    /// A quantity of the model is infinite for these parameters (e.g. E[I] with α ≤ 2 on the
    /// infinite plane, or E[d^-α] of serving UAVs at height 0).
    #[error("{quantity} diverges: {reason}")]
    Divergent {
        /// What diverges.
        quantity: &'static str,
        /// Why, in words.
        reason: String,
    },
    /// A Gamma approximation's moment matching produced a non-positive or non-finite parameter.
    #[error(
        "{variant}: moment matching gives {parameter} = {value}, not a valid Gamma parameter (> 0, finite)"
    )]
    InvalidGammaFit {
        /// Which variant.
        variant: &'static str,
        /// ν, θ, ν′ or θ′.
        parameter: &'static str,
        /// The value obtained.
        value: f64,
    },
    /// An analysis route cannot evaluate this network (or this quantity) to its stated
    /// accuracy; decided once, when the [`crate::Evaluator`] is built.
    #[error("{route} cannot evaluate this network: {reason}")]
    Unsupported {
        /// The route, e.g. "exact" or "gamma-literal-literal".
        route: &'static str,
        /// Why, in words, with the offending parameter and the supported range.
        reason: String,
    },
    /// A numerical integration failed to meet its tolerance.
    #[error("quadrature for {what} did not converge ({})", quadrature_detail(*.value, *.error))]
    Quadrature {
        /// What was being integrated.
        what: &'static str,
        /// The estimate reached.
        value: f64,
        /// The error estimate.
        error: f64,
    },
}

/// "estimate v, error e", leaving out what is not a number (a route without an error estimate
/// passes NaN): messages never print NaN.
fn quadrature_detail(value: f64, error: f64) -> String {
    match (value.is_nan(), error.is_nan()) {
        (false, false) => format!("estimate {value}, error {error}"),
        (false, true) => format!("estimate {value}, no error estimate"),
        (true, false) => format!("no finite estimate, error {error}"),
        (true, true) => "no finite estimate".to_string(),
    }
}

/// Result alias of stochgeo.
pub type Result<T> = std::result::Result<T, Error>;

pub(crate) fn check(name: &'static str, value: f64, ok: bool, valid: &'static str) -> Result<()> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(Error::InvalidParameter { name, value, valid })
    }
}
