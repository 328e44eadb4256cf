//! The drivers in the real world: full laps of every project track and,
//! when `BAYESTEER_TORCS_DIR` is set, of every TORCS track in that folder
//! (CI: ../shared/torcs, the paper's five roads and nine ovals), at cruise
//! speeds of 40, 50, 60 and 70 mph, with no crash, no time off the main
//! track, and the MPC closer to the centreline than the PID. A test per
//! group of tracks; `--nocapture` prints each lap's row.
//! `BAYESTEER_REQUIRE_TORCS=1` makes a missing TORCS folder a failure
//! instead of a skip.

use crate::driver_common;

use std::sync::Arc;

use bayesteer_sim::driver::Driver;
use bayesteer_sim::track::{Track, builtin, catalog, torcs};
use bayesteer_sim::world::{World, WorldParams};
use driver_common::drivers_for;

/// What one lap gave.
#[derive(Debug, Clone)]
struct LapStats {
    track: String,
    driver: String,
    mph: f64,
    /// Arc length of the first crash, m.
    crash_at: Option<f64>,
    /// Time spent with |trackPos| > 1, s.
    off_track: f64,
    mean_abs_tp: f64,
    max_abs_tp: f64,
    /// None when the lap did not finish.
    lap_time: Option<f64>,
    fallbacks: u64,
    solves: u64,
}

impl LapStats {
    fn ok(&self) -> bool {
        self.crash_at.is_none() && self.off_track == 0.0 && self.lap_time.is_some()
    }

    fn row(&self) -> String {
        format!(
            "| {} | {} | {} | {} | {:.3} | {:.4} | {:.3} | {} | {} |",
            self.track,
            self.mph,
            self.driver,
            self.crash_at
                .map_or("no".into(), |s| format!("at s={s:.0}")),
            self.off_track,
            self.mean_abs_tp,
            self.max_abs_tp,
            self.lap_time.map_or("-".into(), |t| format!("{t:.2}")),
            if self.driver == "mpc" {
                format!("{}/{}", self.fallbacks, self.solves)
            } else {
                "-".into()
            },
        )
    }
}

const HEADER: &str = "| track | mph | driver | crash | off-track s | mean abs trackPos | max abs trackPos | lap time s | fallbacks/solves |\n|---|---|---|---|---|---|---|---|---|";

fn world(track: &Arc<Track>) -> World {
    World::new(Arc::clone(track), WorldParams::default()).expect("world")
}

/// One lap from the start line, starting at 10 m/s.
fn lap(track: &Arc<Track>, driver: &mut dyn Driver, mph_speed: f64) -> LapStats {
    let mut w = world(track);
    w.reset(0.0, 0.0, 0.0, 10.0).expect("reset");
    driver.reset();
    let (mut sum, mut n, mut max_tp) = (0.0, 0u64, 0.0f64);
    let mut crash_at = None;
    let mut lap_time = None;
    let limit = track.length() / 4.0 + 30.0;
    while w.time() < limit {
        let action = {
            let obs = w.observation();
            driver.act(&obs)
        };
        let ev = w.step(action).expect("the driver's action is in range");
        let tp = w.track_pos().abs();
        sum += tp;
        n += 1;
        max_tp = max_tp.max(tp);
        if let Some(c) = ev.crash {
            crash_at = Some(c.s);
            break;
        }
        if let Some(l) = ev.lap {
            lap_time = Some(l.time);
            break;
        }
        if ev.reached_end {
            lap_time = Some(w.time());
            break;
        }
    }
    LapStats {
        track: track.name().to_string(),
        driver: driver.name().to_string(),
        mph: mph_speed,
        crash_at,
        off_track: w.time_off_track(),
        mean_abs_tp: sum / n.max(1) as f64,
        max_abs_tp: max_tp,
        lap_time,
        fallbacks: 0,
        solves: 0,
    }
}

/// Both drivers on `track` at `mph_speed`: (pid, mpc).
fn both(track: &Arc<Track>, mph_speed: f64) -> (LapStats, LapStats) {
    let (mut pid, mut mpc) = drivers_for(&WorldParams::default(), mph_speed, None);
    let p = lap(track, &mut pid, mph_speed);
    let mut m = lap(track, &mut mpc, mph_speed);
    m.fallbacks = mpc.fallbacks();
    m.solves = mpc.solves();
    (p, m)
}

