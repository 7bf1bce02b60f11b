//! Helpers shared by integration tests.

/// Whether this is a CI run (`CI=true`, as CI services and `.ci/run` set it): there a test whose
/// tool is missing fails instead of skipping.
#[allow(dead_code)]
pub fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true" || v == "1")
}

/// Says why a test cannot run here and returns, so the caller can skip; in CI ([`in_ci`]) that
/// is a failure instead.
#[allow(dead_code)]
pub fn skip(why: &str) {
    assert!(
        !in_ci(),
        "{why}; CI=true, so a missing tool fails the run (.ci/run provisions them)"
    );
    println!("SKIPPED: {why}");
}

/// The Python interpreter to check interoperability with: `GRASPX_PYTHON` (CI provisions a venv
/// with mujoco, pyarrow, pandas, polars, duckdb, onnx and onnxruntime) or `python3`, if it can
/// import `modules` (comma-separated). Otherwise [`skip`]s: `None` outside CI, a failure in CI.
#[allow(dead_code)]
pub fn python_with(modules: &str) -> Option<String> {
    let python = std::env::var("GRASPX_PYTHON").unwrap_or_else(|_| "python3".to_owned());
    let ok = std::process::Command::new(&python)
        .args(["-c", &format!("import {modules}")])
        .output()
        .is_ok_and(|o| o.status.success());
    if ok {
        Some(python)
    } else {
        skip(&format!("{python} cannot import {modules}"));
        None
    }
}

/// The Float64 column `name` of a metrics table (panics naming the column if it is absent or of
/// another type).
#[allow(dead_code)]
pub fn float_column<'a>(
    batch: &'a arrow::array::RecordBatch,
    name: &str,
) -> &'a arrow::array::Float64Array {
    batch
        .column_by_name(name)
        .unwrap_or_else(|| panic!("no column {name}"))
        .as_any()
        .downcast_ref::<arrow::array::Float64Array>()
        .unwrap_or_else(|| panic!("{name} is not Float64"))
}

/// How many columns of a metrics table belong to `group` (named `group.item`).
#[allow(dead_code)]
pub fn group_width(
    batch: &arrow::array::RecordBatch,
    group: graspx::vocabulary::registry::MetricGroup,
) -> usize {
    let prefix = format!("{}.", group.name());
    batch
        .schema()
        .fields()
        .iter()
        .filter(|field| field.name().starts_with(&prefix))
        .count()
}

/// The design of the default (paper) manifest, for tests that place or run single attempts.
#[allow(dead_code)]
pub fn default_design() -> graspx::simulate::design::Design {
    let manifest =
        graspx::manifest::Manifest::from_str("[experiment]\nname = \"test\"\n", "test.toml")
            .expect("the defaults are valid");
    graspx::simulate::stage::SimulateStage::new(&manifest).design()
}

/// Runs the `graspx` binary with `args` in `dir`, whatever its exit status.
#[allow(dead_code)]
pub fn graspx(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_graspx"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap_or_else(|e| panic!("graspx {args:?} does not start: {e}"))
}

/// [`graspx`], which must succeed; its output.
#[allow(dead_code)]
pub fn graspx_ok(dir: &std::path::Path, args: &[&str]) -> std::process::Output {
    let output = graspx(dir, args);
    assert!(
        output.status.success(),
        "graspx {args:?} failed ({}): {}",
        output.status,
        String::from_utf8_lossy(&output.stderr)
    );
    output
}

/// [`graspx`], which must exit with `code` and say `says` on stderr; its stderr.
#[allow(dead_code)]
pub fn graspx_exits(dir: &std::path::Path, args: &[&str], code: i32, says: &str) -> String {
    let output = graspx(dir, args);
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert_eq!(
        output.status.code(),
        Some(code),
        "graspx {args:?}: {stderr}"
    );
    assert!(stderr.contains(says), "graspx {args:?}: {stderr}");
    stderr
}
