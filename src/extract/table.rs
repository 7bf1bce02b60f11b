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

use crate::dataset::measured::LABEL_COLUMN;
use crate::engine::{Table, TableError};
use crate::extract::metrics::{self, RowContext};
use crate::geometry::{mat3_at, vec3_at};
use crate::manifest::Moment;
use crate::simulate::stage::EPISODES_FILE;
use crate::simulate::table::read_moments;
use crate::vocabulary::registry::{MetricColumn, MetricGroup};

/// The columns copied unchanged from `episodes.parquet`, with their types.
pub const IDENTITY_COLUMNS: [(&str, DataType); 8] = [
    ("episode", DataType::UInt64),
    ("shape", DataType::Utf8),
    ("size", DataType::Utf8),
    ("orientation", DataType::Utf8),
    ("config_index", DataType::UInt32),
    (LABEL_COLUMN, DataType::Boolean),
    ("unstable", DataType::Boolean),
    ("near_found", DataType::Boolean),
];

/// Why an episodes table could not be turned into metrics.
#[derive(Debug, thiserror::Error)]
pub enum MetricsTableError {
    #[error(transparent)]
    Episodes(#[from] TableError),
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
    table: &Table<'_>,
    name: &'static str,
    expected: &DataType,
) -> Result<ArrayRef, TableError> {
    let array = table.any(name)?;
    if array.data_type() != expected {
        return Err(table.wrong_type(name, &expected.to_string(), array));
    }
    Ok(Arc::clone(array))
}

fn row_contexts(table: &Table<'_>) -> Result<Vec<RowContext>, TableError> {
    let sizes = table.fixed_f64_lists("object_size", 3)?;
    let positions = table.fixed_f64_lists("start_palm_pos", 3)?;
    let rotations = table.fixed_f64_lists("start_palm_mat", 9)?;
    Ok((0..table.rows())
        .map(|row| RowContext {
            object_size: vec3_at(sizes, row),
            start_palm_pos: vec3_at(positions, row),
            start_palm_mat: mat3_at(rotations, row),
        })
        .collect())
}

/// Computes the metrics of `groups` at `moment` for every row of an episodes batch (errors name
/// it `episodes.parquet`).
pub fn metrics_batch(
    episodes_batch: &RecordBatch,
    groups: &[MetricGroup],
    moment: Moment,
) -> Result<RecordBatch, MetricsTableError> {
    let groups = canonical_groups(groups);
    if groups.is_empty() {
        return Err(MetricsTableError::NoGroups);
    }
    let table = Table::new(EPISODES_FILE, episodes_batch);
    let mut columns: Vec<ArrayRef> = IDENTITY_COLUMNS
        .iter()
        .map(|(name, data_type)| identity_column(&table, name, data_type))
        .collect::<Result<_, _>>()?;
    let moments = read_moments(&table, moment_prefix(moment))?;
    let contexts = row_contexts(&table)?;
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
