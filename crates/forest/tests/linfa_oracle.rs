//! linfa-trees as the oracle: on features with ≤ 256 distinct values the histogram search is
//! exact, so one tree without bootstrap, examining every feature at every split, must predict
//! exactly what linfa-trees' `DecisionTree` predicts with the same criterion and limits.
//!
//! The data has all-distinct values per column: linfa-trees 0.8.1 skips the cut after a value
//! whenever a row outside the node shares it (its "next value is equal" test looks at the
//! globally sorted column, not the node's rows), so on data with repeated values it misses
//! splits and leaves impure leaves where an exact tree (and ours) keeps splitting.
//!
//! Fully grown trees agree exactly on the training rows, and on off-grid probe points up to a
//! few per cent: their deepest nodes hold a few rows, where two different cuts often score
//! exactly the same, and linfa-trees breaks such ties by f32 rounding (so the trees may differ
//! between training points; measured: 34 of 2000 probes for Gini, none for entropy). Depth- and
//! size-limited trees, whose nodes are large, must agree exactly on the probes too.

mod common;

use graspx_forest::{Criterion, Fit, MaxFeatures, RandomForestParams};
use linfa::Dataset;
use linfa::traits::Predict;
use linfa_trees::{DecisionTree, SplitQuality};
use ndarray::{Array1, Array2};

fn compare(
    criterion: Criterion,
    max_depth: Option<usize>,
    min_split: usize,
    min_leaf: usize,
    probe_tolerance: f64,
) {
    let (x, y) = common::distinct_levels(250, 4, 17);
    // Points off the training grid too, so thresholds (not only partitions) must agree.
    let (probe, _) = common::synthetic(2_000, 4, 0, 18);
    let ours = RandomForestParams::new()
        .trees(1)
        .bootstrap(false)
        .max_features(MaxFeatures::All)
        .criterion(criterion)
        .max_depth(max_depth)
        .min_samples_split(min_split)
        .min_samples_leaf(min_leaf)
        .fit(&Dataset::new(x.clone(), y.clone()))
        .unwrap();
    let quality = match criterion {
        Criterion::Gini => SplitQuality::Gini,
        Criterion::Entropy => SplitQuality::Entropy,
    };
    let oracle = DecisionTree::params()
        .split_quality(quality)
        .max_depth(max_depth)
        .min_weight_split(min_split as f32)
        .min_weight_leaf(min_leaf as f32)
        .fit(&Dataset::new(x.clone(), y.clone()))
        .unwrap();
    for (points, tolerance) in [(&x, 0.0), (&probe, probe_tolerance)] {
        let expected: Array1<bool> = oracle.predict(points);
        let p = ours.predict_proba(points.view());
        let disagree: Vec<usize> = (0..points.nrows())
            .filter(|&i| {
                // An exact 50/50 leaf has no majority; linfa then picks either class.
                p[i] != 0.5 && (p[i] > 0.5) != expected[i]
            })
            .collect();
        assert!(
            disagree.len() as f64 <= tolerance * points.nrows() as f64,
            "{criterion:?} depth {max_depth:?}: {} of {} rows disagree, e.g. row {:?}",
            disagree.len(),
            points.nrows(),
            disagree.first()
        );
    }
}

#[test]
fn fully_grown_gini_tree_matches_linfa_trees() {
    compare(Criterion::Gini, None, 2, 1, 0.025);
}

#[test]
fn fully_grown_entropy_tree_matches_linfa_trees() {
    compare(Criterion::Entropy, None, 2, 1, 0.025);
}

#[test]
fn limited_trees_match_linfa_trees() {
    compare(Criterion::Gini, Some(3), 2, 1, 0.0);
    compare(Criterion::Gini, Some(4), 3, 2, 0.0);
    compare(Criterion::Entropy, Some(4), 2, 1, 0.0);
    compare(Criterion::Gini, None, 40, 15, 0.0);
    compare(Criterion::Entropy, None, 30, 12, 0.0);
}

#[test]
fn oracle_data_really_has_at_most_256_levels() {
    let (x, _): (Array2<f64>, _) = common::distinct_levels(250, 4, 17);
    for column in x.columns() {
        let mut values: Vec<f64> = column.to_vec();
        values.sort_by(f64::total_cmp);
        values.dedup();
        assert_eq!(values.len(), 250);
    }
}
