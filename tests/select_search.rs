//! The group searches: backward elimination keeps the informative groups of a synthetic table
//! (real forests), breaks ties by registry order, and forward selection stops by the gain rule.

mod dataset_synthetic;

use std::path::Path;

use graspx::classifier::forest_params;
use graspx::dataset::model::fit_on_split;
use graspx::dataset::{Confusion, MetricsTable, Score, keyed_rng, keyed_seed, stratified_split};
use graspx::manifest::ClassifierSection;
use graspx::select::search::{Probe, backward_elimination, forward_selection};
use graspx::vocabulary::registry::MetricGroup;

fn auc(value: f64) -> Score {
    Score {
        auc: value,
        accuracy: value,
        confusion: Confusion::default(),
    }
}

#[test]
fn elimination_keeps_the_groups_the_label_depends_on() {
    let batch = dataset_synthetic::metrics_batch(800, 3);
    let table = MetricsTable::from_batch(&batch, Path::new("synthetic.parquet")).unwrap();
    let split = stratified_split(
        &table.strata,
        &table.labels,
        0.25,
        true,
        &mut keyed_rng(1, &[]),
    );
    let classifier = ClassifierSection {
        trees: 15,
        ..ClassifierSection::default()
    };
    let score = |probe: &Probe| -> anyhow::Result<Score> {
        let seed = keyed_seed(
            1,
            &[
                &probe.iteration,
                &probe.candidate.map_or("start", |g| g.name()),
            ],
        );
        let columns = table.column_indices(&probe.groups)?;
        Ok(fit_on_split(&table, &split, &columns, &forest_params(&classifier, seed))?.score)
    };
    let result = backward_elimination(&MetricGroup::ALL, &score).unwrap();
    let path: Vec<_> = result.path().collect();
    assert_eq!(
        path.len(),
        MetricGroup::ALL.len(),
        "one kept set per group count"
    );
    let last_two = &path[MetricGroup::ALL.len() - 2].probe.groups;
    assert_eq!(last_two, &vec![MetricGroup::ObjPos, MetricGroup::ObjSize]);
    let last = &path[MetricGroup::ALL.len() - 1].probe.groups;
    assert!(last == &vec![MetricGroup::ObjPos] || last == &vec![MetricGroup::ObjSize]);
    // Both informative groups together separate the classes far better than either alone.
    assert!(path[MetricGroup::ALL.len() - 2].score.auc > 0.95);
    assert!(
        path[MetricGroup::ALL.len() - 1].score.auc < path[MetricGroup::ALL.len() - 2].score.auc
    );
    // n candidates at n groups left: 1 + 19 + 18 + … + 2 trials.
    let n = MetricGroup::ALL.len();
    assert_eq!(result.trials.len(), 1 + n * (n + 1) / 2 - 1);
}

#[test]
fn elimination_ties_go_to_the_first_group_in_registry_order() {
    let start = [
        MetricGroup::Gravity,
        MetricGroup::ObjPos,
        MetricGroup::WristPos,
    ];
    let result = backward_elimination(&start, &|_: &Probe| Ok(auc(0.7))).unwrap();
    let removed: Vec<_> = result.path().filter_map(|t| t.probe.candidate).collect();
    assert_eq!(removed, vec![MetricGroup::WristPos, MetricGroup::ObjPos]);
    assert_eq!(
        result.last().unwrap().probe.groups,
        vec![MetricGroup::Gravity]
    );
}

/// AUC = 0.5 + the sum of each present group's weight.
fn weighted(probe: &Probe) -> anyhow::Result<Score> {
    let weight = |group: &MetricGroup| match group {
        MetricGroup::ObjPos => 0.2,
        MetricGroup::ObjSize => 0.1,
        MetricGroup::FingerObjDistDistal => 0.05,
        MetricGroup::Gravity => 0.004,
        _ => 0.0,
    };
    Ok(auc(0.5 + probe.groups.iter().map(weight).sum::<f64>()))
}

