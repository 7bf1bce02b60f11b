//! Parquet and Arrow-schema I/O with fixed writer settings, so the same batches always give
//! the same bytes (cache artifacts can be compared and hashed) and files open in pyarrow,
//! pandas, polars and DuckDB.
//!
//! Writer settings: ZSTD level 3, row groups of [`ROW_GROUP_ROWS`] rows, page statistics,
//! `created_by = "graspx <version>"`, no extra key-value metadata and no timestamps.

use std::collections::BTreeMap;
use std::fs::File;
use std::path::Path;
use std::sync::Arc;

use arrow::datatypes::{Schema, SchemaRef};
use arrow::record_batch::{RecordBatch, RecordBatchReader};
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::basic::{Compression, ZstdLevel};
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

fn writer_properties() -> Result<WriterProperties, parquet::errors::ParquetError> {
    Ok(WriterProperties::builder()
        .set_writer_version(WriterVersion::PARQUET_1_0)
        .set_compression(Compression::ZSTD(ZstdLevel::try_new(ZSTD_LEVEL)?))
        .set_max_row_group_row_count(Some(ROW_GROUP_ROWS))
        .set_max_row_group_bytes(None)
        .set_statistics_enabled(EnabledStatistics::Page)
        .set_created_by(created_by())
        .set_key_value_metadata(None)
        .build())
}

/// Writes `batches` (all with schema `schema`) to `path` atomically and returns the row count.
/// On any error no file appears under `path` (an existing file there is left untouched).
pub fn write_parquet_atomic(
    path: &Path,
    schema: &SchemaRef,
    batches: &[RecordBatch],
) -> Result<u64, EngineError> {
    let parquet_err = |error| EngineError::Parquet {
        path: path.to_path_buf(),
        error,
    };
    let props = writer_properties().map_err(parquet_err)?;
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
    let parquet_err = |error| EngineError::Parquet {
        path: path.to_path_buf(),
        error,
    };
    let file = File::open(path).map_err(|e| EngineError::io("open", path, e))?;
    let reader = ParquetRecordBatchReaderBuilder::try_new(file)
        .map_err(parquet_err)?
        .with_batch_size(READ_BATCH_ROWS)
        .build()
        .map_err(parquet_err)?;
    let schema = reader.schema();
    let batches = reader
        .collect::<Result<Vec<_>, _>>()
        .map_err(|error| EngineError::Arrow {
            path: path.to_path_buf(),
            error,
        })?;
    arrow::compute::concat_batches(&schema, &batches).map_err(|error| EngineError::Arrow {
        path: path.to_path_buf(),
        error,
    })
}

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
