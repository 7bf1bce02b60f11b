//! A feature table read from CSV or Parquet: the named numeric columns as an f64 matrix and,
//! optionally, a binary label — what `graspx train` and `graspx predict` feed the forest.
//! Every problem names the file, the column and the row (a supplied [`Table`]: rows count from 1,
//! header excluded).

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow::array::{Array, ArrayRef, AsArray, RecordBatch};
use arrow::compute::cast;
use arrow::datatypes::{DataType, Float64Type};
use ndarray::{Array1, Array2};

use super::error::ClassifierError;
use crate::engine::parquet_io::read_parquet;
use crate::engine::{Table, TableError};

/// Features (rows × columns, finite) and the label, if one was asked for.
#[derive(Debug, Clone)]
pub struct FeatureTable {
    pub path: PathBuf,
    pub columns: Vec<String>,
    pub records: Array2<f64>,
    pub labels: Option<Array1<bool>>,
    /// Integer columns left out of the default feature list (ids such as `trial` look like
    /// this), for the caller to name; empty when the columns were given.
    pub integers_left_out: Vec<String>,
}

impl FeatureTable {
    /// Reads `path` (`.csv` with a header row, or `.parquet`), keeping `columns` in the given
    /// order, or — if `None` — every Float64 column except the label ([`is_feature_type`]).
    /// Integer columns are accepted when named; the label may be boolean, 0/1 integers or
    /// true/false text.
    pub fn read(
        path: &Path,
        columns: Option<&[String]>,
        label: Option<&str>,
    ) -> Result<FeatureTable, ClassifierError> {
        let batch = read_batch(path)?;
        let file = path.display().to_string();
        let table = Table::supplied(&file, &batch);
        let schema = batch.schema();
        let unlabelled = || {
            schema
                .fields()
                .iter()
                .filter(move |f| Some(f.name().as_str()) != label)
        };
        let integers_left_out: Vec<String> = match columns {
            Some(_) => Vec::new(),
            None => unlabelled()
                .filter(|f| f.data_type().is_integer())
                .map(|f| f.name().clone())
                .collect(),
        };
        let columns: Vec<String> = match columns {
            Some(columns) => columns.to_vec(),
            None => unlabelled()
                .filter(|f| is_feature_type(f.data_type()))
                .map(|f| f.name().clone())
                .collect(),
        };
        if columns.is_empty() {
            return Err(ClassifierError::NoFeatureColumns {
                path: path.to_path_buf(),
                integers: integers_left_out.join(", "),
            });
        }
        for (i, column) in columns.iter().enumerate() {
            if columns[..i].contains(column) {
                return Err(ClassifierError::DuplicateColumn {
                    path: path.to_path_buf(),
                    column: column.clone(),
                });
            }
            if Some(column.as_str()) == label {
                return Err(ClassifierError::LabelIsFeature {
                    path: path.to_path_buf(),
                    column: column.clone(),
                });
            }
        }
        let mut records = Array2::zeros((table.rows(), columns.len()));
        for (j, column) in columns.iter().enumerate() {
            let values = numeric_values(&table, column)?;
            records.column_mut(j).assign(&Array1::from(values));
        }
        let labels = match label {
            Some(label) => Some(Array1::from(label_values(&table, label)?)),
            None => None,
        };
        Ok(FeatureTable {
            path: path.to_path_buf(),
            columns,
            records,
            labels,
            integers_left_out,
        })
    }
}

/// The column type taken as features by default: Float64, what every metric is. Integer
/// columns (a CSV column of whole numbers such as `trial` is read as Int64, `metrics.parquet`'s
/// `config_index` is UInt32) are mostly ids and bookkeeping, so they are features only when
/// named.
fn is_feature_type(data_type: &DataType) -> bool {
    matches!(data_type, DataType::Float64)
}

pub(crate) fn read_batch(path: &Path) -> Result<RecordBatch, ClassifierError> {
    let read_error = |reason: String| ClassifierError::Read {
        path: path.to_path_buf(),
        reason,
    };
    // Only a regular file of bounded size (not a FIFO, a device, a directory).
    crate::bounded_read::open_regular(path, "the table", crate::bounded_read::TABLE_LIMIT)
        .map_err(|e| read_error(e.reason()))?;
    let batch = match path.extension().and_then(|e| e.to_str()) {
        Some("parquet") => read_parquet(path).map_err(|e| read_error(e.to_string())),
        Some("csv") => {
            let open = || File::open(path).map_err(|e| read_error(e.to_string()));
            let format = arrow::csv::reader::Format::default().with_header(true);
            let (schema, _) = format
                .infer_schema(open()?, None)
                .map_err(|e| read_error(e.to_string()))?;
            let schema = Arc::new(schema);
            let reader = arrow::csv::ReaderBuilder::new(Arc::clone(&schema))
                .with_header(true)
                .build(open()?)
                .map_err(|e| read_error(e.to_string()))?;
            let batches = reader
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| read_error(e.to_string()))?;
            arrow::compute::concat_batches(&schema, &batches).map_err(|e| read_error(e.to_string()))
        }
        _ => Err(ClassifierError::UnsupportedFormat {
            path: path.to_path_buf(),
        }),
    }?;
    refuse_duplicated_names(path, &batch)?;
    Ok(batch)
}