#[test]
fn forward_selection_adds_while_the_gain_reaches_the_minimum() {
    let seed = [MetricGroup::ObjPos, MetricGroup::ObjSize];
    let pool = [
        MetricGroup::ObjPos,
        MetricGroup::ObjSize,
        MetricGroup::FingerObjDistDistal,
        MetricGroup::Gravity,
        MetricGroup::WristPos,
    ];
    let result = forward_selection(&seed, auc(0.8), &pool, 0.01, &weighted).unwrap();
    let last = result.last().unwrap();
    assert_eq!(
        last.probe.groups,
        vec![
            MetricGroup::ObjPos,
            MetricGroup::ObjSize,
            MetricGroup::FingerObjDistDistal
        ]
    );
    assert_eq!(last.probe.iteration, 1);
    // Iteration 2 tried gravity (+0.004) and wrist_pos (+0) and kept neither.
    let second: Vec<_> = result
        .trials
        .iter()
        .filter(|t| t.probe.iteration == 2)
        .collect();
    assert_eq!(second.len(), 2);
    assert!(second.iter().all(|t| !t.kept));
    // A lower bar lets gravity in too, and wrist_pos (gain 0) still stays out.
    let lenient = forward_selection(&seed, auc(0.8), &pool, 0.001, &weighted).unwrap();
    assert!(
        lenient
            .last()
            .unwrap()
            .probe
            .groups
            .contains(&MetricGroup::Gravity)
    );
    assert!(
        !lenient
            .last()
            .unwrap()
            .probe
            .groups
            .contains(&MetricGroup::WristPos)
    );
}

#[test]
fn forward_selection_keeps_its_seed_when_nothing_helps() {
    let seed = [MetricGroup::ObjPos];
    let pool = [
        MetricGroup::ObjPos,
        MetricGroup::WristPos,
        MetricGroup::HandSlides,
    ];
    let result = forward_selection(&seed, auc(0.7), &pool, 0.01, &weighted).unwrap();
    assert_eq!(
        result.last().unwrap().probe.groups,
        vec![MetricGroup::ObjPos]
    );
    assert_eq!(
        result.trials.len(),
        3,
        "the start row and both rejected additions"
    );
}

#[test]
fn each_elimination_step_names_the_runner_up_and_its_margin() {
    let start = [
        MetricGroup::ObjPos,
        MetricGroup::ObjSize,
        MetricGroup::FingerObjDistDistal,
        MetricGroup::Gravity,
    ];
    let result = backward_elimination(&start, &weighted).unwrap();
    let decisions = result.decisions();
    // 4 → 3, 3 → 2, 2 → 1 groups.
    assert_eq!(decisions.len(), 3);
    let first = &decisions[0];
    assert_eq!(first.candidates, 4);
    assert_eq!(first.kept.probe.candidate, Some(MetricGroup::Gravity));
    // Dropping gravity costs 0.004, the next cheapest (finger_obj_dist_distal) 0.05.
    assert_eq!(
        first.runner_up.probe.candidate,
        Some(MetricGroup::FingerObjDistDistal)
    );
    assert!((first.margin() - 0.046).abs() < 1e-12);
    let last = &decisions[2];
    assert_eq!(last.kept.probe.candidate, Some(MetricGroup::ObjSize));
    assert_eq!(last.runner_up.probe.candidate, Some(MetricGroup::ObjPos));
    assert!((last.margin() - 0.1).abs() < 1e-12);
    // The search's path passes through the set each step kept.
    assert_eq!(
        result.kept_with(2).unwrap().probe.groups,
        vec![MetricGroup::ObjPos, MetricGroup::ObjSize]
    );
    // Ties: the runner-up is the first tied candidate in registry order after the kept one.
    let flat = backward_elimination(&start, &|_: &Probe| Ok(auc(0.7))).unwrap();
    let tie = &flat.decisions()[0];
    assert_eq!(tie.kept.probe.candidate, Some(MetricGroup::ObjPos));
    assert_eq!(tie.runner_up.probe.candidate, Some(MetricGroup::ObjSize));
    assert_eq!(tie.margin(), 0.0);
}
