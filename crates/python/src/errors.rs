//! The Python exceptions of the bindings and the one mapping of every library error onto them.
//!
//! | cause | Python |
//! |---|---|
//! | a value outside its range, a bad name, a bad study file | `ValueError` |
//! | a value of the wrong type (bool, str, complex, masked array, float for an integer) | `TypeError` |
//! | an analysis that cannot evaluate this network or quantity to its accuracy | `UnsupportedError` (a `ValueError`) |
//! | a study file that does not exist | `FileNotFoundError` |
//! | any other failure of the program itself | `RuntimeError` |
//!
//! Messages are the library's (parameter, value, valid range) with the names of its Rust
//! constants left out: a Python user reads the range, not `MAX_THRESHOLD_DB`.

use pyo3::create_exception;
use pyo3::exceptions::{PyFileNotFoundError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use std::fmt::Display;
use uavcomp::{montecarlo, stochgeo};

create_exception!(
    _uavcomp,
    UnsupportedError,
    PyValueError,
    "An analysis cannot evaluate this network or quantity to its stated accuracy (the message says \
why); another analysis may. A subclass of ValueError: the input is valid for the model, not for \
this method."
);

/// `ValueError("invalid {name} = {value}: must be {valid}")`, the library's form.
pub(crate) fn invalid(name: &str, value: impl Display, valid: impl Display) -> PyErr {
    PyValueError::new_err(format!("invalid {name} = {value}: must be {valid}"))
}

/// `TypeError("{name} must be {want}, not {type of got}")`.
pub(crate) fn wrong_type(name: &str, want: &str, got: &Bound<'_, PyAny>) -> PyErr {
    let ty = got
        .get_type()
        .name()
        .map_or_else(|_| "?".to_string(), |n| n.to_string());
    PyTypeError::new_err(format!("{name} must be {want}, not {ty}"))
}

/// The message without parenthesised Rust constant names: "1..=64 (MAX_SCHEMES)" reads
/// "1..=64", "conditional-Gamma rate (CONDITIONAL_WORK_BUDGET) used up" reads
/// "conditional-Gamma rate used up".
pub(crate) fn for_python(message: &str) -> String {
    let mut out = String::with_capacity(message.len());
    let mut rest = message;
    while let Some(open) = rest.find(" (") {
        let after = &rest[open + 2..];
        let close = after.find(')');
        let is_constant = close.is_some_and(|c| {
            let inner = &after[..c];
            inner.contains('_')
                && inner
                    .chars()
                    .all(|ch| ch.is_ascii_uppercase() || ch.is_ascii_digit() || ch == '_')
        });
        match close {
            Some(c) if is_constant => {
                out.push_str(&rest[..open]);
                rest = &after[c + 1..];
            }
            _ => {
                out.push_str(&rest[..open + 2]);
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

/// The Python exception class an error maps to.
#[derive(Clone, Copy)]
enum Kind {
    Value,
    Unsupported,
    Runtime,
    NotFound,
}

impl Kind {
    fn err(self, msg: String) -> PyErr {
        match self {
            Self::Value => PyValueError::new_err(msg),
            Self::Unsupported => UnsupportedError::new_err(msg),
            Self::Runtime => PyRuntimeError::new_err(msg),
            Self::NotFound => PyFileNotFoundError::new_err(msg),
        }
    }

    /// A model error: a bad parameter is `ValueError`; everything else the analysis can say —
    /// unsupported, divergent, a failed moment fit, a used-up budget, a quadrature that did
    /// not converge — means "this analysis cannot answer here": `UnsupportedError`.
    fn of_model(e: &stochgeo::Error) -> Self {
        match e {
            stochgeo::Error::InvalidParameter { .. } => Self::Value,
            _ => Self::Unsupported,
        }
    }

    /// An engine error: bad configuration is `ValueError`; an estimate that cannot be given is
    /// `UnsupportedError` (the quantity is not defined for this network); the rest
    /// `RuntimeError`.
    // Engine errors gain variants as the library grows: the wildcard is deliberate.
    #[allow(clippy::match_wildcard_for_single_variants)]
    fn of_engine(e: &montecarlo::Error) -> Self {
        match e {
            montecarlo::Error::Model(m) => Self::of_model(m),
            montecarlo::Error::InvalidParameter { .. }
            | montecarlo::Error::UnknownScheme(_)
            | montecarlo::Error::SchemeConflict { .. } => Self::Value,
            montecarlo::Error::NoEstimate { .. } => Self::Unsupported,
            _ => Self::Runtime,
        }
    }

    /// A CLI-library error (studies, scenarios): by its innermost error (an error with a
    /// context — the file, the point — keeps its class): the model's and the engine's as
    /// above, an analysis that cannot answer `UnsupportedError` (a bad parameter
    /// `ValueError`), a design the analysis cannot answer `UnsupportedError`, a missing file
    /// `FileNotFoundError`, other I/O `RuntimeError`, bad input `ValueError`.
    fn of_cli(e: &uavcomp_cli::Error) -> Self {
        use uavcomp_cli::Error as E;
        match e.root() {
            E::Model(m) => Self::of_model(m),
            E::Engine(m) => Self::of_engine(m),
            E::Analysis { source, .. } => match source {
                stochgeo::Error::InvalidParameter { .. } => Self::Value,
                _ => Self::Unsupported,
            },
            E::Io { source, .. } | E::Input { source, .. }
                if source.kind() == std::io::ErrorKind::NotFound =>
            {
                Self::NotFound
            }
            E::Io { .. } => Self::Runtime,
            // A design the analysis cannot answer (a corner it refuses, a point where it
            // cannot reach its accuracy, an objective not implemented yet).
            E::Design(
                design::Error::Unsupported { .. }
                | design::Error::NotYet { .. }
                | design::Error::Evaluation { .. },
            ) => Self::Unsupported,
            _ => Self::Value,
        }
    }
}

/// A model error as its Python exception ([`Kind::of_model`]).
#[allow(clippy::needless_pass_by_value)] // shaped for `map_err(model_error)`
pub(crate) fn model_error(e: stochgeo::Error) -> PyErr {
    Kind::of_model(&e).err(for_python(&e.to_string()))
}

/// An engine error as its Python exception ([`Kind::of_engine`]).
#[allow(clippy::needless_pass_by_value)] // shaped for `map_err(engine_error)`
pub(crate) fn engine_error(e: montecarlo::Error) -> PyErr {
    Kind::of_engine(&e).err(for_python(&e.to_string()))
}

/// A CLI-library error as its Python exception ([`Kind::of_cli`]); the message keeps the
/// context (file, point).
#[allow(clippy::needless_pass_by_value)] // shaped for `map_err(cli_error)`
pub(crate) fn cli_error(e: uavcomp_cli::Error) -> PyErr {
    Kind::of_cli(&e).err(for_python(&e.to_string()))
}

/// A case-study error of the facade: the model's own, or bad input.
#[allow(clippy::match_wildcard_for_single_variants)]
pub(crate) fn facade_error(e: uavcomp::scenarios::Error) -> PyErr {
    match e {
        uavcomp::scenarios::Error::Model(m) => model_error(m),
        other => PyValueError::new_err(for_python(&other.to_string())),
    }
}

/// An internal failure (a worker thread that stopped, a shape that cannot be built).
pub(crate) fn internal(e: impl Display) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}
