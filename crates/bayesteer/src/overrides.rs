//! Typed configuration from layers of field overrides: a serde struct's
//! defaults with the fields each layer names replaced in turn (nested maps
//! merge into nested structs), and a name the struct does not have an error
//! that lists the known ones. The Python extension builds every
//! `XxxParams` from keyword dicts this way.

use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::{Map, Value};

/// A layer names a field the struct does not have, or a value of the wrong
/// type or out of the struct's range.
#[derive(Debug, thiserror::Error)]
#[error("{what}: {message}")]
pub struct OverrideError {
    /// The struct (or nested field) at fault, e.g. `WorldParams.car`.
    pub what: String,
    /// What is wrong.
    pub message: String,
}

impl OverrideError {
    fn new(what: &str, message: impl ToString) -> Self {
        OverrideError {
            what: what.to_string(),
            message: message.to_string(),
        }
    }
}

/// A serde struct from its defaults with each layer's fields replaced in
/// turn; `what` names the struct in errors.
pub fn layered<T: Serialize + DeserializeOwned + Default>(
    layers: Vec<Map<String, Value>>,
    what: &str,
) -> Result<T, OverrideError> {
    let mut base = serde_json::to_value(T::default()).map_err(|e| OverrideError::new(what, e))?;
    for layer in layers {
        merge(&mut base, layer, what)?;
    }
    serde_json::from_value(base).map_err(|e| OverrideError::new(what, e))
}

/// Replaces the fields of `base` named in `over`, recursing into nested
/// structs; a name `base` does not have is an error listing the known ones.
fn merge(base: &mut Value, over: Map<String, Value>, what: &str) -> Result<(), OverrideError> {
    let Value::Object(b) = base else {
        return Ok(());
    };
    for (k, v) in over {
        let Some(slot) = b.get_mut(&k) else {
            let known: Vec<&str> = b.keys().map(String::as_str).collect();
            return Err(OverrideError::new(
                what,
                format!("unknown field `{k}`; known fields: {}", known.join(", ")),
            ));
        };
        match (slot, v) {
            (slot @ Value::Object(_), Value::Object(inner)) => {
                merge(slot, inner, &format!("{what}.{k}"))?
            }
            (slot, v) => *slot = v,
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use serde::Deserialize;

    use super::*;

    #[derive(Debug, Default, PartialEq, Serialize, Deserialize)]
    #[serde(deny_unknown_fields, default)]
    struct Inner {
        a: f64,
        b: u32,
    }

    #[derive(Debug, Default, PartialEq, Serialize, Deserialize)]
    #[serde(deny_unknown_fields, default)]
    struct Outer {
        x: f64,
        inner: Inner,
    }

    fn map(v: Value) -> Map<String, Value> {
        match v {
            Value::Object(m) => m,
            _ => unreachable!("a test literal"),
        }
    }

    #[test]
    fn later_layers_win_and_nested_maps_merge() {
        let o: Outer = layered(
            vec![
                map(serde_json::json!({"x": 1.0, "inner": {"a": 2.0}})),
                map(serde_json::json!({"inner": {"b": 3}})),
            ],
            "Outer",
        )
        .unwrap();
        assert_eq!(
            o,
            Outer {
                x: 1.0,
                inner: Inner { a: 2.0, b: 3 }
            }
        );
    }

    #[test]
    fn an_unknown_or_mistyped_field_is_named() {
        let e = layered::<Outer>(vec![map(serde_json::json!({"inner": {"c": 1}}))], "Outer")
            .unwrap_err();
        assert_eq!(e.what, "Outer.inner");
        assert!(
            e.message.contains("`c`") && e.message.contains("a, b"),
            "{e}"
        );
        let e = layered::<Outer>(vec![map(serde_json::json!({"x": "fast"}))], "Outer")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("Outer: "), "{e}");
    }
}
