//! The triggers' rules, text forms and resolutions.

use super::*;

fn m(mean: f64, std: f64) -> TickMetrics {
    TickMetrics::from_mean_std(mean, std)
}

#[test]
fn cov_rule_is_symmetric_in_the_sign_of_the_mean() {
    let t = Trigger::default();
    assert!(t.holds(&m(-0.1, 0.0031), None)); // cov = -3.1
    assert!(t.holds(&m(0.1, 0.0031), None));
    assert!(!t.holds(&m(-0.1, 0.0029), None));
    assert!(!t.holds(&m(100.0, 3.0), None)); // exactly 3 is not beyond 3
}

#[test]
fn relstd_is_cov_away_from_zero_and_absolute_near_it() {
    let t: Trigger = "relstd:0.03:0.02".parse().unwrap();
    // |mean| = 0.5 >= floor: std > 0.015, i.e. |cov| > 3.
    assert!(t.holds(&m(-0.5, 0.016), None));
    assert!(!t.holds(&m(-0.5, 0.014), None));
    // mean 0: std > 0.03 * 0.02 = 0.0006, where cov:3 fires on any spread.
    assert!(!t.holds(&m(0.0, 0.0005), None));
    assert!(Trigger::default().holds(&m(0.0, 0.0005), None));
    assert!(t.holds(&m(0.0, 0.0007), None));
}

#[test]
fn any_holds_when_either_part_holds_and_round_trips() {
    let t: Trigger = "any(std:0.02,cov:50)".parse().unwrap();
    assert_eq!(t.to_string(), "any(std:0.02,cov:50)");
    assert!(t.holds(&m(0.0, 0.03), None)); // std fires
    assert!(!t.holds(&m(0.1, 0.01), None)); // cov 10 % < 50, std 0.01 < 0.02
    assert!(t.holds(&m(0.001, 0.01), None)); // cov = 1000 % fires, std does not
    let nested: Trigger = "any(never,any(std:1,relstd:0.03:0.02))".parse().unwrap();
    assert_eq!(nested.parts().len(), 3);
    assert_eq!(nested.to_string().parse::<Trigger>().unwrap(), nested);
}

#[test]
fn bad_any_strings_say_why() {
    for (s, says) in [
        ("any(std:0.1)", "at least two"),
        ("any(std:0.1,cov:3", "end with ')'"),
        ("any(std:0.1),cov:3)", "unbalanced"),
        ("any(std:0.1,wobble:3)", "unknown trigger"),
        ("any(std:-1,cov:3)", ">= 0"),
    ] {
        let err = s.parse::<Trigger>().unwrap_err().to_string();
        assert!(err.contains(says), "{s}: {err}");
    }
}

#[test]
fn calibrated_parses_resolves_and_refuses_bad_alphas() {
    let t: Trigger = "calibrated".parse().unwrap();
    assert_eq!(t, Trigger::Calibrated { alpha: 0.01 });
    assert_eq!(t.to_string().parse::<Trigger>().unwrap(), t);
    let any: Trigger = "any(calibrated:0.05,cov:50)".parse().unwrap();
    assert!(any.is_calibrated() && !Trigger::default().is_calibrated());
    let r = any
        .resolve_calibrated(&mut |a| Ok::<_, ()>(a * 2.0))
        .unwrap();
    assert_eq!(r.to_string(), "any(std:0.1,cov:50)");
    assert!(
        crate::Supervisor::new(crate::SupervisorConfig {
            trigger: r,
            ..Default::default()
        })
        .is_ok()
    );
    // A supervisor refuses it unresolved, saying what to do.
    let cfg = crate::SupervisorConfig {
        trigger: any,
        ..Default::default()
    };
    let err = crate::Supervisor::new(cfg).unwrap_err().to_string();
    assert!(
        err.contains("calibrated") && err.contains("resolve"),
        "{err}"
    );
    for s in [
        "calibrated:0",
        "calibrated:1",
        "calibrated:NaN",
        "calibrated:abc",
        "calibrated:",
    ] {
        let err = s.parse::<Trigger>().unwrap_err().to_string();
        assert!(err.contains("alpha"), "{s}: {err}");
    }
}

#[test]
fn spread_parses_reads_the_predictor_and_resolves_to_std() {
    let t: Trigger = "spread".parse().unwrap();
    assert_eq!(
        t,
        Trigger::Spread {
            alpha: DEFAULT_ALPHA
        }
    );
    assert_eq!(t.to_string(), "spread:0.01");
    let any: Trigger = "any(spread:0.001,risk:1)".parse().unwrap();
    assert!(any.is_risk() && !any.is_calibrated() && !any.needs_risk());
    let r = any.resolve_spread(&mut |a| Ok::<_, ()>(a * 100.0)).unwrap();
    assert_eq!(r.to_string(), "any(std:0.1,risk:1:0.01)");
    assert!(!t.holds(&m(0.0, 9.0), None), "unresolved, it never holds");
    for (bad, what) in [
        ("spread:0", "alpha"),
        ("spread:1", "alpha"),
        ("spread:1:2", "ALPHA"),
    ] {
        let e = bad.parse::<Trigger>().unwrap_err().to_string();
        assert!(e.contains(what), "{bad}: {e}");
    }
    let cfg = crate::SupervisorConfig {
        trigger: t,
        ..Default::default()
    };
    assert!(
        crate::Supervisor::new(cfg).is_err(),
        "unresolved spread refused"
    );
}

