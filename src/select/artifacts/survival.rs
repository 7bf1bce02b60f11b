//! `survival.parquet`: per run and group, how the group fared over every search seed.

use std::sync::Arc;

use arrow::array::RecordBatch;
use arrow::datatypes::{Schema, SchemaRef};
use arrow::error::ArrowError;

use super::SURVIVAL_FILE;
use crate::engine::columns::{
    Artifact, bool_field, bools, f64_field, f64s, strings, u32_field, u32s, utf8_field,
};
use crate::engine::table::{Table, TableError};
use crate::manifest::SelectRun;
use crate::vocabulary::registry::MetricGroup;

/// How one group fared in one run's searches, over every search seed.
#[derive(Debug, Clone, PartialEq)]
pub struct SurvivalRow {
    pub run: SelectRun,
    pub group: MetricGroup,
    /// Whether `[select] rangefinder_groups` lists it.
    pub rangefinder: bool,
    /// Searches (search seeds) of the run.
    pub seeds: u32,
    /// Searches whose 3-group set holds the group.
    pub in_reduced: u32,
    /// Searches whose forward-selection result holds it.
    pub in_forward: u32,
    /// Per search seed, the smallest kept set of the elimination that still held it (its
    /// size; 1 = the last group left). Stored comma-joined.
    pub survived_to: Vec<u32>,
}

impl SurvivalRow {
    /// The mean of `survived_to` (0 without seeds).
    pub fn mean_survived_to(&self) -> f64 {
        let sum: u32 = self.survived_to.iter().sum();
        f64::from(sum) / self.survived_to.len().max(1) as f64
    }

    /// `survived_to` as stored: comma-joined.
    fn survived_to_text(&self) -> String {
        self.survived_to
            .iter()
            .map(u32::to_string)
            .collect::<Vec<_>>()
            .join(",")
    }
}

impl Artifact for SurvivalRow {
    const FILE: &'static str = SURVIVAL_FILE;

    fn schema() -> SchemaRef {
        Arc::new(Schema::new(vec![
            utf8_field("run"),
            utf8_field("group"),
            bool_field("rangefinder"),
            u32_field("seeds"),
            u32_field("in_reduced"),
            u32_field("in_forward"),
            utf8_field("survived_to"),
            f64_field("mean_survived_to"),
        ]))
    }

    fn to_batch(rows: &[Self]) -> Result<RecordBatch, ArrowError> {
        RecordBatch::try_new(
            Self::schema(),
            vec![
                strings(rows.iter().map(|row| row.run.name())),
                strings(rows.iter().map(|row| row.group.name())),
                bools(rows.iter().map(|row| row.rangefinder)),
                u32s(rows.iter().map(|row| row.seeds)),
                u32s(rows.iter().map(|row| row.in_reduced)),
                u32s(rows.iter().map(|row| row.in_forward)),
                strings(rows.iter().map(SurvivalRow::survived_to_text)),
                f64s(rows.iter().map(SurvivalRow::mean_survived_to)),
            ],
        )
    }

    fn from_batch(file: &str, batch: &RecordBatch) -> Result<Vec<Self>, TableError> {
        let table = Table::new(file, batch);
        let (run, group, rangefinder, seeds) = (
            table.strings("run")?,
            table.strings("group")?,
            table.bools("rangefinder")?,
            table.u32s("seeds")?,
        );
        let (in_reduced, in_forward, survived_to) = (
            table.u32s("in_reduced")?,
            table.u32s("in_forward")?,
            table.strings("survived_to")?,
        );
        (0..table.rows())
            .map(|row| {
                let text = survived_to.get(row)?;
                let sizes = text
                    .split(',')
                    .filter(|size| !size.is_empty())
                    .map(|size| {
                        size.parse::<u32>().map_err(|_| {
                            survived_to.invalid(
                                row,
                                format!("{size:?} in {text:?} is not a set size (comma-separated whole numbers expected)"),
                            )
                        })
                    })
                    .collect::<Result<_, _>>()?;
                Ok(SurvivalRow {
                    run: run.parse(row)?,
                    group: group.parse(row)?,
                    rangefinder: rangefinder.get(row)?,
                    seeds: seeds.get(row)?,
                    in_reduced: in_reduced.get(row)?,
                    in_forward: in_forward.get(row)?,
                    survived_to: sizes,
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_support::{round_trip, with_strings};
    use super::*;

    fn rows() -> Vec<SurvivalRow> {
        vec![SurvivalRow {
            run: SelectRun::AllGroups,
            group: MetricGroup::RangeDistal,
            rangefinder: true,
            seeds: 3,
            in_reduced: 2,
            in_forward: 1,
            survived_to: vec![1, 3, 2],
        }]
    }

    #[test]
    fn rows_survive_a_round_trip() {
        round_trip(&rows());
        assert_eq!(rows()[0].mean_survived_to(), 2.0);
    }

    #[test]
    fn a_wrong_run_is_located() {
        let batch = with_strings(&rows(), "run", &["all_group"]);
        let error = SurvivalRow::from_batch("survival.parquet", &batch)
            .unwrap_err()
            .to_string();
        assert!(
            error.starts_with(
                "survival.parquet: column `run`, row 0: unknown select run \"all_group\""
            ) && error.contains("did you mean \"all_groups\"?"),
            "{error}"
        );
    }
}
