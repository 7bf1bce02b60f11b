//! Growing one tree on quantised data, with scikit-learn's best-split semantics at histogram
//! speed.
//!
//! At every node features are drawn without replacement until `max_features` were drawn and
//! at least one of them was not constant in the node (scikit-learn's rule: a constant feature
//! counts as drawn); the best cut of each is scored by weighted impurity and the best one
//! wins, its threshold the midpoint of the node's two raw values either side of it.
//!
//! A feature's best cut: nodes of at least [`SMALL_NODE`] rows build a class histogram over
//! the feature's bins (as parent − sibling when the parent has one and the sibling is, or can
//! cheaply be made, available, so no node scans more rows than the smaller child) and find
//! the best cut between bins; bins are exact for features with ≤ 256 values. For the others,
//! once every drawn feature's best cut between bins is known, each bin gets a bound on what
//! any cut inside it could score, and only the bins whose bound beats the node's best so far
//! are sorted on raw values and searched: the result is the exact search's (an earlier
//! version searched only the two bins next to the best cut between bins, and missed the best
//! cut at about 2 % of the nodes, which cost 0.006–0.008 AUC on a table of 100 mostly-noise
//! columns). Smaller nodes sort their rows, by bin and within a bin by raw value.
//!
//! Partitions are stable, so a node's rows stay in row order and its histogram fills read
//! each binned column front to back. With whole-number weights (bootstrap counts, uniform
//! class weights) every sum is exact, so a cut with both sides pure scores exactly 0 and
//! ends the node's search; the remaining feature draws are still made, so the trees are the
//! exhaustive search's.
//!
//! This module grows the tree (node order, partitions, the choice among candidates); its parts
//! are [`histograms`] (filling, subtracting and scanning class histograms), [`refine`] (the
//! exact search inside bins) and [`small`] (sorted search in small nodes).

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::bins::{BinnedData, MAX_BINS, split_threshold};
use crate::params::Criterion;
use crate::split::{
    BinCut, Histogram, HistogramScan, Stats, cut_score, inside_bin_bound, scan_histogram,
    weighted_impurity,
};
use crate::tree::{LEAF, Node, Tree};

mod histograms;
mod refine;
mod small;

use small::Sorted;

/// Nodes with fewer rows search cuts by sorting their rows instead of histograms (zeroing
/// and scanning 256 bins would cost more than sorting a few rows).
const SMALL_NODE: usize = 64;

/// The growth limits of one tree (resolved from the forest parameters).
pub(crate) struct GrowSettings {
    /// Features drawn per split (more only while every one drawn was constant).
    pub(crate) max_features: usize,
    /// Examine features in column order without drawing (max_features = all).
    pub(crate) in_order: bool,
    pub(crate) criterion: Criterion,
    pub(crate) max_depth: usize,
    pub(crate) min_samples_split: usize,
    pub(crate) min_samples_leaf: usize,
    pub(crate) min_impurity_decrease: f64,
}

/// What one tree trains on: in-bag rows (distinct) and a weight per data row
/// (bootstrap count × class weight; 0 out of bag).
pub(crate) struct TreeSample {
    pub(crate) rows: Vec<u32>,
    pub(crate) weight: Vec<f64>,
}

/// How a cut sends the rows of its boundary bins `low..=high` (rows below `low` go left,
/// above `high` right).
#[derive(Debug, Clone, Copy)]
enum Boundary {
    /// Bin `low` left, bin `high` right: the bins decide, the threshold is placed between the
    /// node's raw values when the node is partitioned.
    Bins,
    /// Rows of the boundary bins go left when their raw value is ≤ this.
    Raw(f64),
}

/// A feature's best cut at a node.
#[derive(Debug, Clone, Copy)]
struct Cut {
    score: f64,
    low: u8,
    high: u8,
    boundary: Boundary,
    left: Stats,
}

