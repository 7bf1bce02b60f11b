//! One decision tree: grown on quantised data by histogram split search, stored as a compact
//! pre-order node array that predicts from raw f64 values.
//!
//! Growth keeps, for every pending node, the per-feature class histograms it has built. A
//! child needing feature `f` that its parent also examined gets it as parent − sibling, after
//! building the sibling's histogram only if the sibling is the smaller of the two, so no node
//! ever scans more rows than the smaller child. Nodes below [`SMALL_NODE`] rows skip
//! histograms (zeroing and scanning 256 bins would cost more than sorting a few rows).

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::bins::{BinnedData, MAX_BINS};
use crate::params::Criterion;

/// Marks a leaf in [`Node`]'s feature slot.
const LEAF: u32 = u32::MAX;

/// Nodes with fewer rows search splits by sorting their rows' bins instead of histograms.
const SMALL_NODE: usize = 48;

/// A node: (feature or [`LEAF`], index of the right child, threshold or leaf P(positive)).
/// The left child of node `i` is `i + 1` (pre-order), rows with `x[feature] <= threshold` go
/// left. A tuple so the JSON model stays compact (`[f, right, value]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct Node(u32, u32, f64);

/// One node of a trained tree as exporters see it. Nodes are in pre-order: a split at index
/// `i` sends rows with `x[feature] <= threshold` to node `i + 1` and the rest (NaN included) to
/// node `right`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NodeView {
    Split {
        feature: usize,
        threshold: f64,
        right: usize,
    },
    /// P(positive) of the rows that reach the leaf.
    Leaf { probability: f64 },
}

/// A trained tree.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub(crate) struct Tree {
    nodes: Vec<Node>,
}

impl Tree {
    /// The fraction of positive (weighted) training rows in the leaf `row` falls into.
    #[inline]
    pub(crate) fn proba(&self, row: &[f64]) -> f64 {
        let mut index = 0usize;
        loop {
            let Node(feature, right, value) = self.nodes[index];
            if feature == LEAF {
                return value;
            }
            index = if row[feature as usize] <= value {
                index + 1
            } else {
                right as usize
            };
        }
    }

    pub(crate) fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// The nodes in stored (pre-order) order, for exporters.
    pub(crate) fn views(&self) -> impl ExactSizeIterator<Item = NodeView> + '_ {
        self.nodes.iter().map(|&Node(feature, right, value)| {
            if feature == LEAF {
                NodeView::Leaf { probability: value }
            } else {
                NodeView::Split {
                    feature: feature as usize,
                    threshold: value,
                    right: right as usize,
                }
            }
        })
    }

    /// Checks a loaded tree can be walked without going out of bounds or looping: children
    /// come after their parent, features exist, leaf values are probabilities.
    pub(crate) fn check(&self, features: usize) -> Result<(), String> {
        let len = self.nodes.len();
        if len == 0 {
            return Err("a tree has no nodes".into());
        }
        for (index, &Node(feature, right, value)) in self.nodes.iter().enumerate() {
            if feature == LEAF {
                if !(0.0..=1.0).contains(&value) {
                    return Err(format!("leaf {index} has probability {value}"));
                }
                continue;
            }
            let right = right as usize;
            if feature as usize >= features || right <= index + 1 || right >= len {
                return Err(format!(
                    "node {index} (feature {feature}, right child {right}) points outside the tree"
                ));
            }
            if !value.is_finite() {
                return Err(format!("node {index} has threshold {value}"));
            }
        }
        Ok(())
    }
}

/// The growth limits of one tree (resolved from the forest parameters).
pub(crate) struct GrowSettings {
    /// Features examined per split (at least this many non-constant ones, if they exist).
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

/// Weighted class totals and the row count of a node or one side of a split.
#[derive(Debug, Clone, Copy, Default)]
struct Stats {
    negative: f64,
    positive: f64,
    rows: f64,
}

impl Stats {
    fn add(&mut self, bin: &[f64; 3]) {
        self.negative += bin[0];
        self.positive += bin[1];
        self.rows += bin[2];
    }

    fn minus(self, other: Stats) -> Stats {
        Stats {
            negative: self.negative - other.negative,
            positive: self.positive - other.positive,
            rows: self.rows - other.rows,
        }
    }

    fn weight(&self) -> f64 {
        self.negative + self.positive
    }

