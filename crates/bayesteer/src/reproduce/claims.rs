//! What the paper claims for each test track, and judging drives against
//! it. The claims are the paper's own words, reduced to checks:
//!
//! | track | paper | judged drives | check |
//! |---|---|---|---|
//! | E-Track 4 | "both controllers complete the track without any manual interventions ... without any crash or off-the-track navigation" | the BNN alone, the DNN alone | completed, no crash, off-track time 0 |
//! | E-Track 6 | a figure, no claim | none | none |
//! | Wheel 2 | one handover, at a hairpin | the paper's supervised BNN (`bnn-cov`) | completed, exactly 1 handover, at a hairpin |
//! | Spring | handovers at several hairpins | `bnn-cov` | completed, every handover at a hairpin, at 2 or more different hairpins |
//!
//! The supervised rows of E-Track 4 are shown, not judged: the paper's
//! claim there is about the networks alone. A hairpin is a bend that turns
//! the car around ([`bayesteer_sim::track::hairpin`]: at least 135 degrees
//! within a 135 degree arc of radius 30 m); a handover is "at" a hairpin
//! when it starts inside it or at most [`HAIRPIN_LEAD_M`] before it (the
//! trigger fires on the way in, while the car brakes).
//!
//! On the project's own tracks the easy and hard test tracks stand in for
//! E-Track 4 and Spring (the medium one, like E-Track 6, has no claim).
//!
//! Several drives of one (track, controller) (the study's repeats) are
//! judged as a rate: the claim holds when more than half of them match it.

use bayesteer_sim::Track;
use bayesteer_sim::track::hairpin::{Hairpin, hairpins};
use serde::Serialize;

use crate::drive::DriveReport;

/// A handover is at a hairpin when it starts at most this far before it,
/// or inside it, m.
pub const HAIRPIN_LEAD_M: f64 = 150.0;

/// The paper's claim for one track.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Claim {
    /// The networks alone complete the lap, no crash, never off the track
    /// (E-Track 4).
    CleanLapAlone,
    /// No claim made (E-Track 6).
    None,
    /// Exactly one handover, at a hairpin (Wheel 2).
    OneHandoverAtHairpin,
    /// Handovers at two or more different hairpins, all at hairpins
    /// (Spring).
    HandoversAtHairpins,
}

impl Claim {
    /// The claim in words.
    pub fn text(self) -> &'static str {
        match self {
            Claim::CleanLapAlone => "completed, no crash, never off the track",
            Claim::None => "shown, no claim",
            Claim::OneHandoverAtHairpin => "one handover, at a hairpin",
            Claim::HandoversAtHairpins => "handovers at several hairpins, all at hairpins",
        }
    }

    /// The controllers (by their plan names) whose drives the claim judges.
    pub fn judged(self) -> &'static [&'static str] {
        match self {
            Claim::CleanLapAlone => &["bnn-alone", "dnn-alone"],
            Claim::None => &[],
            Claim::OneHandoverAtHairpin | Claim::HandoversAtHairpins => &["bnn-cov"],
        }
    }

    /// Whether the claim judges the drives of `controller`.
    pub fn judges(self, controller: &str) -> bool {
        self.judged().contains(&controller)
    }
}

/// The paper's claim for a test track, by the TORCS name or the project
/// track's role (0 easy, 1 medium, 2 hard).
pub fn claim_for(track: &str, project_role: Option<usize>) -> Claim {
    let t = track.to_ascii_lowercase();
    if t.contains("e-track-4") || project_role == Some(0) {
        Claim::CleanLapAlone
    } else if t.contains("wheel-2") {
        Claim::OneHandoverAtHairpin
    } else if t.contains("spring") || project_role == Some(2) {
        Claim::HandoversAtHairpins
    } else {
        Claim::None
    }
}