/// A feature whose bins hold several raw values: where its histogram is, so the cuts inside
/// its bins can be searched once every drawn feature's best cut between bins is known.
#[derive(Debug, Clone, Copy)]
struct Refinable {
    /// Its index in the node's histogram set.
    slot: usize,
    /// Where this node's bins of the feature were written while filling its histogram.
    local: Option<usize>,
}

/// One drawn, non-constant feature of a node.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    feature: u32,
    cut: Option<Cut>,
    refinable: Option<Refinable>,
}

/// The best cut of a node so far and the index of its candidate (ties go to the feature drawn
/// first, as in an exact search over the features in draw order).
#[derive(Debug, Clone, Copy)]
struct Best {
    index: usize,
    cut: Cut,
}

/// The chosen split of a node.
#[derive(Debug, Clone, Copy)]
struct Split {
    feature: u32,
    cut: Cut,
    /// Weighted impurity decrease (parent − children), for importances.
    decrease: f64,
}

/// The histograms a node has built, by feature.
type HistogramSet = Vec<(u32, Histogram)>;

fn find_histogram(set: &[(u32, Histogram)], feature: u32) -> Option<usize> {
    set.iter().position(|(f, _)| *f == feature)
}

/// A node waiting to be written: its rows are `rows[start..end]`.
struct Pending {
    start: usize,
    end: usize,
    depth: usize,
    stats: Stats,
    histograms: HistogramSet,
    split: Option<Split>,
    /// The parent whose right-child pointer this node fills (None for left children and root).
    right_of: Option<usize>,
}

/// One side of a split's candidate: where the sibling's rows are and its histograms.
struct Sibling<'s> {
    start: usize,
    end: usize,
    histograms: &'s mut HistogramSet,
}

/// A tree being grown.
struct Grower<'a> {
    data: &'a BinnedData<'a>,
    settings: &'a GrowSettings,
    rng: &'a mut ChaCha8Rng,
    rows: Vec<u32>,
    /// Per position in `rows` (moved with it): the row's weight in its class's slot.
    class_weight: Vec<[f64; 2]>,
    /// The rows a partition sends right, in order, while the left ones move to the front.
    right_side: Vec<(u32, [f64; 2])>,
    order: Vec<u32>,
    spare: Vec<Histogram>,
    /// The node's drawn features.
    candidates: Vec<Candidate>,
    /// Per filled histogram of the current node, the bin of each of its rows (so a refinement
    /// finds the rows of two bins without gathering again).
    local_bins: Vec<Vec<u8>>,
    local_used: usize,
    /// Small-node sort keys: (bin << 16 | position in the node, raw value or NaN).
    keys: Vec<(u32, f64)>,
    /// The same keys alone, sorted before the raw values join them.
    order_keys: Vec<u32>,
    /// Raw values with positions in the node, for sorting inside bins.
    raw: Vec<(f64, u32)>,
    /// Rows of the bins searched inside: (bin, raw value, position in the node).
    inside: Vec<(u8, f64, u32)>,
    /// Per bin, the totals of the bins below it and whether a cut inside it is searched.
    prefixes: Box<[(Stats, bool); MAX_BINS]>,
    nodes: Vec<Node>,
    importances: Vec<f64>,
    root_weight: f64,
    /// Every row weight is a whole number (bootstrap counts, uniform class weights): sums of
    /// weights are then exact, a cut with both sides pure scores exactly 0 and every other cut
    /// scores above it, so a node's search can stop at the first such cut.
    integral_weights: bool,
}

