//! The handover machine driven through `Supervisor::tick` with scripted
//! sequences of wide (trigger holds) and narrow (clear) sample sets.

use bayesteer_supervisor::{
    ManualSpell, Mode, Reason, Summary, Supervisor, SupervisorConfig, SupervisorError, TickOutcome,
    Trigger,
};

/// Spread 0.5: `std:0.1` holds.
const WIDE: [f64; 2] = [-0.5, 0.5];
/// No spread: `std:0.1` is clear.
const NARROW: [f64; 2] = [0.2, 0.2];

/// A supervisor on `std:0.1` with the paper's 50 / 50 ticks, and a script
/// runner that feeds it ticks from `next` on, with s = tick / 10 m.
struct Run {
    sup: Supervisor,
    next: u64,
}

impl Run {
    fn new(trigger: &str) -> Self {
        let config = SupervisorConfig {
            trigger: trigger.parse().unwrap(),
            ..SupervisorConfig::default()
        };
        Self {
            sup: Supervisor::new(config).unwrap(),
            next: 0,
        }
    }

    /// `n` ticks of `samples`; returns their outcomes.
    fn feed(&mut self, n: u64, samples: &[f64]) -> Vec<TickOutcome> {
        (0..n)
            .map(|_| {
                let t = self.next;
                self.next += 1;
                self.sup.tick(t, t as f64 / 10.0, samples).unwrap()
            })
            .collect()
    }

    fn finish(mut self) -> Summary {
        let last = self.next.saturating_sub(1);
        self.sup.finish(last, last as f64 / 10.0).unwrap()
    }
}

fn no_events(outcomes: &[TickOutcome], mode: Mode) {
    for o in outcomes {
        assert_eq!(o.event, None, "tick {}", o.tick);
        assert_eq!(o.mode, mode, "tick {}", o.tick);
    }
}

#[test]
fn forty_nine_triggered_ticks_do_not_switch_fifty_do() {
    let mut run = Run::new("std:0.1");
    let out = run.feed(49, &WIDE);
    no_events(&out, Mode::Autonomous);
    assert!(out.iter().all(|o| o.triggered));
    let out = run.feed(1, &WIDE);
    assert_eq!(out[0].mode, Mode::Manual);
    let e = out[0].event.unwrap();
    assert_eq!((e.tick, e.s), (49, 4.9));
    assert_eq!((e.from, e.to), (Mode::Autonomous, Mode::Manual));
    assert_eq!(e.reason, Reason::TriggerHeld { ticks: 50 });
    assert_eq!(run.sup.events(), &[e]);
}

#[test]
fn an_interruption_resets_the_count() {
    let mut run = Run::new("std:0.1");
    no_events(&run.feed(49, &WIDE), Mode::Autonomous);
    no_events(&run.feed(1, &NARROW), Mode::Autonomous);
    no_events(&run.feed(49, &WIDE), Mode::Autonomous);
    let out = run.feed(1, &WIDE);
    assert_eq!(out[0].event.map(|e| e.tick), Some(99));
}

#[test]
fn the_network_drives_again_after_fifty_clear_ticks() {
    let mut run = Run::new("std:0.1");
    run.feed(50, &WIDE); // handover on tick 49
    no_events(&run.feed(49, &NARROW), Mode::Manual);
    // An interruption in manual resets the clear count too.
    no_events(&run.feed(1, &WIDE), Mode::Manual);
    no_events(&run.feed(49, &NARROW), Mode::Manual);
    let out = run.feed(1, &NARROW);
    let e = out[0].event.unwrap();
    assert_eq!(
        (e.tick, e.from, e.to),
        (149, Mode::Manual, Mode::Autonomous)
    );
    assert_eq!(e.reason, Reason::TriggerClear { ticks: 50 });
    assert_eq!(out[0].mode, Mode::Autonomous);
    run.feed(10, &NARROW);
    let s = run.finish();
    assert_eq!(s.handover_count, 1);
    assert_eq!(
        s.handovers,
        vec![ManualSpell {
            start_tick: 49,
            start_s: 4.9,
            end_tick: Some(149),
            end_s: Some(14.9),
            ticks: 100,
            reason: Reason::TriggerHeld { ticks: 50 },
        }]
    );
    assert_eq!(
        (s.ticks, s.manual_ticks, s.autonomous_ticks),
        (160, 100, 60)
    );
    assert_eq!(s.triggered_ticks, 51);
    assert!(!s.ended_in_manual);
    assert_eq!(s.final_mode, Mode::Autonomous);
    assert_eq!(
        (s.first_tick, s.last_tick, s.final_tick),
        (Some(0), Some(159), Some(159))
    );
    assert_eq!(s.events.len(), 2);
}

