//! [`LateralBatch`]: N lateral tasks stepped together on a [`WorkerPool`]
//! kept between calls; the engine of `bayesteer.vector_env`.
//!
//! Each world owns its start-state generator (seeded from the reset seed
//! and its index), so the results do not depend on the thread count. A
//! world whose episode ended is reset at its next step (Gymnasium's
//! `NEXT_STEP` autoreset): that step returns its first observation with
//! reward 0 and neither flag set.

use std::sync::Arc;

use bayesteer_sim::driver::LongitudinalParams;
use bayesteer_sim::world::WorldParams;
use bayesteer_sim::{Result, SimError, Track};
use rand::SeedableRng;
use rand::rngs::StdRng;

use crate::lateral::config::LateralConfig;
use crate::lateral::pool::WorkerPool;
use crate::lateral::task::LateralCore;

/// Largest batch.
pub const MAX_WORLDS: usize = 65_536;

/// Most worker threads.
pub const MAX_THREADS: usize = 256;

/// Worlds per unit of work handed to a thread.
const CHUNK: usize = 4;

/// One world of the batch and its bookkeeping.
#[derive(Debug)]
struct Slot {
    core: LateralCore,
    rng: StdRng,
    needs_reset: bool,
}

impl Slot {
    fn reset(&mut self) -> Result<()> {
        self.needs_reset = false;
        self.core.reset_from(&mut self.rng)
    }

    /// One env step (or the autoreset): reward, terminated, truncated.
    fn step(&mut self, steer: f64) -> Result<(f64, bool, bool)> {
        if self.needs_reset {
            self.reset()?;
            return Ok((0.0, false, false));
        }
        let r = self.core.step(steer)?;
        self.needs_reset = r.terminated || r.truncated;
        Ok((r.reward, r.terminated, r.truncated))
    }
}

/// A few neighbouring worlds and their outputs of the last call.
#[derive(Debug)]
struct Chunk {
    /// Index of the first world.
    first: usize,
    slots: Vec<Slot>,
    /// `(slots, beams)` scans.
    obs: Vec<f32>,
    reward: Vec<f64>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    /// The first error of the last call.
    error: Option<SimError>,
}

impl Chunk {
    fn new(first: usize, slots: Vec<Slot>, beams: usize) -> Self {
        let n = slots.len();
        Chunk {
            first,
            slots,
            obs: vec![0.0; n * beams],
            reward: vec![0.0; n],
            terminated: vec![false; n],
            truncated: vec![false; n],
            error: None,
        }
    }

    /// Runs `f` on each world in turn, stopping at the first error; copies
    /// each world's scan into `obs`.
    fn each(&mut self, mut f: impl FnMut(usize, &mut Slot) -> Result<(f64, bool, bool)>) {
        self.error = None;
        let beams = self.obs.len() / self.slots.len().max(1);
        for (j, slot) in self.slots.iter_mut().enumerate() {
            match f(self.first + j, slot) {
                Ok((r, te, tr)) => {
                    self.reward[j] = r;
                    self.terminated[j] = te;
                    self.truncated[j] = tr;
                    self.obs[j * beams..(j + 1) * beams].copy_from_slice(slot.core.world.scan());
                }
                Err(e) => {
                    self.error = Some(e);
                    return;
                }
            }
        }
    }
}

/// The outputs of one batch step, world by world.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BatchStep {
    /// `(n, beams)` scans, row-major.
    pub obs: Vec<f32>,
    /// `(n,)` rewards.
    pub reward: Vec<f64>,
    /// `(n,)` episode ends by a crash or the end of an open track.
    pub terminated: Vec<bool>,
    /// `(n,)` episode ends by the time or lap limit.
    pub truncated: Vec<bool>,
}

/// N lateral-control worlds stepped together.
#[derive(Debug)]
pub struct LateralBatch {
    pool: WorkerPool<Chunk>,
    n: usize,
    beams: usize,
    range: f64,
    step_time: f64,
}

