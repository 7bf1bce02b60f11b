//! Helpers shared by integration tests.

/// The Python interpreter to check interoperability with: `GRASPX_PYTHON` (CI provisions a venv
/// with mujoco, pyarrow, pandas, polars, duckdb, onnx and onnxruntime) or `python3`, if it can
/// import `modules` (comma-separated). Otherwise prints why the caller skips and returns `None`;
/// in CI (`CI=true`), where the tools are provisioned, a missing one fails the test instead.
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
        let why = format!("{python} cannot import {modules} (CI provisions them; see .ci/run)");
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "{why}: in CI this test must not skip"
        );
        println!("SKIPPED: {why}");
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
    group: graspx::extract::registry::MetricGroup,
) -> usize {
    let prefix = format!("{}.", group.name());
    batch
        .schema()
        .fields()
        .iter()
        .filter(|field| field.name().starts_with(&prefix))
        .count()
}
