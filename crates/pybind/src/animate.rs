//! `bayesteer._core.animate`: a drive log to an animated GIF, as
//! `bayesteer animate` makes it, with the GIL released.

use std::path::PathBuf;

use bayesteer::animate::AnimateParams;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::OrPyErr;
use crate::ints;

/// Animates the drive log `log` into the GIF `out` and returns what was
/// written: `out`, `frames`, `width`, `height`, `bytes`, `window_s`
/// (first and last drive time animated) and `truncated` (how the log is
/// cut off, or `None`).
#[pyfunction]
#[pyo3(signature = (log, out, *, from_s=None, to_s=None, fps=10.0, speedup=1.0, width=960, history_s=10.0, jobs=0, force=false))]
#[allow(clippy::too_many_arguments)]
pub fn animate<'py>(
    py: Python<'py>,
    log: PathBuf,
    out: PathBuf,
    from_s: Option<f64>,
    to_s: Option<f64>,
    fps: f64,
    speedup: f64,
    #[pyo3(from_py_with = ints::width)] width: u32,
    history_s: f64,
    #[pyo3(from_py_with = ints::jobs)] jobs: usize,
    force: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let params = AnimateParams {
        from_s,
        to_s,
        fps,
        speedup,
        width_px: width,
        history_s,
        jobs,
        force,
    };
    let s = py
        .detach(|| bayesteer::animate::animate(&log, &out, &params, &mut |_| {}))
        .py()?;
    let d = PyDict::new(py);
    d.set_item("out", s.out.display().to_string())?;
    d.set_item("frames", s.frames)?;
    d.set_item("width", s.width)?;
    d.set_item("height", s.height)?;
    d.set_item("bytes", s.bytes)?;
    d.set_item("window_s", s.window_s)?;
    d.set_item("truncated", s.truncation.map(|t| t.describe()))?;
    Ok(d)
}
