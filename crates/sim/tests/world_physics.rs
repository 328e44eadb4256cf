//! The world: wall crashes and no tunnelling up to 90 m/s, off-track time,
//! laps that count only when the whole track was driven, a self-crossing
//! track whose other level never takes part, and bad inputs.

use bayesteer_sim::SimError;
use bayesteer_sim::driver::Action;
use bayesteer_sim::track::{Segment, Shape, SideStrips, Track, TrackSpec, Turn};
use bayesteer_sim::world::{World, WorldParams};
use line_follower::follow;
use std::f64::consts::{FRAC_PI_2, PI};

fn seg(name: &str, shape: Shape) -> Segment {
    Segment::new(name, shape, SideStrips::constant(1.0, 2.0))
}

fn track(closed: bool, segments: Vec<Segment>) -> Track {
    Track::new(TrackSpec::in_code("test", 10.0, closed, segments)).unwrap()
}

/// A 2 km straight, walls 8 m either side of the centreline.
fn straight() -> Track {
    track(false, vec![seg("s", Shape::straight(2000.0))])
}

fn stadium() -> Track {
    let strips = SideStrips::constant(1.0, 2.0);
    Track::new(TrackSpec::stadium(150.0, 50.0, 10.0, strips)).unwrap()
}

/// A figure eight: the second straight crosses the first at (100, 0), at
/// s = 100 and s = 771 m.
fn figure_eight() -> Track {
    track(
        true,
        vec![
            seg("s1", Shape::straight(200.0)),
            seg("a1", Shape::arc(Turn::Left, 100.0, 270.0)),
            seg("s2", Shape::straight(200.0)),
            seg("a2", Shape::arc(Turn::Right, 100.0, 270.0)),
        ],
    )
}

use crate::line_follower;

const COAST: Action = Action {
    steer: 0.0,
    throttle: 0.0,
    brake: 0.0,
};

#[test]
fn straight_into_a_wall_at_20_ms_crashes() {
    let mut w = World::new(straight(), WorldParams::default()).unwrap();
    w.reset(500.0, 0.0, FRAC_PI_2 * 0.5, 20.0).unwrap();
    let mut crash = None;
    let mut left_track = false;
    for _ in 0..1000 {
        let ev = w.step(COAST).unwrap();
        left_track |= ev.left_track;
        if let Some(c) = ev.crash {
            crash = Some(c);
            break;
        }
    }
    let c = crash.expect("no crash");
    assert!(c.left, "{c:?}");
    assert!((c.speed - 20.0).abs() < 1.0, "{c:?}");
    assert!((c.s - 500.0 - 8.0).abs() < 3.0, "{c:?}");
    assert!(w.crashed() && left_track && w.is_off_track());
    assert!(w.time_off_track() > 0.0);
}

#[test]
fn no_tunnelling_up_to_90_ms() {
    for &speed in &[20.0, 45.0, 70.0, 90.0] {
        for &angle in &[0.15, 0.6, FRAC_PI_2] {
            for side in [1.0, -1.0] {
                let mut w = World::new(straight(), WorldParams::default()).unwrap();
                w.reset(300.0, 0.0, side * angle, speed).unwrap();
                let mut crashed = false;
                for _ in 0..3000 {
                    crashed |= w.step(COAST).unwrap().crash.is_some();
                    // The centre can come at most half a car length
                    // (diagonal) closer than the wall at 8 m.
                    assert!(
                        w.lateral().abs() < 8.0,
                        "through the wall at {speed} m/s, angle {angle}: lateral {}",
                        w.lateral()
                    );
                }
                assert!(crashed, "no crash at {speed} m/s angle {angle}");
            }
        }
    }
}

#[test]
fn laps_count_only_when_the_whole_track_was_driven() {
    let t = stadium();
    let l = t.length();
    let mut w = World::new(t, WorldParams::default()).unwrap();
    // Start 60 m before the line: crossing it is not a lap.
    w.reset(l - 60.0, 0.0, 0.0, 20.0).unwrap();
    let mut crossings = 0;
    let mut laps = Vec::new();
    while w.time() < 90.0 && laps.len() < 2 {
        let ev = w.step(follow(&w, 20.0)).unwrap();
        assert!(ev.crash.is_none() && !ev.off_track, "{ev:?} at s {}", w.s());
        crossings += ev.crossed_line as u32;
        if let Some(lap) = ev.lap {
            laps.push(lap);
        }
    }
    assert_eq!(laps.len(), 2, "crossings {crossings}");
    assert_eq!(crossings, 3);
    assert_eq!(w.laps(), 2);
    for lap in &laps {
        assert!((lap.time - l / 20.0).abs() < 1.5, "{lap:?}");
        assert!((lap.distance - l).abs() < 10.0, "{lap:?}");
    }
}

#[test]
fn driving_backwards_across_the_line_is_no_lap() {
    let t = stadium();
    let l = t.length();
    let mut w = World::new(t, WorldParams::default()).unwrap();
    // Facing backwards 20 m past the line: drive back across it and on.
    w.reset(20.0, 0.0, PI, 10.0).unwrap();
    for _ in 0..2000 {
        let ev = w.step(COAST).unwrap();
        assert!(ev.lap.is_none() && !ev.crossed_line);
    }
    assert!(w.progress() < -10.0, "{}", w.progress());
    assert!(w.s() > l - 20.0);
}

