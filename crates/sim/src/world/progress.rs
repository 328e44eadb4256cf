//! How far the car has come along the track: the bookkeeping of
//! laps (a lap counts only when the whole track was covered in the driving
//! direction since the previous one), lap times and distances, and time
//! spent off the main track.

use crate::track::Track;

/// Laps, lap times and off-track time since the last reset.
#[derive(Debug, Clone, Default)]
pub(crate) struct Progress {
    /// Arc length now, m.
    pub s: f64,
    /// Net arc length travelled forward since the reset, m (backwards
    /// subtracts).
    pub progress: f64,
    /// Net forward arc length since the current lap started, m.
    pub lap_progress: f64,
    /// Time the current lap started, s.
    pub lap_start_time: f64,
    /// Path length driven since the current lap started, m.
    pub lap_distance: f64,
    /// Path length driven since the reset, m.
    pub distance: f64,
    /// Completed laps.
    pub laps: u32,
    /// Time of the last completed lap, s.
    pub last_lap_time: Option<f64>,
    /// Distance driven in the last completed lap, m.
    pub last_lap_distance: Option<f64>,
    /// Time spent with |trackPos| > 1 since the reset, s.
    pub time_off_track: f64,
}

/// What one update of [`Progress`] observed.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct ProgressUpdate {
    /// A lap was completed: its time and distance.
    pub lap: Option<(f64, f64)>,
    /// The car crossed the start line forward (with or without a lap).
    pub crossed_line: bool,
}

impl Progress {
    /// Starts over at arc length `s`, time 0.
    pub(crate) fn reset(s: f64) -> Progress {
        Progress {
            s,
            ..Progress::default()
        }
    }

    /// Moves to arc length `s` at time `time` (end of the step), having
    /// driven `path` metres; `off_track` says whether the car is beyond the
    /// main track edges, for `dt` seconds.
    pub(crate) fn update(
        &mut self,
        track: &Track,
        s: f64,
        time: f64,
        path: f64,
        off_track: bool,
        dt: f64,
    ) -> ProgressUpdate {
        let ds = track.ds(self.s, s);
        let mut out = ProgressUpdate::default();
        self.progress += ds;
        self.lap_progress += ds;
        self.distance += path;
        self.lap_distance += path;
        if off_track {
            self.time_off_track += dt;
        }
        // Forward across the start line: the unwrapped position passes L.
        if track.is_closed() && ds > 0.0 && self.s + ds >= track.length() {
            out.crossed_line = true;
            if self.lap_progress >= track.length() - LAP_TOLERANCE {
                let t = time - self.lap_start_time;
                self.laps += 1;
                self.last_lap_time = Some(t);
                self.last_lap_distance = Some(self.lap_distance);
                out.lap = Some((t, self.lap_distance));
            }
            self.lap_progress = s;
            self.lap_start_time = time;
            self.lap_distance = 0.0;
        }
        self.s = s;
        out
    }
}

/// How much of the track a lap may miss and still count, m (a reset a
/// little past the line).
pub const LAP_TOLERANCE: f64 = 1.0;
