//! Same seed and same actions give bit-identical trajectories: across two
//! fresh worlds, across a reset, and across processes (the test binary runs
//! itself again with an environment variable and prints its hash).

use bayesteer_sim::driver::Action;
use bayesteer_sim::track::{SideStrips, Track, TrackSpec};
use bayesteer_sim::world::{World, WorldParams};

const CHILD_ENV: &str = "BAYESTEER_DETERMINISM_CHILD";

fn stadium() -> Track {
    let strips = SideStrips::constant(1.0, 2.0);
    Track::new(TrackSpec::stadium(150.0, 50.0, 12.0, strips)).unwrap()
}

/// FNV-1a, 64 bit.
fn fnv(h: &mut u64, bytes: &[u8]) {
    for &b in bytes {
        *h ^= b as u64;
        *h = h.wrapping_mul(0x100_0000_01b3);
    }
}

/// Drives 6000 steps (12 s) with noisy LIDAR and a scan-dependent steering
/// law, so that any difference in physics or noise shows, and hashes the
/// state and scan of every step.
fn run(seed: u64) -> u64 {
    let mut params = WorldParams {
        seed,
        ..WorldParams::default()
    };
    params.lidar.noise = true;
    let mut w = World::new(stadium(), params).unwrap();
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for episode in 0..2 {
        w.reset(10.0 + 30.0 * episode as f64, 1.0, 0.05, 15.0)
            .unwrap();
        for i in 0..3000 {
            let o = w.observation();
            let lr = (o.scan[18] - o.scan[0]) as f64;
            let a = Action {
                steer: (0.05 * lr + o.angle + 0.2 * (i as f64 * 0.01).sin()).clamp(-1.0, 1.0),
                throttle: if o.speed < 25.0 { 0.6 } else { 0.0 },
                brake: 0.0,
            };
            for r in o.scan {
                fnv(&mut h, &r.to_le_bytes());
            }
            w.step(a).unwrap();
            fnv(&mut h, &w.state_bytes());
        }
    }
    h
}

#[test]
fn two_fresh_worlds_give_identical_bytes() {
    let a = run(42);
    let b = run(42);
    assert_eq!(a, b);
    assert_ne!(a, run(43), "the seed must matter (LIDAR noise)");
}

#[test]
fn a_second_process_gives_identical_bytes() {
    if let Ok(seed) = std::env::var(CHILD_ENV) {
        // The child: print the hash and stop.
        println!("HASH={}", run(seed.parse().unwrap()));
        return;
    }
    let exe = std::env::current_exe().unwrap();
    // The test's name in its binary: its module path without the crate's.
    let module = module_path!().split_once("::").map_or("", |(_, m)| m);
    let name = format!("{module}::a_second_process_gives_identical_bytes");
    let out = std::process::Command::new(exe)
        .args(["--exact", &name, "--nocapture", "--test-threads=1"])
        .env(CHILD_ENV, "42")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let child: u64 = text
        .lines()
        .find_map(|l| l.split("HASH=").nth(1))
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no hash in the child's output: {text}"));
    assert_eq!(child, run(42));
}
