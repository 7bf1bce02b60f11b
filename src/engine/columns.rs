//! The writing side of an artifact: field and column builders, and the [`Artifact`] trait that
//! ties one row type to its file name, Arrow schema, writer and reader.
//!
//! Each artifact module (e.g. `select::artifacts::selection`) implements [`Artifact`] once, so
//! the stage that writes a file and every stage or test that reads it share one row type; the
//! readers go through [`super::table::Table`] and report located [`TableError`]s.

use std::path::Path;
use std::sync::Arc;

use arrow::array::{
    ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray, UInt32Array, UInt64Array,
};
use arrow::datatypes::{DataType, Field, SchemaRef};
use arrow::error::ArrowError;

use super::table::TableError;

/// One artifact: its rows, file name, schema, writer and reader.
pub trait Artifact: Sized {
    /// The file name under the stage's output directory.
    const FILE: &'static str;

    /// The published schema (also committed under `schemas/`).
    fn schema() -> SchemaRef;

    /// `rows` as one batch of [`Artifact::schema`].
    fn to_batch(rows: &[Self]) -> Result<RecordBatch, ArrowError>;

    /// The rows of `batch`; `file` names the table in errors.
    fn from_batch(file: &str, batch: &RecordBatch) -> Result<Vec<Self>, TableError>;

    /// The rows of the Parquet file at `path` (errors name the path).
    fn read(path: &Path) -> anyhow::Result<Vec<Self>> {
        let batch = super::parquet_io::read_parquet(path)?;
        Ok(Self::from_batch(&path.display().to_string(), &batch)?)
    }
}

/// A non-null Utf8 field.
pub fn utf8_field(name: &str) -> Field {
    Field::new(name, DataType::Utf8, false)
}

/// A nullable Utf8 field.
pub fn optional_utf8_field(name: &str) -> Field {
    Field::new(name, DataType::Utf8, true)
}

/// A non-null UInt32 field.
pub fn u32_field(name: &str) -> Field {
    Field::new(name, DataType::UInt32, false)
}

/// A non-null UInt64 field.
pub fn u64_field(name: &str) -> Field {
    Field::new(name, DataType::UInt64, false)
}

/// A non-null Float64 field.
pub fn f64_field(name: &str) -> Field {
    Field::new(name, DataType::Float64, false)
}

/// A nullable Float64 field.
pub fn optional_f64_field(name: &str) -> Field {
    Field::new(name, DataType::Float64, true)
}

/// A non-null Boolean field.
pub fn bool_field(name: &str) -> Field {
    Field::new(name, DataType::Boolean, false)
}

pub fn strings<S: AsRef<str>>(values: impl Iterator<Item = S>) -> ArrayRef {
    Arc::new(StringArray::from_iter_values(values))
}

pub fn optional_strings<S: AsRef<str>>(values: impl Iterator<Item = Option<S>>) -> ArrayRef {
    Arc::new(StringArray::from_iter(values))
}

pub fn u32s(values: impl Iterator<Item = u32>) -> ArrayRef {
    Arc::new(UInt32Array::from_iter_values(values))
}

pub fn u64s(values: impl Iterator<Item = u64>) -> ArrayRef {
    Arc::new(UInt64Array::from_iter_values(values))
}

pub fn f64s(values: impl Iterator<Item = f64>) -> ArrayRef {
    Arc::new(Float64Array::from_iter_values(values))
}

pub fn optional_f64s(values: impl Iterator<Item = Option<f64>>) -> ArrayRef {
    Arc::new(Float64Array::from_iter(values))
}

/// Non-null booleans (built from options so the array has no validity buffer, as before).
pub fn bools(values: impl Iterator<Item = bool>) -> ArrayRef {
    Arc::new(BooleanArray::from_iter(values.map(Some)))
}
