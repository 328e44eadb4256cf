//! `WorldBatch`: N lateral tasks stepped in Rust in one call, split over
//! threads with the GIL released; the engine of `bayesteer.vector_env`.
//!
//! Each world owns its start-state RNG (seeded from the reset seed and its
//! index), so the results do not depend on the thread count. A world whose
//! episode ended is reset at its next step (Gymnasium's `NEXT_STEP`
//! autoreset): that step returns its first observation with reward 0 and
//! neither flag set.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use bayesteer_sim::{Result, SimError};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};

use crate::arrays::f64_array;
use crate::errors::{OrPyErr, shape_error};
use crate::lateral::{LateralCore, core_from_args};

/// Largest batch.
pub const MAX_WORLDS: usize = 65_536;

/// Where episodes start.
#[derive(Debug, Clone, Copy)]
struct Start {
    /// Draw s uniformly over the track and the offset within
    /// `offset_fraction` of the half width.
    random: bool,
    /// Fixed start arc length, m (when not random).
    s: f64,
    /// Fixed start offset, m (when not random).
    offset: f64,
    /// Largest random offset as a fraction of the half width.
    offset_fraction: f64,
}

/// One world of the batch and its bookkeeping.
struct Slot {
    core: LateralCore,
    rng: StdRng,
    needs_reset: bool,
}

impl Slot {
    fn reset(&mut self, start: &Start) -> Result<()> {
        let track = self.core.world.track().clone();
        let (s, offset) = if start.random {
            let span = if track.is_closed() {
                track.length()
            } else {
                (track.length() - 50.0).max(0.0)
            };
            let s = if span > 0.0 {
                self.rng.random_range(0.0..span)
            } else {
                0.0
            };
            let half = start.offset_fraction * 0.5 * track.width();
            let off = if half > 0.0 {
                self.rng.random_range(-half..half)
            } else {
                0.0
            };
            (s, off)
        } else {
            (start.s, start.offset)
        };
        let seed = self.rng.random::<u64>();
        self.needs_reset = false;
        self.core.reset(s, offset, 0.0, None, seed)
    }

    /// One env step (or the autoreset); writes the scan into `obs`.
    fn step(&mut self, start: &Start, steer: f64, obs: &mut [f32]) -> Result<(f64, bool, bool)> {
        let out = if self.needs_reset {
            self.reset(start)?;
            (0.0, false, false)
        } else {
            let r = self.core.step(steer)?;
            self.needs_reset = r.terminated || r.truncated;
            (r.reward, r.terminated, r.truncated)
        };
        obs.copy_from_slice(self.core.world.scan());
        Ok(out)
    }
}

/// N lateral-control worlds stepped together.
#[pyclass(name = "WorldBatch", module = "bayesteer._core")]
pub struct WorldBatch {
    slots: Vec<Slot>,
    start: Start,
    threads: usize,
    beams: usize,
    range: f64,
    step_time: f64,
}

/// Worlds per unit of work handed to a thread.
const CHUNK: usize = 4;