#[test]
fn risk_parses_resolves_and_compares_the_probability() {
    let t: Trigger = "risk:1.5".parse().unwrap();
    assert_eq!(
        t,
        Trigger::Risk {
            horizon_s: 1.5,
            alpha: DEFAULT_ALPHA
        }
    );
    assert_eq!(t.to_string().parse::<Trigger>().unwrap(), t);
    let any: Trigger = "any(calibrated:0.01,risk:1:0.02)".parse().unwrap();
    assert!(any.is_risk() && !any.needs_risk());
    let r = any
        .resolve_risk(&mut |h, a| Ok::<_, ()>(h * a * 10.0))
        .unwrap();
    assert_eq!(r.to_string(), "any(calibrated:0.01,riskp:0.2)");
    assert!(!r.is_risk() && r.needs_risk());
    let p: Trigger = "riskp:0.2".parse().unwrap();
    let quiet = m(0.1, 0.0);
    assert!(p.holds(&quiet, Some(0.21)));
    assert!(!p.holds(&quiet, Some(0.2))); // exactly P is not beyond P
    assert!(!p.holds(&quiet, None));
    // A supervisor refuses it unresolved.
    let err = crate::Supervisor::new(crate::SupervisorConfig {
        trigger: "risk:1".parse().unwrap(),
        ..Default::default()
    })
    .unwrap_err()
    .to_string();
    assert!(err.contains("risk") && err.contains("train-risk"), "{err}");
    for (s, says) in [
        ("risk", "HORIZON"),
        ("risk:0", "horizon"),
        ("risk:-1", "horizon"),
        ("risk:inf", "horizon"),
        ("risk:1:0", "alpha"),
        ("risk:1:1", "alpha"),
        ("risk:1:0.1:3", "HORIZON"),
        ("riskp:1", "below 1"),
        ("riskp:-0.1", ">= 0"),
        ("riskp:x", "not a number"),
    ] {
        let err = s.parse::<Trigger>().unwrap_err().to_string();
        assert!(err.contains(says), "{s}: {err}");
    }
}

/// A supervisor with `riskp` hands over on the risk of the context,
/// refuses a tick without one and a probability outside [0, 1].
#[test]
fn a_risk_supervisor_reads_the_context_and_refuses_ticks_without_risk() {
    let mut sup = crate::Supervisor::new(crate::SupervisorConfig {
        trigger: "riskp:0.5".parse().unwrap(),
        on_ticks: 2,
        ..Default::default()
    })
    .unwrap();
    let ctx = |p: Option<f64>| crate::TickContext {
        risk: p,
        ..Default::default()
    };
    let quiet = m(0.1, 0.0);
    for bad in [None, Some(1.5), Some(f64::NAN)] {
        let err = sup.tick_with(0, 0.0, quiet, &ctx(bad)).unwrap_err();
        assert!(err.to_string().contains("risk"), "{bad:?}: {err}");
    }
    let modes: Vec<_> = [0.2, 0.6, 0.7, 0.1]
        .iter()
        .enumerate()
        .map(|(i, &p)| {
            sup.tick_with(i as u64, 0.0, quiet, &ctx(Some(p)))
                .unwrap()
                .mode
        })
        .collect();
    use crate::Mode::{Autonomous as A, Manual as M};
    assert_eq!(modes, [A, A, M, M]);
}

#[test]
fn never_never_holds() {
    assert!(!Trigger::Never.holds(&m(0.0, 1e9), None));
}

#[test]
fn prefer_parses_round_trips_picks_its_part_and_must_be_resolved() {
    let text = "prefer(any(spread:0.01,risk:1:0.01),calibrated:0.01)";
    let t: Trigger = text.parse().unwrap();
    assert_eq!(t.to_string(), text);
    assert!(t.needs_model() && t.is_risk() && t.is_calibrated());
    // never holds unresolved, and a supervisor refuses it
    assert!(!t.holds(&m(0.0, 10.0), Some(1.0)));
    let config = crate::SupervisorConfig {
        trigger: t.clone(),
        ..Default::default()
    };
    let e = config.validate().unwrap_err().to_string();
    assert!(e.contains("prefer"), "{e}");
    // the caller's look at the model picks the part
    let with = t.resolve_prefer(&|a| a.is_risk());
    assert_eq!(with.to_string(), "any(spread:0.01,risk:1:0.01)");
    let without = t.resolve_prefer(&|_| false);
    assert_eq!(without.to_string(), "calibrated:0.01");
    assert!(!without.needs_model() || without.is_calibrated());
    // any other trigger is itself
    let plain: Trigger = "std:0.1".parse().unwrap();
    assert_eq!(plain.resolve_prefer(&|_| false), plain);
    assert!(!plain.needs_model());
}

#[test]
fn bad_prefer_strings_say_why() {
    for (text, says) in [
        ("prefer(std:0.1)", "two triggers"),
        ("prefer(std:0.1,cov:3,never)", "two triggers"),
        ("prefer(std:0.1,cov:3", "must end with ')'"),
        ("prefer(prefer(std:0.1,cov:3),never)", "does not nest"),
        ("any(prefer(std:0.1,cov:3),never)", "outermost"),
        ("prefer(std:x,cov:3)", "threshold"),
    ] {
        let e = text.parse::<Trigger>().unwrap_err().to_string();
        assert!(e.contains(says), "{text}: {e}");
    }
}