/// Grows one tree; returns it with its raw (unnormalised) impurity decrease per feature.
pub(crate) fn grow(
    data: &BinnedData,
    labels: &[u8],
    sample: TreeSample,
    settings: &GrowSettings,
    rng: &mut ChaCha8Rng,
) -> (Tree, Vec<f64>) {
    let features = data.features();
    let mut root = Stats::default();
    for &row in &sample.rows {
        let w = sample.weight[row as usize];
        if labels[row as usize] == 1 {
            root.positive += w;
        } else {
            root.negative += w;
        }
        root.rows += 1.0;
    }
    let end = sample.rows.len();
    let integral_weights = sample
        .rows
        .iter()
        .all(|&row| sample.weight[row as usize].fract() == 0.0);
    let class_weight = sample
        .rows
        .iter()
        .map(|&row| {
            let mut slots = [0.0; 2];
            slots[labels[row as usize] as usize] = sample.weight[row as usize];
            slots
        })
        .collect();
    let mut grower = Grower {
        data,
        settings,
        rng,
        rows: sample.rows,
        class_weight,
        right_side: Vec::new(),
        order: (0..features as u32).collect(),
        spare: Vec::new(),
        candidates: Vec::new(),
        local_bins: Vec::new(),
        local_used: 0,
        keys: Vec::new(),
        order_keys: Vec::new(),
        raw: Vec::new(),
        inside: Vec::new(),
        prefixes: Box::new([(Stats::default(), false); MAX_BINS]),
        nodes: Vec::new(),
        importances: vec![0.0; features],
        root_weight: root.weight(),
        integral_weights,
    };
    let mut first = Pending {
        start: 0,
        end,
        depth: 0,
        stats: root,
        histograms: Vec::new(),
        split: None,
        right_of: None,
    };
    first.split = grower.find_split(0, end, 0, root, &mut first.histograms, None, None);
    grower.emit(first);
    (
        Tree {
            nodes: grower.nodes,
        },
        grower.importances,
    )
}

