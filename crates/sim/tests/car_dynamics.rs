//! Physical checks of the car in the world: steady-state cornering radius
//! against the linear bicycle model, saturation near mu * g, 0-100 km/h,
//! braking distance, low-speed soundness and bad car parameters.

use bayesteer_sim::car::{CarParams, GRAVITY, steady_state_radius};
use bayesteer_sim::driver::Action;
use bayesteer_sim::track::{Segment, Shape, SideStrips, Track, TrackSpec};
use bayesteer_sim::world::{World, WorldParams};

/// A straight 2 km wide and 6 km long: room to drive circles on.
fn plain() -> Track {
    Track::new(TrackSpec {
        name: "plain".into(),
        origin: "test".into(),
        width: 2000.0,
        closed: false,
        friction: 1.0,
        segments: vec![Segment {
            name: "s".into(),
            shape: Shape::Straight { length: 6000.0 },
            steps: 1,
            left: SideStrips::default(),
            right: SideStrips::default(),
        }],
    })
    .unwrap()
}

fn world() -> World {
    World::new(plain(), WorldParams::default()).unwrap()
}

/// Throttle or brake holding the forward speed at `target`.
fn hold(w: &World, target: f64, steer: f64) -> Action {
    let e = target - w.velocity().u;
    Action {
        steer,
        throttle: (3.0 * e).clamp(0.0, 1.0),
        brake: (-3.0 * e).clamp(0.0, 1.0),
    }
}

#[test]
fn steady_state_radius_matches_the_bicycle_model() {
    let p = CarParams::default();
    for &(speed, delta) in &[(15.0, 0.05), (10.0, 0.1), (20.0, 0.03)] {
        let mut w = world();
        w.reset(3000.0, 0.0, 0.0, speed).unwrap();
        let steer = delta / p.steer_lock;
        let mut radii = Vec::new();
        for i in 0..15_000 {
            let a = hold(&w, speed, steer);
            w.step(a).unwrap();
            if i >= 12_500 {
                let v = w.velocity();
                radii.push(v.u.hypot(v.v) / v.r);
            }
        }
        let r = radii.iter().sum::<f64>() / radii.len() as f64;
        let v = w.velocity();
        let want = steady_state_radius(&p, v.u, delta);
        eprintln!("speed {speed} delta {delta}: radius {r:.2} m, model {want:.2} m");
        assert!((v.u - speed).abs() < 0.3, "speed {}", v.u);
        assert!(
            ((r - want) / want).abs() < 0.05,
            "speed {speed} delta {delta}: radius {r} m, bicycle model {want} m"
        );
    }
}

#[test]
fn lateral_acceleration_saturates_near_mu_g() {
    let p = CarParams::default();
    let mu_g = p.tire_friction * GRAVITY;
    let mut w = world();
    w.reset(3000.0, 0.0, 0.0, 30.0).unwrap();
    let mut lat_acc = Vec::new();
    let mut worst_total: f64 = 0.0;
    let dt = w.params().dt;
    // Full lock, coasting (throttle would use up the rear's grip).
    for i in 0..600 {
        let (vx0, vy0) = w.world_velocity();
        let a = Action {
            steer: 1.0,
            throttle: 0.0,
            brake: 0.0,
        };
        w.step(a).unwrap();
        let (vx1, vy1) = w.world_velocity();
        let (ax, ay) = ((vx1 - vx0) / dt, (vy1 - vy0) / dt);
        worst_total = worst_total.max(ax.hypot(ay));
        if i >= 150 {
            let sp = vx1.hypot(vy1);
            lat_acc.push((ax * -vy1 + ay * vx1).abs() / sp);
        }
    }
    let mean = lat_acc.iter().sum::<f64>() / lat_acc.len() as f64;
    eprintln!("lateral {mean:.2} m/s^2, peak total {worst_total:.2}, mu g {mu_g:.2}");
    assert!(
        mean > 0.85 * mu_g && mean <= 1.0 * mu_g,
        "lateral acceleration {mean} m/s^2 vs mu g {mu_g}"
    );
    // Tires never give more than mu * m * g; drag adds a little.
    assert!(
        worst_total < 1.03 * mu_g,
        "total acceleration {worst_total}"
    );
}

