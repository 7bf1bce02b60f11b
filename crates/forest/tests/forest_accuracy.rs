//! Accuracy that quantisation alone would lose: a boundary between two values that share a
//! quantile bin. scikit-learn can cut between any two distinct values; a forest that cut only
//! between its 256 bins could not separate a bin that straddles a boundary, at any depth
//! (which cost a fully grown forest about 0.01 AUC on 100 000-row tables with sharp
//! boundaries). The full comparison against scikit-learn, seven families × five seeds, is the
//! `forest_suite` benchmark.

use graspx_forest::metrics::roc_auc;
use graspx_forest::{Fit, RandomForestParams};
use ndarray::{Array1, Array2};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `rows` rows: column 0 cycles through 1000 integer levels (4 per quantile bin), columns
/// 1–5 are uniform noise; the label is column 0 ≥ `boundary`.
fn levels_table(rows: usize, boundary: f64) -> (Array2<f64>, Array1<bool>) {
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let x = Array2::from_shape_fn((rows, 6), |(i, j)| {
        if j == 0 {
            ((i * 389) % 1000) as f64
        } else {
            rng.r#gen::<f64>()
        }
    });
    let y = x.column(0).mapv(|v| v >= boundary);
    (x, y)
}

#[test]
fn a_boundary_inside_a_bin_is_cut_where_scikit_learn_cuts_it() {
    for boundary in [250.0, 501.0, 733.0, 999.0] {
        let (x, y) = levels_table(20_000, boundary);
        let forest = RandomForestParams::new()
            .seed(2)
            .fit(&linfa::DatasetBase::new(x.view(), y.view()))
            .unwrap();
        // Every tree that draws column 0 cuts it at the midpoint of the two levels either
        // side of the boundary, so the forest predicts by the boundary alone.
        for level in [boundary - 1.0, boundary] {
            let probe = [level, 0.5, 0.5, 0.5, 0.5, 0.5];
            let p = forest.predict_proba_row(&probe);
            assert_eq!(
                p > 0.5,
                level >= boundary,
                "boundary {boundary}: P(level {level}) = {p}"
            );
        }
        for offset in [-0.49, 0.49] {
            let probe = [boundary - 0.5 + offset, 0.5, 0.5, 0.5, 0.5, 0.5];
            assert_eq!(
                forest.predict_proba_row(&probe) > 0.5,
                offset > 0.0,
                "boundary {boundary}: the threshold lies midway between the levels"
            );
        }
        let p = forest.predict_proba(x.view());
        let auc = roc_auc(p.as_slice().unwrap(), &y.to_vec()).unwrap();
        assert_eq!(auc, 1.0, "boundary {boundary}");
    }
}
