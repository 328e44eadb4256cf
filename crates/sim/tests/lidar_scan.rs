//! LIDAR scans against closed-form answers on a straight and on a circle,
//! the sweep against the parry-cast reference, off-track readings, noise
//! statistics and bad configurations.

use bayesteer_sim::lidar::{
    Lidar, LidarParams, LidarPose, LidarTarget, SCR_ANGLES_DEG, ScanMethod,
};
use bayesteer_sim::track::{Segment, Shape, SideStrips, Track, TrackSpec, Turn};
use std::f64::consts::PI;

fn seg(name: &str, shape: Shape, side: f64) -> Segment {
    Segment::new(name, shape, SideStrips::constant(0.0, side))
}

fn straight(width: f64, length: f64) -> Track {
    let segments = vec![seg("s", Shape::straight(length), 3.0)];
    Track::new(TrackSpec::in_code("straight", width, false, segments)).unwrap()
}

fn circle(radius: f64, width: f64) -> Track {
    let c = Shape::Arc {
        turn: Turn::Left,
        radius,
        end_radius: radius,
        angle: 2.0 * PI,
    };
    Track::new(TrackSpec::in_code(
        "circle",
        width,
        true,
        vec![seg("c", c, 3.0)],
    ))
    .unwrap()
}

fn stadium() -> Track {
    let strips = SideStrips::constant(0.0, 4.0);
    Track::new(TrackSpec::stadium(150.0, 40.0, 12.0, strips)).unwrap()
}

fn both_methods(params: &LidarParams) -> [LidarParams; 2] {
    let mut a = params.clone();
    a.method = ScanMethod::Sweep;
    let mut b = params.clone();
    b.method = ScanMethod::Cast;
    [a, b]
}

/// Exact reading on a straight along +x with edges at y = +-half.
fn straight_reading(half: f64, x0: f64, y0: f64, beta: f64, x_end: f64, range: f64) -> f64 {
    let (s, c) = beta.sin_cos();
    let t = if s > 0.0 {
        (half - y0) / s
    } else if s < 0.0 {
        (-half - y0) / s
    } else {
        f64::INFINITY
    };
    let x_hit = x0 + t * c;
    if t.is_finite() && (0.0..=x_end).contains(&x_hit) {
        t.min(range)
    } else {
        range
    }
}

#[test]
fn straight_scan_matches_closed_form() {
    let track = straight(10.0, 1000.0);
    for params in both_methods(&LidarParams::default()) {
        let mut lidar = Lidar::new(&track, params.clone(), 1).unwrap();
        for &(s, lat, err) in &[(100.0, 0.0, 0.0), (300.0, 2.0, 0.2), (500.0, -3.5, -0.4)] {
            let yaw: f64 = err;
            let pose = LidarPose {
                x: s,
                y: lat,
                yaw,
                s,
                track_pos: lat / 5.0,
            };
            let scan = lidar.scan(&track, pose).to_vec();
            for (k, a) in SCR_ANGLES_DEG.iter().enumerate() {
                let want = straight_reading(5.0, s, lat, yaw + a.to_radians(), 1000.0, 200.0);
                // parry works in f32: allow 1e-4 relative for the casts.
                let tol = match params.method {
                    ScanMethod::Sweep => 1e-3,
                    ScanMethod::Cast => 1e-3 + 2e-4 * want,
                };
                assert!(
                    (scan[k] as f64 - want).abs() < tol,
                    "{:?} s={s} lat={lat} beam {a}: got {} want {want}",
                    params.method,
                    scan[k]
                );
            }
        }
    }
}

/// Exact first hit of a ray from `p` along `d` inside the annulus
/// between radii `ri` and `ro` around the origin; `None` for grazing rays
/// whose answer a 1 m polygon cannot resolve.
fn annulus_reading(p: (f64, f64), d: (f64, f64), ri: f64, ro: f64, range: f64) -> Option<f64> {
    let b = p.0 * d.0 + p.1 * d.1;
    let pp = p.0 * p.0 + p.1 * p.1;
    let closest = (pp - b * b).max(0.0).sqrt();
    if (closest - ri).abs() < 0.5 && b < 0.0 {
        return None;
    }
    let root = |r: f64| {
        let disc = b * b - (pp - r * r);
        (disc >= 0.0).then(|| (-b - disc.sqrt(), -b + disc.sqrt()))
    };
    let mut t = f64::INFINITY;
    if let Some((t0, _)) = root(ri)
        && t0 > 0.0
    {
        t = t0;
    }
    if let Some((_, t1)) = root(ro) {
        t = t.min(t1);
    }
    Some(t.min(range))
}

