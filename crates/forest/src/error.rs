//! The forest's error type: every way training, prediction, metrics or model loading can be
//! refused, each with a message that names the offending row/column/value and a fix.

use thiserror::Error;

/// Why the forest refused its input.
#[derive(Debug, Error)]
pub enum ForestError {
    #[error(
        "the training records have no rows; give the forest at least one example of each class"
    )]
    NoRows,
    #[error("the records have no feature columns; select at least one metric")]
    NoFeatures,
    #[error(
        "record at row {row}, column {column} is {value}; the forest needs finite values \
         (drop or impute that row)"
    )]
    NonFinite {
        row: usize,
        column: usize,
        value: f64,
    },
    #[error(
        "column {column} asked for, but the quantised table has {columns} columns; \
         ask for columns of the table it was built from"
    )]
    ColumnOutOfRange { column: usize, columns: usize },
    #[error("{what}: {left} against {right}; they must have the same length")]
    LengthMismatch {
        what: &'static str,
        left: usize,
        right: usize,
    },
    #[error(
        "every training row has the label {label}; a classifier needs examples of both classes"
    )]
    SingleClass { label: bool },
    #[error("target at row {row} is {value}; binary targets must be 0 or 1")]
    NonBinaryTarget { row: usize, value: usize },
    #[error(
        "the model was trained on {expected} features but the records have {found} columns; \
         pass the same columns, in the same order, as at training"
    )]
    FeatureCount { expected: usize, found: usize },
    #[error("invalid forest parameter {name}: {reason}")]
    InvalidParameter { name: &'static str, reason: String },
    #[error(
        "model file format version {found}, but this build reads version {expected}; \
         retrain the model with this version of graspx"
    )]
    FormatVersion { found: u32, expected: u32 },
    #[error("the model is corrupt: {reason}")]
    CorruptModel { reason: String },
    #[error(
        "AUC is undefined with {positives} positive and {negatives} negative labels; both classes are needed"
    )]
    AucUndefined { positives: usize, negatives: usize },
    #[error("score at index {index} is {value}; scores must be finite")]
    NonFiniteScore { index: usize, value: f64 },
    #[error("cannot start a pool of {threads} threads: {reason}")]
    ThreadPool { threads: usize, reason: String },
    #[error("model JSON: {0}")]
    Json(#[from] serde_json::Error),
    #[error(transparent)]
    Linfa(#[from] linfa::Error),
}
