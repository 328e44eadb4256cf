//! The lateral-control task behind the Gymnasium envs
//! (`bayesteer.env.LateralEnv`, `bayesteer.vector_env.LateralVectorEnv`):
//! the policy steers, the shared longitudinal controller holds the speed,
//! the reward is progress along the track minus a penalty for time off it.
//!
//! One file per concept: [`config`] (the task's settings), [`start`] (where
//! episodes start, drawn from a seeded generator), [`task`] (one world:
//! reward and episode end), [`batch`] (N worlds stepped together),
//! [`pool`] (the persistent worker threads that step them) and [`run`]
//! (a driver or a fixed action sequence on a world for many ticks).
//! The Python extension only converts arguments and releases the GIL.

pub mod batch;
pub mod config;
pub mod pool;
pub mod run;
pub mod start;
pub mod task;

pub use batch::{BatchStep, LateralBatch, MAX_WORLDS};
pub use config::{LateralConfig, speed_params};
pub use pool::WorkerPool;
pub use run::{RunLog, StepLog, run_driver, step_actions};
pub use start::{END_MARGIN_M, StartConfig, StartState};
pub use task::{LateralCore, LateralInfo, LateralStep};
