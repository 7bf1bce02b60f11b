//! What can go wrong reading a feature table or a saved classifier, with messages that name
//! the file, the column and the row, and say how to fix it.

use std::path::PathBuf;

use thiserror::Error;

use crate::engine::{EngineError, TableError};
use crate::forest::ForestError;

#[derive(Debug, Error)]
pub enum ClassifierError {
    #[error("{path}: cannot read the table: {reason}")]
    Read { path: PathBuf, reason: String },
    #[error("{path}: {reason}")]
    ReadModel { path: PathBuf, reason: String },
    #[error("{path}: unsupported table type; give a .csv or .parquet file")]
    UnsupportedFormat { path: PathBuf },
    /// A missing column, a column of the wrong type, or a cell that is empty or not a value the
    /// classifier can use (not a number, not finite, not a label).
    #[error(transparent)]
    Table(#[from] TableError),
    #[error(
        "{path}: no Float64 feature columns besides the label{}; name the features with --features",
        if integers.is_empty() { String::new() } else { format!(" (integer columns, not taken unless named: {integers})") }
    )]
    NoFeatureColumns { path: PathBuf, integers: String },
    #[error(
        "{path}: the header names column `{column}` twice (columns {first} and {second}); rename or drop one copy, since only one could be read"
    )]
    DuplicatedName {
        path: PathBuf,
        column: String,
        first: usize,
        second: usize,
    },
    #[error("{path}: label column `{column}` cannot also be a feature")]
    LabelIsFeature { path: PathBuf, column: String },
    #[error("{path}: column `{column}` is selected twice")]
    DuplicateColumn { path: PathBuf, column: String },
    // The message carries the forest's own text, so it is not also exposed as `source()`
    // (anyhow's `{:#}` would print it twice).
    #[error("{path}: {error}")]
    Forest { path: PathBuf, error: ForestError },
    #[error("{path}: not a graspx classifier model: {reason}")]
    Model { path: PathBuf, reason: String },
    #[error(transparent)]
    Engine(#[from] EngineError),
}