impl LateralBatch {
    /// `n` worlds (1 to [`MAX_WORLDS`]) on `track`, stepped by `threads`
    /// threads (the number of cores when `None`). A fixed start is checked
    /// here, once.
    pub fn new(
        track: Arc<Track>,
        params: WorldParams,
        speed: LongitudinalParams,
        cfg: LateralConfig,
        n: usize,
        threads: Option<usize>,
    ) -> Result<Self> {
        if !(1..=MAX_WORLDS).contains(&n) {
            return Err(SimError::param(
                "WorldBatch.n",
                format!("a batch holds 1 to {MAX_WORLDS} worlds, got {n}"),
            ));
        }
        if threads == Some(0) || threads.is_some_and(|t| t > MAX_THREADS) {
            return Err(SimError::param(
                "WorldBatch.threads",
                format!("must be in [1, {MAX_THREADS}], got {threads:?}"),
            ));
        }
        cfg.validate()?;
        let beams = params.lidar.angles_deg.len();
        let range = params.lidar.range;
        let step_time = cfg.step_time(params.dt);
        let mut slots = Vec::with_capacity(n);
        for i in 0..n {
            let mut core = LateralCore::new(track.clone(), params.clone(), speed, cfg)?;
            if !cfg.start.random && i == 0 {
                core.reset(cfg.start.s, cfg.start.offset, 0.0, None, 0)?;
            }
            slots.push(Slot {
                core,
                rng: StdRng::seed_from_u64(i as u64),
                needs_reset: true,
            });
        }
        let mut chunks = Vec::with_capacity(n.div_ceil(CHUNK));
        let mut rest = slots.into_iter();
        for first in (0..n).step_by(CHUNK) {
            chunks.push(Chunk::new(
                first,
                rest.by_ref().take(CHUNK).collect(),
                beams,
            ));
        }
        let threads = threads
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |c| c.get()))
            .clamp(1, MAX_THREADS);
        Ok(LateralBatch {
            pool: WorkerPool::new(chunks, threads),
            n,
            beams,
            range,
            step_time,
        })
    }

    /// Resets every world; with a `seed`, world `i` first reseeds its
    /// generator from `(seed, i)`. Returns the `(n, beams)` scans.
    pub fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f32>> {
        self.pool.run(Arc::new(move |c: &mut Chunk| {
            c.each(|i, slot| {
                if let Some(seed) = seed {
                    slot.rng = StdRng::seed_from_u64(mix(seed, i as u64));
                }
                slot.reset()?;
                Ok((0.0, false, false))
            })
        }));
        Ok(self.gather()?.obs)
    }

    /// Steps every world once with its steering `steer[i]` (in [-1, 1];
    /// `steer` holds one per world).
    pub fn step(&mut self, steer: &[f64]) -> Result<BatchStep> {
        if steer.len() != self.n {
            return Err(SimError::InvalidAction(format!(
                "{} actions for {} worlds",
                steer.len(),
                self.n
            )));
        }
        let steer: Arc<[f64]> = steer.into();
        self.pool.run(Arc::new(move |c: &mut Chunk| {
            c.each(|i, slot| slot.step(steer[i]))
        }));
        self.gather()
    }

    /// The outputs of the last call in world order, or its first error.
    fn gather(&self) -> Result<BatchStep> {
        let mut out = BatchStep {
            obs: Vec::with_capacity(self.n * self.beams),
            reward: Vec::with_capacity(self.n),
            terminated: Vec::with_capacity(self.n),
            truncated: Vec::with_capacity(self.n),
        };
        for mut c in self.pool.chunks() {
            if let Some(e) = c.error.take() {
                return Err(e);
            }
            out.obs.extend_from_slice(&c.obs);
            out.reward.extend_from_slice(&c.reward);
            out.terminated.extend_from_slice(&c.terminated);
            out.truncated.extend_from_slice(&c.truncated);
        }
        Ok(out)
    }

    /// Arc length of each car, m.
    pub fn s(&self) -> Vec<f64> {
        let mut s = Vec::with_capacity(self.n);
        for c in self.pool.chunks() {
            s.extend(c.slots.iter().map(|x| x.core.world.s()));
        }
        s
    }

    /// Number of worlds.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether the batch has no worlds (never: a batch holds at least one).
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// LIDAR beams per world.
    pub fn beams(&self) -> usize {
        self.beams
    }

    /// LIDAR range, m.
    pub fn range(&self) -> f64 {
        self.range
    }

    /// Env step length, s.
    pub fn step_time(&self) -> f64 {
        self.step_time
    }

    /// Threads that step the worlds.
    pub fn threads(&self) -> usize {
        self.pool.threads()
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

#[cfg(test)]
mod tests {
    use bayesteer_sim::track::catalog::load_track;

    use super::*;

    fn batch(n: usize, threads: usize, cfg: LateralConfig) -> LateralBatch {
        let track = Arc::new(load_track("oakfield").unwrap());
        LateralBatch::new(
            track,
            WorldParams::default(),
            LongitudinalParams::default(),
            cfg,
            n,
            Some(threads),
        )
        .unwrap()
    }

    /// Every output of a few hundred steps with episodes that end (short
    /// time limit) and autoresets.
    fn trace(threads: usize) -> Vec<BatchStep> {
        let cfg = LateralConfig {
            max_time: 0.3,
            physics_steps: 5,
            ..LateralConfig::default()
        };
        let mut b = batch(11, threads, cfg);
        let mut out = vec![BatchStep {
            obs: b.reset(Some(42)).unwrap(),
            ..BatchStep::default()
        }];
        for k in 0..120 {
            let steer: Vec<f64> = (0..11).map(|i| ((i + k) as f64 * 0.37).sin()).collect();
            out.push(b.step(&steer).unwrap());
        }
        out
    }

    #[test]
    fn results_do_not_depend_on_the_thread_count() {
        let one = trace(1);
        assert!(one.iter().any(|s| s.truncated.iter().any(|&t| t)));
        for threads in [2, 3, 5] {
            assert!(trace(threads) == one, "{threads} threads differ from one");
        }
    }

    #[test]
    fn the_reset_seed_fixes_every_start() {
        let mut a = batch(6, 2, LateralConfig::default());
        let mut b = batch(6, 1, LateralConfig::default());
        assert_eq!(a.reset(Some(9)).unwrap(), b.reset(Some(9)).unwrap());
        let s = a.s();
        assert_ne!(a.reset(Some(10)).unwrap(), b.reset(Some(9)).unwrap());
        // Different worlds start in different places.
        assert!(s.windows(2).all(|w| w[0] != w[1]), "{s:?}");
    }

    #[test]
    fn an_ended_episode_restarts_at_the_next_step() {
        let cfg = LateralConfig {
            max_time: 0.004,
            ..LateralConfig::default()
        };
        let mut b = batch(2, 2, cfg);
        b.reset(Some(1)).unwrap();
        assert_eq!(b.step(&[0.0, 0.0]).unwrap().truncated, [false, false]);
        let end = b.step(&[0.0, 0.0]).unwrap();
        assert_eq!(end.truncated, [true, true]);
        let again = b.step(&[0.0, 0.0]).unwrap();
        assert_eq!(again.reward, [0.0, 0.0]);
        assert_eq!(again.truncated, [false, false]);
    }

    #[test]
    fn bad_sizes_and_actions_are_errors() {
        let track = Arc::new(load_track("oakfield").unwrap());
        let new = |n, threads| {
            LateralBatch::new(
                track.clone(),
                WorldParams::default(),
                LongitudinalParams::default(),
                LateralConfig::default(),
                n,
                threads,
            )
        };
        assert!(
            new(0, None)
                .unwrap_err()
                .to_string()
                .contains("WorldBatch.n")
        );
        assert!(new(2, Some(0)).unwrap_err().to_string().contains("threads"));
        let mut b = new(3, Some(2)).unwrap();
        b.reset(Some(0)).unwrap();
        b.step(&[0.0; 3]).unwrap();
        assert!(b.step(&[0.0, 0.0]).is_err());
        let e = b.step(&[0.0, f64::NAN, 0.0]).unwrap_err();
        assert!(matches!(e, SimError::InvalidAction(_)), "{e}");
    }
}
