//! `report.json` of a drive: how far the car got, who drove, how unsure the
//! network was.
//!
//! Every key with a unit names it (`_m`, `_s`, `_mps`); the names before
//! the units were added are read as aliases, so reports and study cells
//! written earlier still load.

use bayesteer_supervisor::ManualSpell;
use serde::{Deserialize, Serialize};

/// Where and how the car crashed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CrashInfo {
    /// Arc length of the crash, m.
    pub s: f64,
    /// Speed at the crash, m/s.
    #[serde(rename = "speed_mps", alias = "speed")]
    pub speed: f64,
    /// Simulated time of the crash, s.
    #[serde(rename = "time_s", alias = "time")]
    pub time: f64,
}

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
    #[serde(alias = "cruise_speed")]
    pub cruise_speed_mps: f64,
    /// Seed of the run.
    pub seed: u64,
    /// Laps asked for.
    pub laps_requested: u32,
    /// Laps completed.
    pub laps_completed: u32,
    /// Whether every lap asked for was completed.
    pub completed: bool,
    /// Time of the first completed lap, s.
    #[serde(alias = "lap_time")]
    pub lap_time_s: Option<f64>,
    /// Whether the car hit a wall.
    pub crashed: bool,
    /// Where, if it did.
    pub crash: Option<CrashInfo>,
    /// Whether the time limit ended the run.
    pub timed_out: bool,
    /// Time off the main track (|trackPos| > 1), s.
    #[serde(alias = "off_track_time")]
    pub off_track_time_s: f64,
    /// Distance driven along the track, m.
    #[serde(alias = "distance")]
    pub distance_m: f64,
    /// Simulated time, s.
    #[serde(rename = "time_s", alias = "time")]
    pub time: f64,
    /// Control ticks.
    pub ticks: u64,
    /// Number of handovers to the safety driver.
    pub handover_count: usize,
    /// The spells of manual driving, one per handover.
    pub handovers: Vec<ManualSpell>,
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
    /// Takeovers at which the safety driver's first plan would have left
    /// the track and it drove a fixed manoeuvre first (the MPC's first
    /// response), as counted by the driver.
    #[serde(default)]
    pub safety_first_responses: u64,
    /// Ticks whose CoV was clamped at the supervisor's `COV_CAP`, i.e.
    /// `100 * std > COV_CAP * |mean|`: the MC mean is so close to zero that
    /// the CoV is beyond any `cov` threshold (which must be below the cap).
    #[serde(default)]
    pub cov_saturated_ticks: u64,
    /// The network alone (trigger `never`, `unreadable_scan` hold): ticks
    /// whose scan no working sensor gives, on which the network was not
    /// asked and its last command was held. Absent under a supervisor
    /// (which hands over instead) and when such a scan fails the drive.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub held_command_ticks: Option<u64>,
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
                self.lap_time_s.map_or("-".into(), |t| format!("{t:.2} s")),
            ),
            (
                "crashed".into(),
                self.crash.map_or("no".into(), |c| {
                    format!("yes, at s = {:.1} m, {:.1} m/s", c.s, c.speed)
                }),
            ),
            (
                "off track".into(),
                format!("{:.2} s", self.off_track_time_s),
            ),
            (
                "held commands".into(),
                self.held_command_ticks.map_or("-".into(), |n| {
                    format!("{n} ticks (unreadable scan, network alone)")
                }),
            ),
            (
                "distance".into(),
                format!("{:.1} m in {:.1} s", self.distance_m, self.time),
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

/// A clean one-lap report of a 1500 m track in 60 s (30 000 ticks, no
/// handover), for the tests of what reads reports to start from.
#[cfg(test)]
pub(crate) fn clean_lap_report() -> DriveReport {
    DriveReport {
        track: "two-hairpins".into(),
        track_length_m: 1500.0,
        model: "m".into(),
        model_kind: "bnn".into(),
        trigger: "cov:3".into(),
        on_ticks: 50,
        off_ticks: 50,
        samples: 30,
        safety_driver: "mpc".into(),
        takeover: true,
        cruise_speed_mps: 26.8,
        seed: 0,
        laps_requested: 1,
        laps_completed: 1,
        completed: true,
        lap_time_s: Some(60.0),
        crashed: false,
        crash: None,
        timed_out: false,
        off_track_time_s: 0.0,
        distance_m: 1500.0,
        time: 60.0,
        ticks: 30_000,
        handover_count: 0,
        handovers: Vec::new(),
        autonomy_share_distance: 1.0,
        autonomy_share_time: 1.0,
        mean_abs_track_pos: 0.1,
        max_abs_track_pos: 0.3,
        mean_std: 0.01,
        max_std: 0.02,
        odd_total: 0,
        safety_fallbacks: 0,
        safety_first_responses: 0,
        cov_saturated_ticks: 0,
        held_command_ticks: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn crashed_report() -> DriveReport {
        DriveReport {
            crashed: true,
            crash: Some(CrashInfo {
                s: 100.0,
                speed: 20.0,
                time: 5.0,
            }),
            ..clean_lap_report()
        }
    }

    #[test]
    fn every_key_with_a_unit_names_it() {
        let v = serde_json::to_value(crashed_report()).unwrap();
        for key in [
            "track_length_m",
            "cruise_speed_mps",
            "lap_time_s",
            "off_track_time_s",
            "distance_m",
            "time_s",
        ] {
            assert!(v.get(key).is_some(), "{key} missing from {v}");
        }
        for old in [
            "cruise_speed",
            "lap_time",
            "off_track_time",
            "distance",
            "time",
        ] {
            assert!(v.get(old).is_none(), "{old} still in {v}");
        }
        assert_eq!(
            v["crash"],
            serde_json::json!({"s": 100.0, "speed_mps": 20.0, "time_s": 5.0})
        );
    }

    #[test]
    fn a_report_written_before_the_units_still_loads() {
        let mut v = serde_json::to_value(crashed_report()).unwrap();
        let o = v.as_object_mut().unwrap();
        for (new, old) in [
            ("cruise_speed_mps", "cruise_speed"),
            ("lap_time_s", "lap_time"),
            ("off_track_time_s", "off_track_time"),
            ("distance_m", "distance"),
            ("time_s", "time"),
        ] {
            let x = o.remove(new).unwrap();
            o.insert(old.into(), x);
        }
        let crash = o["crash"].as_object_mut().unwrap();
        let speed = crash.remove("speed_mps").unwrap();
        crash.insert("speed".into(), speed);
        let time = crash.remove("time_s").unwrap();
        crash.insert("time".into(), time);
        let back: DriveReport = serde_json::from_value(v).unwrap();
        assert_eq!(back, crashed_report());
    }
}
