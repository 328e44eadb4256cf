//! The drivers' parts on their own: the speed envelope of the shared
//! longitudinal control, parameter checks, action ranges, and the MPC's
//! fallback to the PID when a solve fails.

use bayesteer_sim::car::GRAVITY;
use bayesteer_sim::driver::{
    Driver, LongitudinalParams, MpcDriver, MpcParams, Observation, PidDriver, PidParams,
    SpeedController, mph,
};
use bayesteer_sim::track::{SideStrips, Track, TrackSpec};

/// A 300 m straight, then a 20 m-radius left hairpin, then a straight back
/// and a 20 m hairpin home.
fn track() -> Track {
    let strips = SideStrips::constant(1.0, 2.0);
    Track::new(TrackSpec::stadium(300.0, 20.0, 12.0, strips)).unwrap()
}

fn obs(track: &Track, time: f64, s: f64, lateral: f64, speed: f64) -> Observation<'_> {
    Observation {
        time,
        s,
        lateral,
        track_pos: 2.0 * lateral / track.width(),
        angle: 0.0,
        speed,
        lateral_speed: 0.0,
        yaw_rate: 0.0,
        steer: 0.0,
        scan: &[],
        track,
    }
}

#[test]
fn target_speed_is_cruise_far_from_curves_and_the_curve_speed_in_them() {
    let t = track();
    let p = LongitudinalParams::default();
    let c = SpeedController::new(p).unwrap();
    // Far from the hairpin: the cruise speed.
    assert_eq!(c.target_speed(&t, 10.0, p.cruise_speed), p.cruise_speed);
    // In the hairpin: sqrt(margin * mu * g * R).
    let vc = (p.lateral_margin * p.tire_friction * GRAVITY * 20.0).sqrt();
    let inside = c.target_speed(&t, 320.0, vc);
    assert!((inside - vc).abs() < 1e-9, "{inside} vs {vc}");
    // Before it: the braking envelope sqrt(vc^2 + 2 b mu g d), d shortened
    // by the lead distance.
    let (s, v) = (270.0, 20.0);
    let d = 300.0 - s - p.lead_time * v;
    let env = (vc * vc + 2.0 * p.brake_margin * p.tire_friction * GRAVITY * d).sqrt();
    let before = c.target_speed(&t, s, v);
    assert!(
        (before - env.min(p.cruise_speed)).abs() < 1e-9,
        "{before} vs {env}"
    );
    assert!(before < p.cruise_speed && before > vc);
}

#[test]
fn speed_control_throttles_below_target_and_brakes_above() {
    let t = track();
    let mut c = SpeedController::new(LongitudinalParams::with_cruise(mph(60.0))).unwrap();
    let (th, br) = c.longitudinal(&obs(&t, 0.0, 10.0, 0.0, 10.0));
    assert!(th > 0.0 && br == 0.0, "{th} {br}");
    c.reset();
    let (th, br) = c.longitudinal(&obs(&t, 0.0, 290.0, 0.0, 30.0));
    assert!(th == 0.0 && br > 0.0, "{th} {br}");
}

#[test]
fn bad_parameters_are_errors_naming_the_parameter() {
    let e = PidDriver::new(PidParams {
        kp_pos: f64::NAN,
        ..PidParams::default()
    })
    .unwrap_err();
    assert!(e.to_string().contains("PidParams.kp_pos"), "{e}");
    let e = SpeedController::new(LongitudinalParams {
        lateral_margin: 1.5,
        ..Default::default()
    })
    .unwrap_err();
    assert!(e.to_string().contains("lateral_margin"), "{e}");
    for (params, name) in [
        (
            MpcParams {
                horizon: 0,
                ..Default::default()
            },
            "horizon",
        ),
        (
            MpcParams {
                solve_every: 0,
                ..Default::default()
            },
            "solve_every",
        ),
        (
            MpcParams {
                block: 50,
                ..Default::default()
            },
            "block",
        ),
        (
            MpcParams {
                weight_steer_rate: 0.0,
                ..Default::default()
            },
            "weight_steer_rate",
        ),
        (
            MpcParams {
                step: -0.1,
                ..Default::default()
            },
            "step",
        ),
        (
            MpcParams {
                yaw_rate_factor: f64::NAN,
                ..Default::default()
            },
            "yaw_rate_factor",
        ),
    ] {
        let e = MpcDriver::new(params).unwrap_err();
        assert!(e.to_string().contains(name), "{e}");
    }
}

#[test]
fn actions_stay_in_range_far_off_the_line() {
    let t = track();
    let mut pid = PidDriver::new(PidParams::default()).unwrap();
    let mut mpc = MpcDriver::new(MpcParams::default()).unwrap();
    for (i, lateral) in [-7.0, -3.0, 0.0, 3.0, 7.0].into_iter().enumerate() {
        for s in [0.0, 295.0, 330.0] {
            let o = obs(&t, i as f64, s, lateral, 30.0);
            for a in [pid.act(&o), mpc.act(&o)] {
                assert!((-1.0..=1.0).contains(&a.steer), "{a:?}");
                assert!((0.0..=1.0).contains(&a.throttle), "{a:?}");
                assert!((0.0..=1.0).contains(&a.brake), "{a:?}");
            }
        }
    }
    // Far left steers right, far right steers left.
    assert!(pid.act(&obs(&t, 10.0, 10.0, 5.0, 20.0)).steer < 0.0);
    assert!(pid.act(&obs(&t, 11.0, 10.0, -5.0, 20.0)).steer > 0.0);
    mpc.reset();
    assert!(mpc.act(&obs(&t, 0.0, 10.0, 5.0, 20.0)).steer < 0.0);
    mpc.reset();
    assert!(mpc.act(&obs(&t, 0.0, 10.0, -5.0, 20.0)).steer > 0.0);
    assert_eq!(mpc.fallbacks(), 0, "{:?}", mpc.last_failure());
}

#[test]
fn a_failed_solve_falls_back_to_the_pid_and_is_counted() {
    let t = track();
    // One interior-point iteration is never enough: every solve fails.
    let params = MpcParams {
        max_iterations: 1,
        ..Default::default()
    };
    let mut mpc = MpcDriver::new(params).unwrap();
    let mut pid = PidDriver::new(PidParams {
        longitudinal: params.longitudinal,
        ..params.fallback
    })
    .unwrap();
    for k in 0..5 {
        let o = obs(&t, 0.002 * k as f64, 10.0, 2.0, 20.0);
        let a = mpc.act(&o);
        assert_eq!(a, pid.act(&o), "tick {k}");
    }
    assert_eq!(mpc.fallbacks(), 5);
    assert_eq!(mpc.failures(), 5);
    assert!(
        mpc.last_failure().unwrap().contains("MaxIterations"),
        "{:?}",
        mpc.last_failure()
    );
    // A non-finite observation is a failure too, not a panic.
    let mut mpc = MpcDriver::new(MpcParams::default()).unwrap();
    let a = mpc.act(&obs(&t, 0.0, 10.0, f64::NAN, 20.0));
    assert!(a.steer.is_finite());
    assert_eq!(mpc.fallbacks(), 1);
}
