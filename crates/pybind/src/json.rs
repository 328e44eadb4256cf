//! Conversion between Python objects and `serde_json::Value`, so that every
//! Rust serde struct (`CarParams`, `TrackInfo`, reports) crosses the boundary
//! as a plain dict, with serde's own error messages naming unknown or
//! mistyped fields.

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::{Map, Number, Value};

use crate::errors::{ConfigError, OrPyErr};

/// Deepest nesting accepted from Python (guards against cyclic structures).
const MAX_DEPTH: usize = 32;

/// A Python object (dict, list, str, int, float, bool, None) as JSON.
pub fn to_value(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Value> {
    convert(obj, what, 0)
}

fn convert(obj: &Bound<'_, PyAny>, what: &str, depth: usize) -> PyResult<Value> {
    if depth > MAX_DEPTH {
        return Err(crate::errors::ArgumentTypeError::new_err(format!(
            "{what}: nested deeper than {MAX_DEPTH} levels"
        )));
    }
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if obj.is_instance_of::<PyBool>() {
        return Ok(Value::Bool(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        if let Ok(i) = obj.extract::<i64>() {
            return Ok(Value::from(i));
        }
        if let Ok(u) = obj.extract::<u64>() {
            return Ok(Value::from(u));
        }
        return Err(ConfigError::new_err(format!(
            "{what}: integer out of range (a field takes at most [{}, {}])",
            i64::MIN,
            u64::MAX
        )));
    }
    if obj.is_instance_of::<PyString>() {
        return Ok(Value::String(obj.extract()?));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut map = Map::new();
        for (k, v) in d.iter() {
            let key: String = k.extract().map_err(|_| {
                crate::errors::ArgumentTypeError::new_err(format!("{what}: dict keys must be str"))
            })?;
            let inner = format!("{what}.{key}");
            map.insert(key, convert(&v, &inner, depth + 1)?);
        }
        return Ok(Value::Object(map));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut out = Vec::new();
        for (i, v) in obj.try_iter()?.enumerate() {
            out.push(convert(&v?, &format!("{what}[{i}]"), depth + 1)?);
        }
        return Ok(Value::Array(out));
    }
    // Floats, numpy scalars and anything else with __float__.
    if obj.is_instance_of::<PyFloat>() || obj.hasattr("__float__")? {
        let x: f64 = obj
            .extract()
            .or_else(|_| obj.call_method0("__float__")?.extract())?;
        return Number::from_f64(x)
            .map(Value::Number)
            .ok_or_else(|| ConfigError::new_err(format!("{what}: {x} is not a finite number")));
    }
    let ty = obj.get_type().name()?.to_string();
    Err(crate::errors::ArgumentTypeError::new_err(format!(
        "{what}: expected a dict, list, str, number, bool or None, got {ty}"
    )))
}

/// A JSON value as the matching Python object.
pub fn from_value<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => PyInt::new(py, i).into_any(),
            (None, Some(u)) => PyInt::new(py, u).into_any(),
            _ => PyFloat::new(py, n.as_f64().unwrap_or(f64::NAN)).into_any(),
        },
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| from_value(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, from_value(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// Any serde value as a Python dict (or list, number, ...).
pub fn to_py<'py, T: Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    let v = serde_json::to_value(value)
        .map_err(|e| ConfigError::new_err(format!("cannot convert to a dict: {e}")))?;
    from_value(py, &v)
}

/// A serde struct from a Python dict; `what` names it in errors, e.g.
/// `CarParams`. Missing fields take their defaults when the struct has
/// `#[serde(default)]`; unknown fields are an error when it denies them.
pub fn from_py<T: DeserializeOwned>(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<T> {
    let v = to_value(obj, what)?;
    serde_json::from_value(v).map_err(|e| ConfigError::new_err(format!("{what}: {e}")))
}

/// A serde struct from its defaults with the fields of `overrides` (a dict)
/// replaced; `what` names the struct in errors.
pub fn with_overrides<T: Serialize + DeserializeOwned + Default>(
    overrides: Option<&Bound<'_, PyAny>>,
    what: &str,
) -> PyResult<T> {
    let layers = match overrides.filter(|o| !o.is_none()) {
        Some(o) => vec![dict_value(o, what)?],
        None => Vec::new(),
    };
    layered(layers, what)
}

/// A dict argument as a JSON object; anything else is a `TypeError`.
pub fn dict_value(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Map<String, Value>> {
    match to_value(obj, what)? {
        Value::Object(m) => Ok(m),
        _ => {
            let ty = obj.get_type().name()?.to_string();
            Err(crate::errors::ArgumentTypeError::new_err(format!(
                "{what}: expected a dict, got {ty}"
            )))
        }
    }
}

/// A serde struct from its defaults with each layer's fields replaced in
/// turn (see [`bayesteer::overrides::layered`]); a bad field is a
/// `ConfigError`.
pub fn layered<T: Serialize + DeserializeOwned + Default>(
    layers: Vec<Map<String, Value>>,
    what: &str,
) -> PyResult<T> {
    bayesteer::overrides::layered(layers, what).py()
}
