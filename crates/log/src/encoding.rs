//! How a log's messages are encoded: [`LogEncoding`] (JSON or protobuf),
//! the [`LogMessage`] trait every message type implements for both, and
//! the protobuf descriptors of bayesteer's own records ([`ProtoField`],
//! [`descriptor_set`]).
//!
//! Foxglove reads both natively. JSON channels carry a `jsonschema` schema
//! (Foxglove's official JSON Schemas and ours, [`crate::schemas`]);
//! protobuf channels carry a `protobuf` schema, a serialised
//! `google.protobuf.FileDescriptorSet`: Foxglove's official descriptors
//! (from the `foxglove` crate) for its message types, and for ours one
//! built here from the record's field table, which names the same fields
//! and tags as the record's `prost` derive (a test in each record's module
//! checks the two agree on the wire).

use std::fmt;
use std::str::FromStr;

use prost::Message as _;
use prost_types::field_descriptor_proto::{Label, Type};
use prost_types::{
    DescriptorProto, FieldDescriptorProto, FileDescriptorProto, FileDescriptorSet,
    OneofDescriptorProto,
};
use serde::{Deserialize, Serialize};

use crate::error::{LogError, Result};

/// The encoding of a log's messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LogEncoding {
    /// JSON messages with JSON Schemas: readable by eye and by any JSON
    /// tool, several times larger.
    Json,
    /// Protobuf messages with their descriptors (Foxglove's official ones
    /// for its types): the compact encoding, and the default.
    #[default]
    Protobuf,
}

impl LogEncoding {
    /// Every encoding, in the order the help lists them.
    pub const ALL: [LogEncoding; 2] = [LogEncoding::Protobuf, LogEncoding::Json];

    /// The name used on the command line and in configs.
    pub fn as_str(self) -> &'static str {
        match self {
            LogEncoding::Json => "json",
            LogEncoding::Protobuf => "protobuf",
        }
    }

    /// The MCAP schema encoding of the channels (a well-known value).
    pub fn schema_encoding(self) -> &'static str {
        match self {
            LogEncoding::Json => "jsonschema",
            LogEncoding::Protobuf => "protobuf",
        }
    }

    /// The MCAP message encoding of the channels (a well-known value).
    pub fn message_encoding(self) -> &'static str {
        match self {
            LogEncoding::Json => "json",
            LogEncoding::Protobuf => "protobuf",
        }
    }

    /// The encoding whose MCAP message encoding is `name`, if bayesteer
    /// reads it.
    pub fn from_message_encoding(name: &str) -> Option<LogEncoding> {
        LogEncoding::ALL
            .into_iter()
            .find(|e| e.message_encoding() == name)
    }
}

impl fmt::Display for LogEncoding {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for LogEncoding {
    type Err = LogError;

    fn from_str(s: &str) -> Result<Self> {
        LogEncoding::ALL
            .into_iter()
            .find(|e| e.as_str() == s)
            .ok_or_else(|| {
                LogError::param(
                    "log encoding",
                    format!("`{s}` is not one of protobuf, json"),
                )
            })
    }
}

/// A message a log can carry in either encoding: JSON through its serde
/// form, protobuf through [`encode_protobuf`](Self::encode_protobuf), in
/// the message type of its topic's [`crate::SchemaDef::proto`].
pub trait LogMessage: Serialize {
    /// Appends the message's protobuf encoding to `buf`.
    fn encode_protobuf(&self, buf: &mut Vec<u8>) -> Result<()>;
}

/// Encodes a `prost` message into `buf` (for [`LogMessage`] impls).
pub fn encode_prost(message: &impl prost::Message, buf: &mut Vec<u8>) -> Result<()> {
    message
        .encode(buf)
        .map_err(|e| LogError::param("protobuf message", format!("cannot encode: {e}")))
}

/// The scalar type of a field of one of bayesteer's own protobuf records.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProtoType {
    /// `double`.
    Double,
    /// `uint64`.
    Uint64,
    /// `uint32`.
    Uint32,
    /// `bool`.
    Bool,
    /// `string`.
    String,
}

