//! Reading Python arguments as numpy and scipy users expect: real numbers are `int`, `float` or
//! numpy real scalars (a 0-d real array too), integers are `int` or numpy integers, and nothing
//! is coerced silently — `bool`, `str`, complex numbers, masked arrays and object arrays are a
//! `TypeError`; a value of the right type outside its range (including an integer too large
//! for any range, such as `2**64`) is a `ValueError` naming the parameter.
//!
//! The limits are the program's own constants, shared with the CLI: [`MAX_DROPS`],
//! [`MAX_SEED`], [`MAX_THRESHOLDS`], [`MAX_THRESHOLD_DB`], [`MAX_THREADS`].

use crate::errors::{invalid, wrong_type};
use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyString};

pub(crate) use uavcomp::montecarlo::MAX_THRESHOLD_DB;
pub(crate) use uavcomp_cli::MAX_THREADS;
pub(crate) use uavcomp_cli::scenario::{MAX_DROPS, MAX_SEED, MAX_THRESHOLDS};

const REAL: &str = "a real number (int, float or a numpy real scalar)";
const INTEGER: &str = "an integer (int or a numpy integer)";

fn numpy(py: Python<'_>) -> PyResult<Bound<'_, PyModule>> {
    py.import(intern!(py, "numpy"))
}

/// `bool` or `numpy.bool_`: numbers to Python, never meant as one here.
fn is_bool(obj: &Bound<'_, PyAny>) -> PyResult<bool> {
    if obj.is_instance_of::<PyBool>() {
        return Ok(true);
    }
    let np_bool = numpy(obj.py())?.getattr(intern!(obj.py(), "bool_"))?;
    obj.is_instance(&np_bool)
}

/// A real number: `int`, `float`, a numpy real scalar or a 0-d real array. Non-finite values
/// pass (the caller's range check names them).
///
/// # Errors
/// `TypeError` for anything else (bool, str, complex, None, arrays of more than 0 dimensions);
/// `ValueError` for an `int` too large for a float.
pub(crate) fn real(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<f64> {
    let py = obj.py();
    if is_bool(obj)? {
        return Err(wrong_type(name, REAL, obj));
    }
    if let Ok(f) = obj.cast::<PyFloat>() {
        return Ok(f.value());
    }
    let numbers = py.import(intern!(py, "numbers"))?;
    let is_real = obj.is_instance(&numbers.getattr(intern!(py, "Real"))?)?;
    let np = numpy(py)?;
    let is_0d_real = obj.is_instance(&np.getattr(intern!(py, "ndarray"))?)?
        && obj.getattr(intern!(py, "ndim"))?.extract::<usize>()? == 0
        && real_kind(obj)?;
    if !(is_real || is_0d_real) {
        return Err(wrong_type(name, REAL, obj));
    }
    obj.extract::<f64>().map_err(|_| {
        invalid(
            name,
            obj.str().map_or_else(|_| "?".into(), |s| s.to_string()),
            "a finite real number",
        )
    })
}

/// The dtype kind of an array is signed or unsigned integer or float.
fn real_kind(arr: &Bound<'_, PyAny>) -> PyResult<bool> {
    let kind: String = arr
        .getattr(intern!(arr.py(), "dtype"))?
        .getattr(intern!(arr.py(), "kind"))?
        .extract()?;
    Ok(matches!(kind.as_str(), "i" | "u" | "f"))
}

/// A real number in `[lo, hi]` (`unit` printed after the value and the bounds).
pub(crate) fn real_in(
    name: &str,
    obj: &Bound<'_, PyAny>,
    lo: f64,
    hi: f64,
    unit: &str,
) -> PyResult<f64> {
    let x = real(name, obj)?;
    if x.is_finite() && (lo..=hi).contains(&x) {
        Ok(x)
    } else {
        Err(invalid(
            name,
            format!("{}{unit}", py_repr(obj.py(), x)),
            format!(
                "in [{}, {}]{unit}",
                py_repr(obj.py(), lo),
                py_repr(obj.py(), hi)
            ),
        ))
    }
}

/// An integer (`int` or numpy integer; not bool, not float) in `lo ..= hi`.
///
/// # Errors
/// `TypeError` for another type, `ValueError` outside the range (also for integers beyond
/// 128 bits: never `OverflowError`).
pub(crate) fn integer(name: &str, obj: &Bound<'_, PyAny>, lo: u64, hi: u64) -> PyResult<u64> {
    let py = obj.py();
    let numbers = py.import(intern!(py, "numbers"))?;
    if is_bool(obj)? || !obj.is_instance(&numbers.getattr(intern!(py, "Integral"))?)? {
        return Err(wrong_type(name, INTEGER, obj));
    }
    let as_int = obj.call_method0(intern!(py, "__index__"))?;
    let value = as_int.extract::<i128>().ok();
    match value.and_then(|v| u64::try_from(v).ok()) {
        Some(v) if (lo..=hi).contains(&v) => Ok(v),
        _ => Err(invalid(
            name,
            as_int.str()?,
            format!("an integer in [{lo}, {hi}]"),
        )),
    }
}

/// `str` only (not bytes, not a number).
pub(crate) fn text(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<String> {
    match obj.cast::<PyString>() {
        Ok(s) => Ok(s.to_str()?.to_string()),
        Err(_) => Err(wrong_type(name, "a str", obj)),
    }
}

/// The seed of the per-chunk random streams: an integer in `0 ..= 2⁶³ − 1` (the CLI's range:
/// a study file, whose integers are signed 64-bit, must be able to state it), or a
/// `numpy.random.SeedSequence`, mapped to `int(ss.generate_state(1, numpy.uint64)[0]) & (2⁶³ −
/// 1)`: the first 64-bit word of its state with the top bit cleared — a pure function of the
/// sequence's entropy and spawn key, so spawned children give independent, reproducible seeds.
pub(crate) fn seed(obj: &Bound<'_, PyAny>) -> PyResult<u64> {
    let py = obj.py();
    let np = numpy(py)?;
    let seq = np
        .getattr(intern!(py, "random"))?
        .getattr(intern!(py, "SeedSequence"))?;
    if obj.is_instance(&seq)? {
        let state = obj.call_method1(
            intern!(py, "generate_state"),
            (1, np.getattr(intern!(py, "uint64"))?),
        )?;
        let word: u64 = state.get_item(0)?.extract()?;
        return Ok(word & MAX_SEED);
    }
    if is_bool(obj)? {
        return Err(wrong_type(
            "seed",
            "an integer or a numpy.random.SeedSequence",
            obj,
        ));
    }
    integer("seed", obj, 0, MAX_SEED).map_err(|e| {
        if e.is_instance_of::<pyo3::exceptions::PyTypeError>(py) {
            wrong_type("seed", "an integer or a numpy.random.SeedSequence", obj)
        } else {
            e
        }
    })
}

/// Worker threads, `1 ..= MAX_THREADS`; more than this machine's CPUs is allowed (the result
/// does not depend on it) but warned about with a `RuntimeWarning`: it only slows the run.
pub(crate) fn threads(obj: &Bound<'_, PyAny>) -> PyResult<usize> {
    let n = integer("threads", obj, 1, MAX_THREADS as u64)? as usize;
    let cpus = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    if n > cpus {
        let py = obj.py();
        let warnings = py.import(intern!(py, "warnings"))?;
        let category = py.get_type::<pyo3::exceptions::PyRuntimeWarning>();
        let kwargs = pyo3::types::PyDict::new(py);
        kwargs.set_item("stacklevel", 2)?;
        warnings.call_method(
            intern!(py, "warn"),
            (
                format!(
                    "threads = {n} is more than the {cpus} CPUs of this machine: the result is the \
                     same, the run only slower"
                ),
                category,
            ),
            Some(&kwargs),
        )?;
    }
    Ok(n)
}

/// Real values of any array-like, flattened in C order, with the input's shape (empty for a
/// scalar or a 0-d array).
pub(crate) struct RealArray {
    /// The values, C order.
    pub(crate) values: Vec<f64>,
    /// The input's shape.
    pub(crate) shape: Vec<usize>,
}

/// Any array-like of real numbers: a scalar, a numpy scalar, a 0-d or N-d array, a list or a
/// tuple. `TypeError` for bool, str, complex and object data and for masked arrays (their mask
/// would be ignored: fill or compress them first).
pub(crate) fn real_array(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<RealArray> {
    let py = obj.py();
    let np = numpy(py)?;
    let masked = np
        .getattr(intern!(py, "ma"))?
        .getattr(intern!(py, "MaskedArray"))?;
    if obj.is_instance(&masked)? {
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "{name} must not be a masked array: its mask would be ignored (use .filled(...) or \
             .compressed() first)"
        )));
    }
    const WANT: &str = "real numbers (int or float: a scalar, a sequence or an array)";
    if is_bool(obj)? || obj.is_instance_of::<PyString>() {
        return Err(wrong_type(name, WANT, obj));
    }
    let arr = np.call_method1(intern!(py, "asarray"), (obj,))?;
    if !real_kind(&arr)? {
        let dtype = arr.getattr(intern!(py, "dtype"))?.str()?.to_string();
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "{name} must be {WANT}, not data of dtype {dtype}"
        )));
    }
    // `astype` keeps the shape (0-d stays 0-d); the view iterates in logical C order whatever
    // the memory layout.
    let as_f64 = arr.call_method1(
        intern!(py, "astype"),
        (np.getattr(intern!(py, "float64"))?,),
    )?;
    let typed = as_f64.cast::<PyArrayDyn<f64>>()?;
    let shape = typed.shape().to_vec();
    let values = typed.readonly().as_array().iter().copied().collect();
    Ok(RealArray { values, shape })
}

