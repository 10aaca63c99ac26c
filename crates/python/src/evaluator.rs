//! `uavcomp.Evaluator`: one analysis prepared for one network, evaluated over array-likes
//! the way numpy ufuncs are (scalar in, scalar out; any shape in, the same shape out).

use crate::args::{py_repr, real_array, shaped, text};
use crate::errors::{UnsupportedError, invalid, model_error};
use crate::interrupt::interruptible;
use pyo3::prelude::*;
use std::sync::Arc;
use uavcomp::stochgeo::{self, MAX_THRESHOLD, MIN_THRESHOLD, Quantity};

/// One analysis prepared for one network, returned by :meth:`Network.evaluator`: every
/// capability check is done when it is built, so a method either answers to the analysis's
/// accuracy or raises.
///
/// Attributes
/// ----------
/// analysis : str
///     The analysis that answers, e.g. ``"exact"`` (also when ``"best"`` was asked for).
#[pyclass(frozen, module = "uavcomp")]
pub(crate) struct Evaluator {
    inner: Arc<stochgeo::Evaluator>,
}

impl Evaluator {
    pub(crate) fn new(inner: Arc<stochgeo::Evaluator>) -> Self {
        Self { inner }
    }
}

/// The analysis's threshold range in dB (its linear [`MIN_THRESHOLD`, `MAX_THRESHOLD`]).
fn analysis_range_db() -> (f64, f64) {
    (10.0 * MIN_THRESHOLD.log10(), 10.0 * MAX_THRESHOLD.log10())
}

#[pymethods]
impl Evaluator {
    /// The analysis that answers, e.g. "exact".
    #[getter]
    fn analysis(&self) -> String {
        self.inner.analysis().name()
    }

    /// Coverage probability P(SIR > γ) (`Eq: CP`; the SINR with a link budget).
    ///
    /// Parameters
    /// ----------
    /// thresholds_db : array_like of float
    ///     SIR thresholds γ in dB: a scalar or an array of any shape, at most 1000 values,
    ///     each within [-50, 60] dB (the analysis's range; the simulation accepts ±200 dB).
    ///
    /// Returns
    /// -------
    /// float or numpy.ndarray
    ///     P(SIR > γ) (dimensionless, in [0, 1]): a float for a scalar input, else a float64
    ///     array of the input's shape.
    ///
    /// Raises
    /// ------
    /// TypeError
    ///     Thresholds that are not real numbers (bool, str, complex, object) or a masked array.
    /// ValueError
    ///     More than 1000 thresholds, or a threshold that is not finite or beyond ±200 dB.
    /// UnsupportedError
    ///     A threshold outside the analysis's range [-50, 60] dB, or the analysis cannot reach
    ///     its accuracy here.
    #[pyo3(text_signature = "(self, thresholds_db)")]
    fn coverage(&self, py: Python<'_>, thresholds_db: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let t = crate::args::thresholds_db(thresholds_db)?;
        let (lo, hi) = analysis_range_db();
        if let Some(&bad) = t.values.iter().find(|&&x| !(lo..=hi).contains(&x)) {
            return Err(UnsupportedError::new_err(format!(
                "invalid threshold (thresholds_db) = {} dB for the analysis: must be in [{}, {}] dB \
                 (the simulation covers ±{} dB)",
                py_repr(py, bad),
                py_repr(py, lo),
                py_repr(py, hi),
                crate::args::MAX_THRESHOLD_DB
            )));
        }
        let lin: Vec<f64> = t.values.iter().map(|db| 10f64.powf(db / 10.0)).collect();
        let ev = Arc::clone(&self.inner);
        let p = if lin.is_empty() {
            Vec::new()
        } else {
            interruptible(py, move |_| ev.coverage(&lin))?.map_err(model_error)?
        };
        shaped(py, p, &t.shape)
    }

    /// Ergodic rate E[ln(1 + SIR)] (`Eq: ADR`).
    ///
    /// Returns
    /// -------
    /// float
    ///     The rate in nats per channel use (divide by ln 2 for bits).
    ///
    /// Raises
    /// ------
    /// UnsupportedError
    ///     The rate is not defined here (drops without interferer have an infinite SIR) or the
    ///     analysis cannot reach its accuracy.
    #[pyo3(text_signature = "(self)")]
    fn ergodic_rate(&self, py: Python<'_>) -> PyResult<f64> {
        let ev = Arc::clone(&self.inner);
        interruptible(py, move |_| ev.ergodic_rate())?.map_err(model_error)
    }

    /// Probability density of the signal, the interference or the SIR.
    ///
    /// Parameters
    /// ----------
    /// quantity : {"signal", "interference", "sir"}
    ///     Signal power S and interference I (values x in units of path gain, m^-α, with unit
    ///     transmit power) or the SIR (linear).
    /// x : array_like of float
    ///     Where to evaluate: a scalar or an array of any shape, each value >= 0.
    ///
    /// Returns
    /// -------
    /// float or numpy.ndarray
    ///     The density at x (per unit of x): a float for a scalar input, else a float64 array
    ///     of the input's shape.
    ///
    /// Raises
    /// ------
    /// TypeError
    ///     ``quantity`` not a str, or ``x`` not real numbers.
    /// ValueError
    ///     An unknown quantity, or x negative or NaN.
    /// UnsupportedError
    ///     The analysis has no density (the exact analysis) or cannot reach its accuracy.
    #[pyo3(text_signature = "(self, quantity, x)")]
    fn density(
        &self,
        py: Python<'_>,
        quantity: &Bound<'_, PyAny>,
        x: &Bound<'_, PyAny>,
    ) -> PyResult<Py<PyAny>> {
        let q = match text("quantity", quantity)?.as_str() {
            "signal" => Quantity::Signal,
            "interference" => Quantity::Interference,
            "sir" => Quantity::Sir,
            other => {
                return Err(invalid(
                    "quantity",
                    format!("'{other}'"),
                    "one of signal, interference, sir",
                ));
            }
        };
        let xs = real_array("x", x)?;
        let ev = Arc::clone(&self.inner);
        let values = xs.values;
        let d = if values.is_empty() {
            Vec::new()
        } else {
            interruptible(py, move |_| ev.density(q, &values))?.map_err(model_error)?
        };
        shaped(py, d, &xs.shape)
    }

    fn __repr__(&self) -> String {
        format!(
            "<uavcomp.Evaluator analysis='{}'>",
            self.inner.analysis().name()
        )
    }
}
