//! Behaviour of the trained forest: determinism across pools, separable data, probabilities,
//! serialisation and refused input.

mod common;

use graspx_forest::metrics::{accuracy, roc_auc};
use graspx_forest::{
    ClassWeight, Criterion, Fit, ForestError, MaxFeatures, Predict, RandomForest,
    RandomForestParams,
};
use linfa::Dataset;
use ndarray::{Array1, Array2, array};

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

#[test]
fn probabilities_are_identical_whatever_the_thread_count() {
    let (x, y) = common::synthetic(3_000, 10, 0, 7);
    let data = Dataset::new(x.clone(), y);
    let params = RandomForestParams::new().trees(12).seed(99);
    let runs: Vec<(Array1<f64>, Vec<f64>)> = [1, 2, 4]
        .iter()
        .map(|&threads| {
            pool(threads).install(|| {
                let forest = params.fit(&data).unwrap();
                (
                    forest.predict_proba(x.view()),
                    forest.feature_importances().to_vec(),
                )
            })
        })
        .collect();
    assert_eq!(runs[0], runs[1]);
    assert_eq!(runs[0], runs[2]);
    let own_pool = params.clone().threads(Some(3)).fit(&data).unwrap();
    assert_eq!(own_pool.predict_proba(x.view()), runs[0].0);
    let other_seed = params.seed(100).fit(&data).unwrap();
    assert_ne!(
        other_seed.predict_proba(x.view()),
        runs[0].0,
        "the seed matters"
    );
}

#[test]
fn separable_data_is_learned_perfectly() {
    let (x, _) = common::synthetic(400, 3, 0, 21);
    let y = Array1::from_shape_fn(400, |i| x[[i, 1]] > 0.5);
    for criterion in [Criterion::Gini, Criterion::Entropy] {
        let forest = RandomForestParams::new()
            .criterion(criterion)
            .seed(3)
            .fit(&Dataset::new(x.clone(), y.clone()))
            .unwrap();
        let predicted: Array1<bool> = forest.predict(&x);
        assert_eq!(predicted, y, "{criterion:?}");
        let importances = forest.feature_importances();
        assert!((importances.iter().sum::<f64>() - 1.0).abs() < 1e-9);
        assert!(
            importances[1] > importances[0] && importances[1] > importances[2],
            "{importances:?}"
        );
    }
}

#[test]
fn probabilities_lie_in_unit_interval_and_pure_leaves_give_labels() {
    let (x, y) = common::synthetic(2_000, 6, 0, 11);
    // Without bootstrap and with all features every tree is grown to pure leaves on the
    // same rows, so each training row's probability is exactly its label.
    let forest = RandomForestParams::new()
        .trees(3)
        .bootstrap(false)
        .max_features(MaxFeatures::All)
        .fit(&Dataset::new(x.clone(), y.clone()))
        .unwrap();
    let p = forest.predict_proba(x.view());
    for (p, &label) in p.iter().zip(y.iter()) {
        assert_eq!(*p, if label { 1.0 } else { 0.0 });
    }
    let forest = RandomForestParams::new()
        .max_depth(Some(4))
        .class_weight(ClassWeight::Balanced)
        .fit(&Dataset::new(x.clone(), y.clone()))
        .unwrap();
    let p = forest.predict_proba(x.view());
    assert!(p.iter().all(|p| (0.0..=1.0).contains(p)));
    assert!(
        p.iter().any(|&p| p > 0.0 && p < 1.0),
        "depth-limited leaves are mixed"
    );
    let labels: Array1<bool> = forest.predict(&x);
    assert_eq!(labels, p.mapv(|p| p > 0.5));
    for i in 0..20 {
        let row = x.row(i).to_vec();
        assert_eq!(forest.predict_proba_row(&row), p[i]);
    }
}

#[test]
fn held_out_quality_is_reasonable() {
    let (x, y) = common::synthetic(6_000, 8, 0, 5);
    let (train_x, test_x) = (
        x.slice(ndarray::s![..4_000, ..]),
        x.slice(ndarray::s![4_000.., ..]),
    );
    let (train_y, test_y) = (y.slice(ndarray::s![..4_000]), y.slice(ndarray::s![4_000..]));
    let forest = RandomForestParams::new()
        .seed(1)
        .fit(&linfa::DatasetBase::new(train_x, train_y))
        .unwrap();
    let p = forest.predict_proba(test_x);
    let truth: Vec<bool> = test_y.to_vec();
    let auc = roc_auc(p.as_slice().unwrap(), &truth).unwrap();
    let predicted: Vec<bool> = p.iter().map(|&p| p > 0.5).collect();
    assert!(auc > 0.9, "AUC {auc}");
    assert!(accuracy(&predicted, &truth) > 0.85);
}

