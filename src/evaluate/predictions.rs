//! `external_predictions.parquet`: every Figure 7 forest's P(success) for every scored row of
//! the external dataset, so that each accuracy and AUC in the report can be recomputed, and
//! the grasps the classifiers get wrong can be looked up by their row in the dataset.

use std::sync::Arc;

use arrow::array::{
    ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray, UInt32Array, UInt64Array,
};
use arrow::datatypes::{DataType, Field, Schema, SchemaRef};
use arrow::error::ArrowError;

use super::external::Prediction;
use crate::dataset::measured::LABEL_COLUMN;
use crate::dataset::score::predicts_success;

pub const PREDICTIONS_FILE: &str = "external_predictions.parquet";

/// One row per (feature set, training noise level, repeat, dataset row).
pub fn predictions_schema() -> SchemaRef {
    let field = |name: &str, data_type: DataType, description: &str| {
        Field::new(name, data_type, false).with_metadata(std::collections::HashMap::from([(
            "description".to_owned(),
            description.to_owned(),
        )]))
    };
    Arc::new(Schema::new(vec![
        field("feature_set", DataType::Utf8, "The feature set's name."),
        field(
            "level",
            DataType::Float64,
            "Training noise level p (fraction of each metric's training range).",
        ),
        field(
            "repeat",
            DataType::UInt32,
            "Repeat (its own split and noise).",
        ),
        field(
            "row",
            DataType::UInt64,
            "The external dataset's data row, counted from 1 below the header.",
        ),
        field(
            LABEL_COLUMN,
            DataType::Boolean,
            "The row's measured outcome.",
        ),
        field(
            "p_success",
            DataType::Float64,
            "The forest's probability of success.",
        ),
        field(
            "predicted",
            DataType::Boolean,
            "The forest's prediction: p_success > 0.5.",
        ),
    ]))
}

pub fn predictions_batch(rows: &[Prediction]) -> Result<RecordBatch, ArrowError> {
    let columns: Vec<ArrayRef> = vec![
        Arc::new(StringArray::from_iter_values(
            rows.iter().map(|r| r.feature_set.as_str()),
        )),
        Arc::new(Float64Array::from_iter_values(rows.iter().map(|r| r.level))),
        Arc::new(UInt32Array::from_iter_values(rows.iter().map(|r| r.repeat))),
        Arc::new(UInt64Array::from_iter_values(rows.iter().map(|r| r.row))),
        Arc::new(BooleanArray::from(
            rows.iter().map(|r| r.success).collect::<Vec<_>>(),
        )),
        Arc::new(Float64Array::from_iter_values(
            rows.iter().map(|r| r.probability),
        )),
        Arc::new(BooleanArray::from(
            rows.iter()
                .map(|r| predicts_success(r.probability))
                .collect::<Vec<_>>(),
        )),
    ];
    RecordBatch::try_new(predictions_schema(), columns)
}