#[test]
fn a_run_ending_in_manual_leaves_the_handover_open() {
    let mut run = Run::new("std:0.1");
    run.feed(60, &WIDE);
    let s = run.finish();
    assert!(s.ended_in_manual);
    assert_eq!(s.handovers.len(), 1);
    let h = s.handovers[0];
    assert_eq!(
        (h.start_tick, h.end_tick, h.end_s, h.ticks),
        (49, None, None, 11)
    );
    assert_eq!((s.manual_ticks, s.autonomous_ticks), (11, 49));
}

#[test]
fn never_monitors_and_never_switches() {
    let mut run = Run::new("never");
    let out = run.feed(500, &WIDE);
    no_events(&out, Mode::Autonomous);
    assert!(out.iter().all(|o| !o.triggered));
    let s = run.finish();
    assert_eq!(
        (s.handover_count, s.manual_ticks, s.autonomous_ticks),
        (0, 0, 500)
    );
    assert_eq!(s.max_std, Some(0.5)); // it still measures
}

#[test]
fn cov_hands_over_on_a_straight_where_relstd_does_not() {
    // Mean steer 0 with a little spread: CoV saturates; relstd:0.03:0.02
    // compares std 0.0005 with 0.03 * 0.02 = 0.0006.
    let straight = [-0.0005, 0.0005];
    let mut cov = Run::new("cov:3");
    let out = cov.feed(50, &straight);
    assert!(out[0].metrics.cov_saturated);
    assert_eq!(out[49].mode, Mode::Manual);
    let mut rel = Run::new("relstd:0.03:0.02");
    no_events(&rel.feed(50, &straight), Mode::Autonomous);
    // Away from zero relstd:0.03:0.02 is cov:3: mean 0.5, std 0.02 (CoV 4 %).
    let out = rel.feed(50, &[0.48, 0.52]);
    assert!((out[0].metrics.cov - 4.0).abs() < 1e-9);
    assert_eq!(out[49].mode, Mode::Manual);
}

#[test]
fn odd_counts_add_up_and_std_is_summarised() {
    let mut outlier = [0.0_f64; 10];
    outlier[9] = 10.0; // one odd sample, std 3
    let mut run = Run::new("never");
    let out = run.feed(3, &outlier);
    assert_eq!(
        out.iter().map(|o| o.odd_total).collect::<Vec<_>>(),
        vec![1, 2, 3]
    );
    run.feed(1, &NARROW);
    assert_eq!(run.sup.odd_total(), 3);
    let s = run.finish();
    assert_eq!(s.odd_total, 3);
    assert_eq!(s.max_std, Some(3.0));
    assert_eq!(s.mean_std, Some(9.0 / 4.0));
}

#[test]
fn ticks_may_start_anywhere_but_must_follow_on() {
    let mut sup = Supervisor::new(SupervisorConfig::default()).unwrap();
    sup.tick(1000, 0.0, &NARROW).unwrap();
    let e = sup.tick(1002, 0.0, &NARROW).unwrap_err();
    assert_eq!(
        e,
        SupervisorError::TickOutOfOrder {
            last: 1000,
            expected: 1001,
            got: 1002
        }
    );
    assert!(e.to_string().contains("must be 1001"), "{e}");
    assert!(sup.tick(1000, 0.0, &NARROW).is_err());
    sup.tick(1001, 0.0, &NARROW).unwrap();
}

#[test]
fn a_bad_tick_changes_nothing() {
    let mut sup = Supervisor::new(SupervisorConfig {
        trigger: Trigger::Std { threshold: 0.1 },
        on_ticks: 2,
        off_ticks: 2,
        ..SupervisorConfig::default()
    })
    .unwrap();
    sup.tick(0, 0.0, &WIDE).unwrap();
    let before = sup.clone();
    assert!(matches!(
        sup.tick(1, 0.0, &[0.3_f64]),
        Err(SupervisorError::TooFewSamples { got: 1, min: 2 })
    ));
    assert!(matches!(
        sup.tick(1, 0.0, &[0.3_f64, f64::NAN]),
        Err(SupervisorError::NonFiniteSample { index: 1, .. })
    ));
    assert!(matches!(
        sup.tick(1, f64::INFINITY, &WIDE),
        Err(SupervisorError::NonFiniteS { tick: 1, .. })
    ));
    assert_eq!(sup, before);
    // The retried tick completes the count as if nothing had happened.
    assert_eq!(sup.tick(1, 0.0, &WIDE).unwrap().mode, Mode::Manual);
}

