//! `bayesteer.Supervisor`: the handover state machine fed per-tick Monte
//! Carlo samples from Python, with its outcomes and summary as dicts.

use bayesteer_supervisor::{Supervisor, SupervisorConfig, TickContext, TickMetrics};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::f64_array;
use crate::errors::{OrPyErr, shape_error};
use crate::ints;
use crate::json;

/// Decides who drives from the spread of the network's MC samples.
#[pyclass(name = "Supervisor", module = "bayesteer._core")]
pub struct PySupervisor {
    inner: Supervisor,
}

#[pymethods]
impl PySupervisor {
    /// `config` and the keyword arguments are `SupervisorConfig` fields:
    /// `trigger` (`"cov:3"`, `"std:0.05"`, `"relstd:0.03:0.02"`, `"never"`,
    /// `"any(std:0.02,cov:50)"`), `on_ticks`, `off_ticks` (default the
    /// paper's 50), `hand_back` (`"clear"` or `"agree:TOL:CURV"`),
    /// `min_manual_ticks`.
    #[new]
    #[pyo3(signature = (config=None, **kwargs))]
    fn new(
        config: Option<&Bound<'_, PyAny>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let mut layers = Vec::new();
        if let Some(c) = config.filter(|c| !c.is_none()) {
            layers.push(json::dict_value(c, "SupervisorConfig")?);
        }
        if let Some(k) = kwargs {
            layers.push(json::dict_value(k.as_any(), "SupervisorConfig")?);
        }
        let cfg: SupervisorConfig = json::layered(layers, "SupervisorConfig")?;
        Ok(PySupervisor {
            inner: Supervisor::new(cfg).py()?,
        })
    }

    /// Feeds tick `tick` (0, 1, 2, ... in order) at arc length `s` (m) with
    /// its MC `samples` (1-D); returns the outcome dict (`metrics`,
    /// `triggered`, `ready`, `mode`, `event`, `odd_total`). The hand-back
    /// rule reads `safety_steer` (the safety driver's last steering),
    /// `curvature_ahead` (1/m) and `safety_busy` (a veto) on manual ticks;
    /// `agree` needs the first two. `risk` is the failure predictor's
    /// probability for the tick, which a `riskp:P` trigger needs.
    #[pyo3(signature = (tick, s, samples, *, safety_steer=None, curvature_ahead=None, safety_busy=false, risk=None))]
    #[allow(clippy::too_many_arguments)]
    fn tick<'py>(
        &mut self,
        py: Python<'py>,
        #[pyo3(from_py_with = ints::tick)] tick: u64,
        s: f64,
        samples: &Bound<'py, PyAny>,
        safety_steer: Option<f64>,
        curvature_ahead: Option<f64>,
        safety_busy: bool,
        risk: Option<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (v, shape) = f64_array(samples, "samples")?;
        if shape.len() != 1 {
            return Err(shape_error("samples", "(n,)", &shape));
        }
        let metrics = TickMetrics::from_samples(&v).py()?;
        let ctx = TickContext {
            safety_steer,
            curvature_ahead,
            safety_busy,
            risk,
        };
        let out = self.inner.tick_with(tick, s, metrics, &ctx).py()?;
        json::to_py(py, &out)
    }

    /// Feeds many ticks at once: `samples` `(ticks, n)`, ticks numbered from
    /// `first_tick`, arc lengths `s` `(ticks,)`. Returns arrays `mode`
    /// (0 autonomous: the network steers, 1 manual: the safety driver), `triggered`, `std`, `cov` per tick.
    fn tick_many<'py>(
        &mut self,
        py: Python<'py>,
        #[pyo3(from_py_with = ints::first_tick)] first_tick: u64,
        s: &Bound<'py, PyAny>,
        samples: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (v, shape) = f64_array(samples, "samples")?;
        let (sv, sshape) = f64_array(s, "s")?;
        let [rows, n] = shape[..] else {
            return Err(shape_error("samples", "(ticks, n)", &shape));
        };
        if sshape != [rows] {
            return Err(shape_error("s", &format!("({rows},)"), &sshape));
        }
        let sup = &mut self.inner;
        let res = py.detach(|| {
            let mut mode = Vec::with_capacity(rows);
            let mut trig = Vec::with_capacity(rows);
            let mut std = Vec::with_capacity(rows);
            let mut cov = Vec::with_capacity(rows);
            for (i, row) in v.chunks_exact(n.max(1)).take(rows).enumerate() {
                let o = sup.tick(first_tick + i as u64, sv[i], row)?;
                mode.push(u8::from(o.mode == bayesteer_supervisor::Mode::Manual));
                trig.push(o.triggered);
                std.push(o.metrics.std);
                cov.push(o.metrics.cov);
            }
            Ok::<_, bayesteer_supervisor::SupervisorError>((mode, trig, std, cov))
        });
        let (mode, trig, std, cov) = res.py()?;
        let d = PyDict::new(py);
        d.set_item("mode", mode.into_pyarray(py))?;
        d.set_item("triggered", trig.into_pyarray(py))?;
        d.set_item("std", std.into_pyarray(py))?;
        d.set_item("cov", cov.into_pyarray(py))?;
        Ok(d)
    }

    /// The uncertainty metrics of one tick's samples (no state change).
    #[staticmethod]
    fn metrics<'py>(py: Python<'py>, samples: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (v, shape) = f64_array(samples, "samples")?;
        if shape.len() != 1 {
            return Err(shape_error("samples", "(n,)", &shape));
        }
        json::to_py(py, &TickMetrics::from_samples(&v).py()?)
    }

    /// Ends the run at `final_tick`, `final_s`; returns the summary dict.
    fn finish<'py>(
        &mut self,
        py: Python<'py>,
        #[pyo3(from_py_with = ints::final_tick)] final_tick: u64,
        final_s: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        let summary = self.inner.finish(final_tick, final_s).py()?;
        json::to_py(py, &summary)
    }

    /// Who drives now: `"autonomous"` (the network) or `"manual"` (the safety driver).
    #[getter]
    fn mode<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json::to_py(py, &self.inner.mode())
    }
    /// The handovers so far, as dicts.
    #[getter]
    fn events<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json::to_py(py, &self.inner.events())
    }
    /// The configuration as a dict.
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json::to_py(py, self.inner.config())
    }
    /// Total odd counts so far.
    #[getter]
    fn odd_total(&self) -> u64 {
        self.inner.odd_total()
    }
}
