//! Scoring a node's candidate cuts: class totals, weighted impurity, the best cut over a
//! feature's bin histogram, and the bound that tells whether cutting inside a bin could beat
//! a given score (so the grower sorts a bin's raw values only when that can matter).

use crate::bins::MAX_BINS;
use crate::params::Criterion;

/// Weighted class totals and the row count of a node or one side of a cut.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Stats {
    pub(crate) negative: f64,
    pub(crate) positive: f64,
    pub(crate) rows: f64,
}

impl Stats {
    #[inline]
    pub(crate) fn add(&mut self, entry: &[f64; 3]) {
        self.negative += entry[0];
        self.positive += entry[1];
        self.rows += entry[2];
    }

    pub(crate) fn plus(self, other: Stats) -> Stats {
        Stats {
            negative: self.negative + other.negative,
            positive: self.positive + other.positive,
            rows: self.rows + other.rows,
        }
    }

    pub(crate) fn minus(self, other: Stats) -> Stats {
        Stats {
            negative: self.negative - other.negative,
            positive: self.positive - other.positive,
            rows: self.rows - other.rows,
        }
    }

    pub(crate) fn weight(&self) -> f64 {
        self.negative + self.positive
    }

    pub(crate) fn is_pure(&self) -> bool {
        self.negative <= 0.0 || self.positive <= 0.0
    }

    fn of(entry: &[f64; 3]) -> Stats {
        Stats {
            negative: entry[0],
            positive: entry[1],
            rows: entry[2],
        }
    }
}

/// Weight × impurity of a node (the quantity a split lowers).
pub(crate) fn weighted_impurity(criterion: Criterion, stats: Stats) -> f64 {
    let total = stats.weight();
    if total <= 0.0 {
        return 0.0;
    }
    match criterion {
        Criterion::Gini => {
            let (a, b) = (stats.negative.max(0.0), stats.positive.max(0.0));
            total - (a * a + b * b) / total
        }
        Criterion::Entropy => {
            let term = |w: f64| {
                if w > 0.0 {
                    -w * (w / total).log2()
                } else {
                    0.0
                }
            };
            term(stats.negative) + term(stats.positive)
        }
    }
}

/// The score of a cut (lower is better): both sides' weighted impurities.
#[inline]
pub(crate) fn cut_score(criterion: Criterion, left: Stats, node: Stats) -> f64 {
    weighted_impurity(criterion, left) + weighted_impurity(criterion, node.minus(left))
}

/// Per-bin [negative weight, positive weight, rows] of a node's rows for one feature.
pub(crate) type Histogram = Box<[[f64; 3]; MAX_BINS]>;

/// The best cut between two bins of a histogram.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BinCut {
    pub(crate) score: f64,
    /// The last occupied bin on the left and the first on the right.
    pub(crate) low: u8,
    pub(crate) high: u8,
    /// Totals of bins ≤ `low`.
    pub(crate) left: Stats,
}

/// What a feature's histogram holds for a node.
pub(crate) enum HistogramScan {
    /// Only this bin is occupied.
    OneBin(u8),
    /// At least two bins are occupied; the best cut between bins (None if every cut leaves a
    /// side below `min_leaf` rows).
    Cuts(Option<BinCut>),
}

/// The best cut between the occupied bins of `histogram` for a node with totals `node`.
pub(crate) fn scan_histogram(
    histogram: &Histogram,
    node: Stats,
    criterion: Criterion,
    min_leaf: f64,
) -> HistogramScan {
    let mut left = Stats::default();
    let mut best: Option<BinCut> = None;
    let mut occupied = 0;
    let mut last = 0u8;
    let mut pending: Option<(Stats, u8)> = None;
    for (bin, entry) in histogram.iter().enumerate() {
        if entry[2] <= 0.0 {
            continue;
        }
        // The cut after the previous occupied bin is complete now that its right neighbour
        // (this bin) is known.
        if let Some((cut_left, low)) = pending.take() {
            let score = cut_score(criterion, cut_left, node);
            if best.is_none_or(|b| score < b.score) {
                best = Some(BinCut {
                    score,
                    low,
                    high: bin as u8,
                    left: cut_left,
                });
            }
        }
        occupied += 1;
        last = bin as u8;
        left.add(entry);
        let right_rows = node.rows - left.rows;
        if right_rows < 0.5 {
            break;
        }
        if left.rows >= min_leaf && right_rows >= min_leaf {
            pending = Some((left, bin as u8));
        }
    }
    if occupied == 1 {
        HistogramScan::OneBin(last)
    } else {
        HistogramScan::Cuts(best)
    }
}

