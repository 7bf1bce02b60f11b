//! The forest's hyperparameters: a builder whose defaults are scikit-learn's
//! `RandomForestClassifier(n_estimators=20)` (the paper's forest), checked before training.

use serde::{Deserialize, Serialize};

use crate::error::ForestError;

/// How many features a split considers, drawn afresh at every split.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MaxFeatures {
    /// ⌊√features⌋ (scikit-learn's classifier default).
    Sqrt,
    /// ⌊log₂ features⌋.
    Log2,
    /// ⌊fraction × features⌋, fraction in (0, 1].
    Fraction(f64),
    /// Every feature, in column order (so ties break towards the first column, as in
    /// linfa-trees).
    All,
}

impl MaxFeatures {
    /// How many of `features` a split considers: at least 1, at most `features`.
    pub fn count(self, features: usize) -> usize {
        let n = features as f64;
        let count = match self {
            MaxFeatures::Sqrt => n.sqrt().floor() as usize,
            MaxFeatures::Log2 => n.log2().floor() as usize,
            MaxFeatures::Fraction(fraction) => (fraction * n).floor() as usize,
            MaxFeatures::All => features,
        };
        count.clamp(1, features.max(1))
    }
}

/// The impurity a split minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Criterion {
    Gini,
    /// Shannon entropy in bits.
    Entropy,
}

/// How the two classes are weighted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ClassWeight {
    /// Every row weighs 1 (times its bootstrap count).
    Uniform,
    /// Class c weighs rows / (2 × rows of c), computed on the whole training set (as
    /// scikit-learn's `class_weight="balanced"`).
    Balanced,
}

/// Random-forest settings; build with [`RandomForestParams::new`] and the chained setters, train
/// with `linfa::traits::Fit::fit` or [`RandomForestParams::fit_records`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RandomForestParams {
    pub(crate) trees: usize,
    pub(crate) max_features: MaxFeatures,
    pub(crate) criterion: Criterion,
    pub(crate) max_depth: Option<usize>,
    pub(crate) min_samples_split: usize,
    pub(crate) min_samples_leaf: usize,
    pub(crate) min_impurity_decrease: f64,
    pub(crate) class_weight: ClassWeight,
    pub(crate) bootstrap: bool,
    /// Keep out-of-bag scores. Written to JSON only when set, so the JSON of every other
    /// parameter set (and any cache key made from it) is unchanged.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub(crate) oob: bool,
    pub(crate) seed: u64,
    #[serde(skip)]
    pub(crate) threads: Option<usize>,
}

impl Default for RandomForestParams {
    fn default() -> Self {
        Self {
            trees: 20,
            max_features: MaxFeatures::Sqrt,
            criterion: Criterion::Gini,
            max_depth: None,
            min_samples_split: 2,
            min_samples_leaf: 1,
            min_impurity_decrease: 0.0,
            class_weight: ClassWeight::Uniform,
            bootstrap: true,
            oob: false,
            seed: 0,
            threads: None,
        }
    }
}

impl RandomForestParams {
    /// The paper's forest: 20 trees, √features per split, gini, bootstrap, fully grown.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of trees (≥ 1).
    pub fn trees(mut self, trees: usize) -> Self {
        self.trees = trees;
        self
    }

    pub fn max_features(mut self, max_features: MaxFeatures) -> Self {
        self.max_features = max_features;
        self
    }

    pub fn criterion(mut self, criterion: Criterion) -> Self {
        self.criterion = criterion;
        self
    }

    /// Deepest a leaf may lie (root = depth 0); `None` grows until leaves are pure.
    pub fn max_depth(mut self, max_depth: Option<usize>) -> Self {
        self.max_depth = max_depth;
        self
    }

    /// Fewest (distinct in-bag) rows a node needs to be split (≥ 2).
    pub fn min_samples_split(mut self, rows: usize) -> Self {
        self.min_samples_split = rows;
        self
    }

    /// Fewest (distinct in-bag) rows each child of a split must keep (≥ 1).
    pub fn min_samples_leaf(mut self, rows: usize) -> Self {
        self.min_samples_leaf = rows;
        self
    }

    /// A split is made only if it lowers the weighted impurity, as a fraction of the root's
    /// weight, by at least this much (scikit-learn's `min_impurity_decrease`; default 0).
    pub fn min_impurity_decrease(mut self, decrease: f64) -> Self {
        self.min_impurity_decrease = decrease;
        self
    }

