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
    let default = serde_json::to_value(T::default()).map_err(|e| OverrideError::new(what, e))?;
    let mut base = default.clone();
    for layer in &layers {
        merge(&mut base, layer.clone(), what)?;
    }
    serde_json::from_value(base).map_err(|e| {
        culprit::<T>(&default, &layers, what).unwrap_or_else(|| OverrideError::new(what, e))
    })
}

/// The first overridden field that the struct refuses on its own (a
/// negative count, a string for a number), named by its path with the
/// range of an integer field: serde's own message names neither.
fn culprit<T: DeserializeOwned>(
    default: &Value,
    layers: &[Map<String, Value>],
    what: &str,
) -> Option<OverrideError> {
    let mut leaves = Vec::new();
    for layer in layers {
        collect_leaves(default, layer, &mut Vec::new(), &mut leaves);
    }
    leaves.into_iter().find_map(|(path, v)| {
        let mut one = default.clone();
        let mut slot = &mut one;
        for k in &path {
            slot = slot.get_mut(k.as_str())?;
        }
        *slot = v.clone();
        let e = serde_json::from_value::<T>(one).err()?;
        let field = format!("{what}.{}", path.join("."));
        Some(OverrideError::new(&field, with_range(&e.to_string())))
    })
}

/// The leaves of `over` (paths from the struct's root), recursing where
/// the struct has a nested struct.
fn collect_leaves<'a>(
    base: &Value,
    over: &'a Map<String, Value>,
    path: &mut Vec<String>,
    out: &mut Vec<(Vec<String>, &'a Value)>,
) {
    for (k, v) in over {
        path.push(k.clone());
        match (base.get(k.as_str()), v) {
            (Some(b @ Value::Object(_)), Value::Object(inner)) => {
                collect_leaves(b, inner, path, out)
            }
            _ => out.push((path.clone(), v)),
        }
        path.pop();
    }
}

/// serde's "expected u32" with the range it stands for.
fn with_range(message: &str) -> String {
    const RANGES: [(&str, u64); 5] = [
        ("u8", u8::MAX as u64),
        ("u16", u16::MAX as u64),
        ("u32", u32::MAX as u64),
        ("u64", u64::MAX),
        ("usize", usize::MAX as u64),
    ];
    for (ty, max) in RANGES {
        let expected = format!("expected {ty}");
        if message.ends_with(&expected) {
            return format!("{message}, an integer in [0, {max}]");
        }
    }
    message.to_string()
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
        assert!(e.starts_with("Outer.x: "), "{e}");
    }

    #[test]
    fn an_integer_out_of_its_range_is_named_with_the_range() {
        for bad in [serde_json::json!(-1), serde_json::json!(1u64 << 40)] {
            let e = layered::<Outer>(
                vec![
                    map(serde_json::json!({"x": 2.0})),
                    map(serde_json::json!({"inner": {"b": bad}})),
                ],
                "Outer",
            )
            .unwrap_err();
            assert_eq!(e.what, "Outer.inner.b");
            assert!(e.message.ends_with("an integer in [0, 4294967295]"), "{e}");
        }
    }
}
