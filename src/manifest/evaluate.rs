//! `[evaluate]`: reports, plots and the optional check against measured (real-robot) metrics.

use std::collections::BTreeMap;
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
    /// the outcome) to score the trained classifiers on. Relative to the project root.
    #[serde(
        default,
        deserialize_with = "dataset_path",
        skip_serializing_if = "Option::is_none"
    )]
    #[schemars(with = "PathBuf")]
    pub external_dataset: Option<PathBuf>,
    /// Which rows of `external_dataset` are scored, as `column = value` pairs a row must all
    /// match (cells compared as text; a CSV's `True` reads as `true`), e.g.
    /// `{ source = "real_robot", moment = "after_closing" }`; the other rows stay in the file
    /// for other uses. Default: every row.
    #[serde(
        deserialize_with = "checks::row_filter",
        skip_serializing_if = "BTreeMap::is_empty"
    )]
    #[schemars(schema_with = "checks::row_filter_schema")]
    pub external_filter: BTreeMap<String, String>,
    /// Fill `obj_size.x/y/z` of the external rows from the simulated object of each row's
    /// `shape` and `size` columns (the bounding-box extents the simulation writes, from
    /// src/scene/objects.rs), when the dataset has no object size (the columns are absent or
    /// empty in every scored row): the size of a known test object is a property of the
    /// object, not a measurement (default false).
    pub fill_object_size: bool,
    /// Also score the select stage's `all`, `reduced` and `forward` sets of every run on
    /// `external_dataset`, each restricted to the columns the dataset has (a set with none of
    /// them, or with the same columns as a set already scored, is listed as skipped)
    /// (default true).
    pub external_include_selected: bool,
    /// Plot file formats (default ["svg", "png"]). Stored in canonical order.
    #[serde(deserialize_with = "checks::canonical_set")]
    #[schemars(transform = &checks::CanonicalSet)]
    pub plot_formats: Vec<PlotFormat>,
    /// The feature set whose classifiers Figure 7 trains at every noise level (noise on the
    /// training data, `train_and_test`) and scores on `external_dataset`, the one set beside
    /// the paper's real-robot result: a name from the select stage's feature sets
    /// (`<run>.<role>`) or from `[noise.feature_sets]` (default
    /// "without_rangefinders.forward"). Only the set's columns that the dataset holds are
    /// used (the others are reported as dropped); a set with none of them is an error.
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
    /// re-runs only evaluate). Relative to the project root.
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
            external_filter: BTreeMap::new(),
            fill_object_size: false,
            external_include_selected: true,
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
