//! What the paper reports for each test track, and whether a run matches
//! it. The claims are the paper's own words, reduced to checks:
//!
//! | track | paper | check |
//! |---|---|---|
//! | E-Track 4 | both controllers finish the lap; the BNN with no intervention | completed, 0 handovers |
//! | E-Track 6 | a figure, no claim | none |
//! | Wheel 2 | one handover, at a hairpin | completed, 1 handover, started near a hairpin |
//! | Spring | handovers at several hairpins | completed, >= 2 handovers, all near hairpins |
//!
//! On the project's own tracks the easy, medium and hard test tracks stand
//! in for E-Track 4, E-Track 6 and Spring.

use bayesteer_sim::Track;

use crate::drive::DriveReport;

/// A hairpin: a stretch of radius at most this, m.
pub const HAIRPIN_RADIUS_M: f64 = 30.0;
/// A handover counts as "at a hairpin" when it starts within this distance
/// before a hairpin or inside it, m.
pub const HAIRPIN_LEAD_M: f64 = 150.0;

/// The paper's claim for one track.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Claim {
    /// Completed with no intervention (E-Track 4).
    NoIntervention,
    /// No claim made (E-Track 6).
    None,
    /// Exactly one handover, at a hairpin (Wheel 2).
    OneHandoverAtHairpin,
    /// Several handovers, at hairpins (Spring).
    HandoversAtHairpins,
}

impl Claim {
    /// The claim in words.
    pub fn text(self) -> &'static str {
        match self {
            Claim::NoIntervention => "completed, no intervention",
            Claim::None => "shown, no claim",
            Claim::OneHandoverAtHairpin => "one handover, at a hairpin",
            Claim::HandoversAtHairpins => "handovers at several hairpins",
        }
    }
}

/// The paper's claim for a test track, by the TORCS name or the project
/// track's role (0 easy, 1 medium, 2 hard).
pub fn claim_for(track: &str, project_role: Option<usize>) -> Claim {
    let t = track.to_ascii_lowercase();
    if t.contains("e-track-4") || project_role == Some(0) {
        Claim::NoIntervention
    } else if t.contains("wheel-2") {
        Claim::OneHandoverAtHairpin
    } else if t.contains("spring") || project_role == Some(2) {
        Claim::HandoversAtHairpins
    } else {
        Claim::None
    }
}

/// The arc-length ranges of the track's hairpins `(start, end)`, m.
pub fn hairpins(track: &Track) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    let k_min = 1.0 / HAIRPIN_RADIUS_M;
    for sub in track.subsegments() {
        if sub.curvature.abs() >= k_min {
            let (a, b) = (sub.s0, sub.s0 + sub.length);
            match out.last_mut() {
                Some(last) if a - last.1 < 1.0 => last.1 = b,
                _ => out.push((a, b)),
            }
        }
    }
    out
}

/// Whether a handover starting at `s` is at a hairpin.
pub fn at_hairpin(track: &Track, pins: &[(f64, f64)], s: f64) -> bool {
    pins.iter().any(|&(a, b)| {
        let before = track.ds(s, a);
        (0.0..=HAIRPIN_LEAD_M).contains(&before) || (track.ds(a, s) >= 0.0 && track.ds(s, b) >= 0.0)
    })
}

/// Whether `report` (of the paper's supervised BNN) matches `claim`; none
/// where the paper claims nothing.
pub fn matches(claim: Claim, report: &DriveReport, track: &Track) -> Option<bool> {
    let pins = hairpins(track);
    let all_at_pins = report
        .handovers
        .iter()
        .all(|h| at_hairpin(track, &pins, h.start_s));
    match claim {
        Claim::None => None,
        Claim::NoIntervention => Some(report.completed && report.handover_count == 0),
        Claim::OneHandoverAtHairpin => {
            Some(report.completed && report.handover_count == 1 && all_at_pins)
        }
        Claim::HandoversAtHairpins => {
            Some(report.completed && report.handover_count >= 2 && all_at_pins)
        }
    }
}
