//! `report.json` of a drive: how far the car got, who drove, how unsure the
//! network was.

use serde::{Deserialize, Serialize};

/// Where and how the car crashed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CrashInfo {
    /// Arc length of the crash, m.
    pub s: f64,
    /// Speed at the crash, m/s.
    pub speed: f64,
    /// Simulated time of the crash, s.
    pub time: f64,
}

/// One handover: the safety driver drove from `start_s` to `end_s`
/// (`end_*` none when the run ended with it at the wheel).
pub use bayesteer_supervisor::Handover as HandoverSpan;

/// Everything a drive reports.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DriveReport {
    /// Track name.
    pub track: String,
    /// Track length, m.
    pub track_length_m: f64,
    /// Model file.
    pub model: String,
    /// `bnn` or `dnn`.
    pub model_kind: String,
    /// The trigger, e.g. `cov:3`.
    pub trigger: String,
    /// Consecutive ticks before a handover.
    pub on_ticks: u32,
    /// Consecutive ticks before the wheel goes back.
    pub off_ticks: u32,
    /// MC samples per tick.
    pub samples: usize,
    /// The safety driver.
    pub safety_driver: String,
    /// Whether the safety driver took the speed at each handover (takeover
    /// mode).
    pub takeover: bool,
    /// Cruise speed, m/s.
    pub cruise_speed: f64,
    /// Seed of the run.
    pub seed: u64,
    /// Laps asked for.
    pub laps_requested: u32,
    /// Laps completed.
    pub laps_completed: u32,
    /// Whether every lap asked for was completed.
    pub completed: bool,
    /// Time of the first completed lap, s.
    pub lap_time: Option<f64>,
    /// Whether the car hit a wall.
    pub crashed: bool,
    /// Where, if it did.
    pub crash: Option<CrashInfo>,
    /// Whether the time limit ended the run.
    pub timed_out: bool,
    /// Time off the main track (|trackPos| > 1), s.
    pub off_track_time: f64,
    /// Distance driven along the track, m.
    pub distance: f64,
    /// Simulated time, s.
    pub time: f64,
    /// Control ticks.
    pub ticks: u64,
    /// Number of handovers to the safety driver.
    pub handover_count: usize,
    /// The handovers.
    pub handovers: Vec<HandoverSpan>,
    /// Share of the distance the network drove, 0..1.
    pub autonomy_share_distance: f64,
    /// Share of the time the network drove, 0..1.
    pub autonomy_share_time: f64,
    /// Mean |trackPos|.
    pub mean_abs_track_pos: f64,
    /// Max |trackPos|.
    pub max_abs_track_pos: f64,
    /// Mean MC std of the steering.
    pub mean_std: f64,
    /// Max MC std of the steering.
    pub max_std: f64,
    /// Total odd counts.
    pub odd_total: u64,
    /// Ticks on which the safety driver's fallback steered (the MPC's PID
    /// after a failed solve), as counted by the driver.
    pub safety_fallbacks: u64,
    /// Ticks whose CoV was clamped at the supervisor's `COV_CAP`, i.e.
    /// `100 * std > COV_CAP * |mean|`: the MC mean is so close to zero that
    /// the CoV is beyond any `cov` threshold (which must be below the cap).
    #[serde(default)]
    pub cov_saturated_ticks: u64,
}

impl DriveReport {
    /// A one-screen summary table.
    pub fn table(&self) -> String {
        let mut rows: Vec<(String, String)> = vec![
            ("track".into(), self.track.clone()),
            (
                "model".into(),
                format!("{} ({})", self.model, self.model_kind),
            ),
            (
                "supervisor".into(),
                format!(
                    "{} on {} off {}, {} samples, safety {}",
                    self.trigger, self.on_ticks, self.off_ticks, self.samples, self.safety_driver
                ),
            ),
            (
                "laps".into(),
                format!("{} of {}", self.laps_completed, self.laps_requested),
            ),
            (
                "lap time".into(),
                self.lap_time.map_or("-".into(), |t| format!("{t:.2} s")),
            ),
            (
                "crashed".into(),
                self.crash.map_or("no".into(), |c| {
                    format!("yes, at s = {:.1} m, {:.1} m/s", c.s, c.speed)
                }),
            ),
            ("off track".into(), format!("{:.2} s", self.off_track_time)),
            (
                "distance".into(),
                format!("{:.1} m in {:.1} s", self.distance, self.time),
            ),
            ("handovers".into(), self.handover_count.to_string()),
        ];
        for h in &self.handovers {
            rows.push((
                "  handover".into(),
                format!(
                    "s = {:.1} m to {} ({} ticks)",
                    h.start_s,
                    h.end_s.map_or("end".into(), |e| format!("{e:.1} m")),
                    h.ticks
                ),
            ));
        }
        rows.extend([
            (
                "autonomy".into(),
                format!(
                    "{:.1} % of distance, {:.1} % of time",
                    100.0 * self.autonomy_share_distance,
                    100.0 * self.autonomy_share_time
                ),
            ),
            (
                "|trackPos|".into(),
                format!(
                    "mean {:.3}, max {:.3}",
                    self.mean_abs_track_pos, self.max_abs_track_pos
                ),
            ),
            (
                "std".into(),
                format!("mean {:.4}, max {:.4}", self.mean_std, self.max_std),
            ),
            ("odd counts".into(), self.odd_total.to_string()),
        ]);
        let w = rows.iter().map(|r| r.0.len()).max().unwrap_or(0);
        rows.iter()
            .map(|(k, v)| format!("{k:<w$}  {v}\n"))
            .collect()
    }
}
