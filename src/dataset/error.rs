//! Why the metrics table could not be turned into a feature matrix, or a model into a score.

use std::path::PathBuf;

use crate::vocabulary::registry::MetricGroup;

/// An analysis input problem, naming the file, column or row and how to fix it.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    #[error(transparent)]
    Table(#[from] crate::engine::TableError),
    #[error(
        "{path}: metric group {group} is not in the table (add it to [extract] groups in the manifest)"
    )]
    MissingGroup { path: PathBuf, group: MetricGroup },
    #[error(
        "{path}: no stable attempts are left ({unstable} unstable rows dropped); simulate more attempts"
    )]
    NoRows { path: PathBuf, unstable: usize },
    #[error(
        "the {part} split holds only {class} attempts ({rows} rows); the classifier needs both outcomes (simulate more attempts or change [select] test_fraction)"
    )]
    OneClass {
        part: &'static str,
        class: &'static str,
        rows: usize,
    },
    // These carry their cause's text, so they do not also expose it as `source()` (anyhow's
    // `{:#}` would print it twice).
    #[error("could not read {path}: {error}")]
    Read {
        path: PathBuf,
        error: Box<crate::engine::EngineError>,
    },
    #[error("random forest: {0}")]
    Forest(crate::forest::ForestError),
}

impl From<crate::forest::ForestError> for DatasetError {
    fn from(error: crate::forest::ForestError) -> Self {
        DatasetError::Forest(error)
    }
}
