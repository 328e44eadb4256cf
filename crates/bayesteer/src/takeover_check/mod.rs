//! `bayesteer takeover-check`: can the safety driver take the wheel
//! wherever the network may hand it over? The network drives the track
//! alone; every `every_m` metres its state (offset, heading error, speed,
//! sideslip, yaw rate, wheel angle) is a takeover state, and `perturbed`
//! more are drawn around each within the envelope a supervisor must cover
//! (|trackPos| <= 0.8, |heading error| <= 0.3 rad, the yaw rate as the
//! network left it, up to 10 % above its speed and at most 10 % above the
//! cruise speed). Each state is handed to each safety driver
//! ([`Driver::take_over`], as a supervisor hands it), which must keep the
//! car on the main track for `horizon_s`.
//!
//! - [`states`]: sampling the network's drive and the envelope;
//! - [`recovery`]: one state handed to one safety driver;
//! - [`manoeuvre`]: for a failed state, a simple manoeuvre that recovers
//!   it, if one does (`search`): the driver's failure or the state's;
//! - [`report`]: summary.json, states.csv and the maps.
//!
//! [`Driver::take_over`]: bayesteer_sim::driver::Driver::take_over

pub mod manoeuvre;
pub mod recovery;
pub mod report;
pub mod states;

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use bayesteer_sim::track::catalog::load_track;
use serde::{Deserialize, Serialize};

use crate::collect::MAX_SPEED_MPH;
use crate::expert::ExpertKind;
use crate::outputs::check_free;
use crate::parallel::parallel_map;
pub use manoeuvre::Manoeuvre;
pub use recovery::{Recovery, recover};
pub use report::{DriverSummary, TakeoverSummary};
pub use states::{GripCheck, Origin, TakeoverState};

/// What to check.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TakeoverCheckJob {
    /// The network's model file.
    pub model: PathBuf,
    /// Track name or path.
    pub track: String,
    /// Output folder (summary.json, states.csv, figures/).
    pub out: PathBuf,
    /// Cruise speed of the network's drive and of the safety drivers, mph.
    pub cruise_mph: f64,
    /// The safety drivers to check, the first is the one `summary.json`'s
    /// top-level figures are about.
    pub drivers: Vec<ExpertKind>,
    /// A takeover state every this many metres of the network's drive.
    pub every_m: f64,
    /// States drawn around each of those within the envelope.
    pub perturbed: usize,
    /// How long the safety driver must keep the car on the track, s.
    pub horizon_s: f64,
    /// MC samples per tick of the network's drive.
    pub samples: usize,
    /// Tyre friction times this (a wet track, or another car: the drivers
    /// plan with the car they drive).
    pub friction_scale: f64,
    /// Seed of the network's drive and of the perturbations.
    pub seed: u64,
    /// Worker threads (0: one per core); the results do not depend on it.
    pub jobs: usize,
    /// Replace existing outputs.
    pub force: bool,
    /// For every state some driver failed from, search the manoeuvres of
    /// [`manoeuvre`] for one that recovers it (slow: up to
    /// `manoeuvre::family().len()` drives per failed state).
    pub search: bool,
}

impl Default for TakeoverCheckJob {
    fn default() -> Self {
        TakeoverCheckJob {
            model: PathBuf::new(),
            track: String::new(),
            out: PathBuf::from("takeover-check"),
            cruise_mph: 60.0,
            drivers: vec![ExpertKind::Mpc, ExpertKind::Pid],
            every_m: 10.0,
            perturbed: 2,
            horizon_s: 10.0,
            samples: 30,
            friction_scale: 1.0,
            seed: 0,
            jobs: 0,
            force: false,
            search: false,
        }
    }
}

impl TakeoverCheckJob {
    /// Checks every field that needs no file, naming it.
    pub fn validate(&self) -> Result<()> {
        if !(self.cruise_mph > 0.0 && self.cruise_mph <= MAX_SPEED_MPH) {
            bail!(
                "cruise_mph: {} is outside (0, {MAX_SPEED_MPH}]",
                self.cruise_mph
            );
        }
        if self.drivers.is_empty() {
            bail!("drivers: name at least one safety driver (mpc, pid)");
        }
        if !(self.every_m.is_finite() && self.every_m >= 1.0) {
            bail!("every_m: {} must be at least 1 m", self.every_m);
        }
        if self.perturbed > 100 {
            bail!(
                "perturbed: {} states per point is more than 100",
                self.perturbed
            );
        }
        if !(self.horizon_s.is_finite() && self.horizon_s > 0.0 && self.horizon_s <= 600.0) {
            bail!("horizon_s: {} is outside (0, 600] s", self.horizon_s);
        }
        bayesteer_supervisor::check_sample_count(self.samples)
            .map_err(|e| anyhow::anyhow!("samples: {e}"))?;
        if !(self.friction_scale.is_finite()
            && self.friction_scale > 0.0
            && self.friction_scale <= 2.0)
        {
            bail!("friction_scale: {} is outside (0, 2]", self.friction_scale);
        }
        Ok(())
    }