/// The index (into `pins`) of the hairpin a handover starting at `s` is at:
/// inside it, or at most [`HAIRPIN_LEAD_M`] before it; the nearest ahead
/// when several qualify.
pub fn hairpin_at(track: &Track, pins: &[Hairpin], s: f64) -> Option<usize> {
    if let Some(i) = pins.iter().position(|p| p.contains(track, s)) {
        return Some(i);
    }
    pins.iter()
        .enumerate()
        .map(|(i, p)| (i, p.distance_before(track, s)))
        .filter(|&(_, d)| (0.0..=HAIRPIN_LEAD_M).contains(&d))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
}

/// Whether one drive matches `claim` on `track` (whose hairpins are
/// `pins`); `None` where the paper claims nothing.
pub fn drive_matches(
    claim: Claim,
    report: &DriveReport,
    track: &Track,
    pins: &[Hairpin],
) -> Option<bool> {
    let at: Vec<Option<usize>> = report
        .handovers
        .iter()
        .map(|h| hairpin_at(track, pins, h.start_s))
        .collect();
    let all_at_pins = at.iter().all(Option::is_some);
    let mut distinct: Vec<usize> = at.iter().flatten().copied().collect();
    distinct.sort_unstable();
    distinct.dedup();
    Some(match claim {
        Claim::None => return None,
        Claim::CleanLapAlone => report.completed && !report.crashed && report.off_track_time == 0.0,
        Claim::OneHandoverAtHairpin => {
            report.completed && report.handover_count == 1 && all_at_pins
        }
        Claim::HandoversAtHairpins => {
            report.completed && report.handover_count >= 2 && all_at_pins && distinct.len() >= 2
        }
    })
}

/// The judgement of one claim over the drives of one (track, controller).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Verdict {
    /// Test track.
    pub track: String,
    /// Controller judged.
    pub controller: String,
    /// What the paper claims.
    pub claim: Claim,
    /// Drives judged.
    pub drives: usize,
    /// Drives that match the claim.
    pub matched: usize,
    /// Whether the claim holds: more than half of the drives match.
    pub holds: bool,
}

impl Verdict {
    /// "yes" / "no" for one drive, "k of n" for several.
    pub fn text(&self) -> String {
        let word = if self.holds { "yes" } else { "**no**" };
        if self.drives == 1 {
            word.to_string()
        } else {
            format!("{word} ({} of {})", self.matched, self.drives)
        }
    }
}

/// Judges `claim` over the drives of one (track, controller); `None` when
/// the paper claims nothing there, the claim does not judge `controller`,
/// or there are no drives.
pub fn judge(
    claim: Claim,
    controller: &str,
    reports: &[&DriveReport],
    track: &Track,
) -> Option<Verdict> {
    if !claim.judges(controller) || reports.is_empty() {
        return None;
    }
    let pins = hairpins(track);
    let mut matched = 0;
    for r in reports {
        if drive_matches(claim, r, track, &pins)? {
            matched += 1;
        }
    }
    Some(Verdict {
        track: track.name().to_string(),
        controller: controller.to_string(),
        claim,
        drives: reports.len(),
        matched,
        holds: 2 * matched > reports.len(),
    })
}

/// "k of the n checkable claims hold".
pub fn summary(verdicts: &[Verdict]) -> String {
    let held = verdicts.iter().filter(|v| v.holds).count();
    format!("{held} of the {} checkable claims hold", verdicts.len())
}

#[cfg(test)]
mod tests {
    use super::*;
    use bayesteer_sim::track::{Segment, Shape, SideStrips, TrackSpec, Turn};

    fn seg(shape: Shape) -> Segment {
        Segment {
            name: "s".into(),
            shape,
            steps: 1,
            left: SideStrips::constant(0.0, 5.0),
            right: SideStrips::constant(0.0, 5.0),
        }
    }

