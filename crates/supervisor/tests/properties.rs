//! Property tests of the hysteresis, the summary bookkeeping, the metrics
//! and the trigger strings.

use bayesteer_supervisor::{
    COV_CAP, HandBack, Mode, Supervisor, SupervisorConfig, TickContext, TickMetrics, TickOutcome,
    Trigger,
};
use proptest::prelude::*;

/// Metrics whose `std:0.5` verdict is `triggered`.
fn metrics(triggered: bool) -> TickMetrics {
    let std = if triggered { 1.0 } else { 0.0 };
    TickMetrics {
        mean: 0.3,
        std,
        cov: 100.0 * std / 0.3,
        cov_saturated: false,
        odd_count: u32::from(triggered),
    }
}

/// Runs a script of held / clear ticks from tick `start`.
fn run(on: u32, off: u32, start: u64, script: &[bool]) -> (Vec<TickOutcome>, Supervisor) {
    let mut sup = Supervisor::new(SupervisorConfig {
        trigger: Trigger::Std { threshold: 0.5 },
        on_ticks: on,
        off_ticks: off,
        ..SupervisorConfig::default()
    })
    .unwrap();
    let out = script
        .iter()
        .enumerate()
        .map(|(i, &held)| {
            let tick = start + i as u64;
            sup.tick_metrics(tick, tick as f64 * 0.05, metrics(held))
                .unwrap()
        })
        .collect();
    (out, sup)
}

