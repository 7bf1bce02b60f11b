//! The selection under several search seeds, through the engine on a synthetic metrics table:
//! the survival counts of `survival.parquet` — and of the report's survival table — are those
//! of the searches in `selection.parquet`; every margin is the kept candidate's lead over the
//! best other one; no search split is a repeat's split; and the out-of-bag score a candidate
//! is judged by matches its AUC on held-out rows.

mod dataset_synthetic;

use std::collections::BTreeMap;
use std::path::Path;

use graspx::classifier::forest_params;
use graspx::dataset::MetricsTable;
use graspx::engine::columns::Artifact;
use graspx::engine::{Pipeline, ProgressFactory, RunOptions, Stage};
use graspx::evaluate::stability::survival_table;
use graspx::manifest::{CandidateScoring, ClassifierSection, SelectSection};
use graspx::manifest::{Manifest, SelectRun};
use graspx::select::Direction;
use graspx::select::SelectStage;
use graspx::select::artifacts::{MarginRow, SelectionRow, SurvivalRow};
use graspx::select::scoring::SearchRows;
use graspx::vocabulary::registry::MetricGroup;
use ndarray::Array2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const MANIFEST: &str = r#"
[experiment]
name = "stability"
seed = 11
output = "out"

[select]
repeats = 2
search_seeds = 2
candidate_scoring = "inner_split"

[classifier]
trees = 8
"#;

const ROWS: usize = 500;

fn run(dir: &Path, manifest: &Manifest) {
    let stages: Vec<Box<dyn Stage>> = vec![
        Box::new(dataset_synthetic::SyntheticExtract {
            rows: ROWS,
            seed: 4,
        }),
        Box::new(SelectStage::new(manifest)),
    ];
    Pipeline::new(stages, dir.join("out"))
        .unwrap()
        .with_progress(ProgressFactory::silent())
        .run(&RunOptions::with_jobs(2))
        .unwrap();
}

#[test]
fn two_search_seeds_give_the_survival_counts_the_table_shows() {
    let manifest = Manifest::from_str(MANIFEST, "stability.toml").unwrap();
    let dir = tempfile::tempdir().unwrap();
    run(dir.path(), &manifest);
    let out = dir.path().join("out");
    let selection = SelectionRow::read(&out.join(SelectionRow::FILE)).unwrap();
    let survival = SurvivalRow::read(&out.join(SurvivalRow::FILE)).unwrap();
    let margins = MarginRow::read(&out.join(MarginRow::FILE)).unwrap();

    // Both seeds searched both runs, each scored by the manifest's choice.
    let seeds: std::collections::BTreeSet<(SelectRun, u32)> =
        selection.iter().map(|r| (r.run, r.search_seed)).collect();
    assert_eq!(seeds.len(), 4, "{seeds:?}");
    assert!(
        selection
            .iter()
            .all(|r| r.scored_by == CandidateScoring::InnerSplit)
    );
    assert!(selection.iter().all(|r| r.holdout_auc.is_some()));

    // The 3-group set of every (run, seed), straight from the searches' kept rows.
    let mut expected: BTreeMap<(SelectRun, MetricGroup), u32> = BTreeMap::new();
    for row in selection
        .iter()
        .filter(|r| r.kept && r.direction == Direction::Backward && r.group_count() == 3)
    {
        for &group in &row.groups {
            *expected.entry((row.run, group)).or_default() += 1;
        }
    }
    assert_eq!(
        survival
            .iter()
            .filter(|r| r.run == SelectRun::AllGroups)
            .count(),
        19
    );
    for row in &survival {
        assert_eq!(row.seeds, 2);
        let count = expected.get(&(row.run, row.group)).copied().unwrap_or(0);
        assert_eq!(row.in_reduced, count, "{} {}", row.run, row.group);
        assert_eq!(row.rangefinder, row.group.name().starts_with("range_"));
        let reached = &row.survived_to;
        assert_eq!(reached.len(), 2);
        assert_eq!(
            reached.iter().filter(|&&n| n <= 3).count() as u32,
            row.in_reduced,
            "reaching a set of 3 or fewer is being in the 3-group set"
        );
    }
    // The label depends on obj_pos and obj_size only: every search keeps both.
    for run in SelectRun::ALL {
        for group in [MetricGroup::ObjPos, MetricGroup::ObjSize] {
            assert_eq!(expected[&(run, group)], 2, "{run}");
        }
    }

    // The report's table shows those counts.
    let table = survival_table(&survival, Some(CandidateScoring::InnerSplit));
    let markdown = table.to_markdown();
    for row in &survival {
        let line = format!(
            "| {} | {} | {} | {} of 2 |",
            graspx::evaluate::tables::run_label(row.run),
            row.group,
            if row.rangefinder { "yes" } else { "no" },
            row.in_reduced
        );
        assert!(markdown.contains(&line), "{line} not in\n{markdown}");
    }

    // Each margin is the kept candidate's AUC minus the best of the others at its step.
    assert_eq!(margins.len(), (18 + 14) * 2);
    for margin in &margins {
        let candidates: Vec<_> = selection
            .iter()
            .filter(|r| {
                r.run == margin.run
                    && r.search_seed == margin.search_seed
                    && r.direction == Direction::Backward
                    && r.iteration == margin.iteration
            })
            .collect();
        assert_eq!(candidates.len() as u32, margin.groups_before);
        let kept = candidates.iter().find(|r| r.kept).unwrap();
        let best_other = candidates
            .iter()
            .filter(|r| !r.kept)
            .map(|r| r.auc)
            .fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(kept.candidate, Some(margin.removed));
        assert!((margin.margin() - (kept.auc - best_other)).abs() < 1e-12);
        assert!(margin.margin() >= 0.0);
    }
}

