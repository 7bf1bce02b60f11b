//! Figure 7 end to end: the smoke experiment with an `[evaluate] external_dataset` (a CSV of
//! measured metrics; here, a sample of the smoke experiment's own attempts). The stage trains
//! classifiers at every noise level and scores them on it; the file's blake3 is in the key, so
//! editing it re-runs evaluate alone; a bad cell fails with its column and row.

use std::fmt::Write as _;
use std::path::Path;

use graspx::dataset::MetricsTable;
use graspx::engine::{ProgressFactory, RunOptions, StageId};
use graspx::extract::registry::MetricGroup;
use graspx::manifest::Manifest;
use graspx::pipeline;

fn manifest(dataset: &Path) -> Manifest {
    let smoke = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/smoke.toml"),
    )
    .unwrap();
    let text = format!(
        "{smoke}\n[evaluate]\nexternal_dataset = {:?}\n",
        dataset.display().to_string()
    );
    Manifest::from_str(&text, "smoke+external.toml").unwrap()
}

fn run(
    manifest: &Manifest,
    base: &Path,
    until: Option<StageId>,
) -> anyhow::Result<graspx::engine::RunReport> {
    let pipeline = pipeline::pipeline(manifest, base, ProgressFactory::silent())?;
    Ok(pipeline.run(&RunOptions {
        until,
        force: vec![],
        jobs: 2,
    })?)
}

/// Every `step`-th attempt of the metrics table as CSV: all metric columns and `success`.
fn sample_csv(table: &MetricsTable, step: usize) -> String {
    let mut csv: Vec<&str> = table.columns.iter().map(|c| c.name).collect();
    csv.push("success");
    let mut text = csv.join(",") + "\n";
    for row in (0..table.labels.len()).step_by(step) {
        let values: Vec<String> = table
            .features
            .row(row)
            .iter()
            .map(|v| format!("{v}"))
            .collect();
        let _ = writeln!(text, "{},{}", values.join(","), table.labels[row]);
    }
    text
}

#[test]
fn external_dataset_gives_figure_7_reruns_evaluate_on_edit_and_locates_bad_cells() {
    let dir = tempfile::tempdir().unwrap();
    let dataset = dir.path().join("measured.csv");
    std::fs::write(&dataset, "placeholder\n").unwrap();
    let first = manifest(&dataset);
    run(&first, dir.path(), Some(StageId::Extract)).unwrap();
    let output = dir.path().join(first.output_dir());
    let table = MetricsTable::read(&output.join("metrics.parquet")).unwrap();
    std::fs::write(&dataset, sample_csv(&table, 3)).unwrap();

    // The key is computed from the file as it is when the stage is built.
    let with_data = manifest(&dataset);
    run(&with_data, dir.path(), None).unwrap();
    for file in [
        "figures/figure_7.png",
        "figures/figure_7.svg",
        "tables/external.md",
        "tables/external.csv",
    ] {
        assert!(output.join(file).is_file(), "{file} missing");
    }
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(output.join("summary.json")).unwrap()).unwrap();
    let external = &summary["external"];
    let hash = blake3::hash(&std::fs::read(&dataset).unwrap())
        .to_hex()
        .to_string();
    assert_eq!(external["blake3"], hash);
    assert_eq!(external["rows"], table.labels.len().div_ceil(3));
    assert_eq!(external["feature_set"], "without_rangefinders.forward");
    eprintln!(
        "external: {} rows, {} successes, baseline {}",
        external["rows"], external["successes"], external["always_failure_accuracy"]
    );
    // The dataset's own facts, counted here from the rows written above.
    let rows: Vec<bool> = table.labels.iter().copied().step_by(3).collect();
    let successes = rows.iter().filter(|&&l| l).count();
    assert_eq!(external["successes"], successes);
    let baseline = external["always_failure_accuracy"].as_f64().unwrap();
    assert_eq!(
        baseline,
        (rows.len() - successes) as f64 / rows.len() as f64
    );
    let levels = external["accuracy_by_level"].as_array().unwrap();
    assert_eq!(levels.len(), with_data.noise.levels().len());
    let repeats = with_data.noise.repeats as f64;
    let means: Vec<f64> = levels
        .iter()
        .map(|level| level[1]["mean"].as_f64().unwrap())
        .collect();
    for mean in &means {
        // A mean over repeats of (correct rows / rows): a whole number of rows per repeat.
        let correct = mean * rows.len() as f64 * repeats;
        assert!(
            (correct - correct.round()).abs() < 1e-6,
            "accuracy {mean} is not a count of the {} rows over {repeats} repeats",
            rows.len()
        );
    }
    // Trained on clean data that shares most of these attempts, the classifier beats always
    // predicting failure.
    assert!(
        means[0] > baseline,
        "clean-trained accuracy {} does not beat the baseline {baseline}",
        means[0]
    );
    // The best level is the first with the highest mean.
    let best = means.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let first_best = means.iter().position(|&m| m == best).unwrap();
    assert_eq!(external["best_accuracy"]["mean"].as_f64(), Some(best));
    assert_eq!(external["best_training_noise_level"], levels[first_best][0]);
    if let Ok(keep) = std::env::var("GRASPX_KEEP_FIGURES") {
        std::fs::create_dir_all(&keep).unwrap();
        std::fs::copy(
            output.join("figures/figure_7.png"),
            Path::new(&keep).join("figure_7.png"),
        )
        .unwrap();
    }
    let report = std::fs::read_to_string(output.join("report.md")).unwrap();
    assert!(report.contains("figures/figure_7.png"));

    // Editing the file re-runs evaluate and nothing else.
    std::fs::write(&dataset, sample_csv(&table, 4)).unwrap();
    let again = run(&manifest(&dataset), dir.path(), None).unwrap();
    assert_eq!(again.ran(), vec![StageId::Evaluate]);

    // A cell that is not a number, in the set's first column, data row 2: the error names both.
    let group: MetricGroup = summary["forward"]["without_rangefinders"]["groups"][0]
        .as_str()
        .unwrap()
        .parse()
        .unwrap();
    let column = group.columns()[0].name;
    let mut lines: Vec<String> = sample_csv(&table, 4).lines().map(str::to_owned).collect();
    let index = lines[0].split(',').position(|name| name == column).unwrap();
    let mut cells: Vec<String> = lines[2].split(',').map(str::to_owned).collect();
    cells[index] = "not-a-number".to_owned();
    lines[2] = cells.join(",");
    std::fs::write(&dataset, lines.join("\n") + "\n").unwrap();
    let error = run(&manifest(&dataset), dir.path(), None).unwrap_err();
    let message = format!("{error:#}");
    eprintln!("bad cell reported as: {message}");
    assert!(message.contains(column), "{message}");
    assert!(
        message.contains("not-a-number") || message.contains("row 2"),
        "{message}"
    );
}
