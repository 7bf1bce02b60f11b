//! `docs/metrics.md` is the generator's output, so the metric documentation cannot drift from
//! the registry. Regenerate with `GRASPX_UPDATE_DOCS=1 cargo test --test extract_docs`.

use graspx::extract::docs::{METRICS_DOC_PATH, metrics_markdown};
use graspx::vocabulary::registry::all_columns;

#[test]
fn checked_in_metrics_doc_is_current() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(METRICS_DOC_PATH);
    let generated = metrics_markdown();
    if std::env::var_os("GRASPX_UPDATE_DOCS").is_some() {
        std::fs::write(&path, &generated).expect("write docs/metrics.md");
    }
    let checked_in = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        checked_in == generated,
        "{METRICS_DOC_PATH} is stale: regenerate it with GRASPX_UPDATE_DOCS=1 cargo test --test extract_docs"
    );
}

#[test]
fn the_doc_lists_every_column_with_its_range() {
    let text = metrics_markdown();
    for column in all_columns() {
        assert!(
            text.contains(&format!("| `{}` |", column.name)),
            "{}",
            column.name
        );
    }
    assert!(text.starts_with("# Spatial metrics\n"));
    assert!(text.contains("| obj_pos | `obj_pos.y` | m | palm | [-1.5, 1.5] |"));
}
