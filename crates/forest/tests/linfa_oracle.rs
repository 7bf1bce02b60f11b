//! linfa-trees as the oracle: on features with ≤ 256 distinct values the histogram search is
//! exact, so one tree without bootstrap, examining every feature at every split, must predict
//! exactly what linfa-trees' `DecisionTree` predicts with the same criterion and limits.
//!
//! The data has all-distinct values per column: linfa-trees 0.8.1 skips the cut after a value
//! whenever a row outside the node shares it (its "next value is equal" test looks at the
//! globally sorted column, not the node's rows), so on data with repeated values it misses
//! splits and leaves impure leaves where an exact tree (and ours) keeps splitting.
//!
//! Trees are compared on the training rows, which fixes every cut's partition. Between two
//! training values the trees differ by convention: linfa-trees places a threshold midway
//! between adjacent values of the whole column, we place it midway between the node's
//! adjacent values, as scikit-learn does (`forest_accuracy` checks where).

mod common;

use graspx_forest::{Criterion, Fit, MaxFeatures, RandomForestParams};
use linfa::Dataset;
use linfa::traits::Predict;
use linfa_trees::{DecisionTree, SplitQuality};
use ndarray::{Array1, Array2};

fn compare(criterion: Criterion, max_depth: Option<usize>, min_split: usize, min_leaf: usize) {
    let (x, y) = common::distinct_levels(250, 4, 17);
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
    {
        let points = &x;
        let expected: Array1<bool> = oracle.predict(points);
        let p = ours.predict_proba(points.view());
        let disagree: Vec<usize> = (0..points.nrows())
            .filter(|&i| {
                // An exact 50/50 leaf has no majority; linfa then picks either class.
                p[i] != 0.5 && (p[i] > 0.5) != expected[i]
            })
            .collect();
        assert!(
            disagree.is_empty(),
            "{criterion:?} depth {max_depth:?}: {} of {} rows disagree, e.g. row {:?}",
            disagree.len(),
            points.nrows(),
            disagree.first()
        );
    }
}

#[test]
fn fully_grown_gini_tree_matches_linfa_trees() {
    compare(Criterion::Gini, None, 2, 1);
}

#[test]
fn fully_grown_entropy_tree_matches_linfa_trees() {
    compare(Criterion::Entropy, None, 2, 1);
}

#[test]
fn limited_trees_match_linfa_trees() {
    compare(Criterion::Gini, Some(3), 2, 1);
    compare(Criterion::Gini, Some(4), 3, 2);
    compare(Criterion::Entropy, Some(4), 2, 1);
    compare(Criterion::Gini, None, 40, 15);
    compare(Criterion::Entropy, None, 30, 12);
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
