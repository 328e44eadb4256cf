//! Sensor health driven through the supervisor with scripted scans: an
//! impossible scan hands over on its own tick whatever the uncertainty, the
//! wheel stays with the safety driver while scans stay impossible, and it
//! goes back only after `off` clear ticks with a working sensor.

use bayesteer_supervisor::{
    Mode, Reason, ScanFault, SensorHealth, Supervisor, SupervisorConfig, TickOutcome,
};

/// No spread: `std:0.1` never holds, so only the sensor can hand over.
const NARROW: [f64; 2] = [0.2, 0.2];

/// Feeds `scan` at tick `t` the way a drive does: the check first, the
/// samples only for a possible scan.
fn tick(sup: &mut Supervisor, health: &SensorHealth, t: u64, scan: &[f32]) -> TickOutcome {
    match health.check(scan) {
        Some(fault) => sup.sensor_fault(t, t as f64, fault).unwrap(),
        None => sup.tick(t, t as f64, &NARROW).unwrap(),
    }
}

#[test]
fn every_impossible_scan_hands_over_on_its_first_tick() {
    let health = SensorHealth::new(3, 200.0).unwrap();
    let good = [10.0f32, 20.0, 30.0];
    let cases: [(&[f32], ScanFault); 5] = [
        (&[], ScanFault::Missing),
        (&[1.0, f32::NAN, 2.0], ScanFault::NonFinite { beam: 1 }),
        (&[1.0, 2.0, 250.0], ScanFault::BeyondRange { beam: 2 }),
        (&[-1.0, 2.0, 3.0], ScanFault::Negative { beam: 0 }),
        (&[1.0, 2.0], ScanFault::WrongLength { got: 2, want: 3 }),
    ];
    for (bad, fault) in cases {
        let config = SupervisorConfig {
            trigger: "std:0.1".parse().unwrap(),
            on_ticks: 50,
            off_ticks: 3,
            ..SupervisorConfig::default()
        };
        let mut sup = Supervisor::new(config).unwrap();
        for t in 0..10 {
            assert_eq!(tick(&mut sup, &health, t, &good).mode, Mode::Autonomous);
        }
        let out = tick(&mut sup, &health, 10, bad);
        assert_eq!(out.mode, Mode::Manual, "{fault}");
        assert_eq!(out.sensor, Some(fault));
        let e = out.event.expect("a handover on the bad tick");
        assert_eq!((e.tick, e.reason), (10, Reason::Sensor { fault }));
        // Still broken: the safety driver keeps the wheel.
        for t in 11..20 {
            assert_eq!(tick(&mut sup, &health, t, bad).mode, Mode::Manual);
        }
        // Working again: back after off = 3 clear ticks.
        let modes: Vec<Mode> = (20..23)
            .map(|t| tick(&mut sup, &health, t, &good).mode)
            .collect();
        assert_eq!(modes, [Mode::Manual, Mode::Manual, Mode::Autonomous]);
        let s = sup.finish(22, 22.0).unwrap();
        assert_eq!(s.handover_count, 1);
        assert_eq!(s.handovers[0].reason, Reason::Sensor { fault });
        assert_eq!(s.sensor_fault_ticks, 10);
        assert_eq!(s.ticks, 23);
        assert_eq!(s.mean_std, Some(0.0), "bad ticks are not in the std totals");
    }
}

#[test]
fn the_off_track_scan_is_not_a_fault() {
    let health = SensorHealth::new(19, 200.0).unwrap();
    assert_eq!(health.check(&[-1.0; 19]), None);
}

#[test]
fn the_reason_goes_into_json_by_name() {
    let r = Reason::Sensor {
        fault: ScanFault::NonFinite { beam: 9 },
    };
    let j = serde_json::to_value(r).unwrap();
    assert_eq!(j["kind"], "sensor");
    assert_eq!(j["fault"]["fault"], "non_finite");
    assert_eq!(j["fault"]["beam"], 9);
}
