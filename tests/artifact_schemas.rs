//! The Arrow schemas of the intermediate artifacts under `schemas/`: the checked-in files are
//! what `graspx schema --artifacts schemas` writes, and the command writes exactly those files.
//! (tests/extract_stage.rs checks that published tables have these schemas.)

use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;

use graspx::pipeline::{artifact_schema_files, artifact_schemas};

const REGENERATE: &str = "regenerate with `cargo run --release -- schema --artifacts schemas`";

#[test]
fn checked_in_artifact_schemas_are_current() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("schemas");
    for (file, text) in artifact_schema_files() {
        let checked_in = std::fs::read_to_string(dir.join(file))
            .unwrap_or_else(|error| panic!("schemas/{file}: {error}; {REGENERATE}"));
        assert!(checked_in == text, "schemas/{file} is stale: {REGENERATE}");
    }
    // No schema file is left over from an artifact that no longer exists.
    let listed: BTreeSet<String> = artifact_schemas()
        .into_iter()
        .map(|(file, _)| file.to_owned())
        .collect();
    let present: BTreeSet<String> = std::fs::read_dir(&dir)
        .expect("schemas/")
        .flatten()
        .map(|entry| entry.file_name().to_string_lossy().into_owned())
        .filter(|name| name.ends_with(".arrow.json"))
        .collect();
    assert_eq!(present, listed, "{REGENERATE}");
}

#[test]
fn every_artifact_schema_names_its_columns_and_the_metrics_carry_their_units() {
    let schemas = artifact_schemas();
    let files: Vec<&str> = schemas.iter().map(|(file, _)| *file).collect();
    assert!(
        files.starts_with(&["episodes.arrow.json", "metrics.arrow.json"]),
        "{files:?}"
    );
    let (_, metrics) = &schemas[1];
    let field = metrics.field_with_name("obj_pos.y").expect("obj_pos.y");
    assert_eq!(field.metadata().get("unit").map(String::as_str), Some("m"));
    assert_eq!(
        field.metadata().get("frame").map(String::as_str),
        Some("palm")
    );
    assert_eq!(
        field.metadata().get("group").map(String::as_str),
        Some("obj_pos")
    );
}

#[test]
fn the_command_writes_the_same_files() {
    let dir = tempfile::tempdir().expect("temp dir");
    let out = dir.path().join("schemas");
    let status = Command::new(env!("CARGO_BIN_EXE_graspx"))
        .args(["schema", "--artifacts"])
        .arg(&out)
        .output()
        .expect("graspx runs");
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let written: BTreeSet<String> = std::fs::read_dir(&out)
        .expect("written")
        .flatten()
        .map(|entry| entry.file_name().to_string_lossy().into_owned())
        .collect();
    let expected: BTreeSet<String> = artifact_schema_files()
        .iter()
        .map(|(file, _)| (*file).to_owned())
        .collect();
    assert_eq!(written, expected);
    for (file, text) in artifact_schema_files() {
        assert_eq!(
            std::fs::read_to_string(out.join(file)).expect("read"),
            text,
            "{file}"
        );
    }
}