/// A table whose header names one column twice is refused: every reader looks columns up by
/// name, so one copy would be read and the other silently ignored.
fn refuse_duplicated_names(path: &Path, batch: &RecordBatch) -> Result<(), ClassifierError> {
    let schema = batch.schema();
    let names: Vec<&str> = schema.fields().iter().map(|f| f.name().as_str()).collect();
    for (second, name) in names.iter().enumerate() {
        if let Some(first) = names[..second].iter().position(|n| n == name) {
            return Err(ClassifierError::DuplicatedName {
                path: path.to_path_buf(),
                column: (*name).to_owned(),
                first: first + 1,
                second: second + 1,
            });
        }
    }
    Ok(())
}

/// What a numeric column may be: Arrow's numeric types, or numbers as text (a CSV column holding
/// `NaN` or a typo is read as text).
const NUMERIC: &str = "numeric (a number type, or numbers as text)";

/// A cell's text as a number (surrounding blanks ignored).
pub(crate) fn number(
    table: &Table<'_>,
    column: &str,
    row: usize,
    text: &str,
) -> Result<f64, TableError> {
    let text = text.trim();
    text.parse::<f64>()
        .map_err(|_| table.invalid(column, row, format!("`{text}` is not a number")))
}

/// `value`, unless it is not finite (NaN, ±inf): the classifier and the metrics need finite
/// numbers.
pub(crate) fn finite(
    table: &Table<'_>,
    column: &str,
    row: usize,
    value: f64,
) -> Result<f64, TableError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(table.invalid(
            column,
            row,
            format!(
                "{value} is not a finite number; metrics must be finite (drop or impute the row)"
            ),
        ))
    }
}

/// A numeric column cast to Float64, or the located type error.
pub(crate) fn as_floats(
    table: &Table<'_>,
    column: &str,
    array: &ArrayRef,
) -> Result<ArrayRef, TableError> {
    if !array.data_type().is_numeric() {
        return Err(table.wrong_type(column, NUMERIC, array));
    }
    cast(array, &DataType::Float64).map_err(|_| table.wrong_type(column, NUMERIC, array))
}

/// A numeric (or numeric-text, e.g. CSV with `NaN`) column as finite f64 values; every cell must
/// have one.
fn numeric_values(table: &Table<'_>, column: &str) -> Result<Vec<f64>, TableError> {
    let array = table.any(column)?;
    let values: Vec<f64> = match array.data_type() {
        DataType::Utf8 => {
            let text = array.as_string::<i32>();
            (0..text.len())
                .map(|row| {
                    if text.is_null(row) {
                        return Err(table.null(column, row));
                    }
                    number(table, column, row, text.value(row))
                })
                .collect::<Result<_, _>>()?
        }
        _ => {
            let floats = as_floats(table, column, array)?;
            let floats = floats.as_primitive::<Float64Type>();
            if let Some(row) = (0..floats.len()).find(|&row| floats.is_null(row)) {
                return Err(table.null(column, row));
            }
            floats.values().to_vec()
        }
    };
    for (row, &value) in values.iter().enumerate() {
        finite(table, column, row, value)?;
    }
    Ok(values)
}

/// A binary label column: booleans, 0/1 numbers or true/false/0/1 text; every cell must have one.
pub(crate) fn label_values(table: &Table<'_>, column: &str) -> Result<Vec<bool>, TableError> {
    let array = table.any(column)?;
    let not_binary = |row: usize, value: &dyn std::fmt::Display| {
        table.invalid(
            column,
            row,
            format!("`{value}` is not a label; labels must be true/false or 1/0"),
        )
    };
    if let Some(row) = (0..array.len()).find(|&row| array.is_null(row)) {
        return Err(table.null(column, row));
    }
    match array.data_type() {
        DataType::Boolean => Ok(array.as_boolean().values().iter().collect()),
        DataType::Utf8 => {
            let text = array.as_string::<i32>();
            (0..text.len())
                .map(|row| {
                    let value = text.value(row).trim();
                    match value.to_ascii_lowercase().as_str() {
                        "true" | "1" => Ok(true),
                        "false" | "0" => Ok(false),
                        _ => Err(not_binary(row, &value)),
                    }
                })
                .collect()
        }
        _ => {
            let floats = as_floats(table, column, array).map_err(|_| {
                table.wrong_type(column, "a label (Boolean, 0/1 or true/false text)", array)
            })?;
            floats
                .as_primitive::<Float64Type>()
                .values()
                .iter()
                .enumerate()
                .map(|(row, &value)| match value {
                    1.0 => Ok(true),
                    0.0 => Ok(false),
                    _ => Err(not_binary(row, &value)),
                })
                .collect()
        }
    }
}
