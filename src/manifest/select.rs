//! `[select]`: the feature-group selection experiments (backward elimination and forward
//! selection over metric groups). The search scores candidates on data of its own — out-of-bag
//! rows or an inner validation split of its training rows — and the kept sets are then
//! re-trained on fresh splits for the reported mean ± sd.

use schemars::JsonSchema;
use serde::{Deserialize, Deserializer, Serialize};

use super::checks::{self, Integers, Interval};
use crate::vocabulary::named_enum;
use crate::vocabulary::registry::{MetricGroup, RANGEFINDER_GROUPS};

named_enum! {
    /// A selection run: which groups the selection starts from.
    pub enum SelectRun ("select run") {
        /// Select among all extracted groups.
        AllGroups = "all_groups",
        /// Select among the extracted groups minus `rangefinder_groups`.
        WithoutRangefinders = "without_rangefinders",
    }
}

named_enum! {
    /// The feature sets every selection run yields, by role; the select stage names them
    /// `<run>.<role>` (e.g. `without_rangefinders.forward`). Declared in the order the select
    /// stage writes them.
    pub enum SetRole ("feature set role") {
        /// The run's start set.
        All = "all",
        /// The elimination's 3-group set.
        Reduced = "reduced",
        /// The forward-selection result.
        Forward = "forward",
        /// The first 3 groups the elimination removed.
        EliminatedFirst = "eliminated_first",
    }
}

named_enum! {
    /// How the search scores a candidate group set. Either way the search sees only the
    /// training rows of its own seeded split (keyed by the search seed, never one of the
    /// repeats' splits); that split's test rows score every trial once more as a holdout
    /// check that decides nothing.
    pub enum CandidateScoring ("candidate scoring") {
        /// AUC of the forest's out-of-bag votes: every training row is scored by the trees
        /// whose bootstrap sample left it out (scikit-learn's `oob_score`). Uses every search
        /// row for training and for scoring. Each vote comes from about 37 % of the trees, so
        /// with 20 trees the score reads below the forest's held-out AUC, the more so the
        /// noisier the labels (0.01 at a held-out 0.99; 0.02–0.045 at 0.7–0.87 on synthetic
        /// tables); the holdout AUC beside it in `selection.parquet` shows by how much.
        OutOfBag = "out_of_bag",
        /// AUC on an inner validation split: `test_fraction` of the search rows (stratified
        /// like the outer split) are held out of training and score the candidate.
        InnerSplit = "inner_split",
    }
}

/// Feature-group selection settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct SelectSection {
    /// Fraction of attempts held out for testing, in (0, 1) (default 0.2).
    #[serde(deserialize_with = "test_fraction")]
    #[schemars(transform = &TEST_FRACTION)]
    pub test_fraction: f64,
    /// Keep the success/failure ratio equal in the train and test splits (default true).
    pub stratify: bool,
    /// The groups the "without_rangefinders" run leaves out (default: range_palm,
    /// range_proximal, range_distal, range_location). Stored in canonical order.
    #[serde(deserialize_with = "checks::canonical_set")]
    #[schemars(transform = &checks::CanonicalSet)]
    pub rangefinder_groups: Vec<MetricGroup>,
    /// Forward selection stops when adding the best group raises the AUC by less than this,
    /// in [0, 1] (default 0.01).
    #[serde(deserialize_with = "auc_gain")]
    #[schemars(transform = &AUC_GAIN)]
    pub forward_min_gain: f64,
    /// How many times the kept set of every backward iteration and the forward-selection
    /// result are re-trained, each time on a fresh seeded train/test split with a fresh forest
    /// seed, for their mean ± sd (default 15, as the paper). None of these splits is the one
    /// the search scored its candidates on (see `candidate_scoring`).
    #[serde(deserialize_with = "repeats")]
    #[schemars(transform = &REPEATS)]
    pub repeats: usize,
    /// Which selection runs to perform (default both). Stored in canonical order.
    #[serde(deserialize_with = "checks::canonical_set")]
    #[schemars(transform = &checks::CanonicalSet)]
    pub runs: Vec<SelectRun>,
    /// How the search scores a candidate: "out_of_bag" (default) or "inner_split".
    pub candidate_scoring: CandidateScoring,
    /// How many times the whole search (elimination and forward selection) runs, each under
    /// its own seed: its own search split and forest seeds (default 1). Seed 0's search names
    /// the feature sets, the repeats and the model; every seed counts in the survival table
    /// (how often each group is in a run's 3-group set) and the elimination margins, which
    /// show how firm the search's verdicts are. Each extra seed costs about one search.
    #[serde(deserialize_with = "repeats")]
    #[schemars(transform = &REPEATS)]
    pub search_seeds: usize,
}

impl Default for SelectSection {
    fn default() -> Self {
        Self {
            test_fraction: 0.2,
            stratify: true,
            rangefinder_groups: RANGEFINDER_GROUPS.to_vec(),
            forward_min_gain: 0.01,
            repeats: 15,
            runs: SelectRun::ALL.to_vec(),
            candidate_scoring: CandidateScoring::OutOfBag,
            search_seeds: 1,
        }
    }
}

impl SelectSection {
    /// The names of the feature sets the select stage writes: `<run>.<role>` for every run.
    pub fn feature_set_names(&self) -> Vec<String> {
        self.runs
            .iter()
            .flat_map(|run| SetRole::NAMES.map(|role| format!("{run}.{role}")))
            .collect()
    }
}

const TEST_FRACTION: Interval = Interval::open(0.0, 1.0, "");

fn test_fraction<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(deserializer, TEST_FRACTION)
}

const AUC_GAIN: Interval = Interval::closed(0.0, 1.0, "");

fn auc_gain<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(deserializer, AUC_GAIN)
}

const REPEATS: Integers = Integers::at_least(1);

fn repeats<'de, D: Deserializer<'de>>(deserializer: D) -> Result<usize, D::Error> {
    checks::integer(deserializer, REPEATS)
}