proptest! {
    #[test]
    fn no_switch_before_k_consecutive_ticks(
        on in 1u32..8, off in 1u32..8, start in 0u64..1000,
        script in proptest::collection::vec(any::<bool>(), 0..300),
    ) {
        let (out, _) = run(on, off, start, &script);
        let mut mode = Mode::Autonomous;
        for (i, o) in out.iter().enumerate() {
            prop_assert_eq!(o.event.is_some(), o.mode != mode, "tick {}", o.tick);
            if let Some(e) = o.event {
                prop_assert_eq!((e.tick, e.from, e.to), (o.tick, mode, o.mode));
                // The k ticks ending here all agreed, and (since the mode held
                // before) the run began no earlier than the previous switch.
                let (k, want) = match e.to {
                    Mode::Manual => (on as usize, true),
                    Mode::Autonomous => (off as usize, false),
                };
                prop_assert!(i + 1 >= k, "switched after {} ticks, K = {}", i + 1, k);
                prop_assert!(script[i + 1 - k..=i].iter().all(|&h| h == want));
            }
            mode = o.mode;
        }
    }

    #[test]
    fn k_consecutive_ticks_always_switch(
        on in 1u32..8, off in 1u32..8,
        script in proptest::collection::vec(any::<bool>(), 0..300),
    ) {
        // Wherever a run of K agreeing ticks ends in the opposite mode's
        // favour, the mode must be the new one by then.
        let (out, _) = run(on, off, 0, &script);
        for (i, o) in out.iter().enumerate() {
            let k_on = on as usize;
            let k_off = off as usize;
            if i + 1 >= k_on && script[i + 1 - k_on..=i].iter().all(|&h| h) {
                prop_assert_eq!(o.mode, Mode::Manual, "tick {}", i);
            }
            if i + 1 >= k_off && script[i + 1 - k_off..=i].iter().all(|&h| !h) {
                prop_assert_eq!(o.mode, Mode::Autonomous, "tick {}", i);
            }
        }
    }

    #[test]
    fn handovers_return_or_the_run_ends_in_manual_and_ticks_add_up(
        on in 1u32..8, off in 1u32..8,
        script in proptest::collection::vec(any::<bool>(), 0..300),
    ) {
        let (out, mut sup) = run(on, off, 7, &script);
        let last = 7 + script.len() as u64;
        let s = sup.finish(last, 0.0).unwrap();
        prop_assert_eq!(s.ticks, script.len() as u64);
        prop_assert_eq!(s.autonomous_ticks + s.manual_ticks, s.ticks);
        prop_assert_eq!(
            s.manual_ticks,
            out.iter().filter(|o| o.mode == Mode::Manual).count() as u64
        );
        prop_assert_eq!(s.handovers.iter().map(|h| h.ticks).sum::<u64>(), s.manual_ticks);
        prop_assert_eq!(s.events.len(), s.handover_count * 2 - usize::from(s.ended_in_manual));
        for (i, h) in s.handovers.iter().enumerate() {
            let is_last = i + 1 == s.handovers.len();
            match h.end_tick {
                Some(end) => {
                    prop_assert_eq!(h.ticks, end - h.start_tick);
                    prop_assert!(!(is_last && s.ended_in_manual));
                }
                None => prop_assert!(is_last && s.ended_in_manual),
            }
        }
        for pair in s.events.windows(2) {
            prop_assert_ne!(pair[0].to, pair[1].to);
        }
        if let Some(first) = s.events.first() {
            prop_assert_eq!(first.to, Mode::Manual);
        }
        prop_assert_eq!(s.odd_total, script.iter().filter(|&&h| h).count() as u64);
    }

    #[test]
    fn never_never_switches(
        samples in proptest::collection::vec(
            proptest::collection::vec(-1.0f64..1.0, 2..40), 1..100),
    ) {
        let mut sup = Supervisor::new(SupervisorConfig {
            trigger: Trigger::Never, on_ticks: 1, off_ticks: 1,
            ..SupervisorConfig::default()
        }).unwrap();
        for (t, s) in samples.iter().enumerate() {
            let o = sup.tick(t as u64, 0.0, s).unwrap();
            prop_assert_eq!(o.mode, Mode::Autonomous);
            prop_assert!(!o.triggered);
        }
        prop_assert!(sup.events().is_empty());
    }

    #[test]
    fn metrics_are_finite_and_consistent(
        samples in proptest::collection::vec(-1.0f64..1.0, 2..64),
        shift in prop_oneof![Just(0.0), -1e-9f64..1e-9, -1.0f64..1.0],
    ) {
        let xs: Vec<f64> = samples.iter().map(|x| x * 0.1 + shift).collect();
        let m = TickMetrics::from_samples(&xs).unwrap();
        prop_assert!(m.validate().is_ok());
        prop_assert!(m.mean.is_finite() && m.std.is_finite() && m.std >= 0.0);
        prop_assert!(m.cov.is_finite() && m.cov.abs() <= COV_CAP);
        if m.std > 0.0 {
            prop_assert_eq!(m.cov < 0.0, m.mean < 0.0, "cov {} mean {}", m.cov, m.mean);
        } else {
            prop_assert_eq!(m.cov, 0.0);
        }
        // Chebyshev: fewer than N / 4 samples lie beyond 2 population std,
        // none at all for N <= 5.
        prop_assert!(4 * m.odd_count as usize <= xs.len());
        if xs.len() <= 5 {
            prop_assert_eq!(m.odd_count, 0);
        }
        let xs32: Vec<f32> = xs.iter().map(|&x| x as f32).collect();
        let m32 = TickMetrics::from_samples(&xs32).unwrap();
        prop_assert!(m32.validate().is_ok());
    }

    #[test]
    fn trigger_strings_round_trip(
        kind in 0u8..4, a in 0.0f64..1e5, b in 1e-9f64..10.0,
    ) {
        let t = match kind {
            0 => Trigger::Cov { threshold: a },
            1 => Trigger::Std { threshold: a },
            2 => Trigger::RelStd { ratio: a, floor: b },
            _ => Trigger::Never,
        };
        let back: Trigger = t.to_string().parse().unwrap();
        prop_assert_eq!(&back, &t);
        let json = serde_json::to_string(&t).unwrap();
        prop_assert_eq!(serde_json::from_str::<Trigger>(&json).unwrap(), t.clone());
        let combined = Trigger::Any(vec![t.clone(), Trigger::Std { threshold: b }]);
        prop_assert_eq!(combined.to_string().parse::<Trigger>().unwrap(), combined);
    }

    #[test]
    fn any_fires_exactly_when_a_part_fires(
        mean in -1.0f64..1.0, std in 0.0f64..0.2, a in 0.0f64..0.2, c in 0.0f64..100.0,
    ) {
        let m = TickMetrics {
            mean,
            std,
            cov: if std == 0.0 { 0.0 } else { (100.0 * std / mean).clamp(-COV_CAP, COV_CAP) },
            cov_saturated: false,
            odd_count: 0,
        };
        let (s, v) = (Trigger::Std { threshold: a }, Trigger::Cov { threshold: c });
        let any = Trigger::Any(vec![s.clone(), v.clone()]);
        prop_assert_eq!(any.holds(&m, None), s.holds(&m, None) || v.holds(&m, None));
    }

    /// `riskp:P` holds exactly when the tick's risk is above P, and `any`
    /// with a spread rule fires when either does; the strings round-trip.
    #[test]
    fn risk_fires_exactly_above_its_threshold(
        mean in -1.0f64..1.0, std in 0.0f64..0.2, a in 0.0f64..0.2,
        p in 0.0f64..0.999, risk in 0.0f64..=1.0,
    ) {
        let m = TickMetrics::from_mean_std(mean, std);
        let r = Trigger::RiskAbove { threshold: p };
        prop_assert_eq!(r.holds(&m, Some(risk)), risk > p);
        prop_assert!(!r.holds(&m, None));
        let s = Trigger::Std { threshold: a };
        let any = Trigger::Any(vec![s.clone(), r.clone()]);
        prop_assert_eq!(any.holds(&m, Some(risk)), s.holds(&m, None) || risk > p);
        prop_assert_eq!(any.to_string().parse::<Trigger>().unwrap(), any);
        let unresolved = Trigger::Risk { horizon_s: 0.5 + a, alpha: 0.001 + p / 2.0 };
        prop_assert_eq!(unresolved.to_string().parse::<Trigger>().unwrap(), unresolved);
    }

    /// Under `agree`, the wheel never goes back unless the last K manual
    /// ticks were all clear, agreeing within the tolerance, on a straight
    /// enough road and not vetoed, and the safety driver drove at least the
    /// minimum time.
    #[test]
    fn no_hand_back_before_k_agreeing_ticks_ever(
        off in 1u32..6, min_manual in 0u32..12,
        script in proptest::collection::vec(
            (any::<bool>(), -0.1f64..0.1, 0.0f64..0.02, any::<bool>()), 1..300),
    ) {
        let rule = HandBack::Agree { tolerance: 0.05, max_curvature: 0.01 };
        let mut sup = Supervisor::new(SupervisorConfig {
            trigger: Trigger::Std { threshold: 0.5 },
            on_ticks: 1,
            off_ticks: off,
            hand_back: rule,
            min_manual_ticks: min_manual,
        }).unwrap();
        let mut ready_run = 0u32;
        let mut since = None;
        for (t, &(held, gap, curvature, busy)) in script.iter().enumerate() {
            let t = t as u64;
            let ctx = TickContext {
                safety_steer: Some(0.3 + gap),
                curvature_ahead: Some(curvature),
                safety_busy: busy,
                risk: None,
            };
            let mode_before = sup.mode();
            let o = sup.tick_with(t, 0.0, metrics(held), &ctx).unwrap();
            if mode_before == Mode::Manual {
                let ready = !held && !busy && gap.abs() <= 0.05 && curvature < 0.01;
                prop_assert_eq!(o.ready, Some(ready));
                ready_run = if ready { ready_run + 1 } else { 0 };
                if o.mode == Mode::Autonomous {
                    prop_assert!(ready_run >= off, "back after {} ready ticks", ready_run);
                    let driven = t - since.unwrap();
                    prop_assert!(driven >= u64::from(min_manual), "back after {}", driven);
                }
            } else {
                prop_assert_eq!(o.ready, None);
            }
            if o.mode != mode_before {
                since = (o.mode == Mode::Manual).then_some(t);
                ready_run = 0;
            }
        }
    }

    #[test]
    fn garbage_never_panics(s in "\\PC{0,20}") {
        let _ = s.parse::<Trigger>();
        let _ = s.parse::<HandBack>();
        let _ = format!("any({s},{s})").parse::<Trigger>();
    }
}
