//! Synthetic table families for the forest's accuracy suite (`benches/forest_suite.rs`, which
//! includes this file) and its small regular test: each family is a deterministic function of
//! (rows, seed) built to stress one way a forest can go wrong — mostly-noise columns, feature
//! interactions, thresholds, periodic terms, correlated and duplicated columns, rare
//! positives, few distinct levels.

use ndarray::{Array1, Array2, ArrayView1};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// One family: its name, what it stresses, and its generator.
pub struct Family {
    pub name: &'static str,
    pub about: &'static str,
    pub generate: fn(usize, u64) -> (Array2<f64>, Array1<bool>),
}

/// Every family of the suite, in table order.
pub const FAMILIES: [Family; 7] = [
    Family {
        name: "wide noise",
        about: "40 uniform columns, 8 carry the signal (interactions, a threshold, a periodic \
                term, an absolute difference), 32 pure noise",
        generate: wide_noise,
    },
    Family {
        name: "interactions",
        about: "30 normal columns; the label is a sum of 2- and 3-way products of 7 of them",
        generate: interactions,
    },
    Family {
        name: "thresholds",
        about: "24 columns, a third with 2–12 levels; the label is a sum of steps and boxes",
        generate: thresholds,
    },
    Family {
        name: "periodic",
        about: "20 uniform columns; the label is a sum of sines of 5 of them (several periods \
                across the range)",
        generate: periodic,
    },
    Family {
        name: "correlated",
        about: "6 latent signals each seen as an exact duplicate, two noisy copies and a \
                mixture, plus 18 noise columns (48 in all)",
        generate: correlated,
    },
    Family {
        name: "imbalanced",
        about: "30 columns, 8 informative; 3 % positives",
        generate: imbalanced,
    },
    Family {
        name: "wide noise, 100 columns",
        about: "the wide-noise signal among 92 noise columns (10 drawn per split)",
        generate: wide_noise_100,
    },
];

