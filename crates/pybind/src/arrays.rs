//! Reading array arguments (anything numpy can turn into float64) and
//! actions, with errors that name the argument and the expected shape.

use bayesteer::lateral::run::MAX_TICKS_PER_CALL;
use bayesteer_sim::driver::Action;
use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyFloat, PyInt};

use crate::errors::{shape_error, type_error};

/// A float64 copy of `obj` (list, tuple, array of any real dtype) with its
/// shape. Strings, objects and complex numbers are a `TypeError`.
pub fn f64_array(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<(Vec<f64>, Vec<usize>)> {
    let np = obj.py().import("numpy")?;
    let arr = np.call_method1("asarray", (obj,))?;
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "f" | "i" | "u" | "b") {
        return Err(type_error(
            what,
            "an array of real numbers",
            &arr.getattr("dtype")?,
        ));
    }
    let arr = np.call_method1("ascontiguousarray", (arr, "float64"))?;
    let arr = arr.cast::<PyArrayDyn<f64>>().map_err(|_| {
        crate::errors::ArgumentTypeError::new_err(format!("{what}: expected a float64 array"))
    })?;
    let ro = arr.readonly();
    let shape = ro.shape().to_vec();
    let data = ro
        .as_slice()
        .map_err(|e| crate::errors::ArgumentTypeError::new_err(format!("{what}: {e}")))?
        .to_vec();
    Ok((data, shape))
}

/// An action from `step(steer, throttle, brake)` or `step(action)`, where
/// `action` is `[steer, throttle, brake]` (sequence or array) or a dict
/// with those keys. Range checks are the world's.
pub fn action_arg(first: &Bound<'_, PyAny>, throttle: f64, brake: f64) -> PyResult<Action> {
    if first.is_instance_of::<PyFloat>() || first.is_instance_of::<PyInt>() {
        return Ok(Action {
            steer: first.extract()?,
            throttle,
            brake,
        });
    }
    if let Ok(d) = first.cast::<PyDict>() {
        let mut a = Action::default();
        for (k, v) in d.iter() {
            let key: String = k.extract()?;
            let x: f64 = v
                .extract()
                .map_err(|_| type_error(&format!("action[{key:?}]"), "a float", &v))?;
            match key.as_str() {
                "steer" => a.steer = x,
                "throttle" => a.throttle = x,
                "brake" => a.brake = x,
                _ => {
                    return Err(crate::errors::ArgumentTypeError::new_err(format!(
                        "action: unknown key {key:?}; expected steer, throttle, brake"
                    )));
                }
            }
        }
        return Ok(a);
    }
    let (v, shape) = f64_array(first, "action")?;
    if shape != [3] {
        return Err(shape_error(
            "action",
            "(3,) = [steer, throttle, brake]",
            &shape,
        ));
    }
    Ok(Action {
        steer: v[0],
        throttle: v[1],
        brake: v[2],
    })
}

/// The actions of a batched call: an `(n, 3)` array (one row per step), or
/// one `(3,)` action for `repeat` steps. Returns the rows and the step count;
/// step `i` uses row `i % rows.len()`.
pub fn actions_arg(
    obj: &Bound<'_, PyAny>,
    repeat: Option<usize>,
    what: &str,
) -> PyResult<(Vec<Action>, usize)> {
    let (v, shape) = f64_array(obj, what)?;
    let rows: Vec<Action> = v
        .chunks_exact(3)
        .map(|c| Action {
            steer: c[0],
            throttle: c[1],
            brake: c[2],
        })
        .collect();
    let n = match (shape.as_slice(), repeat) {
        ([3], Some(n)) => n,
        ([k, 3], None) if *k > 0 => *k,
        ([k, 3], Some(n)) if *k > 0 && n == *k => n,
        _ => {
            return Err(shape_error(
                what,
                "(n, 3) rows of [steer, throttle, brake] with n >= 1, or (3,) with n given",
                &shape,
            ));
        }
    };
    if n > MAX_TICKS_PER_CALL {
        return Err(crate::errors::ConfigError::new_err(format!(
            "n = {n}: at most {MAX_TICKS_PER_CALL} steps per call"
        )));
    }
    Ok((rows, n))
}
