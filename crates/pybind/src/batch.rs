//! `WorldBatch`: the Python face of [`bayesteer::lateral::LateralBatch`],
//! N lateral tasks stepped by persistent worker threads with the GIL
//! released; the engine of `bayesteer.vector_env`.

use bayesteer::lateral::LateralBatch;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;

use crate::arrays::f64_array;
use crate::errors::{OrPyErr, ShapeError, shape_error};
use crate::ints;
use crate::lateral::core_from_args;

/// N lateral-control worlds stepped together.
#[pyclass(name = "WorldBatch", module = "bayesteer._core")]
pub struct WorldBatch {
    inner: LateralBatch,
}

/// Observations, rewards, terminated and truncated flags of one step.
type BatchOut<'py> = (
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
);

#[pymethods]
impl WorldBatch {
    /// `n` worlds on `track` with the arguments of `LateralSim` (episodes
    /// start as `task["start"]` says); `threads` defaults to the number of
    /// cores. The worker threads live as long as the batch.
    #[new]
    #[pyo3(signature = (track, n, *, world=None, car=None, lidar=None, speed=None, task=None,
                        threads=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        track: &Bound<'_, PyAny>,
        #[pyo3(from_py_with = ints::worlds)] n: usize,
        world: Option<&Bound<'_, PyAny>>,
        car: Option<&Bound<'_, PyAny>>,
        lidar: Option<&Bound<'_, PyAny>>,
        speed: Option<&Bound<'_, PyAny>>,
        task: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = ints::threads)] threads: Option<usize>,
    ) -> PyResult<Self> {
        let (t, p, sp, cfg) = core_from_args(track, world, car, lidar, speed, task)?;
        let inner = py
            .detach(|| LateralBatch::new(t, p, sp, cfg, n, threads))
            .py()?;
        Ok(WorldBatch { inner })
    }

    /// Resets every world; world `i` draws its starts from a generator
    /// seeded with `(seed, i)`. Returns the observations, `(n, beams)`.
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        #[pyo3(from_py_with = ints::opt_seed)] seed: Option<u64>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let inner = &mut self.inner;
        let obs = py.detach(|| inner.reset(seed)).py()?;
        to_2d(py, obs, self.inner.len(), self.inner.beams())
    }

    /// Steps every world once with `actions` (`(n,)` or `(n, 1)` steering
    /// in [-1, 1]). Returns `(obs (n, beams) float32, rewards (n,),
    /// terminated (n,), truncated (n,))`; a world whose episode ended
    /// restarts at its next step (reward 0, neither flag).
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
    ) -> PyResult<BatchOut<'py>> {
        let n = self.inner.len();
        let (steer, shape) = f64_array(actions, "actions")?;
        if !(shape == [n] || shape == [n, 1]) {
            return Err(shape_error(
                "actions",
                &format!("({n},) or ({n}, 1)"),
                &shape,
            ));
        }
        let inner = &mut self.inner;
        let out = py.detach(|| inner.step(&steer)).py()?;
        Ok((
            to_2d(py, out.obs, n, self.inner.beams())?,
            out.reward.into_pyarray(py),
            out.terminated.into_pyarray(py),
            out.truncated.into_pyarray(py),
        ))
    }

    /// Number of worlds.
    #[getter]
    fn num_envs(&self) -> usize {
        self.inner.len()
    }
    /// LIDAR beams per world.
    #[getter]
    fn beams(&self) -> usize {
        self.inner.beams()
    }
    /// LIDAR range, m.
    #[getter]
    fn range(&self) -> f64 {
        self.inner.range()
    }
    /// Env step length, s.
    #[getter]
    fn step_time(&self) -> f64 {
        self.inner.step_time()
    }
    /// Worker threads.
    #[getter]
    fn threads(&self) -> usize {
        self.inner.threads()
    }
    /// Arc length of each car, m.
    fn s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner.s().into_pyarray(py)
    }
}

fn to_2d(
    py: Python<'_>,
    v: Vec<f32>,
    n: usize,
    beams: usize,
) -> PyResult<Bound<'_, PyArray2<f32>>> {
    Array2::from_shape_vec((n, beams), v)
        .map(|a| a.into_pyarray(py))
        .map_err(|e| ShapeError::new_err(format!("observation shape: {e}")))
}
