//! # bayesteer-sim
//!
//! The world a bayesteer car drives in: the track model (segments sampled to
//! stations, the project's TOML format and the TORCS importer), the rapier2d
//! car world with its bicycle-model tire forces, the SCR-style LIDAR,
//! and the expert and safety drivers. The MCAP logs of datasets and drives are
//! bayesteer-log's.
//!
//! Everything that looks at geometry is local in arc length: queries take a
//! hint `s` and a window, so that a self-crossing track (TORCS's Wheel 2)
//! behaves as it does in TORCS.

pub mod car;
pub mod driver;
pub mod error;
pub mod lidar;
pub mod track;
pub mod world;

pub use error::{Result, SimError};
pub use track::{Track, TrackSpec};
