//! Value semantics shared by the model's Python classes: a hash that agrees with `==`, and the
//! `__reduce__` that pickles through `__setstate__` (validated like the constructor).

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::hash::{Hash, Hasher};

/// A hash of a serialisable value that agrees with `==` on floats: the JSON text with every
/// `-0.0` written as `0.0` (the only two floats that are equal with different text).
pub(crate) fn value_hash<T: serde::Serialize>(v: &T) -> PyResult<isize> {
    fn positive_zero(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Number(n) if n.as_f64() == Some(0.0) => {
                *v = serde_json::json!(0.0);
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(positive_zero),
            serde_json::Value::Object(o) => o.values_mut().for_each(positive_zero),
            _ => {}
        }
    }
    let mut json = serde_json::to_value(v).map_err(crate::errors::internal)?;
    positive_zero(&mut json);
    let mut h = std::collections::hash_map::DefaultHasher::new();
    json.to_string().hash(&mut h);
    Ok(h.finish() as isize)
}

/// `(type(obj), (), state)`: pickle (any protocol) and `copy` call the class without arguments
/// (the defaults) and then `__setstate__(state)`, which validates the state as the constructor
/// does.
pub(crate) fn reduce<'py, T: pyo3::PyClass>(
    obj: &Bound<'py, T>,
    state: Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyTuple>> {
    let py = obj.py();
    PyTuple::new(
        py,
        [
            obj.as_any().get_type().into_any(),
            PyTuple::empty(py).into_any(),
            state.into_any(),
        ],
    )
}
