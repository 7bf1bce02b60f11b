//! Shared synthetic data for the forest tests.

// Each test binary uses only some of the generators.
#![allow(dead_code)]

use ndarray::{Array1, Array2};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// `rows` × `features` uniform values in [0, 1), rounded to `levels` distinct values per
/// feature (0 = unrounded), and a noisy non-linear label.
pub fn synthetic(
    rows: usize,
    features: usize,
    levels: u32,
    seed: u64,
) -> (Array2<f64>, Array1<bool>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let records = Array2::from_shape_fn((rows, features), |_| {
        let x: f64 = rng.r#gen();
        if levels > 0 {
            (x * levels as f64).floor() / levels as f64
        } else {
            x
        }
    });
    let targets = Array1::from_shape_fn(rows, |i| {
        let r = records.row(i);
        let score = (6.0 * r[0]).sin() + r[1] * r[features.min(3) - 1] * 2.0 - 0.7;
        score + 0.3 * (rng.r#gen::<f64>() - 0.5) > 0.0
    });
    (records, targets)
}

/// `rows` × `features` where every column is a random permutation of `0..rows` / `rows`: all
/// values of a column distinct (so ≤ 256 rows means ≤ 256 levels), with a noisy non-linear
/// label.
pub fn distinct_levels(rows: usize, features: usize, seed: u64) -> (Array2<f64>, Array1<bool>) {
    use rand::seq::SliceRandom;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut records = Array2::zeros((rows, features));
    for mut column in records.columns_mut() {
        let mut levels: Vec<usize> = (0..rows).collect();
        levels.shuffle(&mut rng);
        for (value, level) in column.iter_mut().zip(levels) {
            *value = level as f64 / rows as f64;
        }
    }
    let targets = Array1::from_shape_fn(rows, |i| {
        let r = records.row(i);
        (6.0 * r[0]).sin() + r[1] * r[features.min(3) - 1] * 2.0 - 0.7
            + 0.3 * (rng.r#gen::<f64>() - 0.5)
            > 0.0
    });
    (records, targets)
}

pub mod families;
