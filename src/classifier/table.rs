//! A feature table read from CSV or Parquet: the named numeric columns as an f64 matrix and,
//! optionally, a binary label — what `graspx train` and `graspx predict` feed the forest.
//! Every problem names the file, the column and the row (rows count from 1, header excluded).

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow::array::{Array, ArrayRef, AsArray, RecordBatch};
use arrow::compute::cast;
use arrow::datatypes::{DataType, Float64Type};
use ndarray::{Array1, Array2};

use super::error::ClassifierError;
use crate::engine::parquet_io::read_parquet;
use crate::vocabulary::did_you_mean;

/// Features (rows × columns, finite) and the label, if one was asked for.
#[derive(Debug, Clone)]
pub struct FeatureTable {
    pub path: PathBuf,
    pub columns: Vec<String>,
    pub records: Array2<f64>,
    pub labels: Option<Array1<bool>>,
}

impl FeatureTable {
    /// Reads `path` (`.csv` with a header row, or `.parquet`), keeping `columns` in the given
    /// order, or — if `None` — every Float64 or Int64 column except the label ([`is_feature_type`]).
    /// Other integer columns are accepted when named; the label may be boolean, 0/1 integers
    /// or true/false text.
    pub fn read(
        path: &Path,
        columns: Option<&[String]>,
        label: Option<&str>,
    ) -> Result<FeatureTable, ClassifierError> {
        let batch = read_batch(path)?;
        let names: Vec<String> = batch
            .schema()
            .fields()
            .iter()
            .map(|f| f.name().clone())
            .collect();
        let columns: Vec<String> = match columns {
            Some(columns) => columns.to_vec(),
            None => batch
                .schema()
                .fields()
                .iter()
                .filter(|f| is_feature_type(f.data_type()) && Some(f.name().as_str()) != label)
                .map(|f| f.name().clone())
                .collect(),
        };
        if columns.is_empty() {
            return Err(ClassifierError::NoFeatureColumns {
                path: path.to_path_buf(),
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
        let rows = batch.num_rows();
        let mut records = Array2::zeros((rows, columns.len()));
        for (j, column) in columns.iter().enumerate() {
            let array = find_column(path, &batch, &names, column)?;
            let values = numeric_values(path, column, array)?;
            records.column_mut(j).assign(&Array1::from(values));
        }
        let labels = match label {
            Some(label) => {
                let array = find_column(path, &batch, &names, label)?;
                Some(Array1::from(label_values(path, label, array)?))
            }
            None => None,
        };
        Ok(FeatureTable {
            path: path.to_path_buf(),
            columns,
            records,
            labels,
        })
    }
}

/// The column types taken as features by default: Float64, and Int64, which is what a CSV
/// column of whole numbers (`1,2,3`) is read as. Narrower integers (e.g. `metrics.parquet`'s
/// UInt32 `config_index`) are bookkeeping, not measurements.
fn is_feature_type(data_type: &DataType) -> bool {
    matches!(data_type, DataType::Float64 | DataType::Int64)
}

pub(crate) fn read_batch(path: &Path) -> Result<RecordBatch, ClassifierError> {
    let read_error = |reason: String| ClassifierError::Read {
        path: path.to_path_buf(),
        reason,
    };
    match path.extension().and_then(|e| e.to_str()) {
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
    }
}

fn find_column<'b>(
    path: &Path,
    batch: &'b RecordBatch,
    names: &[String],
    column: &str,
) -> Result<&'b ArrayRef, ClassifierError> {
    batch.column_by_name(column).ok_or_else(|| {
        let hint = match did_you_mean(column, names.iter().map(String::as_str)) {
            Some(near) => format!(" (did you mean `{near}`?)"),
            None => format!("; the columns are: {}", names.join(", ")),
        };
        ClassifierError::MissingColumn {
            path: path.to_path_buf(),
            column: column.to_owned(),
            hint,
        }
    })
}

/// A numeric (or numeric-text, e.g. CSV with `NaN`) column as finite f64 values.
fn numeric_values(
    path: &Path,
    column: &str,
    array: &ArrayRef,
) -> Result<Vec<f64>, ClassifierError> {
    let empty = |row: usize| ClassifierError::Empty {
        path: path.to_path_buf(),
        column: column.to_owned(),
        row: row + 1,
    };
    let values: Vec<f64> = match array.data_type() {
        DataType::Utf8 => {
            let text = array.as_string::<i32>();
            let mut values = Vec::with_capacity(text.len());
            for row in 0..text.len() {
                if text.is_null(row) {
                    return Err(empty(row));
                }
                let value = text.value(row).trim();
                values.push(
                    value
                        .parse::<f64>()
                        .map_err(|_| ClassifierError::NotANumber {
                            path: path.to_path_buf(),
                            column: column.to_owned(),
                            row: row + 1,
                            value: value.to_owned(),
                        })?,
                );
            }
            values
        }
        data_type if data_type.is_numeric() => {
            let floats = cast(array, &DataType::Float64).map_err(|e| ClassifierError::Read {
                path: path.to_path_buf(),
                reason: e.to_string(),
            })?;
            let floats = floats.as_primitive::<Float64Type>();
            if let Some(row) = (0..floats.len()).find(|&row| floats.is_null(row)) {
                return Err(empty(row));
            }
            floats.values().to_vec()
        }
        other => {
            return Err(ClassifierError::NotNumeric {
                path: path.to_path_buf(),
                column: column.to_owned(),
                data_type: other.to_string(),
            });
        }
    };
    if let Some((row, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(ClassifierError::NonFinite {
            path: path.to_path_buf(),
            column: column.to_owned(),
            row: row + 1,
            value,
        });
    }
    Ok(values)
}

/// A binary label column: booleans, 0/1 numbers or true/false/0/1 text.
pub(crate) fn label_values(
    path: &Path,
    column: &str,
    array: &ArrayRef,
) -> Result<Vec<bool>, ClassifierError> {
    let not_binary = |row: usize, value: String| ClassifierError::NonBinaryLabel {
        path: path.to_path_buf(),
        column: column.to_owned(),
        row: row + 1,
        value,
    };
    let mut labels = Vec::with_capacity(array.len());
    for row in 0..array.len() {
        if array.is_null(row) {
            return Err(not_binary(row, "empty".into()));
        }
    }
    match array.data_type() {
        DataType::Boolean => labels.extend(array.as_boolean().iter().map(|b| b.unwrap_or(false))),
        DataType::Utf8 => {
            let text = array.as_string::<i32>();
            for row in 0..text.len() {
                let value = text.value(row).trim();
                labels.push(match value.to_ascii_lowercase().as_str() {
                    "true" | "1" => true,
                    "false" | "0" => false,
                    _ => return Err(not_binary(row, value.to_owned())),
                });
            }
        }
        data_type if data_type.is_numeric() => {
            let floats = cast(array, &DataType::Float64).map_err(|e| ClassifierError::Read {
                path: path.to_path_buf(),
                reason: e.to_string(),
            })?;
            for (row, &value) in floats
                .as_primitive::<Float64Type>()
                .values()
                .iter()
                .enumerate()
            {
                labels.push(match value {
                    1.0 => true,
                    0.0 => false,
                    _ => return Err(not_binary(row, value.to_string())),
                });
            }
        }
        other => {
            return Err(ClassifierError::NotNumeric {
                path: path.to_path_buf(),
                column: column.to_owned(),
                data_type: other.to_string(),
            });
        }
    }
    Ok(labels)
}