/// Runs `f` on every (slot, item) pair on `threads` threads that take
/// chunks of [`CHUNK`] worlds from a shared counter (so a thread the OS
/// pauses does not hold the others up); returns the first error in slot
/// order. Each world is touched by one thread only, so results do not
/// depend on the scheduling.
fn par_each<T: Send, F>(slots: &mut [Slot], items: &mut [T], threads: usize, f: F) -> Result<()>
where
    F: Fn(usize, &mut Slot, &mut T) -> Result<()> + Sync,
{
    let n = slots.len();
    if threads <= 1 || n <= CHUNK {
        for (i, (s, t)) in slots.iter_mut().zip(items.iter_mut()).enumerate() {
            f(i, s, t)?;
        }
        return Ok(());
    }
    let chunks: Vec<Mutex<(&mut [Slot], &mut [T])>> = slots
        .chunks_mut(CHUNK)
        .zip(items.chunks_mut(CHUNK))
        .map(Mutex::new)
        .collect();
    let errors: Vec<Mutex<Option<SimError>>> =
        (0..chunks.len()).map(|_| Mutex::new(None)).collect();
    let next = AtomicUsize::new(0);
    let work = || {
        loop {
            let c = next.fetch_add(1, Ordering::Relaxed);
            let Some(chunk) = chunks.get(c) else {
                break;
            };
            let Ok(mut guard) = chunk.lock() else {
                continue;
            };
            let (ss, ts) = &mut *guard;
            for (j, (s, t)) in ss.iter_mut().zip(ts.iter_mut()).enumerate() {
                if let Err(e) = f(c * CHUNK + j, s, t) {
                    if let Ok(mut slot) = errors[c].lock() {
                        *slot = Some(e);
                    }
                    break;
                }
            }
        }
    };
    std::thread::scope(|sc| {
        for _ in 1..threads.min(chunks.len()) {
            sc.spawn(work);
        }
        work();
    });
    for e in errors {
        if let Some(e) = e.into_inner().ok().flatten() {
            return Err(e);
        }
    }
    Ok(())
}

/// One world's share of a step: its action in, its outputs out.
struct Io<'a> {
    steer: f64,
    obs: &'a mut [f32],
    reward: f64,
    terminated: bool,
    truncated: bool,
}

