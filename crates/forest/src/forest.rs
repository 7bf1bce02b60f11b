//! The random forest: training (input checks, quantisation, one bootstrap sample and one
//! seeded RNG stream per tree, trees in parallel in the current rayon pool), prediction of
//! class probabilities from raw values, importances, and the versioned JSON model format.

use linfa::dataset::{AsSingleTargets, DatasetBase};
use linfa::traits::{Fit, PredictInplace};
use ndarray::{Array1, ArrayBase, ArrayView1, ArrayView2, Data, Ix1, Ix2, OwnedRepr, ViewRepr};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::bins::{BinnedData, Column};
use crate::error::ForestError;
use crate::grow::{GrowSettings, TreeSample, grow};
use crate::params::{ClassWeight, MaxFeatures, RandomForestParams};
use crate::table::QuantisedTable;
use crate::tree::{NodeView, Tree};

/// Version of the JSON model layout; bumped whenever it changes, checked on load.
pub const FORMAT_VERSION: u32 = 1;

/// A trained forest. Probabilities are the mean over trees of the positive class's weighted
/// fraction in the leaf a row reaches (scikit-learn's `predict_proba`).
#[derive(Debug, Clone, PartialEq)]
pub struct RandomForest {
    body: ForestBody,
    /// Out-of-bag scores of the training rows, when asked for (never serialised: they
    /// describe the training run, not the model).
    oob: Option<OutOfBag>,
}

/// Out-of-bag scores of a forest's training rows (see [`RandomForestParams::oob`]): row `i`'s
/// score is the mean P(positive) over the trees whose bootstrap sample did not contain it.
#[derive(Debug, Clone)]
pub struct OutOfBag {
    proba: Vec<f64>,
    trees: Vec<u32>,
    labels: Vec<bool>,
    /// Bit `row` of tree `t`'s words: the row was in that tree's bootstrap sample.
    in_bag: Vec<Vec<u64>>,
}

/// Equal when every score is the same number or both NaN (so a forest equals its clone).
impl PartialEq for OutOfBag {
    fn eq(&self, other: &Self) -> bool {
        self.proba.len() == other.proba.len()
            && self
                .proba
                .iter()
                .zip(&other.proba)
                .all(|(a, b)| a.to_bits() == b.to_bits())
            && self.trees == other.trees
            && self.labels == other.labels
            && self.in_bag == other.in_bag
    }
}

impl OutOfBag {
    /// Per training row, the mean out-of-bag P(positive); NaN for a row every tree drew
    /// (with 20 trees about one row in 2.4 million).
    pub fn proba(&self) -> &[f64] {
        &self.proba
    }

    /// Per training row, how many trees left it out of bag.
    pub fn trees(&self) -> &[u32] {
        &self.trees
    }

    /// Whether `row` was in tree `tree`'s bootstrap sample.
    ///
    /// # Panics
    /// If `tree` or `row` is out of range.
    pub fn in_bag(&self, tree: usize, row: usize) -> bool {
        assert!(row < self.proba.len(), "in_bag: row {row} out of range");
        self.in_bag[tree][row / 64] >> (row % 64) & 1 == 1
    }