    /// The output files, in the order they are written.
    pub fn outputs(&self) -> Vec<PathBuf> {
        vec![self.out.join("states.csv"), self.out.join("summary.json")]
    }
}

/// A finished check.
#[derive(Debug, Clone)]
pub struct TakeoverCheck {
    /// The summary as written.
    pub summary: TakeoverSummary,
    /// Every state, in order.
    pub states: Vec<TakeoverState>,
    /// Per driver (in `job.drivers` order), per state.
    pub recoveries: Vec<Vec<Recovery>>,
    /// Per state: `None` not searched (recovered by every driver, or
    /// `search` off), `Some(None)` searched and no manoeuvre recovers it,
    /// `Some(Some(m))` the first that does.
    pub manoeuvres: Vec<Option<Option<Manoeuvre>>>,
}

/// Runs the check; `say` gets a line per stage.
pub fn takeover_check(job: &TakeoverCheckJob, say: &mut dyn FnMut(&str)) -> Result<TakeoverCheck> {
    job.validate()?;
    let track = std::sync::Arc::new(
        load_track(&job.track).with_context(|| format!("track `{}`", job.track))?,
    );
    check_free(&job.outputs(), job.force)?;
    let (model, meta) = crate::train::load_model(&job.model)?;
    let mut world = bayesteer_sim::world::WorldParams::default();
    world.car.tire_friction *= job.friction_scale;
    say(&format!(
        "{}: the network drives alone at {} mph",
        track.name(),
        job.cruise_mph
    ));
    let drive = states::network_drive(job, &model, &meta, &world)?;
    let list = states::takeover_states(job, &world, &drive.points);
    let grip = bayesteer_sim::driver::HandedCar::grip_mps2(&world.car, &track);
    let grips: Vec<GripCheck> = list.iter().map(|s| s.grip_check(&track, grip)).collect();
    say(&format!(
        "{} takeover states ({} along the network's {:.0} m, {} perturbed)",
        list.len(),
        drive.points.len(),
        drive.distance_m,
        list.len() - drive.points.len()
    ));
    let mut recoveries = Vec::new();
    for &kind in &job.drivers {
        let done = parallel_map(&list, job.jobs, |i, st| {
            recover(&track, &world, kind, job, st).with_context(|| format!("{kind} from state {i}"))
        })
        .into_iter()
        .collect::<Result<Vec<_>>>()?;
        let ok = done.iter().filter(|r| r.recovered).count();
        say(&format!(
            "{kind}: recovered {ok} of {} states ({:.1} %)",
            done.len(),
            100.0 * ok as f64 / done.len().max(1) as f64
        ));
        recoveries.push(done);
    }
    let mut searched: Vec<Option<Option<Manoeuvre>>> = vec![None; list.len()];
    if job.search {
        let failed: Vec<usize> = (0..list.len())
            .filter(|&i| recoveries.iter().any(|rs| !rs[i].recovered))
            .collect();
        say(&format!(
            "searching manoeuvres for {} failed state(s)",
            failed.len()
        ));
        let found = parallel_map(&failed, job.jobs, |_, &i| {
            manoeuvre::search(&track, &world, job, &list[i])
                .with_context(|| format!("manoeuvre search from state {i}"))
        })
        .into_iter()
        .collect::<Result<Vec<_>>>()?;
        let n = found.iter().filter(|m| m.is_some()).count();
        say(&format!("a manoeuvre recovers {n} of them"));
        for (&i, m) in failed.iter().zip(found) {
            searched[i] = Some(m);
        }
    }
    let summary = report::summarise(job, &track, &drive, &list, &grips, &recoveries, &searched);
    report::write(job, &track, &summary, &list, &grips, &recoveries, &searched)?;
    Ok(TakeoverCheck {
        summary,
        states: list,
        recoveries,
        manoeuvres: searched,
    })
}
