//! `feature_sets.parquet`: the named group sets each selection run found (`<run>.<role>`),
//! which the noise stage perturbs and evaluate reports.

use std::sync::Arc;

use arrow::array::RecordBatch;
use arrow::datatypes::{Schema, SchemaRef};
use arrow::error::ArrowError;

use super::{FEATURE_SETS_FILE, join_groups, metric_count, split_groups};
use crate::engine::columns::{Artifact, strings, u32_field, u32s, utf8_field};
use crate::engine::table::{Table, TableError};
use crate::manifest::{SelectRun, SetRole};
use crate::vocabulary::registry::MetricGroup;

/// A named group set the selection found.
#[derive(Debug, Clone, PartialEq)]
pub struct FeatureSetRow {
    pub run: SelectRun,
    pub role: SetRole,
    pub groups: Vec<MetricGroup>,
}

impl FeatureSetRow {
    /// `<run>.<role>`.
    pub fn name(&self) -> String {
        format!("{}.{}", self.run, self.role)
    }

    pub fn group_count(&self) -> u32 {
        self.groups.len() as u32
    }

    pub fn metric_count(&self) -> u32 {
        metric_count(&self.groups)
    }
}

impl Artifact for FeatureSetRow {
    const FILE: &'static str = FEATURE_SETS_FILE;

    fn schema() -> SchemaRef {
        Arc::new(Schema::new(vec![
            utf8_field("name"),
            utf8_field("run"),
            utf8_field("role"),
            utf8_field("groups"),
            u32_field("group_count"),
            u32_field("metric_count"),
        ]))
    }

    fn to_batch(rows: &[Self]) -> Result<RecordBatch, ArrowError> {
        RecordBatch::try_new(
            Self::schema(),
            vec![
                strings(rows.iter().map(FeatureSetRow::name)),
                strings(rows.iter().map(|row| row.run.name())),
                strings(rows.iter().map(|row| row.role.name())),
                strings(rows.iter().map(|row| join_groups(&row.groups))),
                u32s(rows.iter().map(FeatureSetRow::group_count)),
                u32s(rows.iter().map(FeatureSetRow::metric_count)),
            ],
        )
    }

    /// The `name` column is derived (`<run>.<role>`); a row whose name disagrees is rejected.
    fn from_batch(file: &str, batch: &RecordBatch) -> Result<Vec<Self>, TableError> {
        let table = Table::new(file, batch);
        let (name, run, role, groups) = (
            table.strings("name")?,
            table.strings("run")?,
            table.strings("role")?,
            table.strings("groups")?,
        );
        (0..table.rows())
            .map(|row| {
                let set = FeatureSetRow {
                    run: run.parse(row)?,
                    role: role.parse(row)?,
                    groups: split_groups(&groups, row)?,
                };
                let stored = name.get(row)?;
                if stored != set.name() {
                    return Err(name.invalid(
                        row,
                        format!(
                            "{stored:?} is not `<run>.<role>` ({:?}); re-run the select stage (`graspx run --force select`)",
                            set.name()
                        ),
                    ));
                }
                Ok(set)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_support::{round_trip, with_strings};
    use super::*;

    fn rows() -> Vec<FeatureSetRow> {
        vec![
            FeatureSetRow {
                run: SelectRun::AllGroups,
                role: SetRole::Reduced,
                groups: vec![MetricGroup::ObjPos, MetricGroup::ObjSize],
            },
            FeatureSetRow {
                run: SelectRun::WithoutRangefinders,
                role: SetRole::EliminatedFirst,
                groups: vec![MetricGroup::Gravity],
            },
        ]
    }

    #[test]
    fn rows_survive_a_round_trip() {
        round_trip(&rows());
        assert_eq!(rows()[1].name(), "without_rangefinders.eliminated_first");
    }

    #[test]
    fn a_wrong_role_is_located() {
        let batch = with_strings(&rows(), "role", &["reduced", "forwards"]);
        let error = FeatureSetRow::from_batch("feature_sets.parquet", &batch)
            .unwrap_err()
            .to_string();
        assert!(
            error.starts_with(
                "feature_sets.parquet: column `role`, row 1: unknown feature set role \"forwards\""
            ) && error.contains("did you mean \"forward\"?"),
            "{error}"
        );
    }
}
