//! Equation 3 of the paper: the noisy metric m′ = m + U(−0.5, 0.5) · v · p, where v is the
//! metric's range of variation (max − min) in the TRAINING split and p the noise level, then
//! clamped to the metric's physical range from the extract registry (a rangefinder never
//! reads below 0).
//!
//! Each column draws from its own seeded stream, so a column's noise does not depend on which
//! other columns share the matrix.

use ndarray::{ArrayView2, ArrayViewMut2};

use super::MetricsTable;
use rand::Rng;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Noise of level p for a matrix's columns.
#[derive(Debug, Clone, PartialEq)]
pub struct Perturbation {
    /// p, as a fraction of each column's training range.
    pub level: f64,
    /// v per column: max − min over the training rows (see [`column_spans`]).
    pub spans: Vec<f64>,
    /// The physical `(min, max)` per column, from the registry.
    pub bounds: Vec<(f64, f64)>,
}

impl Perturbation {
    /// Adds the noise to every cell of `matrix` (columns as in `spans`), column `j` drawing
    /// from a stream seeded with `column_seeds[j]`, rows in order. Level 0 leaves the matrix
    /// untouched.
    pub fn apply(&self, mut matrix: ArrayViewMut2<f64>, column_seeds: &[u64]) {
        if self.level == 0.0 {
            return;
        }
        for (j, mut column) in matrix.columns_mut().into_iter().enumerate() {
            let mut rng = ChaCha8Rng::seed_from_u64(column_seeds[j]);
            let amplitude = self.spans[j] * self.level;
            let (low, high) = self.bounds[j];
            for value in column.iter_mut() {
                let draw: f64 = rng.gen_range(-0.5..0.5);
                *value = (*value + draw * amplitude).clamp(low, high);
            }
        }
    }
}

/// Level `level` noise on `matrix`, which holds `columns` of `table` in that order: v is
/// `spans` (per table column, from [`column_spans`] over the training rows), the bounds are the
/// registry's, and column `c` draws from the stream `column_seed(name of c)`. The one place the
/// stages that noise metrics (noise, Figure 7) build Equation 3 from a table.
pub fn perturb_columns(
    matrix: ArrayViewMut2<f64>,
    table: &MetricsTable,
    columns: &[usize],
    spans: &[f64],
    level: f64,
    column_seed: impl Fn(&str) -> u64,
) {
    let perturbation = Perturbation {
        level,
        spans: columns.iter().map(|&c| spans[c]).collect(),
        bounds: columns.iter().map(|&c| table.columns[c].range).collect(),
    };
    let seeds: Vec<u64> = columns
        .iter()
        .map(|&c| column_seed(table.columns[c].name))
        .collect();
    perturbation.apply(matrix, &seeds);
}

/// v per column of `matrix`: max − min over `rows` (0 for no rows).
pub fn column_spans(matrix: ArrayView2<f64>, rows: &[usize]) -> Vec<f64> {
    matrix
        .columns()
        .into_iter()
        .map(|column| {
            let (low, high) = rows
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(low, high), &row| {
                    (low.min(column[row]), high.max(column[row]))
                });
            if rows.is_empty() { 0.0 } else { high - low }
        })
        .collect()
}
