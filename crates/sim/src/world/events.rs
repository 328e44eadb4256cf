//! What happened during one step: [`StepEvents`], with the crash, lap and
//! off-track reports.

use serde::{Deserialize, Serialize};

/// A wall contact.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Crash {
    /// Arc length of the car when it touched the wall, m.
    pub s: f64,
    /// Car speed just before the step in which it touched, m/s
    /// (`speed_mps` in JSON and Python).
    #[serde(rename = "speed_mps", alias = "speed")]
    pub speed: f64,
    /// Simulated time of the contact, s (`time_s`).
    #[serde(rename = "time_s", alias = "time")]
    pub time: f64,
    /// Whether it was the left wall (else the right).
    pub left: bool,
}

/// A completed lap.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Lap {
    /// Number of the lap (1 for the first completed lap).
    pub number: u32,
    /// Lap time, s (`time_s` in JSON and Python).
    #[serde(rename = "time_s", alias = "time")]
    pub time: f64,
    /// Path length driven in the lap, m (`distance_m`).
    #[serde(rename = "distance_m", alias = "distance")]
    pub distance: f64,
}

/// The events of one [`crate::world::World::step`].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct StepEvents {
    /// A new wall contact began in this step (the car was not touching a
    /// wall the step before).
    pub crash: Option<Crash>,
    /// The car is touching a wall at the end of the step.
    pub touching_wall: bool,
    /// The car is off the main track (|trackPos| > 1) at the end of the step.
    pub off_track: bool,
    /// The car left the main track in this step.
    pub left_track: bool,
    /// A lap was completed in this step.
    pub lap: Option<Lap>,
    /// The car crossed the start line forward in this step.
    pub crossed_line: bool,
    /// On an open track: the car reached the end in this step.
    pub reached_end: bool,
}
