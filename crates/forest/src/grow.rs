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

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::bins::{BinnedData, MAX_BINS, split_threshold};
use crate::params::Criterion;
use crate::split::{
    BinCut, Histogram, HistogramScan, Stats, cut_score, inside_bin_bound, scan_histogram,
    weighted_impurity,
};
use crate::tree::{LEAF, Node, Tree};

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

    /// A feature's candidate from its histogram; None if it is constant in the node.
    #[allow(clippy::too_many_arguments)]
    fn scan_binned(
        &mut self,
        start: usize,
        end: usize,
        feature: u32,
        stats: Stats,
        own: &mut HistogramSet,
        parent: Option<&HistogramSet>,
        sibling: Option<&mut Sibling<'_>>,
    ) -> Option<Candidate> {
        let s = self.settings;
        let (slot, local) = self.histogram(start, end, feature, own, parent, sibling);
        let histogram = &own[slot].1;
        let exact_bins = self.data.levels(feature as usize).is_some();
        match scan_histogram(histogram, stats, s.criterion, s.min_samples_leaf as f64) {
            HistogramScan::OneBin(_) if exact_bins => None,
            HistogramScan::OneBin(bin) => {
                // Every row in one bin: only raw values can cut it (or show it constant).
                let whole = Cut {
                    score: f64::INFINITY,
                    low: bin,
                    high: bin,
                    boundary: Boundary::Bins,
                    left: Stats::default(),
                };
                let cut = self.refine_inside(start, end, feature, whole, local, stats)?;
                Some(Candidate {
                    feature,
                    cut: cut.cut,
                    refinable: None,
                })
            }
            HistogramScan::Cuts(best) => {
                let cut = best.map(|c: BinCut| Cut {
                    score: c.score,
                    low: c.low,
                    high: c.high,
                    boundary: Boundary::Bins,
                    left: c.left,
                });
                let refinable = (!exact_bins).then_some(Refinable { slot, local });
                Some(Candidate {
                    feature,
                    cut,
                    refinable,
                })
            }
        }
    }

    /// Searches the cuts inside the bins of candidate `index` whose bound (the best any cut
    /// inside could score) beats `best`, by sorting the node's rows of those bins on raw values;
    /// updates `best`. Every other bin cannot hold a better cut, so this is exact.
    #[allow(clippy::too_many_arguments)]
    fn refine_bins(
        &mut self,
        start: usize,
        end: usize,
        index: usize,
        refinable: Refinable,
        stats: Stats,
        own: &HistogramSet,
        best: &mut Option<Best>,
    ) {
        let s = self.settings;
        let histogram = &own[refinable.slot].1;
        let limit = best.map_or(f64::INFINITY, |b| b.cut.score);
        let mut prefix = Stats::default();
        let mut any = false;
        for (bin, entry) in histogram.iter().enumerate() {
            if entry[2] <= 0.0 {
                continue;
            }
            let wanted =
                entry[2] >= 2.0 && inside_bin_bound(s.criterion, prefix, entry, stats) < limit;
            self.prefixes[bin] = (prefix, wanted);
            any |= wanted;
            prefix.add(entry);
        }
        if !any {
            return;
        }
        let data = self.data;
        let feature = self.candidates[index].feature;
        let f = feature as usize;
        let raw = data.raw_column(f);
        self.inside.clear();
        match refinable.local {
            Some(buffer) => {
                for (position, &bin) in self.local_bins[buffer][..end - start].iter().enumerate() {
                    if self.prefixes[bin as usize].1 {
                        let row = self.rows[start + position];
                        self.inside.push((bin, raw[row as usize], position as u32));
                    }
                }
            }
            None => {
                let column = data.column(f);
                for (position, &row) in self.rows[start..end].iter().enumerate() {
                    let bin = column[row as usize];
                    if self.prefixes[bin as usize].1 {
                        self.inside.push((bin, raw[row as usize], position as u32));
                    }
                }
            }
        }
        // A bin holds a range of raw values, so the raw values alone order the rows by bin too.
        self.inside.sort_unstable_by(|a, b| a.1.total_cmp(&b.1));
        let min_leaf = s.min_samples_leaf as f64;
        let mut left = Stats::default();
        for i in 0..self.inside.len() {
            let (bin, value, position) = self.inside[i];
            if i == 0 || self.inside[i - 1].0 != bin {
                left = self.prefixes[bin as usize].0;
            }
            let weight = self.class_weight[start + position as usize];
            left.add(&[weight[0], weight[1], 1.0]);
            let Some(&(next_bin, next, _)) = self.inside.get(i + 1) else {
                break;
            };
            // The cut after a bin's last row is a cut between bins, scored already.
            if next_bin != bin
                || next == value
                || left.rows < min_leaf
                || stats.rows - left.rows < min_leaf
            {
                continue;
            }
            let score = cut_score(s.criterion, left, stats);
            let better = match best {
                None => true,
                Some(b) => score < b.cut.score || (score == b.cut.score && index < b.index),
            };
            if better {
                *best = Some(Best {
                    index,
                    cut: Cut {
                        score,
                        low: bin,
                        high: bin,
                        boundary: Boundary::Raw(split_threshold(value, next)),
                        left,
                    },
                });
            }
        }
    }

    /// For a node whose rows all lie in one bin (`cut.low` = `cut.high`): sorts them by raw
    /// value and scans the cuts between distinct values. None if they all have one value (the
    /// feature is constant there).
    fn refine_inside(
        &mut self,
        start: usize,
        end: usize,
        feature: u32,
        cut: Cut,
        local: Option<usize>,
        stats: Stats,
    ) -> Option<Sorted> {
        let (low, high) = (cut.low, cut.high);
        self.raw.clear();
        let data = self.data;
        let f = feature as usize;
        let raw = data.raw_column(f);
        match local {
            Some(buffer) => {
                for (position, &bin) in self.local_bins[buffer][..end - start].iter().enumerate() {
                    if bin == low || bin == high {
                        let row = self.rows[start + position];
                        self.raw.push((raw[row as usize], position as u32));
                    }
                }
            }
            None => {
                let column = data.column(f);
                for (position, &row) in self.rows[start..end].iter().enumerate() {
                    let bin = column[row as usize];
                    if bin == low || bin == high {
                        self.raw.push((raw[row as usize], position as u32));
                    }
                }
            }
        }
        self.raw.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        let (first, last) = (self.raw.first()?.0, self.raw.last()?.0);
        if first == last {
            return None;
        }
        let s = self.settings;
        let min_leaf = s.min_samples_leaf as f64;
        let mut left = Stats::default();
        let mut best: Option<Cut> = None;
        for i in 0..self.raw.len() - 1 {
            let (value, position) = self.raw[i];
            let weight = self.class_weight[start + position as usize];
            left.add(&[weight[0], weight[1], 1.0]);
            let next = self.raw[i + 1].0;
            if next == value || left.rows < min_leaf || stats.rows - left.rows < min_leaf {
                continue;
            }
            let score = cut_score(s.criterion, left, stats);
            if best.is_none_or(|b| score < b.score) {
                best = Some(Cut {
                    score,
                    low,
                    high,
                    boundary: Boundary::Raw(split_threshold(value, next)),
                    left,
                });
            }
        }
        Some(Sorted { cut: best })
    }

    /// A small node's candidate: its rows sorted by bin, and by raw value inside a bin (bins
    /// of a feature with > 256 values hold several); None if the feature is constant here.
    fn scan_sorted(
        &mut self,
        start: usize,
        end: usize,
        feature: u32,
        stats: Stats,
    ) -> Option<Candidate> {
        let f = feature as usize;
        let data = self.data;
        let column = data.column(f);
        let exact_bins = data.levels(f).is_some();
        // (bin << 16 | position in the node, raw value or NaN where the bin alone orders it).
        // The keys are distinct, so sorting them alone gives the one order there is.
        let order = &mut self.order_keys;
        order.clear();
        order.extend(
            self.rows[start..end]
                .iter()
                .enumerate()
                .map(|(position, &row)| u32::from(column[row as usize]) << 16 | position as u32),
        );
        order.sort_unstable();
        let keys = &mut self.keys;
        keys.clear();
        keys.extend(order.iter().map(|&key| (key, f64::NAN)));
        let bin = |key: u32| (key >> 16) as u8;
        let position = |key: u32| (key & 0xFFFF) as usize;
        let n = keys.len();
        let rows = &self.rows[start..end];
        if !exact_bins {
            let raw = data.raw_column(f);
            let mut run = 0;
            while run < n {
                let run_bin = keys[run].0 >> 16;
                let mut run_end = run + 1;
                while run_end < n && keys[run_end].0 >> 16 == run_bin {
                    run_end += 1;
                }
                if run_end - run > 1 {
                    for entry in &mut keys[run..run_end] {
                        entry.1 = raw[rows[position(entry.0)] as usize];
                    }
                    keys[run..run_end].sort_unstable_by(|a, b| a.1.total_cmp(&b.1));
                }
                run = run_end;
            }
        }
        // Sorted, so the feature is constant here when the first and last entries are equal.
        let (first, last) = (keys[0], keys[n - 1]);
        if bin(first.0) == bin(last.0) && (exact_bins || first.1 == last.1) {
            return None;
        }
        let s = self.settings;
        let min_leaf = s.min_samples_leaf as f64;
        let weights = &self.class_weight[start..end];
        let mut left = Stats::default();
        let mut best: Option<(f64, usize, Stats)> = None;
        for i in 0..n - 1 {
            let (key, value) = keys[i];
            let (next_key, next_value) = keys[i + 1];
            let weight = weights[position(key)];
            left.add(&[weight[0], weight[1], 1.0]);
            // Rows sharing a bin have raw values; other neighbours differ by bin.
            let distinct = key >> 16 != next_key >> 16 || (!exact_bins && value != next_value);
            if !distinct || left.rows < min_leaf || stats.rows - left.rows < min_leaf {
                continue;
            }
            let score = cut_score(s.criterion, left, stats);
            if best.is_none_or(|(b, ..)| score < b) {
                best = Some((score, i, left));
            }
        }
        let cut = best.map(|(score, i, left)| {
            let boundary = if exact_bins {
                Boundary::Bins
            } else {
                let value = |k: usize| match keys[k].1 {
                    v if v.is_nan() => data.value(f, rows[position(keys[k].0)]),
                    v => v,
                };
                Boundary::Raw(split_threshold(value(i), value(i + 1)))
            };
            Cut {
                score,
                low: bin(keys[i].0),
                high: bin(keys[i + 1].0),
                boundary,
                left,
            }
        });
        Some(Candidate {
            feature,
            cut,
            refinable: None,
        })
    }

    /// The node's histogram of `feature` (its index in `own`, and where the node's bins were
    /// written if it was filled from the node's rows), built as parent − sibling when the
    /// parent has it and the sibling is (or can cheaply be made) available.
    fn histogram(
        &mut self,
        start: usize,
        end: usize,
        feature: u32,
        own: &mut HistogramSet,
        parent: Option<&HistogramSet>,
        sibling: Option<&mut Sibling<'_>>,
    ) -> (usize, Option<usize>) {
        if let Some(slot) = find_histogram(own, feature) {
            return (slot, None);
        }
        let from_parent = parent.and_then(|p| find_histogram(p, feature).map(|i| &p[i].1));
        // Zeroed only if filled: a subtraction writes every entry.
        let mut histogram = self.spare_histogram();
        let mut local = None;
        let subtracted = match (from_parent, sibling) {
            (Some(parent_histogram), Some(sibling)) => {
                let sibling_rows = sibling.end - sibling.start;
                let sibling_slot = match find_histogram(sibling.histograms, feature) {
                    Some(slot) => Some(slot),
                    None if sibling_rows < end - start => {
                        let mut built = self.fresh_histogram();
                        self.fill(&mut built, sibling.start, sibling.end, feature, None);
                        sibling.histograms.push((feature, built));
                        Some(sibling.histograms.len() - 1)
                    }
                    None => None,
                };
                if let Some(slot) = sibling_slot {
                    let sibling_histogram = &sibling.histograms[slot].1;
                    for ((out, p), q) in histogram
                        .iter_mut()
                        .zip(parent_histogram.iter())
                        .zip(sibling_histogram.iter())
                    {
                        for k in 0..3 {
                            out[k] = p[k] - q[k];
                        }
                    }
                }
                sibling_slot.is_some()
            }
            _ => false,
        };
        if !subtracted {
            histogram.fill([0.0; 3]);
            let buffer = self.local_used;
            self.local_used += 1;
            if self.local_bins.len() < self.local_used {
                self.local_bins.push(Vec::new());
            }
            self.fill(&mut histogram, start, end, feature, Some(buffer));
            local = Some(buffer);
        }
        own.push((feature, histogram));
        (own.len() - 1, local)
    }

    /// Adds rows `start..end` to `histogram`, writing their bins to local buffer `local`.
    fn fill(
        &mut self,
        histogram: &mut Histogram,
        start: usize,
        end: usize,
        feature: u32,
        local: Option<usize>,
    ) {
        let column = self.data.column(feature as usize);
        let rows = &self.rows[start..end];
        let weights = &self.class_weight[start..end];
        match local {
            Some(buffer) => {
                let out = &mut self.local_bins[buffer];
                out.clear();
                out.resize(rows.len(), 0);
                for ((&row, weight), slot) in rows.iter().zip(weights).zip(out.iter_mut()) {
                    let bin = column[row as usize];
                    *slot = bin;
                    let entry = &mut histogram[bin as usize];
                    entry[0] += weight[0];
                    entry[1] += weight[1];
                    entry[2] += 1.0;
                }
            }
            None => {
                for (&row, weight) in rows.iter().zip(weights) {
                    let entry = &mut histogram[column[row as usize] as usize];
                    entry[0] += weight[0];
                    entry[1] += weight[1];
                    entry[2] += 1.0;
                }
            }
        }
    }

    fn fresh_histogram(&mut self) -> Histogram {
        let mut histogram = self.spare_histogram();
        histogram.fill([0.0; 3]);
        histogram
    }

    /// A recycled histogram with whatever it held (or a new, zeroed one).
    fn spare_histogram(&mut self) -> Histogram {
        self.spare
            .pop()
            .unwrap_or_else(|| Box::new([[0.0; 3]; MAX_BINS]))
    }

    fn recycle(&mut self, set: HistogramSet) {
        self.spare.extend(set.into_iter().map(|(_, h)| h));
    }
}

/// The result of sorting rows on raw values: the best valid cut among them, if any.
struct Sorted {
    cut: Option<Cut>,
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
