//! `metrics.parquet`: the episodes table turned into one Float64 column per metric value.
//!
//! The table stands alone (pandas, polars, DuckDB): identity and label columns first, copied
//! from `episodes.parquet`, then the selected groups' columns in registry order, named exactly as
//! the registry names them. Rows keep the episodes table's order; each row is computed on its own
//! (in parallel with rayon), so the result does not depend on thread count.

use std::collections::HashMap;
use std::sync::Arc;

use arrow::array::{Array, ArrayRef, Float64Array, RecordBatch};
use arrow::datatypes::{DataType, Field, Schema, SchemaRef};
use rayon::prelude::*;

use crate::extract::metrics::{self, RowContext};
use crate::manifest::Moment;
use crate::simulate::table::{self as episodes, TableError};
use crate::vocabulary::registry::{MetricColumn, MetricGroup};

/// The columns copied unchanged from `episodes.parquet`, with their types.
pub const IDENTITY_COLUMNS: [(&str, DataType); 8] = [
    ("episode", DataType::UInt64),
    ("shape", DataType::Utf8),
    ("size", DataType::Utf8),
    ("orientation", DataType::Utf8),
    ("config_index", DataType::UInt32),
    ("success", DataType::Boolean),
    ("unstable", DataType::Boolean),
    ("near_found", DataType::Boolean),
];

/// Why an episodes table could not be turned into metrics.
#[derive(Debug, thiserror::Error)]
pub enum MetricsTableError {
    #[error(transparent)]
    Episodes(#[from] TableError),
    #[error("episodes column {column:?} has type {found}, expected {expected}")]
    WrongType {
        column: &'static str,
        found: String,
        expected: String,
    },
    #[error("extract needs at least one metric group (check [extract] groups in the manifest)")]
    NoGroups,
    // Carries the Arrow error's text, so not also as `source()` (it would print twice).
    #[error("could not assemble the metrics table: {0}")]
    Arrow(arrow::error::ArrowError),
}

/// The `episodes.parquet` column prefix of an extraction moment.
pub fn moment_prefix(moment: Moment) -> &'static str {
    match moment {
        Moment::AfterClosing => "closed",
        Moment::NearContact => "near",
    }
}

/// The selected groups in registry order, without repeats.
pub fn canonical_groups(groups: &[MetricGroup]) -> Vec<MetricGroup> {
    MetricGroup::ALL
        .into_iter()
        .filter(|group| groups.contains(group))
        .collect()
}

/// The schema of `metrics.parquet` for `groups` (taken in registry order whatever order they
/// are given in): identity columns, then one non-null Float64 per value. Each metric field
/// carries the registry's facts as Arrow field metadata (`group`, `unit`, `frame`, `min`, `max`,
/// `description`), so a reader of the Parquet file alone (pyarrow, polars) sees them.
pub fn metrics_schema(groups: &[MetricGroup]) -> SchemaRef {
    let mut fields: Vec<Field> = IDENTITY_COLUMNS
        .iter()
        .map(|(name, data_type)| Field::new(*name, data_type.clone(), false))
        .collect();
    for group in canonical_groups(groups) {
        fields.extend(group.columns().iter().map(|column| {
            Field::new(column.name, DataType::Float64, false)
                .with_metadata(column_metadata(group, column))
        }));
    }
    Arc::new(Schema::new(fields))
}

fn column_metadata(group: MetricGroup, column: &MetricColumn) -> HashMap<String, String> {
    HashMap::from([
        ("group".to_owned(), group.name().to_owned()),
        ("unit".to_owned(), column.unit.symbol().to_owned()),
        ("frame".to_owned(), column.frame.to_owned()),
        ("min".to_owned(), column.range.0.to_string()),
        ("max".to_owned(), column.range.1.to_string()),
        ("description".to_owned(), column.description.to_owned()),
    ])
}

fn identity_column(
    batch: &RecordBatch,
    name: &'static str,
    expected: &DataType,
) -> Result<ArrayRef, MetricsTableError> {
    let array = batch
        .column_by_name(name)
        .ok_or_else(|| TableError::MissingColumn(name.to_owned()))?;
    if array.data_type() != expected {
        return Err(MetricsTableError::WrongType {
            column: name,
            found: array.data_type().to_string(),
            expected: expected.to_string(),
        });
    }
    Ok(Arc::clone(array))
}

fn row_contexts(batch: &RecordBatch) -> Result<Vec<RowContext>, MetricsTableError> {
    let sizes = episodes::list_values(batch, "object_size", 3)?;
    let positions = episodes::list_values(batch, "start_palm_pos", 3)?;
    let rotations = episodes::list_values(batch, "start_palm_mat", 9)?;
    let vec3 =
        |values: &[f64], row: usize| [values[3 * row], values[3 * row + 1], values[3 * row + 2]];
    Ok((0..batch.num_rows())
        .map(|row| {
            let mut start_palm_mat = [0.0; 9];
            start_palm_mat.copy_from_slice(&rotations[9 * row..9 * row + 9]);
            RowContext {
                object_size: vec3(sizes, row),
                start_palm_pos: vec3(positions, row),
                start_palm_mat,
            }
        })
        .collect())
}

/// Computes the metrics of `groups` at `moment` for every row of an episodes batch.
pub fn metrics_batch(
    episodes_batch: &RecordBatch,
    groups: &[MetricGroup],
    moment: Moment,
) -> Result<RecordBatch, MetricsTableError> {
    let groups = canonical_groups(groups);
    if groups.is_empty() {
        return Err(MetricsTableError::NoGroups);
    }
    let mut columns: Vec<ArrayRef> = IDENTITY_COLUMNS
        .iter()
        .map(|(name, data_type)| identity_column(episodes_batch, name, data_type))
        .collect::<Result<_, _>>()?;
    let moments = episodes::read_moments(episodes_batch, moment_prefix(moment))?;
    let contexts = row_contexts(episodes_batch)?;
    let width: usize = groups.iter().map(|group| group.value_count()).sum();
    let rows: Vec<Vec<f64>> = moments
        .par_iter()
        .zip(contexts.par_iter())
        .map(|(saved, context)| {
            let mut values = Vec::with_capacity(width);
            metrics::append_groups(&groups, saved, context, &mut values);
            values
        })
        .collect();
    columns.extend((0..width).map(|column| {
        Arc::new(Float64Array::from_iter_values(
            rows.iter().map(|row| row[column]),
        )) as ArrayRef
    }));
    RecordBatch::try_new(metrics_schema(&groups), columns).map_err(MetricsTableError::Arrow)
}