/// The family's stream: one per (family, seed), so families do not share draws.
fn rng(family: u64, seed: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(family);
    rng
}

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let (u, v): (f64, f64) = (rng.r#gen(), rng.r#gen());
    (-2.0 * (1.0 - u).ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// Labels: `score + noise` above its `1 − positive_rate` quantile, so every family has a
/// known positive rate and an AUC below 1.
fn label(score: &[f64], noise: f64, positive_rate: f64, rng: &mut ChaCha8Rng) -> Array1<bool> {
    let noisy: Vec<f64> = score.iter().map(|s| s + noise * normal(rng)).collect();
    let mut sorted = noisy.clone();
    sorted.sort_by(f64::total_cmp);
    let cut = sorted[((1.0 - positive_rate) * sorted.len() as f64) as usize];
    noisy.iter().map(|&s| s > cut).collect()
}

fn uniform_table(rows: usize, columns: usize, rng: &mut ChaCha8Rng) -> Array2<f64> {
    Array2::from_shape_fn((rows, columns), |_| rng.r#gen())
}

fn scores(x: &Array2<f64>, f: impl Fn(ArrayView1<f64>) -> f64) -> Vec<f64> {
    x.rows().into_iter().map(f).collect()
}

/// The wide-noise signal of a uniform row (its first 8 columns).
fn wide_signal(r: ArrayView1<f64>) -> f64 {
    use std::f64::consts::TAU;
    4.0 * (r[0] - 0.5) * (r[1] - 0.5) * 2.0
        + f64::from(u8::from(r[2] > 0.6))
        + (TAU * 1.5 * r[3]).sin()
        + 2.0 * (r[4] - r[5]).abs()
        + 1.5 * r[6] * r[7]
}

/// `columns` uniform columns, the wide-noise signal in the first 8.
pub fn wide_noise_columns(rows: usize, columns: usize, seed: u64) -> (Array2<f64>, Array1<bool>) {
    let mut rng = rng(columns as u64, seed);
    let x = uniform_table(rows, columns, &mut rng);
    let y = label(&scores(&x, wide_signal), 0.35, 0.4, &mut rng);
    (x, y)
}

pub fn wide_noise(rows: usize, seed: u64) -> (Array2<f64>, Array1<bool>) {
    wide_noise_columns(rows, 40, seed)
}

fn wide_noise_100(rows: usize, seed: u64) -> (Array2<f64>, Array1<bool>) {
    wide_noise_columns(rows, 100, seed)
}

fn interactions(rows: usize, seed: u64) -> (Array2<f64>, Array1<bool>) {
    let mut rng = rng(1_000, seed);
    let x = Array2::from_shape_fn((rows, 30), |_| normal(&mut rng));
    let y = label(
        &scores(&x, |r| {
            r[0] * r[1] + 0.7 * r[2] * r[3] * r[4] + r[5].signum() * r[6]
        }),
        0.5,
        0.5,
        &mut rng,
    );
    (x, y)
}

fn thresholds(rows: usize, seed: u64) -> (Array2<f64>, Array1<bool>) {
    let mut rng = rng(2_000, seed);
    let mut x = uniform_table(rows, 24, &mut rng);
    // Every third column has few levels (counts, flags), as many grasp metrics do.
    for j in (0..24).step_by(3) {
        let levels = 2.0 + (j % 11) as f64;
        x.column_mut(j).mapv_inplace(|v| (v * levels).floor());
    }
    let step = |b: bool| f64::from(u8::from(b));
    let y = label(
        &scores(&x, |r| {
            step(r[1] > 0.3 && r[2] < 0.7)
                + 0.8 * step(r[0] >= 1.0)
                + step(((4.0 * r[4]).floor() as i64) % 2 == 0)
                + 0.6 * step(r[3] >= 3.0)
                + 0.7 * step(r[5] > 0.2 && r[7] > 0.5)
        }),
        0.4,
        0.45,
        &mut rng,
    );
    (x, y)
}

fn periodic(rows: usize, seed: u64) -> (Array2<f64>, Array1<bool>) {
    use std::f64::consts::PI;
    let mut rng = rng(3_000, seed);
    let x = uniform_table(rows, 20, &mut rng);
    let y = label(
        &scores(&x, |r| {
            (4.0 * PI * r[0]).sin()
                + (3.0 * PI * r[1]).cos() * r[2]
                + (2.0 * PI * (r[3] + r[4])).sin()
        }),
        0.4,
        0.5,
        &mut rng,
    );
    (x, y)
}

fn correlated(rows: usize, seed: u64) -> (Array2<f64>, Array1<bool>) {
    let mut rng = rng(4_000, seed);
    let mut x = Array2::zeros((rows, 48));
    let mut latent = [0.0; 6];
    for mut row in x.rows_mut() {
        for z in latent.iter_mut() {
            *z = normal(&mut rng);
        }
        for (k, &z) in latent.iter().enumerate() {
            row[5 * k] = z;
            row[5 * k + 1] = z;
            row[5 * k + 2] = z + 0.3 * normal(&mut rng);
            row[5 * k + 3] = z + 0.8 * normal(&mut rng);
            row[5 * k + 4] = 0.5 * z + 0.5 * latent[(k + 1) % 6] + 0.2 * normal(&mut rng);
        }
        for j in 30..48 {
            row[j] = normal(&mut rng);
        }
    }
    let y = label(
        &scores(&x, |r| {
            (r[0] * r[5]).tanh() + (2.0 * r[10]).sin() + r[15].abs() - 0.8 * r[20] + 0.5 * r[25]
        }),
        0.5,
        0.35,
        &mut rng,
    );
    (x, y)
}

fn imbalanced(rows: usize, seed: u64) -> (Array2<f64>, Array1<bool>) {
    let mut rng = rng(5_000, seed);
    let x = uniform_table(rows, 30, &mut rng);
    let y = label(
        &scores(&x, |r| {
            2.0 * r[0] * r[1] + (5.0 * r[2]).sin() + 1.5 * f64::from(u8::from(r[3] > 0.8))
                - (r[4] - r[5]).abs()
                + r[6] * r[7]
        }),
        0.3,
        0.03,
        &mut rng,
    );
    (x, y)
}