/// `values` in `shape`: a Python float for a scalar shape, else a float64 array.
pub(crate) fn shaped(py: Python<'_>, values: Vec<f64>, shape: &[usize]) -> PyResult<Py<PyAny>> {
    use numpy::IntoPyArray;
    if shape.is_empty() {
        return Ok(PyFloat::new(py, values[0]).into_any().unbind());
    }
    Ok(values
        .into_pyarray(py)
        .reshape(shape.to_vec())?
        .into_any()
        .unbind())
}

/// Python's `repr` of a float: the shortest text that reads back to the same value, with an
/// exponent where that is shorter (`1e-300`, not 300 zeros).
pub(crate) fn py_repr(py: Python<'_>, x: f64) -> String {
    PyFloat::new(py, x)
        .repr()
        .map_or_else(|_| x.to_string(), |r| r.to_string())
}

/// Thresholds (dB) for the simulation or the analysis: at most [`MAX_THRESHOLDS`] values
/// (the CLI's), each finite and within ±[`MAX_THRESHOLD_DB`] dB (the engine's). The shape is
/// kept for the caller.
pub(crate) fn thresholds_db(obj: &Bound<'_, PyAny>) -> PyResult<RealArray> {
    let a = real_array("thresholds_db", obj)?;
    if a.values.len() > MAX_THRESHOLDS {
        return Err(invalid(
            "number of thresholds (thresholds_db)",
            a.values.len(),
            format!("at most {MAX_THRESHOLDS}, as in the CLI"),
        ));
    }
    if let Some(&t) = a
        .values
        .iter()
        .find(|t| !(t.is_finite() && t.abs() <= MAX_THRESHOLD_DB))
    {
        return Err(invalid(
            "threshold (thresholds_db)",
            format!("{} dB", py_repr(obj.py(), t)),
            format!("finite and within ±{MAX_THRESHOLD_DB} dB"),
        ));
    }
    Ok(a)
}