    pub fn class_weight(mut self, class_weight: ClassWeight) -> Self {
        self.class_weight = class_weight;
        self
    }

    /// Whether each tree trains on a bootstrap sample (default) or on every row once.
    pub fn bootstrap(mut self, bootstrap: bool) -> Self {
        self.bootstrap = bootstrap;
        self
    }

    /// Whether to score every training row on the trees whose bootstrap sample left it out
    /// (scikit-learn's `oob_score`), read back with [`RandomForest::out_of_bag`]. Off by
    /// default: it keeps one in-bag bit per row and tree plus two numbers per row, and costs
    /// one pass of every out-of-bag row through its trees after training. Needs bootstrap.
    ///
    /// [`RandomForest::out_of_bag`]: crate::RandomForest::out_of_bag
    pub fn oob(mut self, oob: bool) -> Self {
        self.oob = oob;
        self
    }

    /// The seed; tree `t` draws from ChaCha8(seed) on stream `t`, so the forest does not
    /// depend on the thread count.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// Train in a pool of this many threads instead of the caller's current rayon pool.
    pub fn threads(mut self, threads: Option<usize>) -> Self {
        self.threads = threads;
        self
    }

    pub fn tree_count(&self) -> usize {
        self.trees
    }

    pub fn seed_value(&self) -> u64 {
        self.seed
    }

    pub fn max_features_rule(&self) -> MaxFeatures {
        self.max_features
    }

    pub fn criterion_rule(&self) -> Criterion {
        self.criterion
    }

    pub fn class_weight_rule(&self) -> ClassWeight {
        self.class_weight
    }

    /// Checks every setting, naming the first one out of range.
    pub fn validate(&self) -> Result<(), ForestError> {
        let invalid = |name, reason: String| Err(ForestError::InvalidParameter { name, reason });
        if self.trees == 0 {
            return invalid("trees", "a forest needs at least 1 tree".into());
        }
        if self.min_samples_split < 2 {
            return invalid(
                "min_samples_split",
                format!(
                    "{} < 2; a split needs at least 2 rows",
                    self.min_samples_split
                ),
            );
        }
        if self.min_samples_leaf < 1 {
            return invalid("min_samples_leaf", "must be at least 1".into());
        }
        if self.max_depth == Some(0) {
            return invalid("max_depth", "must be at least 1 (or None)".into());
        }
        if let MaxFeatures::Fraction(fraction) = self.max_features
            && !(fraction > 0.0 && fraction <= 1.0)
        {
            return invalid(
                "max_features",
                format!("fraction {fraction} is not in (0, 1]"),
            );
        }
        if !(self.min_impurity_decrease.is_finite() && self.min_impurity_decrease >= 0.0) {
            return invalid(
                "min_impurity_decrease",
                format!("{} is not a finite number ≥ 0", self.min_impurity_decrease),
            );
        }
        if self.oob && !self.bootstrap {
            return invalid(
                "oob",
                "out-of-bag scores need bootstrap samples; set bootstrap(true) or oob(false)"
                    .into(),
            );
        }
        if self.threads == Some(0) {
            return invalid(
                "threads",
                "must be at least 1 (or None for the current pool)".into(),
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn max_features_counts_follow_scikit_learn() {
        assert_eq!(MaxFeatures::Sqrt.count(76), 8);
        assert_eq!(MaxFeatures::Sqrt.count(12), 3);
        assert_eq!(MaxFeatures::Log2.count(76), 6);
        assert_eq!(MaxFeatures::Fraction(0.5).count(75), 37);
        assert_eq!(MaxFeatures::Fraction(0.01).count(12), 1);
        assert_eq!(MaxFeatures::All.count(12), 12);
    }

    #[test]
    fn out_of_range_settings_are_named() {
        let err = RandomForestParams::new()
            .min_samples_split(1)
            .validate()
            .unwrap_err();
        assert!(err.to_string().contains("min_samples_split"), "{err}");
        let err = RandomForestParams::new()
            .max_features(MaxFeatures::Fraction(1.5))
            .validate()
            .unwrap_err();
        assert!(err.to_string().contains("max_features"), "{err}");
        assert!(RandomForestParams::new().validate().is_ok());
    }
}
