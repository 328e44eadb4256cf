//! Ending a [`DriveSession`]: the report from what the drive did, and the
//! output files (drive.mcap finished, report.json, ticks.csv, job.json).

use anyhow::Result;
use bayesteer_sim::driver::mph;

use super::DriveSession;
use crate::drive::{DriveOutcome, DriveReport, UnreadableScan};
use crate::outputs::write_atomic;

impl DriveSession {
    /// Ends the drive: the report, and the output files when the job has a
    /// folder.
    pub fn finish(mut self) -> Result<DriveOutcome> {
        let summary = self.supervisor.finish(self.ticks_driven, self.world.s())?;
        let (w, job, tick) = (&self.world, &self.job, self.ticks_driven);
        let report = DriveReport {
            track: w.track().name().to_string(),
            track_length_m: w.track().length(),
            model: if job.safety_only {
                "-".to_string()
            } else {
                job.model.display().to_string()
            },
            model_kind: if job.safety_only {
                "none"
            } else {
                self.model_kind.as_str()
            }
            .to_string(),
            trigger: job.supervisor.trigger.to_string(),
            on_ticks: job.supervisor.on_ticks,
            off_ticks: job.supervisor.off_ticks,
            samples: if self.job.estimator == bayesteer_bnn::Estimator::Moments {
                0
            } else {
                self.samples_per_tick
            },
            safety_driver: self.safety.name().to_string(),
            takeover: job.takeover,
            cruise_speed_mps: mph(job.cruise_mph),
            seed: job.seed,
            laps_requested: job.laps,
            laps_completed: w.laps(),
            completed: w.laps() >= job.laps,
            lap_time_s: self.lap_time_s,
            crashed: self.crash.is_some(),
            crash: self.crash,
            timed_out: self.crash.is_none() && w.laps() < job.laps,
            off_track_time_s: w.time_off_track(),
            distance_m: self.distance_m,
            time: w.time(),
            ticks: tick,
            handover_count: summary.handover_count,
            handovers: summary.handovers.clone(),
            autonomy_share_distance: if self.distance_m > 0.0 {
                self.autonomous_distance_m / self.distance_m
            } else {
                1.0
            },
            autonomy_share_time: if job.safety_only {
                0.0
            } else if summary.ticks > 0 {
                summary.autonomous_ticks as f64 / summary.ticks as f64
            } else {
                1.0
            },
            mean_abs_track_pos: if tick > 0 {
                self.abs_track_pos_sum / tick as f64
            } else {
                0.0
            },
            max_abs_track_pos: self.max_abs_track_pos,
            mean_std: summary.mean_std.unwrap_or(0.0),
            max_std: summary.max_std.unwrap_or(0.0),
            odd_total: summary.odd_total,
            safety_fallbacks: self.safety.fallbacks(),
            safety_first_responses: self.safety.first_responses(),
            cov_saturated_ticks: summary.cov_saturated_ticks,
            held_command_ticks: (!self.supervised
                && !job.safety_only
                && job.unreadable_scan == UnreadableScan::Hold)
                .then_some(self.held_ticks),
        };
        if let (Some(log), Some(f)) = (self.log.take(), &self.files) {
            log.finish()?;
            write_atomic(&f.report, serde_json::to_string_pretty(&report)?.as_bytes())?;
            if job.keep_ticks {
                let every = job.ticks_csv_every as usize;
                write_atomic(&f.ticks, self.tick_log.to_csv_every(every).as_bytes())?;
            }
            write_atomic(&f.job, serde_json::to_string_pretty(&self.job)?.as_bytes())?;
        }
        Ok(DriveOutcome {
            report,
            ticks: self.tick_log,
        })
    }
}