#[test]
fn serialised_model_round_trips() {
    let (x, y) = common::synthetic(1_500, 5, 0, 2);
    let forest = RandomForestParams::new()
        .trees(7)
        .max_features(MaxFeatures::Fraction(0.6))
        .fit(&Dataset::new(x.clone(), y))
        .unwrap();
    let json = forest.to_json().unwrap();
    let loaded = RandomForest::from_json(&json).unwrap();
    assert_eq!(loaded, forest);
    assert_eq!(
        loaded.predict_proba(x.view()),
        forest.predict_proba(x.view())
    );
    let via_serde: RandomForest = serde_json::from_str(&json).unwrap();
    assert_eq!(via_serde, forest);

    let other_version = json.replacen("\"format_version\":1", "\"format_version\":99", 1);
    let err = RandomForest::from_json(&other_version).unwrap_err();
    assert!(
        matches!(
            err,
            ForestError::FormatVersion {
                found: 99,
                expected: 1
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("retrain"), "{err}");
    let err = serde_json::from_str::<RandomForest>(&other_version).unwrap_err();
    assert!(err.to_string().contains("version 99"), "{err}");
}

#[test]
fn bad_input_is_refused_with_a_clear_error() {
    let good_x = array![[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]];
    let good_y = array![true, false, true];
    let params = RandomForestParams::new();

    let mut nan_x = good_x.clone();
    nan_x[[2, 1]] = f64::NAN;
    let err = params
        .fit(&Dataset::new(nan_x, good_y.clone()))
        .unwrap_err();
    assert!(
        matches!(
            err,
            ForestError::NonFinite {
                row: 2,
                column: 1,
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("row 2, column 1"), "{err}");

    let mut inf_x = good_x.clone();
    inf_x[[0, 0]] = f64::INFINITY;
    assert!(matches!(
        params.fit(&Dataset::new(inf_x, good_y.clone())),
        Err(ForestError::NonFinite {
            row: 0,
            column: 0,
            ..
        })
    ));

    let err = params
        .fit_records(good_x.view(), array![true, false].view())
        .unwrap_err();
    assert!(
        matches!(
            err,
            ForestError::LengthMismatch {
                left: 3,
                right: 2,
                ..
            }
        ),
        "{err}"
    );

    let err = params
        .fit(&Dataset::new(good_x.clone(), array![true, true, true]))
        .unwrap_err();
    assert!(
        matches!(err, ForestError::SingleClass { label: true }),
        "{err}"
    );

    let empty = Array2::<f64>::zeros((0, 2));
    assert!(matches!(
        params.fit(&Dataset::new(empty, Array1::<bool>::from(vec![]))),
        Err(ForestError::NoRows)
    ));
    let no_columns = Array2::<f64>::zeros((3, 0));
    assert!(matches!(
        params.fit(&Dataset::new(no_columns, good_y.clone())),
        Err(ForestError::NoFeatures)
    ));

    let err = params
        .fit(&Dataset::new(good_x.clone(), array![0usize, 2, 1]))
        .unwrap_err();
    assert!(
        matches!(err, ForestError::NonBinaryTarget { row: 1, value: 2 }),
        "{err}"
    );
    let from_usize = params
        .fit(&Dataset::new(good_x.clone(), array![1usize, 0, 1]))
        .unwrap();
    let from_bool = params
        .fit(&Dataset::new(good_x.clone(), good_y.clone()))
        .unwrap();
    assert_eq!(from_usize, from_bool);

    let err = from_bool
        .try_predict_proba(Array2::zeros((2, 3)).view())
        .unwrap_err();
    assert!(
        matches!(
            err,
            ForestError::FeatureCount {
                expected: 2,
                found: 3
            }
        ),
        "{err}"
    );
    assert!(from_bool.try_predict_proba_row(&[1.0]).is_err());

    let err = params
        .clone()
        .trees(0)
        .fit(&Dataset::new(good_x, good_y))
        .unwrap_err();
    assert!(err.to_string().contains("trees"), "{err}");
}

#[test]
fn a_quantised_table_grows_the_forest_of_its_column_subset() {
    // Continuous and few-valued columns, balanced weights and out-of-bag scores: everything
    // quantisation feeds must match a fit on the gathered subset, bit for bit.
    let (x, y) = common::synthetic(2_500, 9, 0, 21);
    let mut x = x;
    x.column_mut(4).mapv_inplace(|v| (v * 3.0).round());
    let table = graspx_forest::QuantisedTable::new(x.view());
    let params = RandomForestParams::new()
        .trees(6)
        .seed(5)
        .class_weight(ClassWeight::Balanced)
        .oob(true);
    for columns in [vec![0, 1, 2, 3, 4, 5, 6, 7, 8], vec![8, 4, 1], vec![4]] {
        let subset = x.select(ndarray::Axis(1), &columns);
        let fresh = params.fit_records(subset.view(), y.view()).unwrap();
        let shared = params.fit_quantised(&table, &columns, y.view()).unwrap();
        assert_eq!(
            fresh.to_json().unwrap(),
            shared.to_json().unwrap(),
            "{columns:?}"
        );
        assert_eq!(fresh, shared, "out-of-bag scores too, {columns:?}");
    }
    assert!(matches!(
        params.fit_quantised(&table, &[2, 9], y.view()),
        Err(ForestError::ColumnOutOfRange {
            column: 9,
            columns: 9
        })
    ));
    assert!(matches!(
        params.fit_quantised(&table, &[], y.view()),
        Err(ForestError::NoFeatures)
    ));
    let mut bad = x.clone();
    bad[[7, 3]] = f64::NAN;
    let table = graspx_forest::QuantisedTable::new(bad.view());
    params
        .fit_quantised(&table, &[0, 1], y.view())
        .expect("the NaN's column is not asked for");
    assert!(matches!(
        params.fit_quantised(&table, &[0, 3], y.view()),
        Err(ForestError::NonFinite {
            row: 7,
            column: 1,
            ..
        })
    ));
}