    /// Straight 300 m, a left hairpin (180 deg, radius 20 m) from 300 to
    /// ~363 m, straight 500 m, a right hairpin from ~863 to ~926 m, a 90
    /// degree corner of radius 15 m at ~1126 m, straight 300 m.
    fn two_hairpins() -> Track {
        let straight = |length| seg(Shape::Straight { length });
        let arc = |turn, radius: f64, deg: f64| {
            seg(Shape::Arc {
                turn,
                radius,
                end_radius: radius,
                angle: deg.to_radians(),
            })
        };
        Track::new(TrackSpec {
            name: "two-hairpins".into(),
            origin: "test".into(),
            width: 10.0,
            closed: false,
            friction: 1.0,
            segments: vec![
                straight(300.0),
                arc(Turn::Left, 20.0, 180.0),
                straight(500.0),
                arc(Turn::Right, 20.0, 180.0),
                straight(200.0),
                arc(Turn::Left, 15.0, 90.0),
                straight(300.0),
            ],
        })
        .unwrap()
    }

    fn report(handovers_at: &[f64]) -> DriveReport {
        let handovers = handovers_at
            .iter()
            .enumerate()
            .map(|(i, &s)| crate::drive::HandoverSpan {
                start_tick: 1000 * i as u64,
                start_s: s,
                end_tick: Some(1000 * i as u64 + 100),
                end_s: Some(s + 5.0),
                ticks: 100,
                reason: bayesteer_supervisor::Reason::TriggerHeld { ticks: 50 },
            })
            .collect();
        DriveReport {
            track: "two-hairpins".into(),
            track_length_m: 1500.0,
            model: "m".into(),
            model_kind: "bnn".into(),
            trigger: "cov:3".into(),
            on_ticks: 50,
            off_ticks: 50,
            samples: 30,
            safety_driver: "mpc".into(),
            cruise_speed: 26.8,
            seed: 0,
            laps_requested: 1,
            laps_completed: 1,
            completed: true,
            lap_time: Some(60.0),
            crashed: false,
            crash: None,
            timed_out: false,
            off_track_time: 0.0,
            distance: 1500.0,
            time: 60.0,
            ticks: 30_000,
            handover_count: handovers_at.len(),
            handovers,
            autonomy_share_distance: 1.0,
            autonomy_share_time: 1.0,
            mean_abs_track_pos: 0.1,
            max_abs_track_pos: 0.3,
            mean_std: 0.01,
            max_std: 0.02,
            odd_total: 0,
            safety_fallbacks: 0,
            cov_saturated_ticks: 0,
            takeover: true,
        }
    }

    fn matches(claim: Claim, r: &DriveReport) -> Option<bool> {
        let t = two_hairpins();
        drive_matches(claim, r, &t, &hairpins(&t))
    }

    #[test]
    fn each_paper_track_has_its_claim_and_judges_its_own_drives() {
        assert_eq!(
            claim_for("torcs:road/e-track-4", None),
            Claim::CleanLapAlone
        );
        assert_eq!(claim_for("torcs:e-track-6", None), Claim::None);
        assert_eq!(
            claim_for("torcs:road/wheel-2", None),
            Claim::OneHandoverAtHairpin
        );
        assert_eq!(claim_for("torcs:spring", None), Claim::HandoversAtHairpins);
        assert_eq!(claim_for("longmere", Some(0)), Claim::CleanLapAlone);
        assert_eq!(claim_for("kestrel-ridge", Some(1)), Claim::None);
        assert_eq!(claim_for("adder-pass", Some(2)), Claim::HandoversAtHairpins);
        // E-Track 4 is about the networks alone, the hairpin claims about
        // the paper's supervisor.
        assert!(Claim::CleanLapAlone.judges("bnn-alone"));
        assert!(Claim::CleanLapAlone.judges("dnn-alone"));
        assert!(!Claim::CleanLapAlone.judges("bnn-cov"));
        assert!(Claim::OneHandoverAtHairpin.judges("bnn-cov"));
        assert!(!Claim::HandoversAtHairpins.judges("bnn-std"));
        assert!(Claim::None.judged().is_empty());
    }

