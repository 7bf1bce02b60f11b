//! `noise.parquet`: one row per (mode, feature set, noise level, repeat) — its schema and batch.

use std::sync::Arc;

use arrow::array::{ArrayRef, Float64Array, RecordBatch, StringArray, UInt32Array};
use arrow::datatypes::{DataType, Field, Schema, SchemaRef};
use arrow::error::ArrowError;

pub const NOISE_FILE: &str = "noise.parquet";

/// One classifier scored at one noise level.
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseRow {
    /// `train_and_test` or `test_only` (a `NoiseMode` name).
    pub mode: String,
    pub feature_set: String,
    /// Comma-joined, registry order.
    pub groups: String,
    pub metric_count: u32,
    /// p.
    pub level: f64,
    pub repeat: u32,
    pub accuracy: f64,
    pub auc: f64,
    /// Accuracy of always predicting failure on this repeat's test split.
    pub baseline_accuracy: f64,
}

pub fn noise_schema() -> SchemaRef {
    let utf8 = |name| Field::new(name, DataType::Utf8, false);
    let f64_field = |name| Field::new(name, DataType::Float64, false);
    let u32_field = |name| Field::new(name, DataType::UInt32, false);
    Arc::new(Schema::new(vec![
        utf8("mode"),
        utf8("feature_set"),
        utf8("groups"),
        u32_field("metric_count"),
        f64_field("level"),
        u32_field("repeat"),
        f64_field("accuracy"),
        f64_field("auc"),
        f64_field("baseline_accuracy"),
    ]))
}

pub fn noise_batch(rows: &[NoiseRow]) -> Result<RecordBatch, ArrowError> {
    let strings = |get: fn(&NoiseRow) -> &str| -> ArrayRef {
        Arc::new(StringArray::from_iter_values(rows.iter().map(get)))
    };
    let floats = |get: fn(&NoiseRow) -> f64| -> ArrayRef {
        Arc::new(Float64Array::from_iter_values(rows.iter().map(get)))
    };
    let counts = |get: fn(&NoiseRow) -> u32| -> ArrayRef {
        Arc::new(UInt32Array::from_iter_values(rows.iter().map(get)))
    };
    RecordBatch::try_new(
        noise_schema(),
        vec![
            strings(|row| &row.mode),
            strings(|row| &row.feature_set),
            strings(|row| &row.groups),
            counts(|row| row.metric_count),
            floats(|row| row.level),
            counts(|row| row.repeat),
            floats(|row| row.accuracy),
            floats(|row| row.auc),
            floats(|row| row.baseline_accuracy),
        ],
    )
}