#[test]
fn zero_to_100_kmh_in_a_believable_time() {
    let mut w = world();
    w.reset(100.0, 0.0, 0.0, 0.0).unwrap();
    let full = Action {
        steer: 0.0,
        throttle: 1.0,
        brake: 0.0,
    };
    while w.velocity().u < 100.0 / 3.6 {
        w.step(full).unwrap();
        assert!(w.time() < 20.0, "never reached 100 km/h");
    }
    let t = w.time();
    eprintln!("0-100 km/h in {t:.2} s");
    assert!((4.0..=8.0).contains(&t), "0-100 km/h in {t} s");
    // Top speed a little under 90 m/s.
    w.reset(100.0, 0.0, 0.0, 85.0).unwrap();
    for _ in 0..10_000 {
        w.step(full).unwrap();
    }
    let top = w.velocity().u;
    eprintln!("top speed {top:.1} m/s");
    assert!((80.0..92.0).contains(&top), "top speed {top}");
}

#[test]
fn braking_from_100_kmh_stops_in_a_believable_distance() {
    let mut w = world();
    w.reset(100.0, 0.0, 0.0, 100.0 / 3.6).unwrap();
    let x0 = w.pose().x;
    let brake = Action {
        steer: 0.0,
        throttle: 0.0,
        brake: 1.0,
    };
    while w.velocity().u > 0.01 {
        w.step(brake).unwrap();
        assert!(w.time() < 10.0, "never stopped");
    }
    let d = w.pose().x - x0;
    eprintln!("100-0 km/h in {d:.1} m, {:.2} s", w.time());
    assert!((20.0..=45.0).contains(&d), "stopping distance {d} m");
    // And it stays put: no creeping or chatter at rest.
    for _ in 0..2000 {
        w.step(brake).unwrap();
    }
    assert!(w.speed() < 1e-3, "speed at rest {}", w.speed());
    assert!(w.velocity().r.abs() < 1e-3);
}

#[test]
fn low_speed_is_sound() {
    // Full lock and full throttle from rest, then braking to a halt: no
    // blow-up of slip angles at v ~ 0.
    let mut w = world();
    w.reset(100.0, 0.0, 0.0, 0.0).unwrap();
    for i in 0..5000 {
        let a = Action {
            steer: if i % 1000 < 500 { 1.0 } else { -1.0 },
            throttle: if i < 2500 { 0.3 } else { 0.0 },
            brake: if i < 2500 { 0.0 } else { 1.0 },
        };
        w.step(a).unwrap();
        let v = w.velocity();
        assert!(v.u.is_finite() && v.v.is_finite() && v.r.is_finite());
        assert!(v.r.abs() < 5.0, "yaw rate {} at step {i}", v.r);
    }
    assert!(w.speed() < 0.05);
}

#[test]
fn non_physical_car_parameters_are_errors() {
    let cases: Vec<(CarParams, &str)> = vec![
        (
            CarParams {
                mass: 0.0,
                ..CarParams::default()
            },
            "CarParams.mass",
        ),
        (
            CarParams {
                mass: -1150.0,
                ..CarParams::default()
            },
            "CarParams.mass",
        ),
        (
            CarParams {
                yaw_inertia: f64::NAN,
                ..CarParams::default()
            },
            "CarParams.yaw_inertia",
        ),
        (
            CarParams {
                tire_friction: 0.0,
                ..CarParams::default()
            },
            "CarParams.tire_friction",
        ),
        (
            CarParams {
                brake_front_share: 1.5,
                ..CarParams::default()
            },
            "brake_front_share",
        ),
        (
            CarParams {
                cg_to_front: 4.0,
                ..CarParams::default()
            },
            "wheelbase",
        ),
    ];
    for (car, needle) in cases {
        let e = car.validate().unwrap_err().to_string();
        assert!(e.contains(needle), "{e}");
        let params = WorldParams {
            car,
            ..WorldParams::default()
        };
        let e = World::new(plain(), params).unwrap_err().to_string();
        assert!(e.contains(needle), "{e}");
    }
    CarParams::default().validate().unwrap();
    let toml_err = toml::from_str::<CarParams>("mas = 3.0").unwrap_err();
    assert!(toml_err.to_string().contains("mas"));
}