    /// Tie-aware ROC AUC ([`roc_auc`](crate::metrics::roc_auc)) of the out-of-bag scores over
    /// the rows that have one.
    pub fn auc(&self) -> Result<f64, ForestError> {
        let (scores, labels): (Vec<f64>, Vec<bool>) = self
            .proba
            .iter()
            .zip(&self.labels)
            .filter(|(p, _)| !p.is_nan())
            .map(|(&p, &l)| (p, l))
            .unzip();
        crate::metrics::roc_auc(&scores, &labels)
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct ForestBody {
    features: usize,
    params: RandomForestParams,
    importances: Vec<f64>,
    trees: Vec<Tree>,
}

impl RandomForestParams {
    /// Trains on `records` (rows × features, finite) with one boolean label per row.
    pub fn fit_records(
        &self,
        records: ArrayView2<f64>,
        targets: ArrayView1<bool>,
    ) -> Result<RandomForest, ForestError> {
        self.validate()?;
        check_training_input(records, targets)?;
        self.in_pool(|| {
            let columns = Column::quantise_all(records);
            self.train(&BinnedData::new(columns.iter().collect()), targets)
        })
    }

    /// Trains on columns `columns` (in that order, repeats allowed) of `table`, with one
    /// boolean label per table row: the forest [`fit_records`](Self::fit_records) grows on
    /// those columns of the table's records, bit for bit, without quantising them again.
    pub fn fit_quantised(
        &self,
        table: &QuantisedTable,
        columns: &[usize],
        targets: ArrayView1<bool>,
    ) -> Result<RandomForest, ForestError> {
        self.validate()?;
        let data = quantised_input(table, columns, targets)?;
        self.in_pool(|| self.train(&data, targets))
    }

    /// Runs `train` in a pool of `threads` threads if set, else in the current pool.
    fn in_pool(
        &self,
        train: impl FnOnce() -> RandomForest + Send,
    ) -> Result<RandomForest, ForestError> {
        match self.threads {
            Some(threads) => Ok(rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .map_err(|e| ForestError::ThreadPool {
                    threads,
                    reason: e.to_string(),
                })?
                .install(train)),
            None => Ok(train()),
        }
    }

    fn train(&self, data: &BinnedData, targets: ArrayView1<bool>) -> RandomForest {
        let rows = data.rows();
        let features = data.features();
        let labels: Vec<u8> = targets.iter().map(|&t| t as u8).collect();
        let class_weight = self.class_weights(&labels);
        let settings = GrowSettings {
            max_features: self.max_features.count(features),
            in_order: self.max_features == MaxFeatures::All,
            criterion: self.criterion,
            max_depth: self.max_depth.unwrap_or(usize::MAX),
            min_samples_split: self.min_samples_split,
            min_samples_leaf: self.min_samples_leaf,
            min_impurity_decrease: self.min_impurity_decrease,
        };
        let grown: Vec<(Tree, Vec<f64>, Vec<u64>)> = (0..self.trees)
            .into_par_iter()
            .map(|tree| {
                let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
                rng.set_stream(tree as u64);
                let sample = self.sample(&mut rng, rows, &labels, class_weight);
                let in_bag = if self.oob {
                    in_bag_bits(&sample.rows, rows)
                } else {
                    Vec::new()
                };
                let (tree, importances) = grow(data, &labels, sample, &settings, &mut rng);
                (tree, importances, in_bag)
            })
            .collect();
        let importances = mean_importances(grown.iter().map(|(_, i, _)| i.as_slice()), features);
        let mut trees = Vec::with_capacity(grown.len());
        let mut in_bag = Vec::with_capacity(grown.len());
        for (tree, _, bits) in grown {
            trees.push(tree);
            in_bag.push(bits);
        }
        let oob = self.oob.then(|| out_of_bag(&trees, in_bag, data, targets));
        RandomForest {
            body: ForestBody {
                features,
                params: self.clone(),
                importances,
                trees,
            },
            oob,
        }
    }

    /// Per-class row weights [negative, positive].
    fn class_weights(&self, labels: &[u8]) -> [f64; 2] {
        match self.class_weight {
            ClassWeight::Uniform => [1.0, 1.0],
            ClassWeight::Balanced => {
                let positives = labels.iter().filter(|&&l| l == 1).count() as f64;
                let total = labels.len() as f64;
                let negatives = total - positives;
                [total / (2.0 * negatives), total / (2.0 * positives)]
            }
        }
    }

    /// A tree's rows: a bootstrap sample (n draws with replacement, counts as weights) or
    /// every row once.
    fn sample(
        &self,
        rng: &mut ChaCha8Rng,
        rows: usize,
        labels: &[u8],
        class_weight: [f64; 2],
    ) -> TreeSample {
        let mut weight = vec![0.0; rows];
        if self.bootstrap {
            for _ in 0..rows {
                weight[rng.gen_range(0..rows)] += 1.0;
            }
        } else {
            weight.fill(1.0);
        }
        let mut in_bag = Vec::with_capacity(rows);
        for (row, w) in weight.iter_mut().enumerate() {
            if *w > 0.0 {
                *w *= class_weight[labels[row] as usize];
                in_bag.push(row as u32);
            }
        }
        TreeSample {
            rows: in_bag,
            weight,
        }
    }
}

/// A bootstrap sample's distinct rows as a bit set over all rows.
fn in_bag_bits(sample_rows: &[u32], rows: usize) -> Vec<u64> {
    let mut bits = vec![0u64; rows.div_ceil(64)];
    for &row in sample_rows {
        bits[row as usize / 64] |= 1 << (row % 64);
    }
    bits
}

/// Every training row scored by the trees that left it out of bag (rows in parallel).
fn out_of_bag(
    trees: &[Tree],
    in_bag: Vec<Vec<u64>>,
    data: &BinnedData,
    targets: ArrayView1<bool>,
) -> OutOfBag {
    let rows = data.rows();
    let scored: Vec<(f64, u32)> = (0..rows)
        .into_par_iter()
        .map_init(
            || vec![0.0; data.features()],
            |buffer, row| {
                for (feature, b) in buffer.iter_mut().enumerate() {
                    *b = data.value(feature, row as u32);
                }
                let (mut sum, mut count) = (0.0, 0u32);
                for (tree, bits) in trees.iter().zip(&in_bag) {
                    if bits[row / 64] >> (row % 64) & 1 == 0 {
                        sum += tree.proba(buffer);
                        count += 1;
                    }
                }
                let mean = if count > 0 {
                    sum / count as f64
                } else {
                    f64::NAN
                };
                (mean, count)
            },
        )
        .collect();
    let (proba, trees) = scored.into_iter().unzip();
    OutOfBag {
        proba,
        trees,
        labels: targets.to_vec(),
        in_bag,
    }
}

/// scikit-learn's importances: each tree's impurity decreases normalised to sum 1, the mean
/// over trees that split at all, normalised again.
fn mean_importances<'a>(per_tree: impl Iterator<Item = &'a [f64]>, features: usize) -> Vec<f64> {
    let mut mean = vec![0.0; features];
    for tree in per_tree {
        let total: f64 = tree.iter().sum();
        if total > 0.0 {
            for (m, v) in mean.iter_mut().zip(tree) {
                *m += v / total;
            }
        }
    }
    let total: f64 = mean.iter().sum();
    if total > 0.0 {
        mean.iter_mut().for_each(|m| *m /= total);
    }
    mean
}

/// Refuses empty, ragged, non-finite or single-class training data.
fn check_training_input(
    records: ArrayView2<f64>,
    targets: ArrayView1<bool>,
) -> Result<(), ForestError> {
    if records.nrows() != targets.len() {
        return Err(ForestError::LengthMismatch {
            what: "record rows against targets",
            left: records.nrows(),
            right: targets.len(),
        });
    }
    if records.nrows() == 0 {
        return Err(ForestError::NoRows);
    }
    if records.ncols() == 0 {
        return Err(ForestError::NoFeatures);
    }
    check_finite(records)?;
    check_two_classes(targets)
}

/// The columns `columns` of `table` as a tree's training data, refusing what
/// [`check_training_input`] refuses of the same records.
fn quantised_input<'t>(
    table: &'t QuantisedTable,
    columns: &[usize],
    targets: ArrayView1<bool>,
) -> Result<BinnedData<'t>, ForestError> {
    if table.rows() != targets.len() {
        return Err(ForestError::LengthMismatch {
            what: "table rows against targets",
            left: table.rows(),
            right: targets.len(),
        });
    }
    if table.rows() == 0 {
        return Err(ForestError::NoRows);
    }
    if columns.is_empty() {
        return Err(ForestError::NoFeatures);
    }
    let mut picked = Vec::with_capacity(columns.len());
    // The first non-finite cell in row-major order, as check_finite reports it.
    let mut non_finite: Option<(usize, usize, f64)> = None;
    for (position, &index) in columns.iter().enumerate() {
        match table.column(index) {
            None => {
                return Err(ForestError::ColumnOutOfRange {
                    column: index,
                    columns: table.features(),
                });
            }
            Some(Ok(column)) => picked.push(column),
            Some(Err((row, value))) => {
                if non_finite.is_none_or(|(first, _, _)| row < first) {
                    non_finite = Some((row, position, value));
                }
            }
        }
    }
    if let Some((row, column, value)) = non_finite {
        return Err(ForestError::NonFinite { row, column, value });
    }
    check_two_classes(targets)?;
    Ok(BinnedData::new(picked))
}

