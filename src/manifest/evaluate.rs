//! `[evaluate]`: reports, plots and the optional check against measured (real-robot) metrics.

use std::path::PathBuf;

use schemars::JsonSchema;
use serde::{Deserialize, Deserializer, Serialize};

use super::checks;
use crate::vocabulary::named_enum;

named_enum! {
    /// An image format for plots.
    pub enum PlotFormat ("plot format") {
        /// Scalable vector graphics.
        Svg = "svg",
        /// Portable network graphics (raster).
        Png = "png",
    }
}

/// Evaluation and reporting settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct EvaluateSection {
    /// Optional CSV or Parquet file of measured metrics (one column per registry column, plus
    /// the outcome) to score the trained classifiers on. Relative to the current directory.
    #[serde(
        default,
        deserialize_with = "dataset_path",
        skip_serializing_if = "Option::is_none"
    )]
    #[schemars(with = "PathBuf")]
    pub external_dataset: Option<PathBuf>,
    /// Plot file formats (default ["svg", "png"]). Stored in canonical order.
    #[serde(deserialize_with = "checks::canonical_set")]
    #[schemars(length(min = 1), extend("uniqueItems" = true))]
    pub plot_formats: Vec<PlotFormat>,
    /// Decimal places of numbers in result snapshots, in [0, 12] (default 4).
    #[serde(deserialize_with = "precision")]
    #[schemars(range(min = 0, max = 12))]
    pub snapshot_precision: u32,
}

impl Default for EvaluateSection {
    fn default() -> Self {
        Self {
            external_dataset: None,
            plot_formats: PlotFormat::ALL.to_vec(),
            snapshot_precision: 4,
        }
    }
}

fn dataset_path<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Option<PathBuf>, D::Error> {
    checks::path_with_extension(deserializer, &["csv", "parquet"]).map(Some)
}

fn precision<'de, D: Deserializer<'de>>(deserializer: D) -> Result<u32, D::Error> {
    checks::integer_in(deserializer, 0, 12)
}
