//! `[extract]`: which metric groups to compute from each simulated attempt, and when.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::checks;
use crate::vocabulary::named_enum;
use crate::vocabulary::registry::MetricGroup;

named_enum! {
    /// The moment of an attempt at which the metrics are measured.
    pub enum Moment ("extraction moment") {
        /// When the fingers have finished closing, before the lift.
        AfterClosing = "after_closing",
        /// When the hand first comes within `simulate.near_contact_distance` of the object.
        NearContact = "near_contact",
    }
}

/// Metric extraction settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct ExtractSection {
    /// Metric groups to extract (default: all 19). Stored in canonical order.
    #[serde(deserialize_with = "checks::canonical_set")]
    #[schemars(transform = &checks::CanonicalSet)]
    pub groups: Vec<MetricGroup>,
    /// When in the attempt the metrics are measured (default "after_closing").
    pub moment: Moment,
}

impl Default for ExtractSection {
    fn default() -> Self {
        Self {
            groups: MetricGroup::ALL.to_vec(),
            moment: Moment::AfterClosing,
        }
    }
}
