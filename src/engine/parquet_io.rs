//! Parquet and Arrow-schema I/O with fixed writer settings, so the same batches always give
//! the same bytes (cache artifacts can be compared and hashed) and files open in pyarrow,
//! pandas, polars and DuckDB.
//!
//! Writer settings: ZSTD level 3, row groups of [`ROW_GROUP_ROWS`] rows, page statistics,
//! `created_by = "graspx <version>"`, no extra key-value metadata and no timestamps. Only
//! working files that never reach a published artifact may carry key-value metadata
//! ([`write_parquet_atomic_with_metadata`], e.g. what cached attempts cost to simulate); it is
//! read back apart from the rows ([`read_parquet_with_metadata`]).

use std::collections::BTreeMap;
use std::fs::File;
use std::path::Path;
use std::sync::Arc;

use arrow::datatypes::{Schema, SchemaRef};
use arrow::record_batch::{RecordBatch, RecordBatchReader};
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::{EnabledStatistics, WriterProperties, WriterVersion};
use serde_json::{Value, json};

use super::atomic::write_atomic_with;
use super::error::EngineError;

/// Rows per Parquet row group: a function of row count only, never of batch boundaries.
pub const ROW_GROUP_ROWS: usize = 65_536;

const ZSTD_LEVEL: i32 = 3;
const READ_BATCH_ROWS: usize = 8_192;

/// The `created_by` string written into every file.
pub fn created_by() -> String {
    format!("graspx {}", env!("CARGO_PKG_VERSION"))
}

fn writer_properties(
    metadata: Option<Vec<KeyValue>>,
) -> Result<WriterProperties, parquet::errors::ParquetError> {
    Ok(WriterProperties::builder()
        .set_writer_version(WriterVersion::PARQUET_1_0)
        .set_compression(Compression::ZSTD(ZstdLevel::try_new(ZSTD_LEVEL)?))
        .set_max_row_group_row_count(Some(ROW_GROUP_ROWS))
        .set_max_row_group_bytes(None)
        .set_statistics_enabled(EnabledStatistics::Page)
        .set_created_by(created_by())
        .set_key_value_metadata(metadata)
        .build())
}

/// Writes `batches` (all with schema `schema`) to `path` atomically and returns the row count.
/// On any error no file appears under `path` (an existing file there is left untouched).
pub fn write_parquet_atomic(
    path: &Path,
    schema: &SchemaRef,
    batches: &[RecordBatch],
) -> Result<u64, EngineError> {
    write_parquet(path, schema, batches, None)
}

/// [`write_parquet_atomic`] with file key-value `metadata`: for working files only (a cache),
/// never for a published artifact, whose bytes must depend on its rows alone.
pub fn write_parquet_atomic_with_metadata(
    path: &Path,
    schema: &SchemaRef,
    batches: &[RecordBatch],
    metadata: &BTreeMap<String, String>,
) -> Result<u64, EngineError> {
    let pairs = metadata
        .iter()
        .map(|(key, value)| KeyValue::new(key.clone(), value.clone()))
        .collect();
    write_parquet(path, schema, batches, Some(pairs))
}

fn write_parquet(
    path: &Path,
    schema: &SchemaRef,
    batches: &[RecordBatch],
    metadata: Option<Vec<KeyValue>>,
) -> Result<u64, EngineError> {
    let parquet_err = |error| EngineError::Parquet {
        path: path.to_path_buf(),
        error,
    };
    let props = writer_properties(metadata).map_err(parquet_err)?;
    let mut rows = 0u64;
    write_atomic_with(path, |file| {
        let mut writer =
            ArrowWriter::try_new(file, Arc::clone(schema), Some(props)).map_err(parquet_err)?;
        for batch in batches {
            if batch.schema().as_ref() != schema.as_ref() {
                return Err(EngineError::SchemaMismatch {
                    path: path.to_path_buf(),
                    expected: describe_schema(schema),
                    found: describe_schema(&batch.schema()),
                });
            }
            writer.write(batch).map_err(parquet_err)?;
            rows += batch.num_rows() as u64;
        }
        writer.close().map_err(parquet_err)?;
        Ok(())
    })?;
    Ok(rows)
}

/// Reads a whole Parquet file into one batch (zero rows if the file has none).
pub fn read_parquet(path: &Path) -> Result<RecordBatch, EngineError> {
    read_parquet_with_metadata(path).map(|(batch, _)| batch)
}

/// Reads a whole Parquet file into one batch and its key-value metadata apart: the batch's
/// schema carries none of it, so rows read from a working file write out without it.
pub fn read_parquet_with_metadata(
    path: &Path,
) -> Result<(RecordBatch, BTreeMap<String, String>), EngineError> {
    let parquet_err = |error| EngineError::Parquet {
        path: path.to_path_buf(),
        error,
    };
    let file = File::open(path).map_err(|e| EngineError::io("open", path, e))?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(file).map_err(parquet_err)?;
    let metadata: BTreeMap<String, String> = builder
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .into_iter()
        .flatten()
        .filter(|pair| pair.key != ARROW_SCHEMA_KEY)
        .filter_map(|pair| Some((pair.key.clone(), pair.value.clone()?)))
        .collect();
    let reader = builder
        .with_batch_size(READ_BATCH_ROWS)
        .build()
        .map_err(parquet_err)?;
    let arrow_err = |error| EngineError::Arrow {
        path: path.to_path_buf(),
        error,
    };
    let schema = reader.schema();
    let batches = reader.collect::<Result<Vec<_>, _>>().map_err(arrow_err)?;
    let batch = arrow::compute::concat_batches(&schema, &batches).map_err(arrow_err)?;
    if metadata.is_empty() {
        return Ok((batch, metadata));
    }
    // The reader copies the key-value pairs into the schema; the rows must not carry them.
    let bare = Arc::new(Schema::new(schema.fields().clone()));
    let batch = batch.with_schema(bare).map_err(arrow_err)?;
    Ok((batch, metadata))
}

/// The key under which the Arrow writer stores the schema itself.
const ARROW_SCHEMA_KEY: &str = "ARROW:schema";

/// The schema as pretty JSON: `{"fields": [{"name", "data_type", "nullable", "metadata"}],
/// "metadata": {}}` with metadata keys sorted; `data_type` is Arrow's display form
/// (e.g. `Float64`, `List(Int64)`), which spells out nested fields.
pub fn schema_to_json(schema: &Schema) -> String {
    let fields: Vec<Value> = schema
        .fields()
        .iter()
        .map(|field| {
            json!({
                "name": field.name(),
                "data_type": field.data_type().to_string(),
                "nullable": field.is_nullable(),
                "metadata": sorted(field.metadata().iter()),
            })
        })
        .collect();
    let document = json!({
        "fields": fields,
        "metadata": sorted(schema.metadata.iter()),
    });
    let mut text = serde_json::to_string_pretty(&document).unwrap_or_default();
    text.push('\n');
    text
}

fn sorted<'a>(entries: impl Iterator<Item = (&'a String, &'a String)>) -> BTreeMap<String, String> {
    entries.map(|(k, v)| (k.clone(), v.clone())).collect()
}

fn describe_schema(schema: &Schema) -> String {
    let fields: Vec<String> = schema
        .fields()
        .iter()
        .map(|f| {
            let null = if f.is_nullable() { "" } else { " not null" };
            format!("{}: {}{null}", f.name(), f.data_type())
        })
        .collect();
    format!("[{}]", fields.join(", "))
}
