//! The default `[evaluate]` feature sets name the "without_rangefinders" run; an experiment that
//! selects only "all_groups" falls back to its forward set, and Figure 7 and `summary.json` are
//! labelled with the set actually used, not the one the default names.

use std::fmt::Write as _;
use std::path::Path;

use graspx::dataset::MetricsTable;
use graspx::engine::{ProgressFactory, RunOptions, StageId};
use graspx::manifest::Manifest;
use graspx::pipeline;

fn manifest(dataset: &Path) -> Manifest {
    let smoke = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/smoke.toml"),
    )
    .unwrap();
    let text = format!(
        "{}\n[evaluate]\nexternal_dataset = {:?}\n",
        smoke.replace("[select]\n", "[select]\nruns = [\"all_groups\"]\n"),
        dataset.display().to_string()
    );
    let manifest = Manifest::from_str(&text, "smoke+fallback.toml").unwrap();
    assert_eq!(
        manifest.evaluate.external_feature_set,
        "without_rangefinders.forward"
    );
    manifest
}

fn run(manifest: &Manifest, base: &Path, until: Option<StageId>) {
    pipeline::pipeline(manifest, base, ProgressFactory::silent())
        .unwrap()
        .run(&RunOptions {
            until,
            force: vec![],
            jobs: 2,
        })
        .unwrap();
}

#[test]
fn a_fallback_feature_set_is_labelled_with_the_set_used() {
    let dir = tempfile::tempdir().unwrap();
    let dataset = dir.path().join("measured.csv");
    std::fs::write(&dataset, "placeholder\n").unwrap();
    run(&manifest(&dataset), dir.path(), Some(StageId::Extract));
    let output = dir.path().join(manifest(&dataset).output_dir());
    let table = MetricsTable::read(&output.join("metrics.parquet")).unwrap();
    let mut csv: String = table
        .columns
        .iter()
        .map(|c| c.name)
        .chain(["success"])
        .collect::<Vec<_>>()
        .join(",");
    csv.push('\n');
    for row in (0..table.labels.len()).step_by(3) {
        let values: Vec<String> = table.features.row(row).iter().map(f64::to_string).collect();
        let _ = writeln!(csv, "{},{}", values.join(","), table.labels[row]);
    }
    std::fs::write(&dataset, csv).unwrap();
    run(&manifest(&dataset), dir.path(), None);

    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(output.join("summary.json")).unwrap()).unwrap();
    let used = "all_groups.forward";
    assert_eq!(summary["reference_feature_set"], used);
    assert_eq!(summary["external"]["feature_set"], used);
    let metrics = summary["forward"]["all_groups"]["metric_count"]
        .as_u64()
        .unwrap();
    let figure = std::fs::read_to_string(output.join("figures/figure_7.svg")).unwrap();
    let label = format!("{used} ({metrics} metrics)");
    assert!(figure.contains(&label), "Figure 7 lacks {label:?}");
    assert!(!figure.contains("without_rangefinders"));
    let report = std::fs::read_to_string(output.join("report.md")).unwrap();
    assert!(
        report
            .contains("which this experiment did not select; `all_groups.forward` is used instead"),
        "the report says nothing of the fallback"
    );
}
