//! The metrics of the smoke experiment (`experiments/smoke.toml`, simulated here from scratch):
//! every group has its declared columns, and every value of both moments is finite and inside
//! its column's declared physical range. Run with `--nocapture` to see each column's observed
//! span next to its declared range.

mod support;
use support::{float_column, group_width};

use std::path::Path;

use arrow::array::{Array, RecordBatch};
use graspx::engine::parquet_io::read_parquet;
use graspx::engine::{ProgressFactory, RunOptions, StageId};
use graspx::extract::stage::{EPISODES_FILE, METRICS_FILE};
use graspx::extract::table::{IDENTITY_COLUMNS, metrics_batch};
use graspx::manifest::{Manifest, Moment};
use graspx::pipeline;
use graspx::vocabulary::registry::{COLUMN_COUNT, MetricGroup, all_columns};

/// Every value finite and in range; returns the violations as text (empty when none).
fn violations(metrics: &RecordBatch, moment: Moment) -> Vec<String> {
    let mut found = Vec::new();
    println!("{moment}: column, observed [min, max], declared [min, max]");
    for column in all_columns() {
        let values = float_column(metrics, column.name);
        assert_eq!(values.null_count(), 0, "{}", column.name);
        let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
        for (row, &value) in values.values().iter().enumerate() {
            let (min, max) = column.range;
            if !value.is_finite() || value < min || value > max {
                found.push(format!(
                    "{moment} row {row}: {} = {value} outside [{min}, {max}]",
                    column.name
                ));
            }
            low = low.min(value);
            high = high.max(value);
        }
        println!(
            "  {:<36} [{low:>9.4}, {high:>9.4}]  [{}, {}]",
            column.name, column.range.0, column.range.1
        );
    }
    found
}

#[test]
fn smoke_metrics_are_complete_finite_and_inside_their_physical_ranges() {
    let manifest_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/smoke.toml");
    let mut manifest = Manifest::load(&manifest_path).expect("smoke manifest");
    let dir = tempfile::tempdir().expect("temp dir");
    manifest.experiment.output = Some(dir.path().join("smoke"));
    let pipeline =
        pipeline::pipeline(&manifest, dir.path(), ProgressFactory::silent()).expect("pipeline");
    let options = RunOptions::with_jobs(2).until(StageId::Extract);
    let report = pipeline.run(&options).expect("simulate and extract");
    assert_eq!(report.ran(), [StageId::Simulate, StageId::Extract]);

    let out = dir.path().join("smoke");
    let metrics = read_parquet(&out.join(METRICS_FILE)).expect("metrics.parquet");
    assert_eq!(metrics.num_rows() as u64, manifest.total_attempts());
    assert_eq!(
        metrics.num_columns(),
        IDENTITY_COLUMNS.len() + COLUMN_COUNT,
        "the smoke manifest extracts all groups"
    );
    for group in MetricGroup::ALL {
        assert_eq!(group_width(&metrics, group), group.value_count(), "{group}");
    }

    // The published table is the after-closing moment; the near-contact one comes from the same
    // episodes.
    let episodes = read_parquet(&out.join(EPISODES_FILE)).expect("episodes.parquet");
    let near = metrics_batch(&episodes, &MetricGroup::ALL, Moment::NearContact).expect("near");
    let mut found = violations(&metrics, Moment::AfterClosing);
    found.extend(violations(&near, Moment::NearContact));
    assert!(
        found.is_empty(),
        "{} violations:\n{}",
        found.len(),
        found.join("\n")
    );
}
