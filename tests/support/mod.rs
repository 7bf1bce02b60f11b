//! Helpers shared by integration tests.

/// The Python interpreter to check interoperability with: `GRASPX_PYTHON` (CI provisions a venv
/// with mujoco, pyarrow, pandas, polars and duckdb) or `python3`, if it can import `modules`
/// (comma-separated). Otherwise prints why the caller skips and returns `None`.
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
        println!("SKIPPED: {python} cannot import {modules} (CI provisions them; see .ci/run)");
        None
    }
}
