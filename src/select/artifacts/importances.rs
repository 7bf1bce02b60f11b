//! `importances.parquet`: each column's mean impurity decrease in the forests of a run's
//! `reduced` and `forward` sets.

use std::sync::Arc;

use arrow::array::RecordBatch;
use arrow::datatypes::{Schema, SchemaRef};
use arrow::error::ArrowError;

use super::IMPORTANCES_FILE;
use crate::engine::columns::{Artifact, f64_field, f64s, strings, utf8_field};
use crate::engine::table::{Table, TableError};
use crate::manifest::{SelectRun, SetRole};
use crate::vocabulary::registry::MetricGroup;

/// One column's mean impurity decrease in a named set's forests.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportanceRow {
    pub run: SelectRun,
    pub role: SetRole,
    /// A column of `group` (the registry's name).
    pub column: &'static str,
    pub group: MetricGroup,
    pub importance: f64,
}

impl Artifact for ImportanceRow {
    const FILE: &'static str = IMPORTANCES_FILE;

    fn schema() -> SchemaRef {
        Arc::new(Schema::new(vec![
            utf8_field("run"),
            utf8_field("role"),
            utf8_field("column"),
            utf8_field("group"),
            f64_field("importance"),
        ]))
    }

    fn to_batch(rows: &[Self]) -> Result<RecordBatch, ArrowError> {
        RecordBatch::try_new(
            Self::schema(),
            vec![
                strings(rows.iter().map(|row| row.run.name())),
                strings(rows.iter().map(|row| row.role.name())),
                strings(rows.iter().map(|row| row.column)),
                strings(rows.iter().map(|row| row.group.name())),
                f64s(rows.iter().map(|row| row.importance)),
            ],
        )
    }

    /// A column that is not one of its group's registry columns is a located error.
    fn from_batch(file: &str, batch: &RecordBatch) -> Result<Vec<Self>, TableError> {
        let table = Table::new(file, batch);
        let (run, role, column, group, importance) = (
            table.strings("run")?,
            table.strings("role")?,
            table.strings("column")?,
            table.strings("group")?,
            table.f64s("importance")?,
        );
        (0..table.rows())
            .map(|row| {
                let group: MetricGroup = group.parse(row)?;
                let name = column.get(row)?;
                let known = group.columns().iter().find(|c| c.name == name).ok_or_else(|| {
                    column.invalid(
                        row,
                        format!(
                            "{name:?} is not a column of group {group} (its columns: {}); re-run the select stage (`graspx run --force select`)",
                            group.columns().iter().map(|c| c.name).collect::<Vec<_>>().join(", ")
                        ),
                    )
                })?;
                Ok(ImportanceRow {
                    run: run.parse(row)?,
                    role: role.parse(row)?,
                    column: known.name,
                    group,
                    importance: importance.get(row)?,
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_support::{round_trip, with_strings};
    use super::*;

    fn rows() -> Vec<ImportanceRow> {
        let group = MetricGroup::ObjPos;
        group
            .columns()
            .iter()
            .map(|column| ImportanceRow {
                run: SelectRun::WithoutRangefinders,
                role: SetRole::Forward,
                column: column.name,
                group,
                importance: 0.25,
            })
            .collect()
    }

    #[test]
    fn rows_survive_a_round_trip() {
        round_trip(&rows());
    }

    #[test]
    fn a_column_of_another_group_is_located() {
        let rows = rows();
        let mut columns: Vec<&str> = rows.iter().map(|row| row.column).collect();
        columns[1] = "obj_size.x";
        let batch = with_strings(&rows, "column", &columns);
        let error = ImportanceRow::from_batch("importances.parquet", &batch)
            .unwrap_err()
            .to_string();
        assert!(
            error.starts_with("importances.parquet: column `column`, row 1: \"obj_size.x\" is not a column of group obj_pos"),
            "{error}"
        );
    }
}