#[pymethods]
impl WorldBatch {
    /// `n` worlds on `track` with the arguments of `LateralSim`; episodes
    /// start at random s and offset (within `offset_fraction` of the half
    /// width) when `random_start`, else at `start_s`, `start_offset`.
    /// `threads` defaults to the number of cores.
    #[new]
    #[pyo3(signature = (track, n, *, world=None, car=None, lidar=None, speed=None, task=None,
                        random_start=true, start_s=0.0, start_offset=0.0, offset_fraction=0.5,
                        threads=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        track: &Bound<'_, PyAny>,
        n: usize,
        world: Option<&Bound<'_, PyAny>>,
        car: Option<&Bound<'_, PyAny>>,
        lidar: Option<&Bound<'_, PyAny>>,
        speed: Option<&Bound<'_, PyAny>>,
        task: Option<&Bound<'_, PyAny>>,
        random_start: bool,
        start_s: f64,
        start_offset: f64,
        offset_fraction: f64,
        threads: Option<usize>,
    ) -> PyResult<Self> {
        if !(1..=MAX_WORLDS).contains(&n) {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "n = {n}: a batch holds 1 to {MAX_WORLDS} worlds"
            )));
        }
        if !(offset_fraction.is_finite() && (0.0..=1.0).contains(&offset_fraction)) {
            return Err(crate::errors::ConfigError::new_err(format!(
                "offset_fraction must be in [0, 1], got {offset_fraction}"
            )));
        }
        let (t, p, sp, cfg) = core_from_args(track, world, car, lidar, speed, task)?;
        let beams = p.lidar.angles_deg.len();
        let range = p.lidar.range;
        let step_time = cfg.physics_steps as f64 * p.dt;
        let start = Start {
            random: random_start,
            s: start_s,
            offset: start_offset,
            offset_fraction,
        };
        let threads = threads
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |c| c.get()))
            .clamp(1, 256);
        let slots = py
            .detach(|| {
                (0..n)
                    .map(|i| {
                        let mut core = LateralCore::new(t.clone(), p.clone(), sp, cfg)?;
                        if !random_start {
                            // Check the fixed start once, here.
                            core.reset(start_s, start_offset, 0.0, None, 0)?;
                        }
                        Ok(Slot {
                            core,
                            rng: StdRng::seed_from_u64(i as u64),
                            needs_reset: true,
                        })
                    })
                    .collect::<Result<Vec<_>>>()
            })
            .py()?;
        Ok(WorldBatch {
            slots,
            start,
            threads,
            beams,
            range,
            step_time,
        })
    }

    /// Resets every world; world `i` draws its starts from a generator
    /// seeded with `(seed, i)`. Returns the observations, `(n, beams)`.
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let n = self.slots.len();
        let beams = self.beams;
        let start = self.start;
        let threads = self.threads;
        let mut obs = vec![0f32; n * beams];
        let slots = &mut self.slots;
        py.detach(|| {
            let mut rows: Vec<&mut [f32]> = obs.chunks_mut(beams.max(1)).collect();
            par_each(slots, &mut rows, threads, |i, slot, row| {
                if let Some(seed) = seed {
                    slot.rng = StdRng::seed_from_u64(mix(seed, i as u64));
                }
                slot.reset(&start)?;
                row.copy_from_slice(slot.core.world.scan());
                Ok(())
            })
        })
        .py()?;
        to_2d(py, obs, n, beams)
    }

    /// Steps every world once with `actions` (`(n,)` or `(n, 1)` steering
    /// in [-1, 1]). Returns `(obs (n, beams) float32, rewards (n,),
    /// terminated (n,), truncated (n,))`; see the module doc for autoreset.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
    )> {
        let n = self.slots.len();
        let (steer, shape) = f64_array(actions, "actions")?;
        if !(shape == [n] || shape == [n, 1]) {
            return Err(shape_error(
                "actions",
                &format!("({n},) or ({n}, 1)"),
                &shape,
            ));
        }
        let beams = self.beams;
        let start = self.start;
        let threads = self.threads;
        let mut obs = vec![0f32; n * beams];
        let slots = &mut self.slots;
        let mut ios: Vec<Io<'_>> = obs
            .chunks_mut(beams.max(1))
            .zip(&steer)
            .map(|(o, &a)| Io {
                steer: a,
                obs: o,
                reward: 0.0,
                terminated: false,
                truncated: false,
            })
            .collect();
        py.detach(|| {
            par_each(slots, &mut ios, threads, |_, slot, io| {
                let (r, te, tr) = slot.step(&start, io.steer, io.obs)?;
                io.reward = r;
                io.terminated = te;
                io.truncated = tr;
                Ok(())
            })
        })
        .py()?;
        let rewards: Vec<f64> = ios.iter().map(|io| io.reward).collect();
        let term: Vec<bool> = ios.iter().map(|io| io.terminated).collect();
        let trunc: Vec<bool> = ios.iter().map(|io| io.truncated).collect();
        drop(ios);
        Ok((
            to_2d(py, obs, n, beams)?,
            rewards.into_pyarray(py),
            term.into_pyarray(py),
            trunc.into_pyarray(py),
        ))
    }

    /// Number of worlds.
    #[getter]
    fn num_envs(&self) -> usize {
        self.slots.len()
    }
    /// LIDAR beams per world.
    #[getter]
    fn beams(&self) -> usize {
        self.beams
    }
    /// LIDAR range, m.
    #[getter]
    fn range(&self) -> f64 {
        self.range
    }
    /// Env step length, s.
    #[getter]
    fn step_time(&self) -> f64 {
        self.step_time
    }
    /// Worker threads.
    #[getter]
    fn threads(&self) -> usize {
        self.threads
    }
    /// Arc length of each car, m.
    fn s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let s: Vec<f64> = self.slots.iter().map(|x| x.core.world.s()).collect();
        s.into_pyarray(py)
    }
}

/// A seed for world `i` from the batch seed (splitmix64's finaliser, so
/// neighbouring seeds give unrelated streams).
fn mix(seed: u64, i: u64) -> u64 {
    let mut z = seed ^ i.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn to_2d(
    py: Python<'_>,
    v: Vec<f32>,
    n: usize,
    beams: usize,
) -> PyResult<Bound<'_, PyArray2<f32>>> {
    Array2::from_shape_vec((n, beams), v)
        .map(|a| a.into_pyarray(py))
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(format!("observation shape: {e}")))
}