#[test]
fn circle_scan_matches_closed_form() {
    // Centreline radius 50 around (0, 50); edges at 45 and 55.
    let track = circle(50.0, 10.0);
    let params = LidarParams::uniform(181);
    for params in both_methods(&params) {
        let mut lidar = Lidar::new(&track, params.clone(), 1).unwrap();
        let mut checked = 0;
        for &(s, lat, err) in &[(0.0, 0.0, 0.0), (40.0, 3.0, 0.3), (200.0, -4.0, -0.5)] {
            let p = track.pose_at(s);
            let (sn, cs) = p.heading.sin_cos();
            let (x, y) = (p.x - lat * sn, p.y + lat * cs);
            let yaw = p.heading + err;
            let pose = LidarPose {
                x,
                y,
                yaw,
                s,
                track_pos: lat / 5.0,
            };
            let scan = lidar.scan(&track, pose).to_vec();
            for (k, a) in params.angles_deg.iter().enumerate() {
                let beta = yaw + a.to_radians();
                let Some(want) =
                    annulus_reading((x, y - 50.0), (beta.cos(), beta.sin()), 45.0, 55.0, 200.0)
                else {
                    continue;
                };
                checked += 1;
                assert!(
                    (scan[k] as f64 - want).abs() < 0.03,
                    "{:?} s={s} beam {a}: got {} want {want}",
                    params.method,
                    scan[k]
                );
            }
        }
        assert!(checked > 400, "{checked}");
    }
}

#[test]
fn sweep_and_parry_casts_agree_with_brute_force_on_a_stadium() {
    let track = stadium();
    for target in [LidarTarget::Edges, LidarTarget::Walls] {
        let mut p = LidarParams::uniform(1080);
        p.target = target;
        let [a, b] = both_methods(&p);
        let mut sweep = Lidar::new(&track, a, 0).unwrap();
        let mut cast = Lidar::new(&track, b, 0).unwrap();
        let (mut worst_sweep, mut cast_misses, mut beams) = (0.0f64, 0, 0);
        for i in 0..40 {
            let s = i as f64 * track.length() / 40.0 + 0.37;
            let lat = 5.0 * ((i as f64) * 0.7).sin();
            let err = 0.6 * ((i as f64) * 1.3).cos();
            let c = track.pose_at(s);
            let (sn, cs) = c.heading.sin_cos();
            let pose = LidarPose {
                x: c.x - lat * sn,
                y: c.y + lat * cs,
                yaw: c.heading + err,
                s,
                track_pos: lat / 6.0,
            };
            let ra = sweep.scan(&track, pose).to_vec();
            let rb = cast.scan(&track, pose).to_vec();
            for (k, (x, y)) in ra.iter().zip(&rb).enumerate() {
                let beta = pose.yaw + p.angles_deg[k].to_radians();
                let want = brute(&track, target, pose.x, pose.y, beta, 200.0);
                worst_sweep = worst_sweep.max((*x as f64 - want).abs());
                // parry works in f32: grazing rays may be off by centimetres.
                if (*y as f64 - want).abs() > 0.05 {
                    cast_misses += 1;
                }
                beams += 1;
            }
        }
        assert!(
            worst_sweep < 1e-3,
            "{target:?}: the sweep is off by {worst_sweep} m"
        );
        assert!(
            cast_misses * 1000 <= beams,
            "{target:?}: {cast_misses} of {beams} parry casts are off by more than 5 cm"
        );
    }
}

#[test]
fn off_track_reads_minus_one_and_walls_are_farther_than_edges() {
    let track = straight(10.0, 1000.0);
    let mut lidar = Lidar::new(&track, LidarParams::default(), 0).unwrap();
    let pose = LidarPose {
        x: 100.0,
        y: 6.0,
        yaw: 0.0,
        s: 100.0,
        track_pos: 1.2,
    };
    assert!(lidar.scan(&track, pose).iter().all(|&r| r == -1.0));
    let mut walls = Lidar::new(
        &track,
        LidarParams {
            target: LidarTarget::Walls,
            ..LidarParams::default()
        },
        0,
    )
    .unwrap();
    let pose = LidarPose {
        x: 100.0,
        y: 0.0,
        yaw: 0.0,
        s: 100.0,
        track_pos: 0.0,
    };
    let w = walls.scan(&track, pose).to_vec();
    // Walls stand 3 m beyond the 5 m half width.
    assert!(
        (w[0] - 8.0).abs() < 1e-4 && (w[18] - 8.0).abs() < 1e-4,
        "{w:?}"
    );
    let e = lidar.scan(&track, pose);
    assert!((e[0] - 5.0).abs() < 1e-4 && (e[18] - 5.0).abs() < 1e-4);
    assert_eq!(e[9], 200.0);
}