/// Failures of one (pid, mpc) pair, as messages.
fn check(p: &LapStats, m: &LapStats) -> Vec<String> {
    let mut bad = Vec::new();
    for r in [p, m] {
        if !r.ok() {
            bad.push(format!("{} failed: {}", r.driver, r.row()));
        }
    }
    if m.mean_abs_tp >= p.mean_abs_tp {
        bad.push(format!(
            "{} at {} mph: mpc mean |trackPos| {:.4} is not below pid's {:.4}",
            m.track, m.mph, m.mean_abs_tp, p.mean_abs_tp
        ));
    }
    bad
}

/// The shared TORCS tracks of `category` (`road`, `oval`) whose folder
/// name `keep` keeps, or None (skip) when no TORCS folder is set.
fn torcs_tracks(category: &str, keep: fn(&str) -> bool) -> Option<Vec<Arc<Track>>> {
    let dir = std::env::var_os("BAYESTEER_TORCS_DIR").filter(|v| !v.is_empty());
    let required = std::env::var("BAYESTEER_REQUIRE_TORCS").is_ok_and(|v| v == "1");
    let Some(dir) = dir else {
        assert!(
            !required,
            "BAYESTEER_REQUIRE_TORCS=1 but BAYESTEER_TORCS_DIR is not set"
        );
        eprintln!("BAYESTEER_TORCS_DIR not set: skipping the TORCS tracks");
        return None;
    };
    let tracks: Vec<Arc<Track>> = torcs::installed()
        .into_iter()
        .filter(|e| e.category == category && keep(&e.name))
        .map(|e| {
            let name = e.full_name();
            Arc::new(catalog::load_track(&name).unwrap_or_else(|err| panic!("{name}: {err}")))
        })
        .collect();
    assert!(
        !tracks.is_empty(),
        "no {category} track in {}",
        dir.display()
    );
    Some(tracks)
}

fn project_tracks() -> Vec<Arc<Track>> {
    builtin::names()
        .into_iter()
        .map(|n| Arc::new(catalog::load_track(n).expect("project track")))
        .collect()
}

/// Both drivers on every track at every speed; a table row per lap.
fn run(tracks: &[Arc<Track>], speeds: &[f64]) {
    let mut bad = Vec::new();
    println!("{HEADER}");
    for t in tracks {
        for &v in speeds {
            let (p, m) = both(t, v);
            println!("{}\n{}", p.row(), m.row());
            bad.extend(check(&p, &m));
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// The matrix's cruise speeds, mph.
const SPEEDS: [f64; 4] = [40.0, 50.0, 60.0, 70.0];

// The matrix, a test per group of tracks so that the harness runs them
// side by side on two threads. The harness starts them in name order and
// hands the next to the first thread free, so the names put the longest
// first (of CPU in the test profile: Spring 152 s, the ovals 182 s in two
// halves, the other roads 107 s, the project's tracks 85 s): Spring and
// the roads on one thread, the ovals and the project's on the other.

/// Whether a TORCS oval's folder name is in the first half of the
/// alphabet's ovals (a- to e-speedway) or the second.
fn first_ovals(name: &str) -> bool {
    name < "e-track"
}

#[test]
fn laps_1_of_spring_at_40_to_70_mph() {
    if let Some(tracks) = torcs_tracks("road", |n| n == "spring") {
        run(&tracks, &SPEEDS);
    }
}

#[test]
fn laps_2_of_the_ovals_a_to_e_speedway_at_40_to_70_mph() {
    if let Some(tracks) = torcs_tracks("oval", first_ovals) {
        run(&tracks, &SPEEDS);
    }
}

#[test]
fn laps_3_of_the_other_ovals_at_40_to_70_mph() {
    if let Some(tracks) = torcs_tracks("oval", |n| !first_ovals(n)) {
        run(&tracks, &SPEEDS);
    }
}

#[test]
fn laps_4_of_the_roads_but_spring_at_40_to_70_mph() {
    if let Some(tracks) = torcs_tracks("road", |n| n != "spring") {
        run(&tracks, &SPEEDS);
    }
}

#[test]
fn laps_5_of_the_project_tracks_at_40_to_70_mph() {
    run(&project_tracks(), &SPEEDS);
}
