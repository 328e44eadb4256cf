//! The drivers in a small closed loop that does not need the world: a
//! dynamic bicycle with saturating tires (cornering stiffnesses unlike the
//! drivers' own model, to test robustness to model error), integrated at
//! 2 ms along core-built tracks with a 15 m hairpin and a chicane.

use bayesteer_sim::car::GRAVITY;
use bayesteer_sim::driver::{
    Action, Driver, LongitudinalParams, MpcDriver, MpcParams, Observation, PidDriver, PidParams,
    mph,
};
use bayesteer_sim::track::{Segment, Shape, SideStrips, Track, TrackSpec, Turn};

const DT: f64 = 0.002;

fn seg(name: &str, shape: Shape) -> Segment {
    Segment {
        name: name.into(),
        shape,
        steps: 1,
        left: SideStrips::constant(1.0, 3.0),
        right: SideStrips::constant(1.0, 3.0),
    }
}

fn arc(turn: Turn, r: f64, deg: f64) -> Shape {
    Shape::Arc {
        turn,
        radius: r,
        end_radius: r,
        angle: deg.to_radians(),
    }
}

fn straight(length: f64) -> Shape {
    Shape::Straight { length }
}

/// Two 200 m straights joined by two 15 m hairpins.
fn hairpins() -> Track {
    Track::new(TrackSpec {
        name: "hairpins".into(),
        origin: "test".into(),
        width: 11.0,
        closed: true,
        friction: 1.0,
        segments: vec![
            seg("s1", straight(200.0)),
            seg("h1", arc(Turn::Left, 15.0, 180.0)),
            seg("s2", straight(200.0)),
            seg("h2", arc(Turn::Left, 15.0, 180.0)),
        ],
    })
    .unwrap()
}

/// A rounded rectangle with a chicane (left, right, left) on both long sides.
fn chicanes() -> Track {
    let s_bend = |p: &str| {
        vec![
            seg(&format!("{p}a"), arc(Turn::Left, 40.0, 30.0)),
            seg(&format!("{p}b"), arc(Turn::Right, 40.0, 60.0)),
            seg(&format!("{p}c"), arc(Turn::Left, 40.0, 30.0)),
        ]
    };
    let mut segments = vec![seg("s1", straight(80.0))];
    segments.extend(s_bend("c1"));
    segments.extend([
        seg("s2", straight(80.0)),
        seg("t1", arc(Turn::Left, 20.0, 90.0)),
        seg("s3", straight(100.0)),
        seg("t2", arc(Turn::Left, 40.0, 90.0)),
        seg("s4", straight(80.0)),
    ]);
    segments.extend(s_bend("c2"));
    segments.extend([
        seg("s5", straight(80.0)),
        seg("t3", arc(Turn::Left, 20.0, 90.0)),
        seg("s6", straight(100.0)),
        seg("t4", arc(Turn::Left, 40.0, 90.0)),
    ]);
    let t = Track::new(TrackSpec {
        name: "chicanes".into(),
        origin: "test".into(),
        width: 12.0,
        closed: true,
        friction: 0.9,
        segments,
    })
    .unwrap();
    t.check_closure().unwrap();
    t
}

/// The toy car: state in world and body frames.
struct ToyCar {
    x: f64,
    y: f64,
    yaw: f64,
    vx: f64,
    vy: f64,
    r: f64,
    delta: f64,
    s: f64,
    time: f64,
}

/// What one lap gave.
#[derive(Debug)]
struct LapResult {
    crashed: bool,
    off_track_ticks: u64,
    mean_abs_track_pos: f64,
    lap_time: f64,
    max_speed: f64,
}

impl ToyCar {
    fn observe<'a>(&self, track: &'a Track) -> Observation<'a> {
        let p = track.project(self.x, self.y, self.s, 30.0);
        let angle = (p.heading - self.yaw + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        Observation {
            time: self.time,
            s: p.s,
            lateral: p.lateral,
            track_pos: 2.0 * p.lateral / track.width(),
            angle,
            speed: self.vx,
            lateral_speed: self.vy,
            yaw_rate: self.r,
            steer: self.delta / 21f64.to_radians(),
            scan: &[],
            track,
        }
    }

    fn step(&mut self, a: &Action, mu_surface: f64) {
        let (m, iz, la, lb) = (1150.0, 2300.0, 1.22, 1.42);
        let (cf, cr) = (75_000.0, 105_000.0);
        let lock = 21f64.to_radians();
        let rate = 360f64.to_radians() * DT;
        let target = a.steer * lock;
        self.delta += (target - self.delta).clamp(-rate, rate);
        let mu = 1.6 * mu_surface;
        let g = GRAVITY;
        let l = la + lb;
        let (fzf, fzr) = (m * g * lb / l, m * g * la / l);
        let v = self.vx.max(1.0);
        let drive = a.throttle * (6000.0f64).min(200_000.0 / v);
        let brake = a.brake * 0.9 * mu * m * g;
        let fxr = drive - 0.45 * brake;
        let fxf = -0.55 * brake;
        let alpha_f = (self.vy + la * self.r).atan2(v) - self.delta;
        let alpha_r = (self.vy - lb * self.r).atan2(v);
        let cap_f = ((mu * fzf).powi(2) - fxf.powi(2)).max(1.0).sqrt();
        let cap_r = ((mu * fzr).powi(2) - fxr.powi(2).min((mu * fzr).powi(2) * 0.99)).sqrt();
        let fyf = -cap_f * (cf * alpha_f / cap_f).tanh();
        let fyr = -cap_r * (cr * alpha_r / cap_r).tanh();
        let drag = 0.5 * 1.2 * 0.35 * 1.92 * self.vx * self.vx + 0.015 * m * g;
        let (sd, cd) = self.delta.sin_cos();
        let ax = (fxr + fxf * cd - fyf * sd - drag) / m + self.vy * self.r;
        let ay = (fyr + fyf * cd + fxf * sd) / m - self.vx * self.r;
        let rdot = (la * (fyf * cd + fxf * sd) - lb * fyr) / iz;
        self.vx = (self.vx + ax * DT).max(0.0);
        self.vy += ay * DT;
        self.r += rdot * DT;
        if self.vx < 0.5 {
            self.vy *= 0.9;
            self.r *= 0.9;
        }
        self.yaw += self.r * DT;
        let (sy, cy) = self.yaw.sin_cos();
        self.x += (self.vx * cy - self.vy * sy) * DT;
        self.y += (self.vx * sy + self.vy * cy) * DT;
        self.time += DT;
    }
}

