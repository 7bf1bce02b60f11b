//! Out-of-bag scores: each training row scored only by the trees that did not draw it, so
//! their AUC estimates the held-out AUC without a held-out set.

mod common;

use graspx_forest::metrics::roc_auc;
use graspx_forest::{Fit, ForestError, RandomForestParams};
use linfa::Dataset;
use ndarray::s;

#[test]
fn out_of_bag_auc_estimates_the_held_out_auc() {
    let (x, y) = common::synthetic(30_000, 10, 0, 41);
    let (train_x, test_x) = (x.slice(s![..20_000, ..]), x.slice(s![20_000.., ..]));
    let (train_y, test_y) = (y.slice(s![..20_000]), y.slice(s![20_000..]));
    let forest = RandomForestParams::new()
        .seed(8)
        .oob(true)
        .fit(&linfa::DatasetBase::new(train_x, train_y))
        .unwrap();
    let p = forest.predict_proba(test_x);
    let held_out = roc_auc(p.as_slice().unwrap(), &test_y.to_vec()).unwrap();
    let oob = forest.out_of_bag().expect("trained with oob(true)");
    let oob_auc = oob.auc().unwrap();
    assert!(
        (oob_auc - held_out).abs() < 0.01,
        "out-of-bag AUC {oob_auc} against held-out {held_out}"
    );
    assert!(held_out > 0.9, "the forest learned something: {held_out}");
    // About e⁻¹ of the 20 trees leave each row out.
    let mean_trees = oob.trees().iter().map(|&t| t as f64).sum::<f64>() / 20_000.0;
    assert!(
        (mean_trees - 20.0 / std::f64::consts::E).abs() < 0.1,
        "{mean_trees}"
    );
}

#[test]
fn a_row_is_scored_by_exactly_the_trees_that_left_it_out() {
    let (x, y) = common::synthetic(2_000, 6, 0, 3);
    let data = Dataset::new(x.clone(), y);
    // With one tree the out-of-bag score is that tree's prediction, or nothing.
    let single = RandomForestParams::new()
        .trees(1)
        .seed(5)
        .oob(true)
        .fit(&data)
        .unwrap();
    let oob = single.out_of_bag().unwrap();
    let p = single.predict_proba(x.view());
    let mut left_out = 0;
    for row in 0..x.nrows() {
        if oob.in_bag(0, row) {
            assert!(oob.proba()[row].is_nan(), "row {row}");
            assert_eq!(oob.trees()[row], 0);
        } else {
            assert_eq!(oob.proba()[row], p[row], "row {row}");
            assert_eq!(oob.trees()[row], 1);
            left_out += 1;
        }
    }
    assert!(
        (600..880).contains(&left_out),
        "{left_out} of 2000 out of bag"
    );

    let forest = RandomForestParams::new()
        .trees(9)
        .seed(5)
        .oob(true)
        .fit(&data)
        .unwrap();
    let oob = forest.out_of_bag().unwrap();
    for row in 0..x.nrows() {
        let out = (0..9).filter(|&t| !oob.in_bag(t, row)).count() as u32;
        assert_eq!(oob.trees()[row], out);
        assert_eq!(oob.proba()[row].is_nan(), out == 0);
    }
    // Tree 0 draws the same sample whatever the forest's size.
    assert!(
        (0..x.nrows()).all(|row| oob.in_bag(0, row) == single.out_of_bag().unwrap().in_bag(0, row))
    );
    // Asking for scores changes nothing in the model, and identical runs agree.
    let plain = RandomForestParams::new()
        .trees(9)
        .seed(5)
        .fit(&data)
        .unwrap();
    assert!(plain.out_of_bag().is_none());
    assert_eq!(
        plain.predict_proba(x.view()),
        forest.predict_proba(x.view())
    );
    let on_two = RandomForestParams::new()
        .trees(9)
        .seed(5)
        .oob(true)
        .threads(Some(2))
        .fit(&data)
        .unwrap();
    assert!(
        on_two.out_of_bag() == forest.out_of_bag(),
        "NaN scores compare equal"
    );
    assert!(forest == forest.clone());
}

#[test]
fn out_of_bag_needs_bootstrap() {
    let (x, y) = common::synthetic(100, 3, 0, 1);
    let err = RandomForestParams::new()
        .oob(true)
        .bootstrap(false)
        .fit(&Dataset::new(x, y))
        .unwrap_err();
    assert!(
        matches!(err, ForestError::InvalidParameter { name: "oob", .. }),
        "{err}"
    );
    assert!(err.to_string().contains("bootstrap(true)"), "{err}");
}