impl ProtoType {
    fn descriptor_type(self) -> Type {
        match self {
            ProtoType::Double => Type::Double,
            ProtoType::Uint64 => Type::Uint64,
            ProtoType::Uint32 => Type::Uint32,
            ProtoType::Bool => Type::Bool,
            ProtoType::String => Type::String,
        }
    }

    /// The protobuf wire type of the field (0 varint, 1 fixed 64-bit, 2
    /// length-delimited).
    pub fn wire_type(self) -> u32 {
        match self {
            ProtoType::Uint64 | ProtoType::Uint32 | ProtoType::Bool => 0,
            ProtoType::Double => 1,
            ProtoType::String => 2,
        }
    }
}

/// One field of one of bayesteer's own protobuf records: what its
/// descriptor says, and what its `prost` derive must say too.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ProtoField {
    /// Field name, the JSON form's key.
    pub name: &'static str,
    /// Field number (the `prost` tag).
    pub number: i32,
    /// Scalar type.
    pub kind: ProtoType,
    /// A proto3 `optional` field (present or absent, like a JSON key that
    /// may be left out).
    pub optional: bool,
}

impl ProtoField {
    /// A plain field.
    pub const fn new(name: &'static str, number: i32, kind: ProtoType) -> Self {
        ProtoField {
            name,
            number,
            kind,
            optional: false,
        }
    }

    /// A proto3 `optional` field.
    pub const fn optional(name: &'static str, number: i32, kind: ProtoType) -> Self {
        ProtoField {
            name,
            number,
            kind,
            optional: true,
        }
    }
}

/// The serialised `FileDescriptorSet` of one proto3 message named
/// `full_name` (`package.Message`, e.g. `bayesteer.Command`) with `fields`:
/// the schema data of its protobuf channel.
pub fn descriptor_set(full_name: &str, fields: &[ProtoField]) -> Vec<u8> {
    let (package, name) = full_name.rsplit_once('.').unwrap_or(("", full_name));
    let mut oneofs = Vec::new();
    let field = fields
        .iter()
        .map(|f| {
            let oneof_index = f.optional.then(|| {
                oneofs.push(OneofDescriptorProto {
                    name: Some(format!("_{}", f.name)),
                    options: None,
                });
                (oneofs.len() - 1) as i32
            });
            FieldDescriptorProto {
                name: Some(f.name.to_string()),
                number: Some(f.number),
                label: Some(Label::Optional as i32),
                r#type: Some(f.kind.descriptor_type() as i32),
                json_name: Some(f.name.to_string()),
                oneof_index,
                proto3_optional: f.optional.then_some(true),
                ..Default::default()
            }
        })
        .collect();
    let message = DescriptorProto {
        name: Some(name.to_string()),
        field,
        oneof_decl: oneofs,
        ..Default::default()
    };
    let file = FileDescriptorProto {
        name: Some(format!("{}.proto", full_name.replace('.', "/"))),
        package: (!package.is_empty()).then(|| package.to_string()),
        message_type: vec![message],
        syntax: Some("proto3".into()),
        ..Default::default()
    };
    FileDescriptorSet { file: vec![file] }.encode_to_vec()
}

/// The full names (`package.Message`) of the top-level messages a
/// serialised `FileDescriptorSet` describes: what a reader checks a
/// protobuf channel's schema name against.
pub fn described_messages(descriptor_set: &[u8]) -> Result<Vec<String>> {
    let set = FileDescriptorSet::decode(descriptor_set)
        .map_err(|e| LogError::param("protobuf descriptor", e.to_string()))?;
    Ok(set
        .file
        .iter()
        .flat_map(|f| {
            let package = f.package.clone().unwrap_or_default();
            f.message_type.iter().map(move |m| {
                let name = m.name.clone().unwrap_or_default();
                if package.is_empty() {
                    name
                } else {
                    format!("{package}.{name}")
                }
            })
        })
        .collect())
}