    fn is_pure(&self) -> bool {
        self.negative <= 0.0 || self.positive <= 0.0
    }
}

/// Weight × impurity of a node (the quantity a split lowers).
fn weighted_impurity(criterion: Criterion, stats: Stats) -> f64 {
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

type Histogram = Box<[[f64; 3]; MAX_BINS]>;

/// The histograms a node has built, by feature.
type HistogramSet = Vec<(u32, Histogram)>;

fn find_histogram(set: &[(u32, Histogram)], feature: u32) -> Option<usize> {
    set.iter().position(|(f, _)| *f == feature)
}

/// The best split of a node.
#[derive(Debug, Clone, Copy)]
struct Split {
    feature: u32,
    bin: u8,
    left: Stats,
    /// Weighted impurity decrease (parent − children), for importances.
    decrease: f64,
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
    data: &'a BinnedData,
    settings: &'a GrowSettings,
    rng: &'a mut ChaCha8Rng,
    rows: Vec<u32>,
    /// Per position in `rows` (moved with it): the row's weight in its class's slot.
    class_weight: Vec<[f64; 2]>,
    order: Vec<u32>,
    spare: Vec<Histogram>,
    small: Vec<(u8, [f64; 2])>,
    nodes: Vec<Node>,
    importances: Vec<f64>,
    root_weight: f64,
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
        order: (0..features as u32).collect(),
        spare: Vec::new(),
        small: Vec::new(),
        nodes: Vec::new(),
        importances: vec![0.0; features],
        root_weight: root.weight(),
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
            self.nodes.push(Node(
                split.feature,
                0,
                self.data.threshold(feature, split.bin),
            ));
            self.importances[feature] += split.decrease;
            let middle = self.partition(node.start, node.end, feature, split.bin);
            let mut left = Pending {
                start: node.start,
                end: middle,
                depth: node.depth + 1,
                stats: split.left,
                histograms: Vec::new(),
                split: None,
                right_of: None,
            };
            let mut right = Pending {
                start: middle,
                end: node.end,
                depth: node.depth + 1,
                stats: node.stats.minus(split.left),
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

    /// Moves the rows with bin ≤ `bin` to the front of `rows[start..end]`; returns where the
    /// right side begins.
    fn partition(&mut self, start: usize, end: usize, feature: usize, bin: u8) -> usize {
        let column = self.data.column(feature);
        let rows = &mut self.rows[start..end];
        let weights = &mut self.class_weight[start..end];
        let mut middle = 0;
        for i in 0..rows.len() {
            if column[rows[i] as usize] <= bin {
                rows.swap(i, middle);
                weights.swap(i, middle);
                middle += 1;
            }
        }
        start + middle
    }

    /// The best split of a node, or None if it must be a leaf (limits, purity, no valid
    /// split, too small a decrease). Examines features in a fresh random order until
    /// `max_features` non-constant ones were seen (scikit-learn's rule).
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
        let mut best: Option<(f64, u32, u8, Stats)> = None;
        let mut non_constant = 0;
        let mut drawn = 0;
        while drawn < features && non_constant < s.max_features {
            let feature = if s.in_order {
                drawn as u32
            } else {
                let pick = self.rng.gen_range(drawn..features);
                self.order.swap(drawn, pick);
                self.order[drawn]
            };
            drawn += 1;
            let candidate = if rows < SMALL_NODE {
                self.scan_sorted(start, end, feature, stats)
            } else {
                let slot = self.histogram(start, end, feature, own, parent, sibling.as_mut());
                scan_histogram(&own[slot].1, stats, s)
            };
            let Some(candidate) = candidate else {
                continue;
            };
            non_constant += 1;
            if let Some((score, bin, left)) = candidate.best
                && best.is_none_or(|(best_score, ..)| score < best_score)
            {
                best = Some((score, feature, bin, left));
            }
        }
        let (score, feature, bin, left) = best?;
        let decrease = weighted_impurity(s.criterion, stats) - score;
        if decrease / self.root_weight + f64::EPSILON < s.min_impurity_decrease {
            return None;
        }
        Some(Split {
            feature,
            bin,
            left,
            decrease: decrease.max(0.0),
        })
    }

    /// The node's histogram of `feature` (its index in `own`), built as parent − sibling
    /// when the parent has it and the sibling is (or can cheaply be made) available.
    fn histogram(
        &mut self,
        start: usize,
        end: usize,
        feature: u32,
        own: &mut HistogramSet,
        parent: Option<&HistogramSet>,
        sibling: Option<&mut Sibling<'_>>,
    ) -> usize {
        if let Some(slot) = find_histogram(own, feature) {
            return slot;
        }
        let from_parent = parent.and_then(|p| find_histogram(p, feature).map(|i| &p[i].1));
        let mut histogram = self.fresh_histogram();
        match (from_parent, sibling) {
            (Some(parent_histogram), Some(sibling)) => {
                let sibling_rows = sibling.end - sibling.start;
                let sibling_slot = match find_histogram(sibling.histograms, feature) {
                    Some(slot) => Some(slot),
                    None if sibling_rows < end - start => {
                        let mut built = self.fresh_histogram();
                        self.fill(&mut built, sibling.start, sibling.end, feature);
                        sibling.histograms.push((feature, built));
                        Some(sibling.histograms.len() - 1)
                    }
                    None => None,
                };
                match sibling_slot {
                    Some(slot) => {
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
                    None => self.fill(&mut histogram, start, end, feature),
                }
            }
            _ => self.fill(&mut histogram, start, end, feature),
        }
        own.push((feature, histogram));
        own.len() - 1
    }

    fn fill(&self, histogram: &mut Histogram, start: usize, end: usize, feature: u32) {
        let column = self.data.column(feature as usize);
        for (&row, weight) in self.rows[start..end]
            .iter()
            .zip(&self.class_weight[start..end])
        {
            let bin = &mut histogram[column[row as usize] as usize];
            bin[0] += weight[0];
            bin[1] += weight[1];
            bin[2] += 1.0;
        }
    }

    fn fresh_histogram(&mut self) -> Histogram {
        match self.spare.pop() {
            Some(mut histogram) => {
                histogram.fill([0.0; 3]);
                histogram
            }
            None => Box::new([[0.0; 3]; MAX_BINS]),
        }
    }

    fn recycle(&mut self, set: HistogramSet) {
        self.spare.extend(set.into_iter().map(|(_, h)| h));
    }

    /// Split search for a small node: its rows sorted by bin.
    fn scan_sorted(
        &mut self,
        start: usize,
        end: usize,
        feature: u32,
        stats: Stats,
    ) -> Option<Candidate> {
        let column = self.data.column(feature as usize);
        self.small.clear();
        for (&row, &weight) in self.rows[start..end]
            .iter()
            .zip(&self.class_weight[start..end])
        {
            self.small.push((column[row as usize], weight));
        }
        self.small.sort_unstable_by_key(|entry| entry.0);
        if self.small.first()?.0 == self.small.last()?.0 {
            return None;
        }
        let s = self.settings;
        let min_leaf = s.min_samples_leaf as f64;
        let mut left = Stats::default();
        let mut best: Option<(f64, u8, Stats)> = None;
        for i in 0..self.small.len() - 1 {
            let (bin, weight) = self.small[i];
            left.add(&[weight[0], weight[1], 1.0]);
            if self.small[i + 1].0 == bin {
                continue;
            }
            let right = stats.minus(left);
            if left.rows < min_leaf || right.rows < min_leaf {
                continue;
            }
            let score =
                weighted_impurity(s.criterion, left) + weighted_impurity(s.criterion, right);
            if best.is_none_or(|(best_score, ..)| score < best_score) {
                best = Some((score, bin, left));
            }
        }
        Some(Candidate { best })
    }
}

/// A non-constant feature's best valid split (None if every cut leaves a side too small).
struct Candidate {
    best: Option<(f64, u8, Stats)>,
}

/// Split search on a histogram; None if the feature is constant in the node.
fn scan_histogram(histogram: &Histogram, stats: Stats, s: &GrowSettings) -> Option<Candidate> {
    let min_leaf = s.min_samples_leaf as f64;
    let mut left = Stats::default();
    let mut best: Option<(f64, u8, Stats)> = None;
    let mut occupied = 0;
    for (bin, entry) in histogram.iter().enumerate() {
        if entry[2] <= 0.0 {
            continue;
        }
        occupied += 1;
        left.add(entry);
        let right = stats.minus(left);
        if right.rows < 0.5 {
            break;
        }
        if left.rows < min_leaf || right.rows < min_leaf {
            continue;
        }
        let score = weighted_impurity(s.criterion, left) + weighted_impurity(s.criterion, right);
        if best.is_none_or(|(best_score, ..)| score < best_score) {
            best = Some((score, bin as u8, left));
        }
    }
    (occupied > 1).then_some(Candidate { best })
}
