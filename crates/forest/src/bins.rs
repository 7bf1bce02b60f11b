//! Quantisation: every feature is cut once, before any tree grows, into at most 256 bins at
//! quantiles of its training values, so split search works on u8 bins and histograms instead
//! of sorting f64 values at every node (`x <= edges[b]` ⇔ bin ≤ b).
//!
//! Bins are only the coarse level of the search. A feature with at most 256 distinct values
//! gets one bin per value, so its bins are exact; any other feature keeps its raw values
//! beside the bins, and the tree grower refines a split inside the bins next to it with
//! them: 256 quantile bins alone cost a fully grown forest about 0.01 AUC on a 100 000-row
//! table with sharp boundaries (a bin straddling a boundary can never be cut), whereas
//! scikit-learn splits between any two distinct values.

use ndarray::ArrayView2;
use rayon::prelude::*;

/// Most bins per feature (a bin index fits in a u8).
pub const MAX_BINS: usize = 256;

/// One feature quantised over the training rows: its cut points, its distinct values when
/// there are at most [`MAX_BINS`], the bin of each row and the raw values. It depends on that
/// column's values alone, so a column quantised once serves every forest that uses it on the
/// same rows ([`crate::QuantisedTable`]) and grows the same trees as a fresh quantisation.
pub(crate) struct Column {
    /// The cut points: the bins encode them, only the tests read them back.
    #[cfg_attr(not(test), allow(dead_code))]
    edges: Vec<f64>,
    /// The value of each bin when bins are exact (one distinct value each).
    levels: Option<Vec<f64>>,
    bins: Vec<u8>,
    /// The raw values by row: gathering a node's values from one column stays in cache,
    /// where rows of the caller's row-major records would not; the copy is the one
    /// quantisation reads anyway.
    raw: Vec<f64>,
}

impl Column {
    /// Quantises one feature's finite `values` (checked by the caller).
    pub(crate) fn quantise(values: Vec<f64>) -> Column {
        let (edges, levels) = match few_distinct(&values) {
            Some(distinct) => (
                distinct
                    .windows(2)
                    .map(|pair| split_threshold(pair[0], pair[1]))
                    .collect(),
                Some(distinct),
            ),
            None => (quantile_edges(&values), None),
        };
        let search = BinSearch::new(&edges);
        let bins = values.iter().map(|&x| search.bin_of(x)).collect();
        Column {
            edges,
            levels,
            bins,
            raw: values,
        }
    }

    /// Every column of finite `records`, one feature per rayon task.
    pub(crate) fn quantise_all(records: ArrayView2<f64>) -> Vec<Column> {
        (0..records.ncols())
            .into_par_iter()
            .map(|feature| Column::quantise(records.column(feature).to_vec()))
            .collect()
    }
}

/// The training records a tree grows on: the quantised columns of its features, in feature
/// order, borrowed from whoever quantised them.
pub(crate) struct BinnedData<'a> {
    rows: usize,
    columns: Vec<&'a Column>,
}

impl<'a> BinnedData<'a> {
    /// The features `columns` (non-empty, equally long).
    pub(crate) fn new(columns: Vec<&'a Column>) -> BinnedData<'a> {
        let rows = columns.first().map_or(0, |column| column.raw.len());
        debug_assert!(columns.iter().all(|column| column.raw.len() == rows));
        BinnedData { rows, columns }
    }

    pub(crate) fn features(&self) -> usize {
        self.columns.len()
    }

    pub(crate) fn rows(&self) -> usize {
        self.rows
    }

    /// The bins of one feature, indexed by row.
    pub(crate) fn column(&self, feature: usize) -> &[u8] {
        &self.columns[feature].bins
    }

    /// The distinct value of each bin, if `feature`'s bins are exact.
    pub(crate) fn levels(&self, feature: usize) -> Option<&[f64]> {
        self.columns[feature].levels.as_deref()
    }

    /// The raw training values of `feature`, indexed by row.
    pub(crate) fn raw_column(&self, feature: usize) -> &[f64] {
        &self.columns[feature].raw
    }

    /// The raw training value of `feature` at `row`.
    #[inline]
    pub(crate) fn value(&self, feature: usize, row: u32) -> f64 {
        self.columns[feature].raw[row as usize]
    }
}

/// A cut between two distinct values `low < high` with `low <= cut < high`, as scikit-learn
/// places it between a node's adjacent values: the midpoint (as halves, which cannot
/// overflow), or `low` if rounding lands it on `high`.
pub(crate) fn split_threshold(low: f64, high: f64) -> f64 {
    let mid = low / 2.0 + high / 2.0;
    if mid < high { mid } else { low }
}

/// The bin of `x`: how many cut points lie strictly below it (the definition [`BinSearch`]
/// computes faster).
#[cfg(test)]
fn bin_of(edges: &[f64], x: f64) -> u8 {
    edges.partition_point(|&edge| edge < x) as u8
}

/// The bin of a value — how many cut points lie strictly below it — for a whole column: the
/// cut points padded with +∞ to 255 slots, so that every lookup is the same eight branch-free
/// halvings with no loop to predict (it cut a 20-tree fit on 76 features by 9 %).
struct BinSearch {
    padded: [f64; MAX_BINS - 1],
}

impl BinSearch {
    fn new(edges: &[f64]) -> BinSearch {
        let mut padded = [f64::INFINITY; MAX_BINS - 1];
        padded[..edges.len()].copy_from_slice(edges);
        BinSearch { padded }
    }

