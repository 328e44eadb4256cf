//! Checked conversion of every integer argument: a Python int outside the
//! range an argument takes (a negative sample count, a seed beyond 2^64)
//! is a `ConfigError` (a `ValueError`) naming the argument and its range,
//! where pyo3's own conversion raises a bare `OverflowError`; a value that
//! is not an int at all is an `ArgumentTypeError` naming the argument.
//!
//! pyo3 passes no argument name to a `from_py_with` extractor, so
//! the `int_args!` macro writes one extractor per argument (its name and range),
//! used as `#[pyo3(from_py_with = ints::seed)] seed: u64`. Defaults stay
//! in the signature, so the text signature and the stubs are unchanged.

use pyo3::exceptions::PyOverflowError;
use pyo3::prelude::*;

use bayesteer::lateral::run::MAX_TICKS_PER_CALL as MAX_TICKS;

use crate::errors::{ConfigError, type_error};

/// `obj` as a `T` in `[lo, hi]`, or the error naming `name` and the range.
pub fn int_in<T>(obj: &Bound<'_, PyAny>, name: &str, lo: i128, hi: i128) -> PyResult<T>
where
    T: TryFrom<i128>,
{
    let out_of_range = || {
        // A huge int's decimal form can be thousands of digits long (or
        // refused by Python's str limit): the range says enough then.
        let shown = obj
            .str()
            .map(|s| s.to_string())
            .ok()
            .filter(|s| s.len() <= 40)
            .unwrap_or_else(|| "an integer beyond it".into());
        ConfigError::new_err(format!(
            "{name} = {shown}: must be an integer in [{lo}, {hi}]"
        ))
    };
    match obj.extract::<i128>() {
        Ok(v) if (lo..=hi).contains(&v) => T::try_from(v).map_err(|_| out_of_range()),
        Ok(_) => Err(out_of_range()),
        Err(e) if e.is_instance_of::<PyOverflowError>(obj.py()) => Err(out_of_range()),
        Err(_) => Err(type_error(name, "an integer", obj)),
    }
}

/// `None` for Python's `None`, else [`int_in`].
pub fn opt_int_in<T>(obj: &Bound<'_, PyAny>, name: &str, lo: i128, hi: i128) -> PyResult<Option<T>>
where
    T: TryFrom<i128>,
{
    if obj.is_none() {
        return Ok(None);
    }
    int_in(obj, name, lo, hi).map(Some)
}

/// The largest value of an unsigned integer type, as `i128`.
macro_rules! max_of {
    ($t:ty) => {
        i128::try_from(<$t>::MAX).unwrap_or(i128::MAX)
    };
}

/// One `from_py_with` extractor per line: `fn_name: Type = "python name"
/// in lo..=hi;` (an `Option<Type>` extractor with `opt`).
macro_rules! int_args {
    ($($f:ident: $t:ty = $name:literal in $lo:expr, $hi:expr;)*) => {$(
        #[doc = concat!("The `", $name, "` argument, checked (see the module doc).")]
        pub fn $f(obj: &Bound<'_, PyAny>) -> PyResult<$t> {
            int_in(obj, $name, $lo, $hi)
        }
    )*};
    ($(opt $f:ident: $t:ty = $name:literal in $lo:expr, $hi:expr;)*) => {$(
        #[doc = concat!("The optional `", $name, "` argument, checked (see the module doc).")]
        pub fn $f(obj: &Bound<'_, PyAny>) -> PyResult<Option<$t>> {
            opt_int_in(obj, $name, $lo, $hi)
        }
    )*};
}

int_args! {
    seed: u64 = "seed" in 0, max_of!(u64);
    jobs: usize = "jobs" in 0, max_of!(usize);
    repeats: u32 = "repeats" in 0, max_of!(u32);
    width: u32 = "width" in 0, max_of!(u32);
    samples: usize = "n" in 1, crate::model::MAX_SAMPLES as i128;
    worlds: usize = "n" in 0, max_of!(usize);
    ticks: usize = "n" in 0, MAX_TICKS as i128;
    steps: usize = "steps" in 0, MAX_TICKS as i128;
    tick: u64 = "tick" in 0, max_of!(u64);
    first_tick: u64 = "first_tick" in 0, max_of!(u64);
    final_tick: u64 = "final_tick" in 0, max_of!(u64);
}

int_args! {
    opt opt_seed: u64 = "seed" in 0, max_of!(u64);
    opt threads: usize = "threads" in 0, max_of!(usize);
    opt repeat: usize = "n" in 0, max_of!(usize);
}
