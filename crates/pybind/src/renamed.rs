//! Python-facing argument names that gained their units (`offset` ->
//! `offset_m`, `speed` -> `speed_mps`): the old keyword still works, with a
//! `DeprecationWarning` naming the new one, so code written before keeps
//! running; so do World's properties under their old names.

use std::ffi::CString;

use pyo3::exceptions::PyDeprecationWarning;
use pyo3::prelude::*;

use crate::errors::ArgumentTypeError;

/// One argument under its new name and (keyword-only, deprecated) its old.
pub struct Renamed<'a, T> {
    /// The function, e.g. `World.reset`.
    pub func: &'a str,
    /// The old keyword and its value, if the caller used it.
    pub old: (&'a str, Option<T>),
    /// The new name and its value (the default if not given).
    pub new: (&'a str, T),
}

impl<T: PartialEq> Renamed<'_, T> {
    /// The value: the new argument's, or the old keyword's with a
    /// `DeprecationWarning`; both given (the new one not at `default`) is
    /// an `ArgumentTypeError`.
    pub fn value(self, py: Python<'_>, default: T) -> PyResult<T> {
        let (old_name, old) = self.old;
        let (new_name, new) = self.new;
        let Some(old) = old else { return Ok(new) };
        if new != default {
            return Err(ArgumentTypeError::new_err(format!(
                "{}: `{old_name}` is the old name of `{new_name}`; give `{new_name}` only",
                self.func
            )));
        }
        warn(py, &format!("{}: `{old_name}`", self.func), new_name)?;
        Ok(old)
    }
}

/// A `DeprecationWarning`: `what` is deprecated, use `new_name`.
pub fn warn(py: Python<'_>, what: &str, new_name: &str) -> PyResult<()> {
    let msg = format!("{what} is deprecated, use `{new_name}` (the unit is in the name)");
    let msg = CString::new(msg).unwrap_or_default();
    PyErr::warn(py, &py.get_type::<PyDeprecationWarning>(), &msg, 1)
}

/// `reset`'s offset (m) and speed (of type `S`: m/s, or optional m/s)
/// from `(old keyword, new argument)` pairs, for `func`.
pub fn reset_offset_speed<S: PartialEq>(
    py: Python<'_>,
    func: &str,
    offset: (Option<f64>, f64),
    speed: (Option<S>, S),
    speed_default: S,
) -> PyResult<(f64, S)> {
    let offset = Renamed {
        func,
        old: ("offset", offset.0),
        new: ("offset_m", offset.1),
    }
    .value(py, 0.0)?;
    let speed = Renamed {
        func,
        old: ("speed", speed.0),
        new: ("speed_mps", speed.1),
    }
    .value(py, speed_default)?;
    Ok((offset, speed))
}