#[test]
fn nothing_may_follow_finish() {
    let mut sup = Supervisor::new(SupervisorConfig::default()).unwrap();
    sup.tick(0, 0.0, &NARROW).unwrap();
    assert!(matches!(
        sup.finish(u64::MAX, 0.0),
        Ok(Summary {
            final_tick: Some(u64::MAX),
            ..
        })
    ));
    let e = sup.tick(1, 0.0, &NARROW).unwrap_err();
    assert_eq!(
        e,
        SupervisorError::Finished {
            final_tick: u64::MAX
        }
    );
    assert!(sup.finish(1, 0.0).is_err());
}

#[test]
fn the_summary_goes_into_json_and_back() {
    let mut run = Run::new("cov:3");
    run.feed(55, &[-0.001, 0.001]);
    let s = run.finish();
    let json = serde_json::to_string_pretty(&s).unwrap();
    assert!(json.contains("\"trigger\": \"cov:3\""), "{json}");
    assert!(json.contains("\"end_tick\": null"), "{json}");
    assert!(json.contains("\"kind\": \"trigger_held\""), "{json}");
    assert!(json.contains("\"to\": \"manual\""), "{json}");
    let mut back: Summary = serde_json::from_str(&json).unwrap();
    // serde_json without its `float_roundtrip` feature may read a float back
    // one ulp off; everything else must come back exactly.
    let (a, b) = (back.mean_std.unwrap(), s.mean_std.unwrap());
    assert!((a - b).abs() <= 4.0 * f64::EPSILON * b, "{a} {b}");
    back.mean_std = s.mean_std;
    assert_eq!(back, s);
}

/// `agree`: the wheel goes back only after K consecutive manual ticks on
/// which the trigger is clear, the network's steering is within the
/// tolerance of the safety driver's and the road ahead is straight, with
/// the safety driver not busy; a tick failing any of these restarts the
/// count.
#[test]
fn agree_gives_back_only_after_k_agreeing_straight_ticks_with_the_driver_not_busy() {
    use bayesteer_supervisor::{HandBack, TickContext, TickMetrics};
    let mut sup = Supervisor::new(SupervisorConfig {
        trigger: "std:0.1".parse().unwrap(),
        hand_back: "agree:0.05:0.01".parse::<HandBack>().unwrap(),
        ..SupervisorConfig::default()
    })
    .unwrap();
    let wide = TickMetrics::from_samples(&WIDE).unwrap();
    // the network proposes 0.2 on every clear tick
    let narrow = TickMetrics::from_samples(&NARROW).unwrap();
    let mut next = 0u64;
    let mut feed = |n: u64, m: TickMetrics, safety: f64, curvature: f64, busy: bool| {
        let ctx = TickContext {
            safety_steer: Some(safety),
            curvature_ahead: Some(curvature),
            safety_busy: busy,
            risk: None,
        };
        (0..n)
            .map(|_| {
                let t = next;
                next += 1;
                sup.tick_with(t, t as f64, m, &ctx).unwrap()
            })
            .collect::<Vec<_>>()
    };
    let out = feed(50, wide, 0.2, 0.0, false);
    assert_eq!(out[49].mode, Mode::Manual);
    // clear, straight, but the safety driver steers 0.0 against the
    // network's 0.2: no agreement however long
    no_events(&feed(200, narrow, 0.0, 0.0, false), Mode::Manual);
    // agreeing within 0.05, in a curve of 0.02 1/m: not yet
    no_events(&feed(200, narrow, 0.17, 0.02, false), Mode::Manual);
    // agreeing on a straight for 49 ticks, then one tick the safety driver
    // is still recovering: the count restarts
    no_events(&feed(49, narrow, 0.17, 0.0, false), Mode::Manual);
    no_events(&feed(1, narrow, 0.2, 0.0, true), Mode::Manual);
    no_events(&feed(49, narrow, 0.23, 0.0, false), Mode::Manual);
    let out = feed(1, narrow, 0.2, 0.0, false);
    let e = out[0]
        .event
        .expect("the wheel back on the 50th agreeing tick");
    assert_eq!(
        (e.tick, e.from, e.to),
        (549, Mode::Manual, Mode::Autonomous)
    );
    assert_eq!(e.reason, Reason::TriggerClear { ticks: 50 });
    assert_eq!(out[0].mode, Mode::Autonomous);
}
