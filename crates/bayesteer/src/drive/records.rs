//! The channels a drive log adds to the log crate's: `/uncertainty`
//! (`bayesteer.Uncertainty`, every logged tick) and `/handover`
//! (`bayesteer.Handover`, each supervisor transition, also as text on
//! `/log`). They speak the supervisor's language, so they live with the
//! drive that writes them and reach the log through its generic channel
//! API ([`LogWriter::write_message`] with a [`Topic`]).

use bayesteer_log::foxglove::LogLevel;
use bayesteer_log::{LogWriter, SchemaDef, Topic};
use serde::{Deserialize, Serialize};

/// `/uncertainty`: `bayesteer.Uncertainty` ([`UncertaintyRecord`]), per
/// logged tick of a drive.
pub const UNCERTAINTY: Topic = Topic {
    name: "/uncertainty",
    schema: SchemaDef {
        name: "bayesteer.Uncertainty",
        text: include_str!("schemas/bayesteer.Uncertainty.json"),
    },
};
/// `/handover`: `bayesteer.Handover` ([`HandoverRecord`]), one per
/// supervisor transition.
pub const HANDOVER: Topic = Topic {
    name: "/handover",
    schema: SchemaDef {
        name: "bayesteer.Handover",
        text: include_str!("schemas/bayesteer.Handover.json"),
    },
};

/// `bayesteer.Uncertainty`: the spread of the MC steering prediction at one
/// tick and the supervisor's mode. Non-finite floats are written as `null`
/// (serde_json's rule; the CoV is undefined where the mean is 0).
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct UncertaintyRecord {
    /// Control tick index.
    pub tick: u64,
    /// Mean of the MC steering samples.
    pub mean: f64,
    /// Standard deviation of the MC steering samples.
    pub std: f64,
    /// Coefficient of variation, 100 * std / mean (signed); `null` in the
    /// log where not finite.
    pub cov: f64,
    /// The failure predictor's probability; left out of the message when
    /// the trigger reads none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub risk: Option<f64>,
    /// Samples farther than 2 std from the mean at this tick.
    pub odd_count: u32,
    /// Running total of odd counts.
    pub odd_total: u64,
    /// Supervisor mode, e.g. `autonomous` or `manual`.
    pub mode: String,
}

/// `bayesteer.Handover`: one supervisor transition.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandoverRecord {
    /// Control tick of the transition.
    pub tick: u64,
    /// Arc length at the transition, m.
    pub s: f64,
    /// Mode before.
    pub from: String,
    /// Mode after.
    pub to: String,
    /// Why, e.g. `|cov| > 3 for 50 ticks`.
    pub reason: String,
}

/// Writes one `/uncertainty` record.
pub fn write_uncertainty(
    w: &mut LogWriter,
    time_ns: u64,
    record: &UncertaintyRecord,
) -> bayesteer_log::Result<()> {
    w.write_message(UNCERTAINTY, time_ns, record)
}

/// Writes a handover to `/handover` and, as text, to `/log`.
pub fn write_handover(
    w: &mut LogWriter,
    time_ns: u64,
    record: &HandoverRecord,
) -> bayesteer_log::Result<()> {
    w.write_message(HANDOVER, time_ns, record)?;
    let text = format!(
        "handover at tick {} (s = {:.1} m): {} -> {}: {}",
        record.tick, record.s, record.from, record.to, record.reason
    );
    w.write_log(time_ns, LogLevel::Info, "supervisor", &text)
}

#[cfg(test)]
mod tests {
    use super::*;
    use bayesteer_log::schema_violations;
    use serde_json::Value;

    fn schema(def: SchemaDef) -> Value {
        let v: Value = serde_json::from_str(def.text).expect(def.name);
        assert_eq!(v["title"], def.name, "title of {}", def.name);
        v
    }

    #[test]
    fn non_finite_cov_is_null_and_follows_the_schema() {
        let schema = schema(UNCERTAINTY.schema);
        for (cov, risk) in [(3.5, None), (f64::NAN, Some(0.25)), (f64::INFINITY, None)] {
            let u = UncertaintyRecord {
                tick: 2,
                mean: 0.1,
                std: 0.35,
                cov,
                risk,
                odd_count: 2,
                odd_total: 4,
                mode: "autonomous".into(),
            };
            let v = serde_json::to_value(&u).unwrap();
            assert_eq!(v["cov"].is_null(), !cov.is_finite(), "{v}");
            assert_eq!(v["mean"], 0.1);
            assert_eq!(v.get("risk").and_then(Value::as_f64), risk, "{v}");
            let errors = schema_violations(&schema, &v, "/uncertainty");
            assert!(errors.is_empty(), "{errors:#?}");
        }
    }

    #[test]
    fn a_handover_follows_its_schema_and_a_bad_one_does_not() {
        let schema = schema(HANDOVER.schema);
        let h = HandoverRecord {
            tick: 2,
            s: 0.1,
            from: "autonomous".into(),
            to: "manual".into(),
            reason: "|cov| > 3 for 50 ticks".into(),
        };
        let mut v = serde_json::to_value(&h).unwrap();
        assert!(schema_violations(&schema, &v, "/handover").is_empty());
        v["extra"] = Value::Bool(true);
        v.as_object_mut().unwrap().remove("reason");
        assert_eq!(schema_violations(&schema, &v, "/handover").len(), 2);
    }
}