fn check_two_classes(targets: ArrayView1<bool>) -> Result<(), ForestError> {
    let positives = targets.iter().filter(|&&t| t).count();
    if positives == 0 || positives == targets.len() {
        return Err(ForestError::SingleClass {
            label: positives > 0,
        });
    }
    Ok(())
}

fn check_finite(records: ArrayView2<f64>) -> Result<(), ForestError> {
    for ((row, column), &value) in records.indexed_iter() {
        if !value.is_finite() {
            return Err(ForestError::NonFinite { row, column, value });
        }
    }
    Ok(())
}

impl RandomForest {
    /// Number of features the forest was trained on.
    pub fn features(&self) -> usize {
        self.body.features
    }

    pub fn tree_count(&self) -> usize {
        self.body.trees.len()
    }

    /// Each tree's nodes, for exporters (the JSON model's layout stays private).
    pub fn tree_nodes(&self) -> impl ExactSizeIterator<Item = Vec<NodeView>> + '_ {
        self.body.trees.iter().map(|tree| tree.views().collect())
    }

    /// Total nodes over all trees.
    pub fn node_count(&self) -> usize {
        self.body.trees.iter().map(Tree::node_count).sum()
    }

    /// The parameters it was trained with.
    pub fn params(&self) -> &RandomForestParams {
        &self.body.params
    }

    /// The training rows' out-of-bag scores, if the forest was trained with
    /// [`RandomForestParams::oob`] (a model loaded from JSON has none).
    pub fn out_of_bag(&self) -> Option<&OutOfBag> {
        self.oob.as_ref()
    }

    /// Mean impurity decrease per feature (column order), summing to 1 (all 0 if no tree
    /// split).
    pub fn feature_importances(&self) -> &[f64] {
        &self.body.importances
    }

    /// P(positive) for one row; allocation-free.
    ///
    /// # Panics
    /// If `row.len()` is not [`features`](Self::features) (use
    /// [`try_predict_proba_row`](Self::try_predict_proba_row) on unchecked input).
    #[inline]
    pub fn predict_proba_row(&self, row: &[f64]) -> f64 {
        assert_eq!(
            row.len(),
            self.body.features,
            "predict_proba_row: the model has {} features",
            self.body.features
        );
        let sum: f64 = self.body.trees.iter().map(|tree| tree.proba(row)).sum();
        sum / self.body.trees.len() as f64
    }

    /// [`predict_proba_row`](Self::predict_proba_row) with the feature count checked.
    pub fn try_predict_proba_row(&self, row: &[f64]) -> Result<f64, ForestError> {
        self.check_features(row.len())?;
        Ok(self.predict_proba_row(row))
    }

    /// P(positive) per row (rows in parallel in the current rayon pool).
    ///
    /// # Panics
    /// If the column count is not [`features`](Self::features) (use
    /// [`try_predict_proba`](Self::try_predict_proba) on unchecked input).
    pub fn predict_proba(&self, records: ArrayView2<f64>) -> Array1<f64> {
        match self.try_predict_proba(records) {
            Ok(p) => p,
            Err(e) => panic!("predict_proba: {e}"),
        }
    }

    /// [`predict_proba`](Self::predict_proba) with the column count checked. Non-finite values
    /// are allowed here (NaN goes right at every split, like a value above every threshold).
    pub fn try_predict_proba(&self, records: ArrayView2<f64>) -> Result<Array1<f64>, ForestError> {
        self.check_features(records.ncols())?;
        const CHUNK: usize = 512;
        let rows = records.nrows();
        let mut out = vec![0.0; rows];
        out.par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(chunk, out)| {
                let mut buffer = vec![0.0; records.ncols()];
                for (i, p) in out.iter_mut().enumerate() {
                    let row = records.row(chunk * CHUNK + i);
                    *p = match row.as_slice() {
                        Some(slice) => self.predict_proba_row(slice),
                        None => {
                            buffer.iter_mut().zip(row.iter()).for_each(|(b, &x)| *b = x);
                            self.predict_proba_row(&buffer)
                        }
                    };
                }
            });
        Ok(Array1::from(out))
    }

    /// Labels: positive when P(positive) > 0.5 (a tie goes to the negative class, as
    /// scikit-learn's argmax over [negative, positive]).
    pub fn try_predict(&self, records: ArrayView2<f64>) -> Result<Array1<bool>, ForestError> {
        Ok(self.try_predict_proba(records)?.mapv(|p| p > 0.5))
    }

    pub fn check_features(&self, found: usize) -> Result<(), ForestError> {
        if found == self.body.features {
            Ok(())
        } else {
            Err(ForestError::FeatureCount {
                expected: self.body.features,
                found,
            })
        }
    }

    /// The model as JSON (with [`FORMAT_VERSION`]).
    pub fn to_json(&self) -> Result<String, ForestError> {
        Ok(serde_json::to_string(self)?)
    }

    /// Reads a model written by [`to_json`](Self::to_json), refusing other format versions and
    /// structurally broken models.
    pub fn from_json(text: &str) -> Result<RandomForest, ForestError> {
        let versioned: Versioned = serde_json::from_str(text)?;
        RandomForest::try_from(versioned)
    }
}