fn lap(track: &Track, driver: &mut dyn Driver) -> LapResult {
    let p0 = track.pose_at(0.0);
    let mut car = ToyCar {
        x: p0.x,
        y: p0.y,
        yaw: p0.heading,
        vx: 15.0,
        vy: 0.0,
        r: 0.0,
        delta: 0.0,
        s: 0.0,
        time: 0.0,
    };
    driver.reset();
    let mut progress = 0.0;
    let (mut sum_tp, mut n, mut off, mut max_speed) = (0.0, 0u64, 0u64, 0.0f64);
    let max_ticks = (track.length() / 5.0 / DT) as u64;
    while progress < track.length() && n < max_ticks {
        let obs = car.observe(track);
        let act = driver.act(&obs);
        assert!((-1.0..=1.0).contains(&act.steer), "{act:?}");
        assert!((0.0..=1.0).contains(&act.throttle), "{act:?}");
        assert!((0.0..=1.0).contains(&act.brake), "{act:?}");
        car.step(&act, track.friction());
        let p = track.project(car.x, car.y, car.s, 30.0);
        progress += track.ds(car.s, p.s);
        car.s = p.s;
        let (wl, wr) = track.walls_at(p.s);
        if p.lateral > wl - 0.97 || -p.lateral > wr - 0.97 {
            return LapResult {
                crashed: true,
                off_track_ticks: off,
                mean_abs_track_pos: sum_tp / n.max(1) as f64,
                lap_time: car.time,
                max_speed,
            };
        }
        let tp = 2.0 * p.lateral / track.width();
        if tp.abs() > 1.0 {
            off += 1;
        }
        sum_tp += tp.abs();
        max_speed = max_speed.max(car.vx);
        n += 1;
    }
    LapResult {
        crashed: progress < track.length(),
        off_track_ticks: off,
        mean_abs_track_pos: sum_tp / n.max(1) as f64,
        lap_time: car.time,
        max_speed,
    }
}

fn pid(mph_speed: f64) -> PidDriver {
    PidDriver::new(PidParams {
        longitudinal: LongitudinalParams::with_cruise(mph(mph_speed)),
        ..PidParams::default()
    })
    .unwrap()
}

fn mpc(mph_speed: f64) -> MpcDriver {
    MpcDriver::new(MpcParams {
        longitudinal: LongitudinalParams::with_cruise(mph(mph_speed)),
        ..MpcParams::default()
    })
    .unwrap()
}

#[test]
fn both_drivers_lap_the_toy_tracks_and_mpc_tracks_closer() {
    for track in [hairpins(), chicanes()] {
        for speed in [40.0, 50.0, 60.0, 70.0] {
            let rp = lap(&track, &mut pid(speed));
            let mut m = mpc(speed);
            let rm = lap(&track, &mut m);
            eprintln!(
                "{} {speed} mph: pid {rp:?}\n    mpc {rm:?} fallbacks {} solves {}",
                track.name(),
                m.fallbacks(),
                m.solves()
            );
            for r in [&rp, &rm] {
                assert!(!r.crashed, "{} at {speed} mph: {r:?}", track.name());
                assert_eq!(
                    r.off_track_ticks,
                    0,
                    "{} at {speed} mph: {r:?}",
                    track.name()
                );
                assert!(r.max_speed < mph(speed) + 1.0, "{r:?}");
                // No lap faster than the cruise speed allows.
                assert!(r.lap_time > track.length() / (mph(speed) + 1.0), "{r:?}");
            }
            assert_eq!(m.fallbacks(), 0, "{:?}", m.last_failure());
            assert!(
                rm.mean_abs_track_pos < rp.mean_abs_track_pos,
                "{} at {speed} mph: mpc {} vs pid {}",
                track.name(),
                rm.mean_abs_track_pos,
                rp.mean_abs_track_pos
            );
        }
    }
}
