//! # bayesteer._core
//!
//! The Python extension module of bayesteer: thin pyo3 wrappers over the
//! `bayesteer` pipelines and the simulator, network and supervisor types.
//! The typed Python package around it lives in `python/bayesteer`.

use pyo3::prelude::*;

/// The extension module `bayesteer._core`.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