/// The serialised form: the version first, the body checked only once the version matches.
#[derive(Serialize, Deserialize)]
struct Versioned {
    format_version: u32,
    #[serde(flatten)]
    body: serde_json::Value,
}

impl TryFrom<Versioned> for RandomForest {
    type Error = ForestError;

    fn try_from(versioned: Versioned) -> Result<Self, ForestError> {
        if versioned.format_version != FORMAT_VERSION {
            return Err(ForestError::FormatVersion {
                found: versioned.format_version,
                expected: FORMAT_VERSION,
            });
        }
        let body: ForestBody = serde_json::from_value(versioned.body)?;
        let corrupt = |reason: String| ForestError::CorruptModel { reason };
        if body.trees.is_empty() {
            return Err(corrupt("it has no trees".into()));
        }
        if body.importances.len() != body.features {
            return Err(corrupt(format!(
                "{} importances for {} features",
                body.importances.len(),
                body.features
            )));
        }
        for (index, tree) in body.trees.iter().enumerate() {
            tree.check(body.features)
                .map_err(|reason| corrupt(format!("tree {index}: {reason}")))?;
        }
        Ok(RandomForest { body, oob: None })
    }
}

impl Serialize for RandomForest {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        #[derive(Serialize)]
        struct Borrowed<'a> {
            format_version: u32,
            #[serde(flatten)]
            body: &'a ForestBody,
        }
        Borrowed {
            format_version: FORMAT_VERSION,
            body: &self.body,
        }
        .serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for RandomForest {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let versioned = Versioned::deserialize(deserializer)?;
        RandomForest::try_from(versioned).map_err(serde::de::Error::custom)
    }
}

