//! `MetricsTable`: registry columns into one matrix, unstable rows dropped and counted, and
//! errors that name the column.

mod dataset_synthetic;

use std::path::Path;

use graspx::dataset::{DatasetError, MetricsTable};
use graspx::vocabulary::registry::{self, MetricGroup};

#[test]
fn unstable_rows_are_dropped_and_counted() {
    let rows = 500;
    let batch = dataset_synthetic::metrics_batch(rows, 1);
    let table = MetricsTable::from_batch(&batch, Path::new("m.parquet")).unwrap();
    let unstable = (0..rows)
        .filter(|r| r % dataset_synthetic::UNSTABLE_EVERY == 7)
        .count();
    assert_eq!(table.unstable_dropped, unstable);
    assert_eq!(table.rows(), rows - unstable);
    assert_eq!(
        table.features.dim(),
        (rows - unstable, registry::COLUMN_COUNT)
    );
    assert!(table.features.iter().all(|v| v.is_finite()));
    assert_eq!(table.groups(), MetricGroup::ALL.to_vec());
    assert_eq!(table.strata_names.len(), 4);
}

#[test]
fn group_columns_follow_the_registry() {
    let batch = dataset_synthetic::metrics_batch(60, 1);
    let table = MetricsTable::from_batch(&batch, Path::new("m.parquet")).unwrap();
    let indices = table
        .column_indices(&[MetricGroup::ObjSize, MetricGroup::ObjPos])
        .unwrap();
    let names: Vec<&str> = indices.iter().map(|&i| table.columns[i].name).collect();
    assert_eq!(
        names,
        [
            "obj_pos.x",
            "obj_pos.y",
            "obj_pos.z",
            "obj_size.x",
            "obj_size.y",
            "obj_size.z"
        ]
    );
}

#[test]
fn a_missing_group_and_a_non_finite_stable_value_are_reported_by_name() {
    let batch = dataset_synthetic::metrics_batch(60, 1);
    let without: Vec<usize> = (0..batch.num_columns())
        .filter(|&i| !batch.schema().field(i).name().starts_with("gravity."))
        .collect();
    let table = MetricsTable::from_batch(&batch.project(&without).unwrap(), Path::new("m.parquet"))
        .unwrap();
    let error = table.column_indices(&[MetricGroup::Gravity]).unwrap_err();
    assert!(matches!(
        error,
        DatasetError::MissingGroup {
            group: MetricGroup::Gravity,
            ..
        }
    ));
    assert!(error.to_string().contains("[extract] groups"), "{error}");
    assert!(!table.groups().contains(&MetricGroup::Gravity));

    // Mark the NaN rows stable: now they must be reported.
    let mut columns = batch.columns().to_vec();
    let unstable = batch.schema().index_of("unstable").unwrap();
    columns[unstable] = std::sync::Arc::new(arrow::array::BooleanArray::from(vec![false; 60]));
    let all_stable = arrow::array::RecordBatch::try_new(batch.schema(), columns).unwrap();
    let error = MetricsTable::from_batch(&all_stable, Path::new("m.parquet")).unwrap_err();
    let text = error.to_string();
    assert!(
        text.contains("finger_pos_proximal.f1_x") && text.contains("row 7"),
        "{text}"
    );
}

#[test]
fn a_missing_label_and_an_empty_metric_cell_are_located_table_errors() {
    let batch = dataset_synthetic::metrics_batch(60, 1);
    let without: Vec<usize> = (0..batch.num_columns())
        .filter(|&i| batch.schema().field(i).name() != "success")
        .collect();
    let error = MetricsTable::from_batch(&batch.project(&without).unwrap(), Path::new("m.parquet"))
        .unwrap_err();
    assert!(matches!(error, DatasetError::Table(_)), "{error}");
    let text = error.to_string();
    assert!(
        text.starts_with("m.parquet: column `success` is missing (found: "),
        "{text}"
    );
    assert!(text.contains("graspx run --force"), "{text}");

    let mut columns = batch.columns().to_vec();
    let metric = batch.schema().index_of("obj_pos.x").unwrap();
    let mut values: Vec<Option<f64>> = vec![Some(0.0); 60];
    values[3] = None;
    columns[metric] = std::sync::Arc::new(arrow::array::Float64Array::from(values));
    let schema = arrow::datatypes::Schema::new(
        batch
            .schema()
            .fields()
            .iter()
            .map(|f| f.as_ref().clone().with_nullable(true))
            .collect::<Vec<_>>(),
    );
    let holed = arrow::array::RecordBatch::try_new(std::sync::Arc::new(schema), columns).unwrap();
    let text = MetricsTable::from_batch(&holed, Path::new("m.parquet"))
        .unwrap_err()
        .to_string();
    assert_eq!(
        text,
        "m.parquet: column `obj_pos.x` is empty (null) in row 3; it must always have a value"
    );
}
