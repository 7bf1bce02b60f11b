//! What can go wrong reading a feature table or a saved classifier, with messages that name
//! the file, the column and the row, and say how to fix it.

use std::path::PathBuf;

use thiserror::Error;

use crate::engine::EngineError;
use crate::forest::ForestError;

#[derive(Debug, Error)]
pub enum ClassifierError {
    #[error("{path}: cannot read the table: {reason}")]
    Read { path: PathBuf, reason: String },
    #[error("{path}: unsupported table type; give a .csv or .parquet file")]
    UnsupportedFormat { path: PathBuf },
    #[error("{path}: no column `{column}`{hint}")]
    MissingColumn {
        path: PathBuf,
        column: String,
        /// ` (did you mean `x`?)` or the list of available columns.
        hint: String,
    },
    #[error(
        "{path}: column `{column}` is {data_type}, not numeric; select numeric metric columns only"
    )]
    NotNumeric {
        path: PathBuf,
        column: String,
        data_type: String,
    },
    #[error("{path}: column `{column}`, row {row}: `{value}` is not a number")]
    NotANumber {
        path: PathBuf,
        column: String,
        row: usize,
        value: String,
    },
    #[error("{path}: column `{column}`, row {row} is empty; fill or drop the row")]
    Empty {
        path: PathBuf,
        column: String,
        row: usize,
    },
    #[error(
        "{path}: column `{column}`, row {row} is {value}; the classifier needs finite values (drop or impute the row)"
    )]
    NonFinite {
        path: PathBuf,
        column: String,
        row: usize,
        value: f64,
    },
    #[error(
        "{path}: label column `{column}`, row {row} is `{value}`; labels must be true/false or 1/0"
    )]
    NonBinaryLabel {
        path: PathBuf,
        column: String,
        row: usize,
        value: String,
    },
    #[error(
        "{path}: no Float64 or Int64 feature columns besides the label; name them with --features"
    )]
    NoFeatureColumns { path: PathBuf },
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
