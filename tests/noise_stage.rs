//! The noise stage through the engine on a synthetic table: accuracy falls with the noise
//! level while the always-failure baseline stays put, and changing `[noise]` re-runs only it;
//! a select change re-runs noise only when the feature sets change.

mod dataset_synthetic;

use std::collections::BTreeMap;
use std::path::Path;

use graspx::engine::columns::Artifact;
use graspx::engine::{Pipeline, ProgressFactory, RunOptions, RunReport, Stage, StageId};
use graspx::manifest::{Manifest, NoiseMode};
use graspx::noise::NoiseStage;
use graspx::noise::artifacts::NoiseRow;
use graspx::select::SelectStage;

const MANIFEST: &str = r#"
[experiment]
name = "noise"
seed = 3
output = "out"

[select]
repeats = 1
runs = ["without_rangefinders"]

[noise]
max_level = 0.4
step = 0.2
repeats = 3
feature_sets = { informative = ["obj_pos", "obj_size"] }

[classifier]
trees = 10
"#;

fn run(dir: &Path, text: &str) -> RunReport {
    let manifest = Manifest::from_str(text, "noise.toml").unwrap();
    let stages: Vec<Box<dyn Stage>> = vec![
        Box::new(dataset_synthetic::SyntheticExtract { rows: 600, seed: 4 }),
        Box::new(SelectStage::new(&manifest)),
        Box::new(NoiseStage::new(&manifest)),
    ];
    Pipeline::new(stages, dir.join("out"))
        .unwrap()
        .with_progress(ProgressFactory::silent())
        .run(&RunOptions::with_jobs(2))
        .unwrap()
}

/// The rows of `noise.parquet`, through the noise stage's own reader.
fn rows(out: &Path) -> Vec<NoiseRow> {
    NoiseRow::read(&out.join(NoiseRow::FILE)).unwrap()
}

#[test]
fn accuracy_falls_with_noise_while_the_baseline_stays_constant() {
    let dir = tempfile::tempdir().unwrap();
    run(dir.path(), MANIFEST);
    let rows = rows(&dir.path().join("out"));
    // 4 selected sets + 1 named, 3 levels, 3 repeats, 2 modes.
    assert_eq!(rows.len(), 5 * 3 * 3 * 2);
    for mode in NoiseMode::ALL {
        let mean = |level: f64| {
            let at: Vec<f64> = rows
                .iter()
                .filter(|r| {
                    r.mode == mode
                        && r.feature_set == "informative"
                        && (r.level - level).abs() < 1e-9
                })
                .map(|r| r.accuracy)
                .collect();
            at.iter().sum::<f64>() / at.len() as f64
        };
        let (clean, mid, noisy) = (mean(0.0), mean(0.2), mean(0.4));
        assert!(clean > 0.9, "{mode}: clean accuracy {clean}");
        assert!(
            mid < clean && noisy < mid,
            "{mode}: {clean} -> {mid} -> {noisy}"
        );
        assert!(
            clean - noisy > 0.05,
            "{mode}: noise barely mattered ({clean} -> {noisy})"
        );
    }
    let mut baselines: BTreeMap<u32, Vec<f64>> = BTreeMap::new();
    for row in &rows {
        baselines
            .entry(row.repeat)
            .or_default()
            .push(row.baseline_accuracy);
    }
    for (repeat, values) in baselines {
        assert!(
            values.iter().all(|&v| v == values[0]),
            "repeat {repeat}: baseline varies"
        );
        assert!(
            values[0] > 0.3 && values[0] < 0.7,
            "the synthetic label is about balanced"
        );
    }
}