#[test]
fn the_crossing_road_never_takes_part() {
    let t = figure_eight();
    let mut w = World::new(t, WorldParams::default()).unwrap();
    // Straight through the crossing at (100, 0) at 30 m/s.
    w.reset(20.0, 0.0, 0.0, 30.0).unwrap();
    while w.s() < 180.0 {
        let ev = w
            .step(Action {
                steer: 0.0,
                throttle: 0.2,
                brake: 0.0,
            })
            .unwrap();
        assert!(ev.crash.is_none(), "hit a wall at s {}", w.s());
        assert!(w.lateral().abs() < 0.5);
        if (59.0..61.0).contains(&w.s()) {
            // Beam 0 reads to the outer edge of the first arc
            // (x = 200 + sqrt(105^2 - 100^2)), not to the crossing road.
            let x = w.pose().x;
            let want = 200.0 + (105.0f64 * 105.0 - 100.0 * 100.0).sqrt() - x;
            let r = w.scan()[9] as f64;
            assert!((r - want).abs() < 0.05, "beam 0 reads {r}, want {want}");
        }
    }
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    let mut w = World::new(straight(), WorldParams::default()).unwrap();
    w.reset(100.0, 0.0, 0.0, 10.0).unwrap();
    let before = w.state_bytes();
    let bad = [
        Action {
            steer: f64::NAN,
            ..COAST
        },
        Action {
            steer: 1.5,
            ..COAST
        },
        Action {
            throttle: -0.1,
            ..COAST
        },
        Action {
            brake: 2.0,
            ..COAST
        },
        Action {
            throttle: f64::INFINITY,
            ..COAST
        },
    ];
    for a in bad {
        match w.step(a) {
            Err(SimError::InvalidAction(m)) => assert!(!m.is_empty()),
            other => panic!("{a:?} gave {other:?}"),
        }
    }
    assert_eq!(
        w.state_bytes(),
        before,
        "a rejected action changed the state"
    );
    for (s, lat, h, v, needle) in [
        (100.0, 6.0, 0.0, 0.0, "lateral"),
        (-5.0, 0.0, 0.0, 0.0, "s"),
        (2100.0, 0.0, 0.0, 0.0, "s"),
        (f64::NAN, 0.0, 0.0, 0.0, "s"),
        (100.0, 0.0, 4.0, 0.0, "heading_error"),
        (100.0, 0.0, 0.0, -3.0, "speed"),
    ] {
        let e = w.reset(s, lat, h, v).unwrap_err().to_string();
        assert!(e.contains(needle), "{e}");
    }
    let params = WorldParams {
        dt: 0.0,
        ..WorldParams::default()
    };
    assert!(
        World::new(straight(), params)
            .unwrap_err()
            .to_string()
            .contains("dt")
    );
    let mut params = WorldParams::default();
    params.lidar.angles_deg.clear();
    assert!(
        World::new(straight(), params)
            .unwrap_err()
            .to_string()
            .contains("no beams")
    );
    let mut params = WorldParams::default();
    params.lidar.range = -1.0;
    assert!(
        World::new(straight(), params)
            .unwrap_err()
            .to_string()
            .contains("range")
    );
}

#[test]
fn steering_is_rate_limited_and_observation_is_consistent() {
    let mut w = World::new(straight(), WorldParams::default()).unwrap();
    w.reset(100.0, 1.0, 0.1, 10.0).unwrap();
    w.step(Action {
        steer: 1.0,
        ..COAST
    })
    .unwrap();
    // 360 deg/s over 2 ms is 0.72 deg of a 21 deg lock.
    let want = 2.0 * PI * 0.002 / 0.3665;
    assert!((w.steer() - want).abs() < 1e-12, "{}", w.steer());
    let o = w.observation();
    assert_eq!(o.scan.len(), 19);
    assert!((o.track_pos - 2.0 * o.lateral / 10.0).abs() < 1e-12);
    assert!((o.angle + 0.1).abs() < 0.01, "{}", o.angle);
    assert!(o.scan[0] > 5.0 && o.scan[18] > 3.0);
}

/// A state handed over mid-drive: the car moves as it was left (sideslip,
/// yaw rate, wheel angle), and a state that is not one is refused by name.
#[test]
fn a_moving_state_is_restored_and_bad_ones_are_named() {
    use bayesteer_sim::car::BodyVelocity;
    let mut w = World::new(stadium(), WorldParams::default()).unwrap();
    let v = BodyVelocity {
        u: 20.0,
        v: -0.8,
        r: 0.25,
    };
    w.reset_moving(30.0, 1.5, 0.1, v, -0.4).unwrap();
    let got = w.velocity();
    assert!((got.u - 20.0).abs() < 1e-4, "{got:?}");
    assert!((got.v + 0.8).abs() < 1e-4, "{got:?}");
    assert!((got.r - 0.25).abs() < 1e-5, "{got:?}");
    assert!((w.steer() + 0.4).abs() < 1e-12);
    assert!((w.lateral() - 1.5).abs() < 1e-6 && (w.angle() + 0.1).abs() < 1e-6);
    // The yaw rate acts: the heading turns left at about r.
    let before = w.pose().yaw;
    for _ in 0..10 {
        w.step(Action {
            steer: -0.4,
            throttle: 0.0,
            brake: 0.0,
        })
        .unwrap();
    }
    assert!(
        w.pose().yaw - before > 0.2 * 0.25 * 0.02,
        "the yaw rate did not act"
    );
    for (state, named) in [
        ((30.0, 9.0, 0.0, 0.0, 0.0), "lateral"),
        ((30.0, 0.0, 0.0, f64::NAN, 0.0), "yaw rate"),
        ((30.0, 0.0, 0.0, 0.0, 1.5), "steer"),
        ((f64::NAN, 0.0, 0.0, 0.0, 0.0), "s"),
    ] {
        let (s, lat, head, r, steer) = state;
        let e = w
            .reset_moving(s, lat, head, BodyVelocity { u: 20.0, v: 0.0, r }, steer)
            .unwrap_err()
            .to_string();
        assert!(e.contains(named), "{named}: {e}");
    }
}