/// A lower bound on the score of any cut inside bin `bin` (some of its rows left, the rest
/// right) when the bins below it hold `prefix`: the weighted impurity sum is concave in the
/// left side's class totals, so its minimum over every subset of the bin lies at a corner —
/// all of one class left, all of the other right. Infinite when no such cut can exist (fewer
/// than two rows, or one class only, where a cut inside cannot beat the cuts either side).
pub(crate) fn inside_bin_bound(
    criterion: Criterion,
    prefix: Stats,
    bin: &[f64; 3],
    node: Stats,
) -> f64 {
    let inside = Stats::of(bin);
    if inside.rows < 2.0 || inside.is_pure() {
        return f64::INFINITY;
    }
    let negatives_left = Stats {
        negative: inside.negative,
        positive: 0.0,
        rows: 0.0,
    };
    let positives_left = Stats {
        negative: 0.0,
        positive: inside.positive,
        rows: 0.0,
    };
    cut_score(criterion, prefix.plus(negatives_left), node).min(cut_score(
        criterion,
        prefix.plus(positives_left),
        node,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn histogram(entries: &[(usize, [f64; 3])]) -> Histogram {
        let mut h = Box::new([[0.0; 3]; MAX_BINS]);
        for &(bin, entry) in entries {
            h[bin] = entry;
        }
        h
    }

    fn total(entries: &[(usize, [f64; 3])]) -> Stats {
        let mut s = Stats::default();
        entries.iter().for_each(|(_, e)| s.add(e));
        s
    }

    #[test]
    fn the_best_cut_between_bins_names_both_neighbours() {
        let entries = [
            (3, [4.0, 0.0, 4.0]),
            (9, [3.0, 1.0, 3.0]),
            (200, [0.0, 5.0, 4.0]),
        ];
        let node = total(&entries);
        let HistogramScan::Cuts(Some(cut)) =
            scan_histogram(&histogram(&entries), node, Criterion::Gini, 1.0)
        else {
            panic!("two occupied bins give a cut");
        };
        assert_eq!((cut.low, cut.high), (9, 200));
        assert_eq!(cut.left.rows, 7.0);
        assert!((cut.score - cut_score(Criterion::Gini, cut.left, node)).abs() < 1e-12);
        // min_leaf 5 leaves only the cut after bin 9 (7 | 4 rows fails; 4 | 7 fails).
        let HistogramScan::Cuts(none) =
            scan_histogram(&histogram(&entries), node, Criterion::Gini, 5.0)
        else {
            panic!()
        };
        assert!(none.is_none());
    }

    #[test]
    fn one_occupied_bin_is_reported_as_such() {
        let entries = [(17, [2.0, 3.0, 4.0])];
        let node = total(&entries);
        assert!(matches!(
            scan_histogram(&histogram(&entries), node, Criterion::Gini, 1.0),
            HistogramScan::OneBin(17)
        ));
    }

    #[test]
    fn the_inside_bound_is_below_every_ordered_cut_of_the_bin() {
        // A bin of rows (class, weight) in raw-value order, with bins below it holding `prefix`.
        let rows = [
            (true, 2.0),
            (false, 1.0),
            (true, 1.0),
            (false, 3.0),
            (true, 1.0),
        ];
        let prefix = Stats {
            negative: 5.0,
            positive: 1.0,
            rows: 5.0,
        };
        let mut bin = [0.0; 3];
        for &(positive, w) in &rows {
            bin[usize::from(positive)] += w;
            bin[2] += 1.0;
        }
        let node = prefix.plus(Stats::of(&bin)).plus(Stats {
            negative: 1.0,
            positive: 6.0,
            rows: 6.0,
        });
        let bound = inside_bin_bound(Criterion::Gini, prefix, &bin, node);
        let mut left = prefix;
        for &(positive, w) in &rows[..rows.len() - 1] {
            left.add(&[
                f64::from(u8::from(!positive)) * w,
                f64::from(u8::from(positive)) * w,
                1.0,
            ]);
            assert!(bound <= cut_score(Criterion::Gini, left, node) + 1e-12);
        }
        assert!(bound.is_finite());
        let pure = [3.0, 0.0, 3.0];
        assert_eq!(
            inside_bin_bound(Criterion::Gini, prefix, &pure, node),
            f64::INFINITY
        );
    }
}
