//! The channels a drive log adds to the log crate's: `/uncertainty`
//! (`bayesteer.Uncertainty`, every logged tick) and `/handover`
//! (`bayesteer.Handover`, each supervisor transition, also as text on
//! `/log`). They speak the supervisor's language, so they live with the
//! drive that writes them and reach the log through its generic channel
//! API ([`LogWriter::write_message`] with a [`Topic`]).

use bayesteer_log::encoding::encode_prost;
use bayesteer_log::foxglove::LogLevel;
use bayesteer_log::{LogMessage, LogWriter, ProtoField, ProtoSchema, ProtoType, SchemaDef, Topic};
use serde::{Deserialize, Serialize};

/// `/uncertainty`: `bayesteer.Uncertainty` ([`UncertaintyRecord`]), per
/// logged tick of a drive.
pub const UNCERTAINTY: Topic = Topic {
    name: "/uncertainty",
    schema: SchemaDef {
        name: "bayesteer.Uncertainty",
        text: include_str!("schemas/bayesteer.Uncertainty.json"),
        proto: ProtoSchema::Fields(&UNCERTAINTY_FIELDS),
    },
};
/// `/handover`: `bayesteer.Handover` ([`HandoverRecord`]), one per
/// supervisor transition.
pub const HANDOVER: Topic = Topic {
    name: "/handover",
    schema: SchemaDef {
        name: "bayesteer.Handover",
        text: include_str!("schemas/bayesteer.Handover.json"),
        proto: ProtoSchema::Fields(&HANDOVER_FIELDS),
    },
};

/// `bayesteer.Uncertainty`: the spread of the MC steering prediction at one
/// tick and the supervisor's mode. Non-finite floats are written as `null`
/// in JSON (serde_json's rule; the CoV is undefined where the mean is 0)
/// and as they are in protobuf (whose message is [`UNCERTAINTY_FIELDS`]).
#[derive(Clone, PartialEq, Serialize, prost::Message)]
pub struct UncertaintyRecord {
    /// Control tick index.
    #[prost(uint64, tag = "1")]
    pub tick: u64,
    /// Mean of the MC steering samples.
    #[prost(double, tag = "2")]
    pub mean: f64,
    /// Standard deviation of the MC steering samples.
    #[prost(double, tag = "3")]
    pub std: f64,
    /// Coefficient of variation, 100 * std / mean (signed); `null` in the
    /// JSON log where not finite.
    #[prost(double, tag = "4")]
    pub cov: f64,
    /// The failure predictor's probability; left out of the message when
    /// the trigger reads none.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[prost(double, optional, tag = "5")]
    pub risk: Option<f64>,
    /// Samples farther than 2 std from the mean at this tick.
    #[prost(uint32, tag = "6")]
    pub odd_count: u32,
    /// Running total of odd counts.
    #[prost(uint64, tag = "7")]
    pub odd_total: u64,
    /// Supervisor mode, e.g. `autonomous` or `manual`.
    #[prost(string, tag = "8")]
    pub mode: String,
}

/// The protobuf fields of `bayesteer.Uncertainty` ([`UncertaintyRecord`]).
pub const UNCERTAINTY_FIELDS: [ProtoField; 8] = [
    ProtoField::new("tick", 1, ProtoType::Uint64),
    ProtoField::new("mean", 2, ProtoType::Double),
    ProtoField::new("std", 3, ProtoType::Double),
    ProtoField::new("cov", 4, ProtoType::Double),
    ProtoField::optional("risk", 5, ProtoType::Double),
    ProtoField::new("odd_count", 6, ProtoType::Uint32),
    ProtoField::new("odd_total", 7, ProtoType::Uint64),
    ProtoField::new("mode", 8, ProtoType::String),
];

impl LogMessage for UncertaintyRecord {
    fn encode_protobuf(&self, buf: &mut Vec<u8>) -> bayesteer_log::Result<()> {
        encode_prost(self, buf)
    }
}

/// `bayesteer.Handover`: one supervisor transition (in protobuf the
/// message of [`HANDOVER_FIELDS`]).
#[derive(Clone, PartialEq, Serialize, Deserialize, prost::Message)]
#[serde(deny_unknown_fields)]
pub struct HandoverRecord {
    /// Control tick of the transition.
    #[prost(uint64, tag = "1")]
    pub tick: u64,
    /// Arc length at the transition, m.
    #[prost(double, tag = "2")]
    pub s: f64,
    /// Mode before.
    #[prost(string, tag = "3")]
    pub from: String,
    /// Mode after.
    #[prost(string, tag = "4")]
    pub to: String,
    /// Why, e.g. `|cov| > 3 for 50 ticks`.
    #[prost(string, tag = "5")]
    pub reason: String,
}

/// The protobuf fields of `bayesteer.Handover` ([`HandoverRecord`]).
pub const HANDOVER_FIELDS: [ProtoField; 5] = [
    ProtoField::new("tick", 1, ProtoType::Uint64),
    ProtoField::new("s", 2, ProtoType::Double),
    ProtoField::new("from", 3, ProtoType::String),
    ProtoField::new("to", 4, ProtoType::String),
    ProtoField::new("reason", 5, ProtoType::String),
];

impl LogMessage for HandoverRecord {
    fn encode_protobuf(&self, buf: &mut Vec<u8>) -> bayesteer_log::Result<()> {
        encode_prost(self, buf)
    }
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
    fn the_field_tables_describe_the_protobuf_bytes() {
        use bayesteer_log::encoding::check_table;
        let u = UncertaintyRecord {
            tick: 1,
            mean: 0.1,
            std: 0.2,
            cov: 200.0,
            risk: Some(0.5),
            odd_count: 3,
            odd_total: 9,
            mode: "manual".into(),
        };
        let mut buf = Vec::new();
        u.encode_protobuf(&mut buf).unwrap();
        check_table(&UNCERTAINTY_FIELDS, &buf).unwrap();
        assert_eq!(
            <UncertaintyRecord as prost::Message>::decode(&buf[..]).unwrap(),
            u
        );
        let h = HandoverRecord {
            tick: 2,
            s: 3.0,
            from: "autonomous".into(),
            to: "manual".into(),
            reason: "std".into(),
        };
        buf.clear();
        h.encode_protobuf(&mut buf).unwrap();
        check_table(&HANDOVER_FIELDS, &buf).unwrap();
        assert_eq!(
            <HandoverRecord as prost::Message>::decode(&buf[..]).unwrap(),
            h
        );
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
