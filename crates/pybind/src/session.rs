//! `bayesteer.DriveSession`: the drive advanced from Python a tick (or a
//! batch of ticks) at a time, for step-wise inspection and plotting.

use std::sync::Mutex;

use bayesteer::drive::{DriveSession, TickStatus};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::drive::{job_and_model, ticks_dict};
use crate::drivers::{ErrorSlot, PyDriver};
use crate::errors::OrPyErr;
use crate::ints;
use crate::json;

/// A drive in progress.
#[pyclass(name = "DriveSession", module = "bayesteer._core")]
pub struct PyDriveSession {
    // A Mutex because the session (its MPC solver) is Send but not Sync.
    inner: Mutex<Option<DriveSession>>,
    /// Where a Python safety driver's exception waits for the tick loop.
    error: Option<ErrorSlot>,
}

impl PyDriveSession {
    fn get(&mut self) -> PyResult<&mut DriveSession> {
        self.inner
            .get_mut()
            .map_err(|_| crate::errors::SimulationError::new_err("the drive session failed"))?
            .as_mut()
            .ok_or_else(|| crate::errors::SimulationError::new_err("the drive session is finished"))
    }
}

#[pymethods]
impl PyDriveSession {
    /// The same arguments as `bayesteer.drive`, and `safety_driver`: a
    /// Python callable that takes the wheel when the supervisor hands over
    /// (it gets the observation dict and returns the steer, or an action
    /// whose throttle and brake are ignored: the shared speed controller
    /// keeps the speed). A person or a Python policy can be the safety
    /// driver this way. Its exceptions are raised by `tick`.
    #[new]
    #[pyo3(signature = (model, *, safety_driver=None, **kwargs))]
    fn new(
        model: &Bound<'_, PyAny>,
        safety_driver: Option<&Bound<'_, PyAny>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let (job, net, meta) = job_and_model(model, kwargs)?;
        let (s, error) = match safety_driver {
            None => (DriveSession::new(&job, &net, &meta).py()?, None),
            Some(f) => {
                let d = PyDriver::from_callable(f, "python", None)?;
                let s = DriveSession::with_safety(&job, &net, &meta, d.inner).py()?;
                (s, Some(d.error))
            }
        };
        Ok(PyDriveSession {
            inner: Mutex::new(Some(s)),
            error,
        })
    }

    /// Advances up to `n` ticks (GIL released); returns whether the drive
    /// is still running.
    #[pyo3(signature = (n=1))]
    fn tick(
        &mut self,
        py: Python<'_>,
        #[pyo3(from_py_with = ints::ticks)] n: usize,
    ) -> PyResult<bool> {
        let error = self.error.clone();
        let failed = move || {
            error
                .as_ref()
                .is_some_and(|e| e.lock().map(|e| e.is_some()).unwrap_or(true))
        };
        let s = self.get()?;
        let running = py
            .detach(|| {
                for _ in 0..n {
                    if s.tick()? == TickStatus::Done {
                        return Ok(false);
                    }
                    if failed() {
                        break;
                    }
                }
                Ok::<bool, anyhow::Error>(true)
            })
            .py()?;
        if let Some(e) = self.error.as_ref().and_then(|e| e.lock().ok()?.take()) {
            return Err(e);
        }
        Ok(running)
    }

    /// Ticks so far.
    #[getter]
    fn ticks(&mut self) -> PyResult<u64> {
        Ok(self.get()?.ticks())
    }
    /// `"autonomous"` or `"manual"`.
    #[getter]
    fn mode(&mut self) -> PyResult<String> {
        Ok(self.get()?.mode().to_string())
    }
    /// The car's arc length, m.
    #[getter]
    fn s(&mut self) -> PyResult<f64> {
        Ok(self.get()?.world().s())
    }
    /// The per-tick log so far, as arrays.
    fn tick_log<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t = self.get()?.tick_log().clone();
        ticks_dict(py, t)
    }
    /// Ends the drive (writing the outputs when the job has a folder);
    /// returns `(report, ticks)` like `bayesteer.drive`.
    fn finish<'py>(
        &mut self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyDict>)> {
        let s = self
            .inner
            .get_mut()
            .ok()
            .and_then(Option::take)
            .ok_or_else(|| {
                crate::errors::SimulationError::new_err("the drive session is finished")
            })?;
        let out = py.detach(|| s.finish()).py()?;
        Ok((json::to_py(py, &out.report)?, ticks_dict(py, out.ticks)?))
    }
}