#[test]
fn noise_is_seeded_with_the_right_spread() {
    let track = straight(10.0, 1000.0);
    let params = LidarParams {
        noise: true,
        ..LidarParams::default()
    };
    let pose = LidarPose {
        x: 100.0,
        y: 0.0,
        yaw: 0.0,
        s: 100.0,
        track_pos: 0.0,
    };
    let mut a = Lidar::new(&track, params.clone(), 7).unwrap();
    let mut b = Lidar::new(&track, params.clone(), 7).unwrap();
    let mut c = Lidar::new(&track, params, 8).unwrap();
    let (mut sum, mut sq, mut n) = (0.0, 0.0, 0.0);
    let mut differs = false;
    for _ in 0..500 {
        let ra = a.scan(&track, pose).to_vec();
        let rb = b.scan(&track, pose).to_vec();
        let rc = c.scan(&track, pose).to_vec();
        assert_eq!(ra, rb);
        differs |= ra != rc;
        // Beam -90 reads 5 m without noise.
        let r = ra[0] as f64 / 5.0;
        sum += r;
        sq += r * r;
        n += 1.0;
    }
    let mean = sum / n;
    let std = (sq / n - mean * mean).sqrt();
    assert!(differs);
    assert!((mean - 1.0).abs() < 0.02, "{mean}");
    assert!((std - 0.1).abs() < 0.015, "{std}");
}

#[test]
fn bad_lidar_params_are_errors() {
    let track = straight(10.0, 100.0);
    let cases = [
        (
            LidarParams {
                angles_deg: vec![],
                ..LidarParams::default()
            },
            "no beams",
        ),
        (
            LidarParams {
                range: 0.0,
                ..LidarParams::default()
            },
            "range",
        ),
        (
            LidarParams {
                range: -5.0,
                ..LidarParams::default()
            },
            "range",
        ),
        (
            LidarParams {
                angles_deg: vec![0.0, f64::NAN],
                ..LidarParams::default()
            },
            "angles_deg[1]",
        ),
        (
            LidarParams {
                noise_std: -0.1,
                ..LidarParams::default()
            },
            "noise_std",
        ),
    ];
    for (p, needle) in cases {
        let e = Lidar::new(&track, p, 0).unwrap_err().to_string();
        assert!(e.contains(needle), "{e}");
    }
}

#[test]
fn params_round_trip_through_json_and_reject_unknown_fields() {
    let p = LidarParams::uniform(7);
    let s = serde_json::to_string(&p).unwrap();
    let q: LidarParams = serde_json::from_str(&s).unwrap();
    assert_eq!(p, q);
    assert!(serde_json::from_str::<LidarParams>(r#"{"rnage": 3}"#).is_err());
}

/// First hit over every boundary segment of the track (no culling).
fn brute(track: &Track, target: LidarTarget, x: f64, y: f64, beta: f64, range: f64) -> f64 {
    let (dx, dy) = (beta.cos(), beta.sin());
    let mut best = range;
    for c in track.chunks() {
        let want = match target {
            LidarTarget::Edges => !c.boundary.is_wall(),
            LidarTarget::Walls => c.boundary.is_wall(),
        };
        if !want {
            continue;
        }
        for w in c.points.windows(2) {
            let (px, py) = (w[0][0] - x, w[0][1] - y);
            let (ex, ey) = (w[1][0] - w[0][0], w[1][1] - w[0][1]);
            let den = dx * ey - dy * ex;
            if den == 0.0 {
                continue;
            }
            let u = (px * dy - py * dx) / den;
            let t = (px * ey - py * ex) / den;
            if (0.0..=1.0).contains(&u) && t >= 0.0 && t < best {
                best = t;
            }
        }
    }
    best
}