    /// How many cut points lie strictly below the finite `x`.
    #[inline]
    fn bin_of(&self, x: f64) -> u8 {
        let mut below = 0usize;
        let mut step = MAX_BINS / 2;
        while step > 0 {
            // below + step - 1 ≤ 254 always; the +∞ padding is never below x.
            below += usize::from(self.padded[below + step - 1] < x) * step;
            step /= 2;
        }
        below as u8
    }
}

/// Most values a feature's quantiles are computed from (an evenly strided subsample beyond
/// that: bins need not be exact once there are more than 256 distinct values, and sorting
/// every column in full would cost more than growing a tree).
const QUANTILE_SAMPLE: usize = 32_768;

/// Cut points (strictly increasing, at most 255) for a feature with more than 256 distinct
/// values: bins holding about equal row counts of a subsample, each cut midway between the
/// last value of a bin and the first of the next.
fn quantile_edges(values: &[f64]) -> Vec<f64> {
    let stride = values.len().div_ceil(QUANTILE_SAMPLE).max(1);
    let mut sample: Vec<f64> = values.iter().copied().step_by(stride).collect();
    sample.sort_unstable_by(f64::total_cmp);
    let mut distinct: Vec<(f64, usize)> = Vec::new();
    for &value in &sample {
        match distinct.last_mut() {
            Some((last, count)) if *last == value => *count += 1,
            _ => distinct.push((value, 1)),
        }
    }
    let total = sample.len() as f64;
    let mut edges = Vec::new();
    let mut cumulative = 0usize;
    for i in 0..distinct.len().saturating_sub(1) {
        cumulative += distinct[i].1;
        let bins_closed = edges.len() + 1;
        if cumulative as f64 >= total * bins_closed as f64 / MAX_BINS as f64
            && edges.len() < MAX_BINS - 1
        {
            edges.push(split_threshold(distinct[i].0, distinct[i + 1].0));
        }
    }
    edges
}

/// The sorted distinct values, if there are at most [`MAX_BINS`] (stops at the first value
/// beyond, so continuous features cost a few hundred comparisons).
fn few_distinct(values: &[f64]) -> Option<Vec<f64>> {
    let mut distinct: Vec<f64> = Vec::with_capacity(MAX_BINS);
    for &value in values {
        let position = distinct.partition_point(|&d| d < value);
        if distinct.get(position) != Some(&value) {
            if distinct.len() == MAX_BINS {
                return None;
            }
            distinct.insert(position, value);
        }
    }
    Some(distinct)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::Array2;

    #[test]
    fn few_distinct_values_get_one_bin_each_and_thresholds_separate_them() {
        let records = Array2::from_shape_vec((5, 1), vec![3.0, 1.0, 2.0, 2.0, 1.0]).unwrap();
        let columns = Column::quantise_all(records.view());
        let binned = BinnedData::new(columns.iter().collect());
        let edges = &columns[0].edges;
        assert_eq!(edges, &vec![1.5, 2.5]);
        assert_eq!(binned.levels(0), Some(&[1.0, 2.0, 3.0][..]));
        assert_eq!(binned.column(0), &[2, 0, 1, 1, 0]);
        assert_eq!(bin_of(edges, 1.5), 0, "x <= edge goes to the lower bin");
    }

    #[test]
    fn many_values_fill_at_most_256_roughly_equal_bins() {
        let records = Array2::from_shape_fn((10_000, 1), |(i, _)| ((i * 7919) % 10_000) as f64);
        let columns = Column::quantise_all(records.view());
        let binned = BinnedData::new(columns.iter().collect());
        let edges = &columns[0].edges;
        assert_eq!(edges.len(), MAX_BINS - 1);
        assert!(binned.levels(0).is_none());
        assert_eq!(binned.value(0, 17), records[[17, 0]]);
        let mut counts = [0usize; MAX_BINS];
        for &bin in binned.column(0) {
            counts[bin as usize] += 1;
        }
        assert!(counts.iter().all(|&c| (25..=55).contains(&c)), "{counts:?}");
        for (row, &bin) in binned.column(0).iter().enumerate() {
            let x = records[[row, 0]];
            if bin > 0 {
                assert!(x > edges[bin as usize - 1]);
            }
            if (bin as usize) < MAX_BINS - 1 {
                assert!(x <= edges[bin as usize]);
            }
        }
    }

    #[test]
    fn branch_free_search_agrees_with_partition_point() {
        let full: Vec<f64> = (0..255).map(f64::from).collect();
        for edges in [vec![], vec![0.5], vec![1.5, 2.5], full] {
            let search = BinSearch::new(&edges);
            for x in [
                -1.0, 0.0, 0.5, 0.7, 1.5, 2.0, 2.5, 3.0, 100.0, 254.0, 254.5, 1e9,
            ] {
                assert_eq!(
                    search.bin_of(x),
                    bin_of(&edges, x),
                    "x = {x}, edges {edges:?}"
                );
            }
        }
    }

    #[test]
    fn adjacent_floats_still_split() {
        let low = 1.0f64;
        let high = f64::from_bits(low.to_bits() + 1);
        let cut = split_threshold(low, high);
        assert!(low <= cut && cut < high);
        assert_eq!(split_threshold(-3.0, 5.0), 1.0);
        let huge = split_threshold(f64::MAX / 1.5, f64::MAX);
        assert!(huge.is_finite() && huge < f64::MAX);
    }
}
