//! The select stage through the engine on a synthetic metrics table: byte-identical across
//! `--jobs` (with the noise stage after it), artifacts that agree with each other, and a saved
//! model that predicts.

mod dataset_synthetic;

use std::path::Path;

use graspx::classifier::TrainedClassifier;
use graspx::engine::columns::Artifact;
use graspx::engine::{Pipeline, ProgressFactory, RunOptions, RunReport, Stage, StageId};
use graspx::manifest::{Manifest, SelectRun, SetRole};
use graspx::noise::NoiseStage;
use graspx::select::Direction;
use graspx::select::SelectStage;
use graspx::select::artifacts::{FeatureSetRow, ImportanceRow, RepeatRow, SelectionRow};
use graspx::vocabulary::registry::MetricGroup;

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
    pipeline.run(&RunOptions::with_jobs(jobs)).unwrap()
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

#[test]
fn artifacts_describe_one_consistent_selection() {
    let dir = tempfile::tempdir().unwrap();
    let report = run(dir.path(), MANIFEST, 2);
    assert_eq!(
        report.ran(),
        vec![StageId::Extract, StageId::Select, StageId::Noise]
    );
    let out = dir.path().join("out");

    let sets = FeatureSetRow::read(&out.join(FeatureSetRow::FILE)).unwrap();
    let set = |run: SelectRun, role: SetRole| -> Vec<MetricGroup> {
        sets.iter()
            .find(|s| s.run == run && s.role == role)
            .unwrap()
            .groups
            .clone()
    };
    for run in SelectRun::ALL {
        let reduced = set(run, SetRole::Reduced);
        assert!(
            reduced.contains(&MetricGroup::ObjPos) && reduced.contains(&MetricGroup::ObjSize),
            "{run}: {reduced:?}"
        );
        assert_eq!(reduced.len(), 3);
        assert_eq!(
            set(run, SetRole::All).len(),
            if run == SelectRun::AllGroups { 19 } else { 15 }
        );
    }
    assert!(
        !set(SelectRun::WithoutRangefinders, SetRole::All)
            .iter()
            .any(|group| group.name().starts_with("range_")),
        "the manifest's rangefinder groups are left out"
    );

    // Every backward iteration has exactly one kept row; the kept path shrinks by one group.
    let selection = SelectionRow::read(&out.join(SelectionRow::FILE)).unwrap();
    let path: Vec<u32> = selection
        .iter()
        .filter(|r| r.run == SelectRun::AllGroups && r.direction == Direction::Backward && r.kept)
        .map(SelectionRow::group_count)
        .collect();
    assert_eq!(path, (1..=19).rev().collect::<Vec<u32>>());

    // Repeats: every kept backward set and the forward result, `repeats` times each.
    let repeats = RepeatRow::read(&out.join(RepeatRow::FILE)).unwrap();
    assert_eq!(
        repeats
            .iter()
            .filter(|r| r.run == SelectRun::AllGroups)
            .count(),
        (19 + 1) * 2
    );

    // The saved model is the forward set's and predicts from those columns.
    let model = TrainedClassifier::load(&out.join("model_all_groups.json")).unwrap();
    let expected: Vec<String> = set(SelectRun::AllGroups, SetRole::Forward)
        .iter()
        .flat_map(|group| group.columns().iter().map(|c| c.name.to_owned()))
        .collect();
    assert_eq!(model.columns, expected);
    assert_eq!(model.label, "success");

    let importances = ImportanceRow::read(&out.join(ImportanceRow::FILE)).unwrap();
    for role in [SetRole::Reduced, SetRole::Forward] {
        assert!(importances.iter().any(|r| r.role == role), "{role}");
    }
}

#[test]
fn a_set_met_twice_is_trained_once_and_scored_alike() {
    let dir = tempfile::tempdir().unwrap();
    run(dir.path(), MANIFEST, 2);
    let out = dir.path().join("out");
    let selection = SelectionRow::read(&out.join(SelectionRow::FILE)).unwrap();
    // Every (search seed, set) scores the same wherever it recurs: the runs meet once the
    // rangefinder groups are gone, and forward selection revisits elimination's sets.
    let mut first: std::collections::HashMap<(u32, Vec<MetricGroup>), (f64, Option<f64>)> =
        std::collections::HashMap::new();
    let mut recurring = 0;
    for row in &selection {
        let mut groups = row.groups.clone();
        groups.sort();
        let scores = (row.auc, row.holdout_auc);
        match first.entry((row.search_seed, groups)) {
            std::collections::hash_map::Entry::Occupied(seen) => {
                assert_eq!(*seen.get(), scores, "{row:?}");
                recurring += 1;
            }
            std::collections::hash_map::Entry::Vacant(slot) => {
                slot.insert(scores);
            }
        }
    }
    assert!(recurring > 0, "the two runs share sets");

    // The record counts one forest per distinct searched set (per seed) and per distinct
    // repeated set and repeat, and the rest as reused.
    let record = std::fs::read_dir(out.join(".cache/select"))
        .unwrap()
        .flatten()
        .find_map(|entry| {
            graspx::engine::StageRecord::read_from(&entry.path())
                .ok()
                .flatten()
        })
        .unwrap();
    let extra = record.extra.unwrap();
    let repeats = RepeatRow::read(&out.join(RepeatRow::FILE)).unwrap();
    let mut distinct_repeats: Vec<(Vec<MetricGroup>, u32)> = repeats
        .iter()
        .map(|r| {
            let mut groups = r.groups.clone();
            groups.sort();
            (groups, r.repeat)
        })
        .collect();
    distinct_repeats.sort();
    distinct_repeats.dedup();
    // The forward seed rows restate an elimination score: no forest of their own.
    let seed_rows = selection
        .iter()
        .filter(|r| r.direction == Direction::Forward && r.iteration == 0)
        .count();
    let trained = extra["forests_trained"].as_u64().unwrap();
    let reused = extra["forests_reused"].as_u64().unwrap();
    assert_eq!(trained, (first.len() + distinct_repeats.len()) as u64);
    assert_eq!(
        trained + reused,
        (selection.len() - seed_rows + repeats.len()) as u64
    );
    assert!(reused > 0);
}