#[test]
fn the_search_never_scores_on_a_repeat_split() {
    let manifest = Manifest::from_str(MANIFEST, "stability.toml").unwrap();
    let stage = SelectStage::new(&manifest);
    let batch = dataset_synthetic::metrics_batch(ROWS, 4);
    let table = MetricsTable::from_batch(&batch, Path::new("synthetic.parquet")).unwrap();
    let repeat_tests: Vec<Vec<usize>> = (0..manifest.select.repeats)
        .map(|r| stage.split(&table, r).test)
        .collect();
    for seed in 0..manifest.select.search_seeds {
        let rows = SearchRows::new(&table, &manifest.select, manifest.experiment.seed, seed);
        // Fit, validation and holdout rows partition the table.
        let mut all: Vec<usize> = [&rows.fit, &rows.validation, &rows.holdout]
            .into_iter()
            .flatten()
            .copied()
            .collect();
        all.sort_unstable();
        assert_eq!(all, (0..table.rows()).collect::<Vec<_>>());
        assert!(!rows.validation.is_empty());
        for test in &repeat_tests {
            assert_ne!(
                &rows.holdout, test,
                "seed {seed}'s holdout is a repeat's test split"
            );
            assert_ne!(&rows.validation, test);
        }
    }
    let other = SearchRows::new(&table, &manifest.select, manifest.experiment.seed, 1);
    let first = SearchRows::new(&table, &manifest.select, manifest.experiment.seed, 0);
    assert_ne!(first.holdout, other.holdout, "each seed has its own split");
}

