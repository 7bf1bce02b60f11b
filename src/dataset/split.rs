//! Seeded train/test splits. Stratified, the test fraction is drawn separately from every
//! (stratum, label) cell — stratum = the attempt's (shape, size) — and the cells pooled, as the
//! reference implementation's 80/20 split did; so every object keeps its success rate in both
//! parts. Indices come back sorted, so the split depends only on the seed.

use std::collections::BTreeMap;

use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

/// Row indices of the training and test parts, each ascending.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Split {
    pub train: Vec<usize>,
    pub test: Vec<usize>,
}

/// Splits rows `0..labels.len()` with `test_fraction` of them (rounded per cell) in `test`.
/// With `stratify`, each (stratum, label) cell is split on its own; otherwise all rows form one
/// cell. `strata[i]` is row i's stratum.
pub fn stratified_split(
    strata: &[u32],
    labels: &[bool],
    test_fraction: f64,
    stratify: bool,
    rng: &mut ChaCha8Rng,
) -> Split {
    let mut cells: BTreeMap<(u32, bool), Vec<usize>> = BTreeMap::new();
    for (row, (&stratum, &label)) in strata.iter().zip(labels).enumerate() {
        let cell = if stratify {
            (stratum, label)
        } else {
            (0, false)
        };
        cells.entry(cell).or_default().push(row);
    }
    let mut train = Vec::with_capacity(labels.len());
    let mut test = Vec::with_capacity(labels.len());
    for rows in cells.values_mut() {
        rows.shuffle(rng);
        let test_rows = ((rows.len() as f64) * test_fraction).round() as usize;
        test.extend_from_slice(&rows[..test_rows]);
        train.extend_from_slice(&rows[test_rows..]);
    }
    train.sort_unstable();
    test.sort_unstable();
    Split { train, test }
}

/// [`stratified_split`] of the rows `rows` (ascending) of a table whose rows have `strata` and
/// `labels`: an inner split, e.g. a validation part of a training part. Returned indices are
/// the table's, each part ascending.
pub fn stratified_split_of(
    rows: &[usize],
    strata: &[u32],
    labels: &[bool],
    test_fraction: f64,
    stratify: bool,
    rng: &mut ChaCha8Rng,
) -> Split {
    let inner_strata: Vec<u32> = rows.iter().map(|&row| strata[row]).collect();
    let inner_labels: Vec<bool> = rows.iter().map(|&row| labels[row]).collect();
    let inner = stratified_split(&inner_strata, &inner_labels, test_fraction, stratify, rng);
    let map = |part: Vec<usize>| part.into_iter().map(|i| rows[i]).collect();
    Split {
        train: map(inner.train),
        test: map(inner.test),
    }
}