#[test]
fn changing_noise_reruns_only_noise_and_select_reruns_noise_when_the_sets_change() {
    let dir = tempfile::tempdir().unwrap();
    assert_eq!(
        run(dir.path(), MANIFEST).ran(),
        vec![StageId::Extract, StageId::Select, StageId::Noise]
    );
    assert!(
        run(dir.path(), MANIFEST).ran().is_empty(),
        "an unchanged manifest is all cached"
    );
    let noise_changed = MANIFEST.replace("max_level = 0.4", "max_level = 0.2");
    assert_eq!(run(dir.path(), &noise_changed).ran(), vec![StageId::Noise]);
    let levels: Vec<f64> = rows(&dir.path().join("out"))
        .iter()
        .map(|r| r.level)
        .collect();
    assert!(levels.iter().all(|&l| l <= 0.2 + 1e-9));
    // More selection repeats select the same sets: noise reads only the feature sets and the
    // metrics, which are byte-identical, so it is served from its stored run (early cut-off).
    let sets = std::fs::read(dir.path().join("out/feature_sets.parquet")).unwrap();
    let select_changed = noise_changed.replace("repeats = 1", "repeats = 2");
    let report = run(dir.path(), &select_changed);
    assert_eq!(report.ran(), vec![StageId::Select]);
    assert_eq!(report.cached(), vec![StageId::Extract, StageId::Noise]);
    assert_eq!(
        std::fs::read(dir.path().join("out/feature_sets.parquet")).unwrap(),
        sets
    );
    // Other sets (the run with rangefinders too) re-run noise.
    let select_changed = select_changed.replace(
        "runs = [\"without_rangefinders\"]",
        "runs = [\"all_groups\", \"without_rangefinders\"]",
    );
    assert_eq!(
        run(dir.path(), &select_changed).ran(),
        vec![StageId::Select, StageId::Noise]
    );
    let classifier_changed = select_changed.replace("trees = 10", "trees = 10\nthreads = 1");
    assert!(
        run(dir.path(), &classifier_changed).ran().is_empty(),
        "threads never change results"
    );
}

#[test]
fn equal_sets_are_computed_once_and_level_0_is_shared_by_both_modes() {
    let twins = MANIFEST.replace(
        r#"feature_sets = { informative = ["obj_pos", "obj_size"] }"#,
        r#"feature_sets = { informative = ["obj_pos", "obj_size"], twin = ["obj_size", "obj_pos"] }"#,
    );
    let dir = tempfile::tempdir().unwrap();
    run(dir.path(), &twins);
    let out = dir.path().join("out");
    let rows = rows(&out);
    // 4 selected sets + 2 named, 3 levels, 3 repeats, 2 modes: every name is reported.
    assert_eq!(rows.len(), 6 * 3 * 3 * 2);
    let find = |mode: NoiseMode, set: &str, level: f64, repeat: u32| {
        rows.iter()
            .find(|r| {
                r.mode == mode
                    && r.feature_set == set
                    && (r.level - level).abs() < 1e-9
                    && r.repeat == repeat
            })
            .unwrap_or_else(|| panic!("no row {mode} {set} {level} {repeat}"))
    };
    let sets: std::collections::BTreeSet<&str> =
        rows.iter().map(|r| r.feature_set.as_str()).collect();
    for repeat in 0..3 {
        for level in [0.0, 0.2, 0.4] {
            for mode in NoiseMode::ALL {
                assert_eq!(
                    find(mode, "informative", level, repeat).accuracy,
                    find(mode, "twin", level, repeat).accuracy,
                    "{mode} {level} {repeat}"
                );
            }
        }
        // Both panels of Figure 6 start from the same forests.
        for set in &sets {
            assert_eq!(
                find(NoiseMode::TrainAndTest, set, 0.0, repeat).accuracy,
                find(NoiseMode::TestOnly, set, 0.0, repeat).accuracy,
                "{set}, repeat {repeat}"
            );
        }
    }
    // The record counts one clean forest per distinct set and repeat, plus one per noisy
    // level of train_and_test, and names the set reported under another's results.
    let records: Vec<_> = std::fs::read_dir(out.join(".cache/noise"))
        .unwrap()
        .flatten()
        .filter_map(|entry| {
            graspx::engine::StageRecord::read_from(&entry.path())
                .ok()
                .flatten()
        })
        .collect();
    assert_eq!(records.len(), 1);
    let extra = records[0].extra.as_ref().unwrap();
    let same: Vec<(String, String)> =
        serde_json::from_value(extra["same_columns_as"].clone()).unwrap();
    let computed_as = |name: &str| {
        same.iter()
            .find(|(set, _)| set == name)
            .map_or(name.to_owned(), |(_, first)| first.clone())
    };
    assert_eq!(computed_as("twin"), computed_as("informative"), "{same:?}");
    assert_ne!(computed_as("twin"), "twin");
    let distinct = 6 - same.len() as u64;
    assert_eq!(extra["forests"].as_u64(), Some(distinct * 3 * (1 + 2)));
}