impl Grower<'_> {
    /// Writes nodes depth-first (left first), finding both children's splits as soon as their
    /// parent is split so the right child can still subtract the left one's histograms.
    fn emit(&mut self, root: Pending) {
        let mut stack = vec![root];
        while let Some(node) = stack.pop() {
            let index = self.nodes.len();
            if let Some(parent) = node.right_of {
                self.nodes[parent].1 = index as u32;
            }
            let Some(split) = node.split else {
                let weight = node.stats.weight();
                let value = if weight > 0.0 {
                    (node.stats.positive / weight).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                self.nodes.push(Node(LEAF, 0, value));
                self.recycle(node.histograms);
                continue;
            };
            let feature = split.feature as usize;
            let (middle, threshold) = self.partition(node.start, node.end, feature, &split.cut);
            self.nodes.push(Node(split.feature, 0, threshold));
            self.importances[feature] += split.decrease;
            let mut left = Pending {
                start: node.start,
                end: middle,
                depth: node.depth + 1,
                stats: split.cut.left,
                histograms: Vec::new(),
                split: None,
                right_of: None,
            };
            let mut right = Pending {
                start: middle,
                end: node.end,
                depth: node.depth + 1,
                stats: node.stats.minus(split.cut.left),
                histograms: Vec::new(),
                split: None,
                right_of: Some(index),
            };
            left.split = self.find_split(
                left.start,
                left.end,
                left.depth,
                left.stats,
                &mut left.histograms,
                Some(&node.histograms),
                Some(Sibling {
                    start: right.start,
                    end: right.end,
                    histograms: &mut right.histograms,
                }),
            );
            right.split = self.find_split(
                right.start,
                right.end,
                right.depth,
                right.stats,
                &mut right.histograms,
                Some(&node.histograms),
                Some(Sibling {
                    start: left.start,
                    end: left.end,
                    histograms: &mut left.histograms,
                }),
            );
            self.recycle(node.histograms);
            stack.push(right);
            stack.push(left);
        }
    }

    /// Moves the rows that `cut` sends left to the front of `rows[start..end]`, keeping the
    /// order of each side; returns where the right side begins and the threshold on raw values
    /// that sends the same rows left.
    ///
    /// Stable, so every node's rows stay in ascending row order (the root's are): the
    /// histogram fills then read each binned column front to back, which the hardware
    /// prefetches, instead of at scattered rows that miss the cache. In a micro-benchmark on
    /// this machine a 5 000-row node's histogram took 2.0 ns a row from rows in order against
    /// 12.5 ns from scattered ones; on a whole 20-tree fit the gain is a few per cent, as most
    /// nodes are small and their rows sparse in any order.
    fn partition(&mut self, start: usize, end: usize, feature: usize, cut: &Cut) -> (usize, f64) {
        let column = self.data.column(feature);
        let (low, high) = (cut.low, cut.high);
        let data = self.data;
        let levels = data.levels(feature);
        let (mut left_max, mut right_min) = (f64::NEG_INFINITY, f64::INFINITY);
        let goes_left = |row: u32, left_max: &mut f64, right_min: &mut f64| -> bool {
            let bin = column[row as usize];
            match cut.boundary {
                Boundary::Raw(threshold) => {
                    bin < low || (bin <= high && data.value(feature, row) <= threshold)
                }
                Boundary::Bins => {
                    if levels.is_none() && (bin == low || bin == high) {
                        let value = data.value(feature, row);
                        if bin == low {
                            *left_max = left_max.max(value);
                        } else {
                            *right_min = right_min.min(value);
                        }
                    }
                    bin <= low
                }
            }
        };
        let mut middle = start;
        self.right_side.clear();
        for i in start..end {
            let row = self.rows[i];
            let weight = self.class_weight[i];
            if goes_left(row, &mut left_max, &mut right_min) {
                self.rows[middle] = row;
                self.class_weight[middle] = weight;
                middle += 1;
            } else {
                self.right_side.push((row, weight));
            }
        }
        for (i, &(row, weight)) in (middle..end).zip(&self.right_side) {
            self.rows[i] = row;
            self.class_weight[i] = weight;
        }
        let threshold = match cut.boundary {
            Boundary::Raw(threshold) => threshold,
            Boundary::Bins => {
                if let Some(levels) = levels {
                    (left_max, right_min) = (levels[low as usize], levels[high as usize]);
                }
                split_threshold(left_max, right_min)
            }
        };
        (middle, threshold)
    }

    /// The best split of a node, or None if it must be a leaf (limits, purity, no valid
    /// split, too small a decrease).
    #[allow(clippy::too_many_arguments)]
    fn find_split(
        &mut self,
        start: usize,
        end: usize,
        depth: usize,
        stats: Stats,
        own: &mut HistogramSet,
        parent: Option<&HistogramSet>,
        mut sibling: Option<Sibling<'_>>,
    ) -> Option<Split> {
        let s = self.settings;
        let rows = end - start;
        if rows < s.min_samples_split
            || rows < 2 * s.min_samples_leaf
            || depth >= s.max_depth
            || stats.is_pure()
        {
            return None;
        }
        let features = self.order.len();
        self.candidates.clear();
        self.local_used = 0;
        let mut drawn = 0;
        // Set by a cut with both sides pure: no later feature can score lower (ties go to the
        // earlier one), so later features are only drawn, to keep the random stream the
        // exhaustive search would leave.
        let mut settled = false;
        while drawn < features && (drawn < s.max_features || self.candidates.is_empty()) {
            let feature = if s.in_order {
                drawn as u32
            } else {
                let pick = self.rng.gen_range(drawn..features);
                self.order.swap(drawn, pick);
                self.order[drawn]
            };
            drawn += 1;
            if settled {
                continue;
            }
            let candidate = if rows < SMALL_NODE {
                self.scan_sorted(start, end, feature, stats)
            } else {
                self.scan_binned(start, end, feature, stats, own, parent, sibling.as_mut())
            };
            if let Some(candidate) = candidate {
                self.candidates.push(candidate);
                settled =
                    self.integral_weights && candidate.cut.is_some_and(|cut| cut.score <= 0.0);
            }
        }
        let mut best: Option<Best> = None;
        for (index, candidate) in self.candidates.iter().enumerate() {
            if let Some(cut) = candidate.cut
                && best.is_none_or(|b| cut.score < b.cut.score)
            {
                best = Some(Best { index, cut });
            }
        }
        // Cuts inside bins, feature by feature in draw order: only bins where a bound on any cut
        // inside beats the best so far are sorted, so the result is the exact search's.
        for index in 0..self.candidates.len() {
            let candidate = self.candidates[index];
            if let Some(refinable) = candidate.refinable {
                self.refine_bins(start, end, index, refinable, stats, own, &mut best);
            }
        }
        let Best { index, cut } = best?;
        let feature = self.candidates[index].feature;
        let decrease = weighted_impurity(s.criterion, stats) - cut.score;
        if decrease / self.root_weight + f64::EPSILON < s.min_impurity_decrease {
            return None;
        }
        Some(Split {
            feature,
            cut,
            decrease: decrease.max(0.0),
        })
    }
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::tree::LEAF;
    use ndarray::Array2;
    use rand::SeedableRng;

    /// The lowest weighted gini over every cut between distinct values of every feature.
    fn exhaustive_best(records: &Array2<f64>, labels: &[u8], rows: &[usize]) -> f64 {
        let node = rows.iter().fold(Stats::default(), |mut s, &r| {
            s.add(&[f64::from(1 - labels[r]), f64::from(labels[r]), 1.0]);
            s
        });
        let mut best = f64::INFINITY;
        for feature in 0..records.ncols() {
            let mut sorted: Vec<usize> = rows.to_vec();
            sorted.sort_by(|&a, &b| records[[a, feature]].total_cmp(&records[[b, feature]]));
            let mut left = Stats::default();
            for pair in sorted.windows(2) {
                let r = pair[0];
                left.add(&[f64::from(1 - labels[r]), f64::from(labels[r]), 1.0]);
                if records[[pair[1], feature]] > records[[r, feature]] {
                    best = best.min(cut_score(Criterion::Gini, left, node));
                }
            }
        }
        best
    }

    #[test]
    fn every_split_is_the_exact_searchs_best_even_inside_bins() {
        // 4000 rows in 256 bins: about 16 raw values per bin, so many best cuts lie inside one.
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let records = Array2::from_shape_fn((4000, 3), |_| rng.r#gen::<f64>());
        let labels: Vec<u8> = (0..4000)
            .map(|i| {
                let r = records.row(i);
                let score = (9.0 * r[0]).sin() + r[1] * r[2] + 0.8 * rng.r#gen::<f64>();
                u8::from(score > 0.6)
            })
            .collect();
        let columns = crate::bins::Column::quantise_all(records.view());
        let data = BinnedData::new(columns.iter().collect());
        let settings = GrowSettings {
            max_features: 3,
            in_order: true,
            criterion: Criterion::Gini,
            max_depth: 7,
            min_samples_split: 2,
            min_samples_leaf: 1,
            min_impurity_decrease: 0.0,
        };
        let sample = TreeSample {
            rows: (0..4000).collect(),
            weight: vec![1.0; 4000],
        };
        let (tree, _) = grow(&data, &labels, sample, &settings, &mut rng);
        let mut checked = 0;
        let mut stack = vec![(0usize, (0..4000).collect::<Vec<usize>>())];
        while let Some((index, rows)) = stack.pop() {
            let Node(feature, right, threshold) = tree.nodes[index];
            if feature == LEAF {
                continue;
            }
            let (left_rows, right_rows): (Vec<usize>, Vec<usize>) = rows
                .iter()
                .partition(|&&r| records[[r, feature as usize]] <= threshold);
            let stats = |rows: &[usize]| {
                rows.iter().fold(Stats::default(), |mut s, &r| {
                    s.add(&[f64::from(1 - labels[r]), f64::from(labels[r]), 1.0]);
                    s
                })
            };
            let node = stats(&rows);
            let ours = cut_score(Criterion::Gini, stats(&left_rows), node);
            let best = exhaustive_best(&records, &labels, &rows);
            assert!(
                ours <= best + 1e-9 * node.rows,
                "node {index} ({} rows): split scores {ours}, the exact search {best}",
                rows.len()
            );
            checked += 1;
            stack.push((index + 1, left_rows));
            stack.push((right as usize, right_rows));
        }
        assert!(checked > 60, "only {checked} splits checked");
    }
}
