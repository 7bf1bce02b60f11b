//! `[select]`: the feature-group selection experiments (backward elimination and forward
//! selection over metric groups, scored by AUC on a held-out test split).

use schemars::JsonSchema;
use serde::{Deserialize, Deserializer, Serialize};

use super::checks::{self, Interval};
use crate::extract::registry::{MetricGroup, RANGEFINDER_GROUPS};
use crate::vocabulary::named_enum;

named_enum! {
    /// A selection run: which groups the selection starts from.
    pub enum SelectRun ("select run") {
        /// Select among all extracted groups.
        AllGroups = "all_groups",
        /// Select among the extracted groups minus `rangefinder_groups`.
        WithoutRangefinders = "without_rangefinders",
    }
}

/// Feature-group selection settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct SelectSection {
    /// Fraction of attempts held out for testing, in (0, 1) (default 0.2).
    #[serde(deserialize_with = "test_fraction")]
    #[schemars(extend("exclusiveMinimum" = 0.0, "exclusiveMaximum" = 1.0))]
    pub test_fraction: f64,
    /// Keep the success/failure ratio equal in the train and test splits (default true).
    pub stratify: bool,
    /// The groups the "without_rangefinders" run leaves out (default: range_palm,
    /// range_proximal, range_distal, range_location). Stored in canonical order.
    #[serde(deserialize_with = "checks::canonical_set")]
    #[schemars(length(min = 1), extend("uniqueItems" = true))]
    pub rangefinder_groups: Vec<MetricGroup>,
    /// Forward selection stops when adding the best group raises the AUC by less than this,
    /// in [0, 1] (default 0.01).
    #[serde(deserialize_with = "auc_gain")]
    #[schemars(range(min = 0.0, max = 1.0))]
    pub forward_min_gain: f64,
    /// How many times the kept set of every backward iteration and the forward-selection
    /// result are re-trained, each time on a fresh seeded train/test split with a fresh forest
    /// seed, for their mean ± sd (default 15, as the paper). The search itself scores every
    /// candidate once, on the split of repeat 0.
    #[serde(deserialize_with = "repeats")]
    #[schemars(range(min = 1))]
    pub repeats: usize,
    /// Which selection runs to perform (default both). Stored in canonical order.
    #[serde(deserialize_with = "checks::canonical_set")]
    #[schemars(length(min = 1), extend("uniqueItems" = true))]
    pub runs: Vec<SelectRun>,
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
        }
    }
}

fn test_fraction<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(deserializer, Interval::open(0.0, 1.0, ""))
}

fn auc_gain<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(deserializer, Interval::closed(0.0, 1.0, ""))
}

fn repeats<'de, D: Deserializer<'de>>(deserializer: D) -> Result<usize, D::Error> {
    checks::integer_at_least(deserializer, 1)
}
