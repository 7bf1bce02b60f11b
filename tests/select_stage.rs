//! The select stage through the engine on a synthetic metrics table: byte-identical across
//! `--jobs` (with the noise stage after it), artifacts that agree with each other, and a saved
//! model that predicts.

mod dataset_synthetic;

use std::path::Path;

use arrow::array::{Array, BooleanArray, StringArray, UInt32Array};
use graspx::classifier::TrainedClassifier;
use graspx::engine::parquet_io::read_parquet;
use graspx::engine::{Pipeline, ProgressFactory, RunOptions, RunReport, Stage, StageId};
use graspx::manifest::Manifest;
use graspx::noise::NoiseStage;
use graspx::select::SelectStage;

pub const MANIFEST: &str = r#"
[experiment]
name = "analysis"
seed = 5
output = "out"

[select]
repeats = 2

[noise]
max_level = 0.3
step = 0.15
repeats = 2
feature_sets = { informative = ["obj_pos", "obj_size"] }

[classifier]
trees = 10
"#;

const ROWS: usize = 600;

fn run(dir: &Path, text: &str, jobs: usize) -> RunReport {
    let manifest = Manifest::from_str(text, "analysis.toml").unwrap();
    let stages: Vec<Box<dyn Stage>> = vec![
        Box::new(dataset_synthetic::SyntheticExtract {
            rows: ROWS,
            seed: 9,
        }),
        Box::new(SelectStage::new(&manifest)),
        Box::new(NoiseStage::new(&manifest)),
    ];
    let pipeline = Pipeline::new(stages, dir.join("out"))
        .unwrap()
        .with_progress(ProgressFactory::silent());
    pipeline
        .run(&RunOptions {
            until: None,
            force: vec![],
            jobs,
        })
        .unwrap()
}

const OUTPUTS: [&str; 9] = [
    "selection.parquet",
    "repeats.parquet",
    "feature_sets.parquet",
    "importances.parquet",
    "survival.parquet",
    "margins.parquet",
    "model_all_groups.json",
    "model_without_rangefinders.json",
    "noise.parquet",
];

#[test]
fn outputs_are_byte_identical_across_thread_counts() {
    let one = tempfile::tempdir().unwrap();
    let two = tempfile::tempdir().unwrap();
    run(one.path(), MANIFEST, 1);
    run(two.path(), MANIFEST, 2);
    for file in OUTPUTS {
        let a = std::fs::read(one.path().join("out").join(file)).unwrap();
        let b = std::fs::read(two.path().join("out").join(file)).unwrap();
        assert!(a == b, "{file} differs between --jobs 1 and --jobs 2");
    }
}

fn strings(batch: &arrow::array::RecordBatch, name: &str) -> Vec<String> {
    let array = batch.column_by_name(name).unwrap();
    let array = array.as_any().downcast_ref::<StringArray>().unwrap();
    (0..array.len())
        .map(|i| array.value(i).to_owned())
        .collect()
}

#[test]
fn artifacts_describe_one_consistent_selection() {
    let dir = tempfile::tempdir().unwrap();
    let report = run(dir.path(), MANIFEST, 2);
    assert_eq!(
        report.ran(),
        vec![StageId::Extract, StageId::Select, StageId::Noise]
    );
    let out = dir.path().join("out");

    let sets = read_parquet(&out.join("feature_sets.parquet")).unwrap();
    let names = strings(&sets, "name");
    let groups = strings(&sets, "groups");
    let set = |name: &str| groups[names.iter().position(|n| n == name).unwrap()].clone();
    for run in ["all_groups", "without_rangefinders"] {
        let reduced = set(&format!("{run}.reduced"));
        assert!(
            reduced.contains("obj_pos") && reduced.contains("obj_size"),
            "{run}: {reduced}"
        );
        assert_eq!(reduced.split(',').count(), 3);
        assert_eq!(
            set(&format!("{run}.all")).split(',').count(),
            if run == "all_groups" { 19 } else { 15 }
        );
    }
    assert!(
        !set("without_rangefinders.all").contains("range_"),
        "the manifest's rangefinder groups are left out"
    );

    // Every backward iteration has exactly one kept row; the kept path shrinks by one group.
    let selection = read_parquet(&out.join("selection.parquet")).unwrap();
    let kept = selection
        .column_by_name("kept")
        .unwrap()
        .as_any()
        .downcast_ref::<BooleanArray>()
        .unwrap()
        .clone();
    let count = selection
        .column_by_name("group_count")
        .unwrap()
        .as_any()
        .downcast_ref::<UInt32Array>()
        .unwrap()
        .clone();
    let run = strings(&selection, "run");
    let direction = strings(&selection, "direction");
    let path: Vec<u32> = (0..selection.num_rows())
        .filter(|&i| run[i] == "all_groups" && direction[i] == "backward" && kept.value(i))
        .map(|i| count.value(i))
        .collect();
    assert_eq!(path, (1..=19).rev().collect::<Vec<u32>>());

    // Repeats: every kept backward set and the forward result, `repeats` times each.
    let repeats = read_parquet(&out.join("repeats.parquet")).unwrap();
    let repeat_runs = strings(&repeats, "run");
    assert_eq!(
        repeat_runs.iter().filter(|r| *r == "all_groups").count(),
        (19 + 1) * 2
    );

    // The saved model is the forward set's and predicts from those columns.
    let model = TrainedClassifier::load(&out.join("model_all_groups.json")).unwrap();
    let forward = set("all_groups.forward");
    let expected: Vec<String> = forward
        .split(',')
        .flat_map(|g| {
            g.parse::<graspx::vocabulary::registry::MetricGroup>()
                .unwrap()
                .columns()
                .iter()
                .map(|c| c.name.to_owned())
        })
        .collect();
    assert_eq!(model.columns, expected);
    assert_eq!(model.label, "success");

    let importances = read_parquet(&out.join("importances.parquet")).unwrap();
    let roles = strings(&importances, "role");
    assert!(roles.iter().any(|r| r == "reduced") && roles.iter().any(|r| r == "forward"));
}
