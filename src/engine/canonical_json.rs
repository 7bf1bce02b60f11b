//! Canonical JSON: one byte string per JSON value, whatever order its object keys were built
//! in, so that content keys never depend on map ordering (serde_json's `preserve_order`
//! feature, if some other crate turns it on, would otherwise leak insertion order).
//!
//! Rules: object members sorted by the UTF-8 bytes of their keys; no whitespace; strings
//! escaped exactly as serde_json escapes them; numbers written as serde_json writes them
//! (integers in decimal, floats in shortest round-trip form, so `1` and `1.0` differ).

use serde_json::Value;

/// The canonical encoding of `value`.
pub fn canonical_json(value: &Value) -> String {
    let mut out = String::new();
    write_value(value, &mut out);
    out
}

fn write_value(value: &Value, out: &mut String) {
    match value {
        Value::Null => out.push_str("null"),
        Value::Bool(b) => out.push_str(if *b { "true" } else { "false" }),
        Value::Number(n) => out.push_str(&n.to_string()),
        Value::String(s) => write_string(s, out),
        Value::Array(items) => {
            out.push('[');
            for (i, item) in items.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                write_value(item, out);
            }
            out.push(']');
        }
        Value::Object(map) => {
            let mut members: Vec<(&String, &Value)> = map.iter().collect();
            members.sort_by(|a, b| a.0.as_bytes().cmp(b.0.as_bytes()));
            out.push('{');
            for (i, (key, item)) in members.into_iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                write_string(key, out);
                out.push(':');
                write_value(item, out);
            }
            out.push('}');
        }
    }
}

fn write_string(s: &str, out: &mut String) {
    // Serialising a &str cannot fail; the fallback keeps this total without a panic path.
    match serde_json::to_string(s) {
        Ok(quoted) => out.push_str(&quoted),
        Err(_) => out.push_str("\"\""),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn object_keys_are_sorted_at_every_depth() {
        let value = json!({"b": 1, "a": {"z": [true, null], "c": "x\"y"}});
        assert_eq!(
            canonical_json(&value),
            r#"{"a":{"c":"x\"y","z":[true,null]},"b":1}"#
        );
    }

    #[test]
    fn insertion_order_does_not_matter() {
        let mut first = serde_json::Map::new();
        first.insert("seed".into(), json!(7));
        first.insert("attempts".into(), json!(2700));
        let mut second = serde_json::Map::new();
        second.insert("attempts".into(), json!(2700));
        second.insert("seed".into(), json!(7));
        assert_eq!(
            canonical_json(&Value::Object(first)),
            canonical_json(&Value::Object(second))
        );
    }

    #[test]
    fn integers_and_floats_stay_distinct() {
        assert_eq!(canonical_json(&json!([1, 1.0, 0.1])), "[1,1.0,0.1]");
    }
}
