//! Hairpins found on real tracks: Wheel 2 and Spring (shipped in
//! tracks/torcs/, so found everywhere), and the project's adder-pass, whose
//! tight 90 degree corners a radius-only rule counted as hairpins.

use bayesteer_sim::track::catalog::load_track;
use bayesteer_sim::track::hairpin::{HAIRPIN_TURN_DEG, Hairpin, hairpins};

fn found(name: &str) -> Vec<Hairpin> {
    let t = load_track(name).unwrap_or_else(|e| panic!("{name}: {e}"));
    let pins = hairpins(&t);
    for p in &pins {
        eprintln!(
            "{name}: {:7.1}-{:7.1} m, turn {:+6.1} deg, min radius {:5.1} m",
            p.start_s, p.end_s, p.turn_deg, p.min_radius_m
        );
        assert!(p.turn_deg.abs() >= HAIRPIN_TURN_DEG - 1.0, "{p:?}");
        assert!(p.end_s > p.start_s && p.start_s >= 0.0 && p.start_s < t.length());
    }
    pins
}

/// Wheel 2 has one hairpin (the 168 degree bend of radius 15 m at 2.7 km,
/// where the paper's one handover is), Spring three; the maps in
/// docs/results-torcs show them.
#[test]
fn wheel_2_has_one_hairpin_and_spring_three() {
    let w = found("torcs:road/wheel-2");
    assert_eq!(w.len(), 1, "{w:?}");
    assert!((w[0].start_s - 2728.0).abs() < 5.0 && (w[0].turn_deg - 167.7).abs() < 1.0);
    assert!((w[0].min_radius_m - 15.0).abs() < 0.01);
    let s = found("torcs:road/spring");
    assert_eq!(s.len(), 3, "{s:?}");
    let starts: Vec<f64> = s.iter().map(|p| p.start_s.round()).collect();
    assert_eq!(starts, [2252.0, 9766.0, 17741.0]);
}

/// A radius-only rule (30 m) put about 40 % of adder-pass "at a hairpin";
/// its three 180 degree bends are 5 %.
#[test]
fn adder_pass_has_its_three_180_degree_bends_and_nothing_else() {
    let t = load_track("adder-pass").unwrap();
    let p = found("adder-pass");
    assert_eq!(p.len(), 3, "{p:?}");
    assert!(p.iter().all(|h| (h.turn_deg.abs() - 180.0).abs() < 1.0));
    let inside: f64 = p.iter().map(|h| h.end_s - h.start_s).sum();
    assert!(inside / t.length() < 0.06, "{inside} m of {}", t.length());
}

/// Forza (training) and E-Track 4 and 6 turn no bend that sharply.
#[test]
fn forza_and_the_e_tracks_have_no_hairpin() {
    for n in [
        "torcs:road/forza",
        "torcs:road/e-track-4",
        "torcs:road/e-track-6",
    ] {
        assert_eq!(found(n), Vec::new(), "{n}");
    }
}
