//! Trigger strings: what parses, what it means, and clear errors for what
//! does not.

use bayesteer_supervisor::{SupervisorConfig, SupervisorError, Trigger};

#[test]
fn the_documented_forms_parse() {
    assert_eq!(
        "cov:3".parse::<Trigger>().unwrap(),
        Trigger::Cov { threshold: 3.0 }
    );
    assert_eq!("cov".parse::<Trigger>().unwrap(), Trigger::default());
    assert_eq!(
        "std:0.05".parse::<Trigger>().unwrap(),
        Trigger::Std { threshold: 0.05 }
    );
    assert_eq!(
        " relstd:0.03:0.02 ".parse::<Trigger>().unwrap(),
        Trigger::RelStd {
            ratio: 0.03,
            floor: 0.02
        }
    );
    assert_eq!("never".parse::<Trigger>().unwrap(), Trigger::Never);
    assert_eq!(
        "cov:2.5e0".parse::<Trigger>().unwrap(),
        Trigger::Cov { threshold: 2.5 }
    );
}

#[test]
fn display_writes_what_parse_reads() {
    for s in ["cov:3", "std:0.05", "relstd:0.03:0.02", "never", "cov:0.1"] {
        let t: Trigger = s.parse().unwrap();
        assert_eq!(t.to_string(), s);
    }
    assert_eq!(Trigger::default().to_string(), "cov:3");
}

/// The error for `input`, with its message checked to name the string and
/// to contain `expect`.
fn parse_error(input: &str, expect: &str) -> SupervisorError {
    let e = input.parse::<Trigger>().unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains(&format!("{input:?}")), "{msg}");
    assert!(msg.contains(expect), "{input}: {msg}");
    e
}

#[test]
fn malformed_strings_are_clear_errors() {
    let e = parse_error("cov:abc", "threshold \"abc\" is not a number");
    assert!(matches!(e, SupervisorError::BadTrigger { .. }));
    parse_error("cov:abc", "cov:THRESHOLD");
    parse_error("cov:-1", "threshold must be >= 0, got -1");
    parse_error("std:", "threshold is missing; expected std:THRESHOLD");
    parse_error("std", "expected std:THRESHOLD");
    parse_error("cov:3:4", "expected cov:THRESHOLD");
    parse_error("cov:inf", "finite");
    parse_error("cov:NaN", "finite");
    parse_error("cov:1e7", "below the CoV cap");
    parse_error("relstd:0.03", "expected relstd:RATIO:FLOOR");
    parse_error("relstd:0.03:0", "floor must be > 0");
    parse_error("relstd:-0.1:0.02", "ratio must be >= 0");
    parse_error("relstd:x:0.02", "ratio \"x\" is not a number");
    parse_error("never:1", "expected never");
}

#[test]
fn unknown_names_list_the_known_forms() {
    for input in ["foo:3", "COV:3", "", "cv:3"] {
        let e = input.parse::<Trigger>().unwrap_err();
        assert!(matches!(e, SupervisorError::UnknownTrigger { .. }), "{e}");
        let msg = e.to_string();
        assert!(msg.contains(&format!("{input:?}")), "{msg}");
        assert!(
            msg.contains("relstd:RATIO:FLOOR") && msg.contains("never"),
            "{msg}"
        );
    }
}

#[test]
fn a_trigger_built_in_code_is_validated_too() {
    let config = SupervisorConfig {
        trigger: Trigger::Std { threshold: -0.5 },
        ..SupervisorConfig::default()
    };
    let e = config.validate().unwrap_err();
    assert!(e.to_string().contains("std:-0.5"), "{e}");
}

#[test]
fn config_reads_from_json_with_defaults_and_rejects_unknown_fields() {
    let c: SupervisorConfig = serde_json::from_str("{}").unwrap();
    assert_eq!(c, SupervisorConfig::default());
    assert_eq!(
        (c.trigger, c.on_ticks, c.off_ticks),
        (Trigger::default(), 50, 50)
    );
    let c: SupervisorConfig =
        serde_json::from_str(r#"{"trigger":"relstd:0.03:0.02","on_ticks":20}"#).unwrap();
    assert_eq!(c.on_ticks, 20);
    assert_eq!(c.off_ticks, 50);
    assert_eq!(
        serde_json::to_string(&c).unwrap(),
        r#"{"trigger":"relstd:0.03:0.02","on_ticks":20,"off_ticks":50,"hand_back":"clear","min_manual_ticks":0}"#
    );
    let e = serde_json::from_str::<SupervisorConfig>(r#"{"on_tick":20}"#).unwrap_err();
    assert!(e.to_string().contains("unknown field `on_tick`"), "{e}");
    let e = serde_json::from_str::<SupervisorConfig>(r#"{"trigger":"cov:abc"}"#).unwrap_err();
    assert!(e.to_string().contains("cov:abc"), "{e}");
}

#[test]
fn zero_ticks_in_the_config_is_an_error() {
    let c = SupervisorConfig {
        on_ticks: 0,
        ..SupervisorConfig::default()
    };
    assert_eq!(
        c.validate(),
        Err(SupervisorError::ZeroTicks { param: "on_ticks" })
    );
    let c = SupervisorConfig {
        off_ticks: 0,
        ..SupervisorConfig::default()
    };
    let e = bayesteer_supervisor::Supervisor::new(c).unwrap_err();
    assert_eq!(e.to_string(), "off_ticks must be at least 1 tick, got 0");
}
