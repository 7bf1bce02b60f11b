//! The generated JSON Schema: stable, valid JSON, and documented for editor completion.

use graspx::manifest::json_schema;
use serde_json::Value;

fn properties_without_description(schema: &Value, path: &str, missing: &mut Vec<String>) {
    if let Some(properties) = schema.get("properties").and_then(Value::as_object) {
        for (key, property) in properties {
            if property
                .get("description")
                .and_then(Value::as_str)
                .is_none_or(str::is_empty)
            {
                missing.push(format!("{path}.{key}"));
            }
        }
    }
}

#[test]
fn schema_is_pretty_json_with_a_trailing_newline() {
    let text = json_schema();
    assert!(text.ends_with("}\n"));
    assert!(text.contains("\n  \"$defs\": {"), "pretty-printed");
    let schema: Value = serde_json::from_str(&text).expect("valid JSON");
    assert_eq!(schema["title"], "Manifest");
    assert_eq!(schema["required"], serde_json::json!(["experiment"]));
}

#[test]
fn every_key_has_a_description() {
    let schema: Value = serde_json::from_str(&json_schema()).expect("valid JSON");
    let mut missing = Vec::new();
    properties_without_description(&schema, "manifest", &mut missing);
    for (name, definition) in schema["$defs"].as_object().expect("$defs") {
        properties_without_description(definition, name, &mut missing);
    }
    assert!(
        missing.is_empty(),
        "keys without a description: {missing:?}"
    );
}

#[test]
fn schema_carries_names_ranges_and_units() {
    let schema: Value = serde_json::from_str(&json_schema()).expect("valid JSON");
    let simulate = &schema["$defs"]["SimulateSection"]["properties"];
    assert_eq!(simulate["timestep"]["minimum"], 0.0005);
    assert_eq!(simulate["timestep"]["maximum"], 0.01);
    assert!(
        simulate["timestep"]["description"]
            .as_str()
            .expect("text")
            .contains(" s ")
    );
    assert_eq!(simulate["attempts_per_configuration"]["default"], 1875);
    assert_eq!(
        schema["$defs"]["SimulateSection"]["additionalProperties"],
        false
    );
    let shapes: Vec<&str> = schema["$defs"]["Shape"]["oneOf"]
        .as_array()
        .expect("variants")
        .iter()
        .filter_map(|variant| variant["const"].as_str())
        .collect();
    assert_eq!(shapes, graspx::vocabulary::Shape::NAMES);
}

#[test]
fn checked_in_schema_is_current() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/schemas/manifest.schema.json");
    let checked_in = std::fs::read_to_string(path).expect("schemas/manifest.schema.json exists");
    assert!(
        checked_in == json_schema(),
        "schemas/manifest.schema.json is stale: regenerate it with `cargo run --release -- schema > schemas/manifest.schema.json`"
    );
}