    #[test]
    fn a_handover_is_at_the_hairpin_it_starts_in_or_shortly_before() {
        let t = two_hairpins();
        let pins = hairpins(&t);
        assert_eq!(pins.len(), 2, "{pins:?}");
        assert_eq!(hairpin_at(&t, &pins, 330.0), Some(0));
        assert_eq!(hairpin_at(&t, &pins, 300.0 - HAIRPIN_LEAD_M + 1.0), Some(0));
        assert_eq!(hairpin_at(&t, &pins, 300.0 - HAIRPIN_LEAD_M - 1.0), None);
        assert_eq!(hairpin_at(&t, &pins, 600.0), None);
        assert_eq!(hairpin_at(&t, &pins, 800.0), Some(1));
        // The 90 degree corner is no hairpin.
        assert_eq!(hairpin_at(&t, &pins, 1130.0), None);
    }

    #[test]
    fn one_handover_at_a_hairpin_matches_only_exactly_that() {
        let c = Claim::OneHandoverAtHairpin;
        assert_eq!(matches(c, &report(&[250.0])), Some(true));
        assert_eq!(matches(c, &report(&[])), Some(false));
        assert_eq!(matches(c, &report(&[250.0, 800.0])), Some(false));
        assert_eq!(matches(c, &report(&[600.0])), Some(false));
        assert_eq!(matches(c, &report(&[1120.0])), Some(false));
        let mut crashed = report(&[250.0]);
        crashed.completed = false;
        crashed.crashed = true;
        assert_eq!(matches(c, &crashed), Some(false));
    }

    #[test]
    fn handovers_at_hairpins_need_two_different_hairpins_and_no_other_handover() {
        let c = Claim::HandoversAtHairpins;
        assert_eq!(matches(c, &report(&[250.0, 800.0])), Some(true));
        assert_eq!(matches(c, &report(&[250.0, 320.0])), Some(false));
        assert_eq!(matches(c, &report(&[250.0, 600.0, 800.0])), Some(false));
        assert_eq!(matches(c, &report(&[800.0])), Some(false));
        assert_eq!(matches(Claim::None, &report(&[250.0, 800.0])), None);
    }

    #[test]
    fn a_clean_lap_alone_has_no_crash_and_no_time_off_the_track() {
        let c = Claim::CleanLapAlone;
        let mut r = report(&[]);
        r.trigger = "never".into();
        assert_eq!(matches(c, &r), Some(true));
        r.off_track_time = 0.25;
        assert_eq!(matches(c, &r), Some(false));
        r.off_track_time = 0.0;
        r.completed = false;
        r.crashed = true;
        assert_eq!(matches(c, &r), Some(false));
    }

    #[test]
    fn several_drives_are_judged_as_a_rate_and_counted_in_the_summary() {
        let t = two_hairpins();
        let (good, bad) = (report(&[250.0]), report(&[600.0]));
        let c = Claim::OneHandoverAtHairpin;
        let v = judge(c, "bnn-cov", &[&good, &bad, &good], &t).unwrap();
        assert_eq!((v.drives, v.matched, v.holds), (3, 2, true));
        assert_eq!(v.text(), "yes (2 of 3)");
        let w = judge(c, "bnn-cov", &[&good, &bad], &t).unwrap();
        assert_eq!((w.matched, w.holds), (1, false));
        assert_eq!(w.text(), "**no** (1 of 2)");
        let one = judge(c, "bnn-cov", &[&bad], &t).unwrap();
        assert_eq!(one.text(), "**no**");
        assert_eq!(judge(c, "bnn-std", &[&good], &t), None);
        assert_eq!(judge(c, "bnn-cov", &[], &t), None);
        assert_eq!(judge(Claim::None, "bnn-cov", &[&good], &t), None);
        assert_eq!(summary(&[v, w, one]), "1 of the 3 checkable claims hold");
    }
}
