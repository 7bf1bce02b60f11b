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
    /// The feature set whose classifiers Figure 7 trains at every noise level (noise on the
    /// training data, `train_and_test`) and scores on `external_dataset`: a name from the
    /// select stage's feature sets (`<run>.<role>`) or from `[noise.feature_sets]`
    /// (default "without_rangefinders.forward", the paper's real-robot model).
    #[serde(deserialize_with = "feature_set_name")]
    pub external_feature_set: String,
    /// The select stage's feature set (`<run>.<role>`) of Table III's confusion matrix and of
    /// the report's headline accuracy under 10 % noise (default
    /// "without_rangefinders.forward", the paper's 21-metric model). When the default names a
    /// run that was not selected, the first forward set is used and the report says so.
    #[serde(deserialize_with = "feature_set_name")]
    pub reference_feature_set: String,
    /// Optional Markdown file the report shows under "Where and why ours differ from the
    /// paper": the authors' reading of this experiment's numbers, kept under version control
    /// beside the manifest (report.md itself is rewritten by every run; editing the file
    /// re-runs only evaluate). Relative to the current directory.
    #[serde(
        default,
        deserialize_with = "markdown_path",
        skip_serializing_if = "Option::is_none"
    )]
    #[schemars(with = "PathBuf")]
    pub discussion: Option<PathBuf>,
}

/// The default of `external_feature_set` and `reference_feature_set`.
pub const DEFAULT_EVALUATE_FEATURE_SET: &str = "without_rangefinders.forward";

impl Default for EvaluateSection {
    fn default() -> Self {
        Self {
            external_dataset: None,
            plot_formats: PlotFormat::ALL.to_vec(),
            external_feature_set: DEFAULT_EVALUATE_FEATURE_SET.to_owned(),
            reference_feature_set: DEFAULT_EVALUATE_FEATURE_SET.to_owned(),
            discussion: None,
        }
    }
}

fn dataset_path<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Option<PathBuf>, D::Error> {
    checks::path_with_extension(deserializer, &["csv", "parquet"]).map(Some)
}

fn markdown_path<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Option<PathBuf>, D::Error> {
    checks::path_with_extension(deserializer, &["md"]).map(Some)
}

/// A feature-set name: one or two dot-separated parts of `[a-z0-9_-]`.
fn feature_set_name<'de, D: Deserializer<'de>>(deserializer: D) -> Result<String, D::Error> {
    let text = String::deserialize(deserializer)?;
    let part_ok = |part: &str| {
        !part.is_empty()
            && part
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_' || c == '-')
    };
    let parts: Vec<&str> = text.split('.').collect();
    if parts.len() <= 2 && parts.iter().all(|part| part_ok(part)) {
        Ok(text)
    } else {
        Err(checks::problem(
            "invalid feature set name",
            "\"<run>.<role>\" (e.g. \"without_rangefinders.forward\") or a [noise.feature_sets] name: lowercase letters, digits, '_' and '-'",
        ))
    }
}