/// A file's structure given as a dict, or the path of the TOML file.
pub(crate) enum DictOrPath<T> {
    /// The dict, read into `T` through JSON (serde's checks: unknown keys, wrong types).
    Dict(T),
    /// The path (str or os.PathLike).
    Path(std::path::PathBuf),
}

/// Reads `obj` (argument `name`) as a dict of `T`'s structure or as the path of a TOML
/// `what` file (study, problem).
pub(crate) fn dict_or_path<T: serde::de::DeserializeOwned>(
    name: &str,
    what: &str,
    obj: &Bound<'_, PyAny>,
) -> PyResult<DictOrPath<T>> {
    if let Ok(dict) = obj.cast::<pyo3::types::PyDict>() {
        let py = obj.py();
        let json: String = py
            .import(intern!(py, "json"))?
            .call_method1(intern!(py, "dumps"), (dict,))?
            .extract()?;
        return serde_json::from_str(&json)
            .map(DictOrPath::Dict)
            .map_err(|e| pyo3::exceptions::PyValueError::new_err(format!("invalid {name}: {e}")));
    }
    obj.extract().map(DictOrPath::Path).map_err(|_| {
        wrong_type(
            name,
            &format!("a path (str or os.PathLike) to a TOML {what} file or a dict"),
            obj,
        )
    })
}