impl<D: Data<Elem = f64>> PredictInplace<ArrayBase<D, Ix2>, Array1<bool>> for RandomForest {
    /// # Panics
    /// On a wrong column count or `y` length (linfa's `Predict` has no error channel; use
    /// [`RandomForest::try_predict`] on unchecked input).
    fn predict_inplace(&self, x: &ArrayBase<D, Ix2>, y: &mut Array1<bool>) {
        assert_eq!(x.nrows(), y.len(), "one output per record row");
        let labels = match self.try_predict(x.view()) {
            Ok(labels) => labels,
            Err(e) => panic!("predict: {e}"),
        };
        y.assign(&labels);
    }

    fn default_target(&self, x: &ArrayBase<D, Ix2>) -> Array1<bool> {
        Array1::from_elem(x.nrows(), false)
    }
}

/// linfa `Fit` for boolean targets (true = positive).
macro_rules! fit_bool {
    ($($storage:ty),*) => {$(
        impl<'t, D: Data<Elem = f64>> Fit<ArrayBase<D, Ix2>, ArrayBase<$storage, Ix1>, ForestError>
            for RandomForestParams
        {
            type Object = RandomForest;

            fn fit(
                &self,
                dataset: &DatasetBase<ArrayBase<D, Ix2>, ArrayBase<$storage, Ix1>>,
            ) -> Result<RandomForest, ForestError> {
                self.fit_records(dataset.records().view(), dataset.as_single_targets())
            }
        }
    )*};
}

/// linfa `Fit` for 0/1 `usize` targets (1 = positive); other values are refused.
macro_rules! fit_usize {
    ($($storage:ty),*) => {$(
        impl<'t, D: Data<Elem = f64>> Fit<ArrayBase<D, Ix2>, ArrayBase<$storage, Ix1>, ForestError>
            for RandomForestParams
        {
            type Object = RandomForest;

            fn fit(
                &self,
                dataset: &DatasetBase<ArrayBase<D, Ix2>, ArrayBase<$storage, Ix1>>,
            ) -> Result<RandomForest, ForestError> {
                let targets = binary_targets(dataset.as_single_targets())?;
                self.fit_records(dataset.records().view(), targets.view())
            }
        }
    )*};
}

fit_bool!(OwnedRepr<bool>, ViewRepr<&'t bool>);
fit_usize!(OwnedRepr<usize>, ViewRepr<&'t usize>);

fn binary_targets(targets: ArrayView1<usize>) -> Result<Array1<bool>, ForestError> {
    targets
        .iter()
        .enumerate()
        .map(|(row, &value)| match value {
            0 => Ok(false),
            1 => Ok(true),
            _ => Err(ForestError::NonBinaryTarget { row, value }),
        })
        .collect()
}
