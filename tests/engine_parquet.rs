//! Parquet helpers: deterministic bytes, atomic writes, round trips, schema JSON, and
//! readability by pyarrow (when installed).

mod support;

use std::collections::HashMap;
use std::path::Path;
use std::process::Command;
use std::sync::Arc;

use arrow::array::{ArrayRef, BooleanArray, Float64Array, Int64Array, ListArray, StringArray};
use arrow::datatypes::{DataType, Field, Float64Type, Schema, SchemaRef};
use arrow::record_batch::RecordBatch;
use graspx::engine::EngineError;
use graspx::engine::parquet_io::{
    read_parquet, read_parquet_with_metadata, schema_to_json, write_parquet_atomic,
    write_parquet_atomic_with_metadata,
};
use parquet::file::reader::{FileReader, SerializedFileReader};

fn schema() -> SchemaRef {
    let mut unit = HashMap::new();
    unit.insert("unit".to_owned(), "m".to_owned());
    unit.insert("frame".to_owned(), "palm".to_owned());
    Arc::new(Schema::new(vec![
        Field::new("episode", DataType::Int64, false),
        Field::new("distance", DataType::Float64, true).with_metadata(unit),
        Field::new("shape", DataType::Utf8, false),
        Field::new("success", DataType::Boolean, false),
        Field::new(
            "forces",
            DataType::List(Arc::new(Field::new("item", DataType::Float64, true))),
            true,
        ),
    ]))
}

fn batch(start: i64, rows: i64) -> RecordBatch {
    let episodes: Vec<i64> = (start..start + rows).collect();
    let columns: Vec<ArrayRef> = vec![
        Arc::new(Int64Array::from(episodes.clone())),
        Arc::new(Float64Array::from(
            episodes
                .iter()
                .map(|e| (e % 5 != 0).then_some(*e as f64 * 0.001))
                .collect::<Vec<_>>(),
        )),
        Arc::new(StringArray::from(
            episodes
                .iter()
                .map(|e| ["cube", "sphere", "cylinder"][(*e % 3) as usize])
                .collect::<Vec<_>>(),
        )),
        Arc::new(BooleanArray::from(
            episodes.iter().map(|e| e % 2 == 0).collect::<Vec<_>>(),
        )),
        Arc::new(ListArray::from_iter_primitive::<Float64Type, _, _>(
            episodes
                .iter()
                .map(|e| Some(vec![Some(*e as f64), Some(0.5)])),
        )),
    ];
    RecordBatch::try_new(schema(), columns).unwrap()
}

fn dir_names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn same_batches_give_identical_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let batches = [batch(0, 300), batch(300, 200)];
    let a = dir.path().join("a.parquet");
    let b = dir.path().join("sub/b.parquet");
    assert_eq!(write_parquet_atomic(&a, &schema(), &batches).unwrap(), 500);
    write_parquet_atomic(&b, &schema(), &batches).unwrap();
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}

#[test]
fn round_trip_preserves_data_schema_and_created_by() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("episodes.parquet");
    write_parquet_atomic(&path, &schema(), &[batch(0, 10), batch(10, 5)]).unwrap();
    let read = read_parquet(&path).unwrap();
    assert_eq!(read, batch(0, 15));
    assert_eq!(read.schema(), schema());

    let reader = SerializedFileReader::new(std::fs::File::open(&path).unwrap()).unwrap();
    let meta = reader.metadata().file_metadata();
    assert_eq!(
        meta.created_by(),
        Some(format!("graspx {}", env!("CARGO_PKG_VERSION")).as_str())
    );
    assert_eq!(meta.num_rows(), 15);
}

#[test]
fn key_value_metadata_is_read_apart_from_the_rows_which_write_out_without_it() {
    let dir = tempfile::tempdir().unwrap();
    let working = dir.path().join("attempts.parquet");
    let metadata = std::collections::BTreeMap::from([("graspx.cost".to_owned(), "{}".to_owned())]);
    write_parquet_atomic_with_metadata(&working, &schema(), &[batch(0, 10)], &metadata).unwrap();
    let (read, found) = read_parquet_with_metadata(&working).unwrap();
    assert_eq!(found, metadata);
    assert_eq!(read.schema(), schema(), "the rows carry no metadata");
    assert_eq!(read_parquet(&working).unwrap().schema(), schema());
    // Written on as a published file would be: the same bytes as rows that never had any.
    let (published, plain) = (dir.path().join("a.parquet"), dir.path().join("b.parquet"));
    write_parquet_atomic(&published, &schema(), &[read]).unwrap();
    write_parquet_atomic(&plain, &schema(), &[batch(0, 10)]).unwrap();
    assert_eq!(
        std::fs::read(&published).unwrap(),
        std::fs::read(&plain).unwrap()
    );
    assert!(read_parquet_with_metadata(&plain).unwrap().1.is_empty());
}