/// The `(field number, wire type)` of every field in one encoded protobuf
/// message, in order: what a test compares with a [`ProtoField`] table.
pub fn wire_fields(mut data: &[u8]) -> Result<Vec<(u32, u32)>> {
    use prost::encoding::{DecodeContext, decode_key, skip_field};
    let bad = |e: prost::DecodeError| LogError::param("protobuf message", e.to_string());
    let mut out = Vec::new();
    while !data.is_empty() {
        let (tag, wire) = decode_key(&mut data).map_err(bad)?;
        out.push((tag, wire as u32));
        skip_field(wire, tag, &mut data, DecodeContext::default()).map_err(bad)?;
    }
    Ok(out)
}

/// Checks that `data`, one record encoded by its `prost` derive with every
/// field set to a non-default value, has exactly the fields of `table` with
/// their wire types: the descriptor written to the log then describes the
/// bytes. The mismatch is named.
pub fn check_table(table: &[ProtoField], data: &[u8]) -> Result<()> {
    let got = wire_fields(data)?;
    let want: Vec<(u32, u32)> = table
        .iter()
        .map(|f| (f.number as u32, f.kind.wire_type()))
        .collect();
    if got != want {
        return Err(LogError::param(
            "protobuf field table",
            format!("the record encodes (tag, wire type) {got:?}, its table says {want:?}"),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encodings_round_trip_their_names() {
        for e in LogEncoding::ALL {
            assert_eq!(e.as_str().parse::<LogEncoding>().unwrap(), e);
            assert_eq!(
                LogEncoding::from_message_encoding(e.message_encoding()),
                Some(e)
            );
        }
        let err = "cbor".parse::<LogEncoding>().unwrap_err().to_string();
        assert!(
            err.contains("`cbor`") && err.contains("protobuf, json"),
            "{err}"
        );
        assert_eq!(LogEncoding::default(), LogEncoding::Protobuf);
    }

    #[test]
    fn a_descriptor_names_its_package_fields_and_optional_oneof() {
        let fields = [
            ProtoField::new("tick", 1, ProtoType::Uint64),
            ProtoField::optional("risk", 2, ProtoType::Double),
        ];
        let data = descriptor_set("bayesteer.X", &fields);
        assert_eq!(described_messages(&data).unwrap(), ["bayesteer.X"]);
        let set = FileDescriptorSet::decode(&data[..]).unwrap();
        let file = &set.file[0];
        assert_eq!(file.package.as_deref(), Some("bayesteer"));
        assert_eq!(file.syntax.as_deref(), Some("proto3"));
        let m = &file.message_type[0];
        assert_eq!(m.name.as_deref(), Some("X"));
        assert_eq!(m.field[0].r#type, Some(Type::Uint64 as i32));
        assert_eq!(m.field[1].proto3_optional, Some(true));
        assert_eq!(m.field[1].oneof_index, Some(0));
        assert_eq!(m.oneof_decl[0].name.as_deref(), Some("_risk"));
    }

    #[test]
    fn a_table_that_disagrees_with_the_bytes_is_named() {
        let mut buf = Vec::new();
        prost::encoding::uint64::encode(1, &5, &mut buf);
        prost::encoding::double::encode(2, &0.5, &mut buf);
        let good = [
            ProtoField::new("tick", 1, ProtoType::Uint64),
            ProtoField::new("x", 2, ProtoType::Double),
        ];
        check_table(&good, &buf).unwrap();
        let bad = [
            ProtoField::new("tick", 1, ProtoType::Uint64),
            ProtoField::new("x", 2, ProtoType::String),
        ];
        let e = check_table(&bad, &buf).unwrap_err().to_string();
        assert!(e.contains("table says"), "{e}");
    }
}
