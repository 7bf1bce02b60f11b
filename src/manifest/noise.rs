//! `[noise]`: the noise-robustness experiment. Each metric value m becomes
//! m' = m + U(−0.5, 0.5) · v · p (the paper's Equation 3), where v is the metric's range of
//! variation (max − min) in the training split and p the noise level; noisy values are clamped
//! to the column's physical range from the metric registry. Classifiers are scored at each
//! level.

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::{Deserialize, Deserializer, Serialize};

use super::checks::{self, Integers, Interval};
use crate::vocabulary::features::FeatureItem;
use crate::vocabulary::named_enum;

named_enum! {
    /// Where noise is applied.
    pub enum NoiseMode ("noise mode") {
        /// Noise on both the training and the test data.
        TrainAndTest = "train_and_test",
        /// Clean training data, noisy test data.
        TestOnly = "test_only",
    }
}

/// Noise-robustness settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct NoiseSection {
    /// Highest noise level p, as a fraction of each metric's range (max − min) in the training
    /// split, in [0, 1] (default 0.30).
    #[serde(deserialize_with = "level")]
    #[schemars(transform = &LEVEL)]
    pub max_level: f64,
    /// Spacing of the noise levels 0, step, 2·step, … up to `max_level`, in (0, 1]
    /// (default 0.025).
    #[serde(deserialize_with = "step")]
    #[schemars(transform = &STEP)]
    pub step: f64,
    /// Where the noise is applied (default both modes). Stored in canonical order.
    #[serde(deserialize_with = "checks::canonical_set")]
    #[schemars(transform = &checks::CanonicalSet)]
    pub modes: Vec<NoiseMode>,
    /// Extra named feature sets to test, as `name = [items…]`, each item a metric group
    /// (`"obj_pos"`) or a single column of one (`"finger_obj_dist_distal.f1_mid"`, see
    /// docs/metrics.md); a set stands for the union of its items' columns. Names: lowercase
    /// letters, digits, `_`, `-`. Default: none.
    #[serde(deserialize_with = "checks::named_sets")]
    pub feature_sets: BTreeMap<String, Vec<FeatureItem>>,
    /// Also test the group sets chosen by the select stage (default true).
    pub include_selected: bool,
    /// Noise draws (each with a fresh train/test split) averaged per level (default 10).
    #[serde(deserialize_with = "repeats")]
    #[schemars(transform = &REPEATS)]
    pub repeats: usize,
}

impl Default for NoiseSection {
    fn default() -> Self {
        Self {
            max_level: 0.30,
            step: 0.025,
            modes: NoiseMode::ALL.to_vec(),
            feature_sets: BTreeMap::new(),
            include_selected: true,
            repeats: 10,
        }
    }
}

impl NoiseSection {
    /// The noise levels 0, step, 2·step, … ≤ `max_level` (computed as multiples of `step` so
    /// that no rounding error accumulates).
    pub fn levels(&self) -> Vec<f64> {
        // A level within a millionth of a step of max_level counts as reaching it.
        let count = (self.max_level / self.step + 1e-6).floor() as usize;
        (0..=count).map(|index| index as f64 * self.step).collect()
    }
}

const LEVEL: Interval = Interval::closed(0.0, 1.0, "");

fn level<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(deserializer, LEVEL)
}

const STEP: Interval = Interval::open_closed(0.0, 1.0, "");

fn step<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(deserializer, STEP)
}

const REPEATS: Integers = Integers::at_least(1);

fn repeats<'de, D: Deserializer<'de>>(deserializer: D) -> Result<usize, D::Error> {
    checks::integer(deserializer, REPEATS)
}
