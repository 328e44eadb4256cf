//! A check of a message against the subset of JSON Schema that bayesteer's
//! schemas use (`type`, `minimum`, `maximum`, `oneOf` of `const`s, `items`,
//! `properties`, `required`, `additionalProperties: false`): enough to
//! test that what a channel carries follows its schema without a JSON
//! Schema library. The full check with the `jsonschema` package is in the
//! Python tests.

use serde_json::Value;

/// Where `message` breaks `schema`, one line each (`at.path: what`); empty
/// when it follows it. `at` names the message's root in the lines, e.g.
/// its topic.
pub fn schema_violations(schema: &Value, message: &Value, at: &str) -> Vec<String> {
    let mut errors = Vec::new();
    check(schema, message, at, &mut errors);
    errors
}

fn check(schema: &Value, v: &Value, at: &str, errors: &mut Vec<String>) {
    if let Some(t) = schema.get("type") {
        let types: Vec<&str> = match t {
            Value::String(s) => vec![s.as_str()],
            Value::Array(a) => a.iter().filter_map(Value::as_str).collect(),
            _ => vec![],
        };
        let ok = types.iter().any(|t| match *t {
            "object" => v.is_object(),
            "array" => v.is_array(),
            "string" => v.is_string(),
            "number" => v.is_number(),
            "integer" => v.is_i64() || v.is_u64(),
            "boolean" => v.is_boolean(),
            "null" => v.is_null(),
            _ => false,
        });
        if !ok {
            errors.push(format!("{at}: {v} is not of type {t}"));
            return;
        }
    }
    if let (Some(min), Some(x)) = (schema.get("minimum").and_then(Value::as_f64), v.as_f64())
        && x < min
    {
        errors.push(format!("{at}: {x} < minimum {min}"));
    }
    if let (Some(max), Some(x)) = (schema.get("maximum").and_then(Value::as_f64), v.as_f64())
        && x > max
    {
        errors.push(format!("{at}: {x} > maximum {max}"));
    }
    if let Some(Value::Array(options)) = schema.get("oneOf") {
        let n = options.iter().filter(|o| o.get("const") == Some(v)).count();
        if n != 1 {
            errors.push(format!("{at}: {v} matches {n} of oneOf"));
        }
    }
    if let (Some(items), Some(arr)) = (schema.get("items"), v.as_array()) {
        for (i, x) in arr.iter().enumerate() {
            check(items, x, &format!("{at}[{i}]"), errors);
        }
    }
    if let Some(obj) = v.as_object() {
        let props = schema.get("properties").and_then(Value::as_object);
        for key in schema
            .get("required")
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
            .filter_map(Value::as_str)
        {
            if !obj.contains_key(key) {
                errors.push(format!("{at}: missing required `{key}`"));
            }
        }
        for (k, x) in obj {
            match props.and_then(|p| p.get(k)) {
                Some(s) => check(s, x, &format!("{at}.{k}"), errors),
                None if schema.get("additionalProperties") == Some(&Value::Bool(false)) => {
                    errors.push(format!("{at}: unexpected `{k}`"))
                }
                None => {}
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::schemas;

    #[test]
    fn catches_what_it_checks() {
        let schema: Value = serde_json::from_str(schemas::LOG.text).unwrap();
        let bad = serde_json::json!({"timestamp": {"sec": -1, "nsec": 0}, "level": 9,
            "message": "m", "name": "n", "file": "f"});
        let errors = schema_violations(&schema, &bad, "log");
        assert_eq!(errors.len(), 3, "{errors:#?}");
        let good = serde_json::json!({"timestamp": {"sec": 1, "nsec": 0}, "level": 2,
            "message": "m", "name": "n", "file": "f", "line": 0});
        assert_eq!(
            schema_violations(&schema, &good, "log"),
            Vec::<String>::new()
        );
    }
}