#[test]
fn zero_batches_write_an_empty_table_with_its_schema() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("empty.parquet");
    assert_eq!(write_parquet_atomic(&path, &schema(), &[]).unwrap(), 0);
    let read = read_parquet(&path).unwrap();
    assert_eq!(read.num_rows(), 0);
    assert_eq!(read.schema(), schema());
}

#[test]
fn failed_write_leaves_no_file_under_the_final_name() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("episodes.parquet");
    let other = Arc::new(Schema::new(vec![Field::new("x", DataType::Int64, false)]));
    let wrong = RecordBatch::try_new(
        Arc::clone(&other),
        vec![Arc::new(Int64Array::from(vec![1, 2]))],
    )
    .unwrap();

    let err = write_parquet_atomic(&path, &schema(), &[batch(0, 100), wrong.clone()]).unwrap_err();
    assert!(matches!(err, EngineError::SchemaMismatch { .. }), "{err}");
    assert!(err.to_string().contains("episodes.parquet"), "{err}");
    assert!(
        dir_names(dir.path()).is_empty(),
        "{:?}",
        dir_names(dir.path())
    );

    write_parquet_atomic(&path, &schema(), &[batch(0, 3)]).unwrap();
    let before = std::fs::read(&path).unwrap();
    assert!(write_parquet_atomic(&path, &schema(), &[batch(0, 50), wrong]).is_err());
    assert_eq!(std::fs::read(&path).unwrap(), before);
    assert_eq!(dir_names(dir.path()), vec!["episodes.parquet".to_owned()]);
}

#[test]
fn reading_a_missing_or_corrupt_file_names_it() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nope.parquet");
    let err = read_parquet(&missing).unwrap_err();
    assert!(err.to_string().contains("nope.parquet"), "{err}");
    let corrupt = dir.path().join("bad.parquet");
    std::fs::write(&corrupt, b"not parquet at all").unwrap();
    let err = read_parquet(&corrupt).unwrap_err();
    assert!(err.to_string().contains("bad.parquet"), "{err}");
}

#[test]
fn schema_json_is_deterministic_and_complete() {
    let expected = r#"{
  "fields": [
    {
      "data_type": "Int64",
      "metadata": {},
      "name": "episode",
      "nullable": false
    },
    {
      "data_type": "Float64",
      "metadata": {
        "frame": "palm",
        "unit": "m"
      },
      "name": "distance",
      "nullable": true
    },
    {
      "data_type": "Utf8",
      "metadata": {},
      "name": "shape",
      "nullable": false
    },
    {
      "data_type": "Boolean",
      "metadata": {},
      "name": "success",
      "nullable": false
    },
    {
      "data_type": "List(Float64)",
      "metadata": {},
      "name": "forces",
      "nullable": true
    }
  ],
  "metadata": {}
}
"#;
    assert_eq!(schema_to_json(&schema()), expected);
}

#[test]
fn pyarrow_reads_the_files() {
    let Some(python) = support::python_with("pyarrow.parquet") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("episodes.parquet");
    write_parquet_atomic(&path, &schema(), &[batch(0, 1000), batch(1000, 234)]).unwrap();
    let script = r#"
import sys, pyarrow.parquet as pq
t = pq.read_table(sys.argv[1])
assert t.num_rows == 1234, t.num_rows
assert t.column_names == ["episode", "distance", "shape", "success", "forces"], t.column_names
assert sum(t.column("episode").to_pylist()) == sum(range(1234))
assert t.column("distance").null_count == 247
assert t.column("shape").to_pylist()[:3] == ["cube", "sphere", "cylinder"]
assert t.column("forces").to_pylist()[2] == [2.0, 0.5]
assert t.schema.field("distance").metadata == {b"unit": b"m", b"frame": b"palm"}
meta = pq.ParquetFile(sys.argv[1]).metadata
assert meta.created_by.startswith("graspx "), meta.created_by
print("ok")
"#;
    let output = Command::new(&python)
        .args(["-c", script, path.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "pyarrow failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert_eq!(String::from_utf8_lossy(&output.stdout).trim(), "ok");
}