/// `rows` attempts whose 12 metrics (obj_pos, obj_size, finger_obj_dist_distal) are uniform in
/// [0, 1] and whose label is drawn with P(success) = a logistic function of an interaction, a
/// threshold and a periodic term: a table a forest ranks well but not perfectly.
fn noisy_table(rows: usize, seed: u64, sharp: f64) -> MetricsTable {
    let groups = [
        MetricGroup::ObjPos,
        MetricGroup::ObjSize,
        MetricGroup::FingerObjDistDistal,
    ];
    let columns: Vec<_> = groups.iter().flat_map(|g| g.columns()).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let features = Array2::from_shape_fn((rows, columns.len()), |_| rng.r#gen::<f64>());
    let labels = (0..rows)
        .map(|r| {
            let x = features.row(r);
            let logit = 4.0 * (x[0] - 0.5) * (x[4] - 0.5) * 4.0
                + if x[7] > 0.6 { 1.5 } else { -1.0 }
                + 1.5 * (6.0 * x[9]).sin();
            rng.r#gen::<f64>() < 1.0 / (1.0 + (-sharp * logit).exp())
        })
        .collect();
    MetricsTable {
        path: "noisy.parquet".into(),
        columns,
        features,
        labels,
        episodes: (0..rows as u64).collect(),
        strata: (0..rows).map(|r| (r % 4) as u32).collect(),
        strata_names: (0..4)
            .map(|s| (format!("shape{s}"), "large".to_owned()))
            .collect(),
        unstable_dropped: 0,
    }
}

#[test]
fn out_of_bag_scores_are_within_0_01_of_the_held_out_auc() {
    // As separable as the grasp data (held-out AUC about 0.99 with every column).
    let table = noisy_table(30_000, 17, 12.0);
    let select = SelectSection {
        candidate_scoring: CandidateScoring::OutOfBag,
        ..SelectSection::default()
    };
    // The paper's forest: 20 trees, √features per split.
    let classifier = ClassifierSection::default();
    let all: Vec<usize> = (0..table.columns.len()).collect();
    let rows = SearchRows::new(&table, &select, 3, 0);
    assert!(
        rows.validation.is_empty(),
        "out-of-bag scoring holds no rows back"
    );
    let fit = rows.quantise(&table);
    let scored = rows
        .score(&table, &fit, &all, &forest_params(&classifier, 40))
        .unwrap();
    let (oob, holdout) = (scored.score.auc, scored.holdout.expect("holdout").auc);
    assert!(holdout > 0.98, "{holdout}");
    assert!(
        (oob - holdout).abs() < 0.01,
        "out-of-bag AUC {oob} against held-out {holdout}"
    );
}

#[test]
fn out_of_bag_reads_low_on_weak_sets_but_ranks_them_as_the_holdout_does() {
    // Noisy labels: each row's out-of-bag vote comes from about 20 / e ≈ 7 of the 20 trees,
    // so it scores a smaller forest than the one held-out rows see.
    let table = noisy_table(30_000, 17, 1.0);
    let select = SelectSection::default();
    let classifier = ClassifierSection::default();
    let all: Vec<usize> = (0..table.columns.len()).collect();
    // Every column; obj_size and the distances (misses obj_pos.x); obj_pos and obj_size
    // (misses the threshold and the periodic term).
    let sets = [all.clone(), all[3..].to_vec(), all[..6].to_vec()];
    let rows = SearchRows::new(&table, &select, 3, 0);
    let fit = rows.quantise(&table);
    let scores: Vec<(f64, f64)> = sets
        .iter()
        .enumerate()
        .map(|(i, columns)| {
            let scored = rows
                .score(
                    &table,
                    &fit,
                    columns,
                    &forest_params(&classifier, 50 + i as u64),
                )
                .unwrap();
            (scored.score.auc, scored.holdout.unwrap().auc)
        })
        .collect();
    for &(oob, holdout) in &scores {
        assert!(
            holdout - oob > 0.015 && holdout - oob < 0.06,
            "out-of-bag {oob} against held-out {holdout}"
        );
    }
    assert!(
        scores[0].0 > scores[1].0 && scores[1].0 > scores[2].0,
        "{scores:?}"
    );
    assert!(
        scores[0].1 > scores[1].1 && scores[1].1 > scores[2].1,
        "{scores:?}"
    );
}
