//! `margins.parquet`: every elimination step of every search, the removed group against the
//! runner-up (the best removal not chosen).

use std::sync::Arc;

use arrow::array::RecordBatch;
use arrow::datatypes::{Schema, SchemaRef};
use arrow::error::ArrowError;

use super::MARGINS_FILE;
use crate::engine::columns::{
    Artifact, f64_field, f64s, optional_f64_field, optional_f64s, strings, u32_field, u32s,
    utf8_field,
};
use crate::engine::table::{Table, TableError};
use crate::manifest::SelectRun;
use crate::vocabulary::registry::MetricGroup;

/// One elimination step of one search: the group removed against the runner-up.
#[derive(Debug, Clone, PartialEq)]
pub struct MarginRow {
    pub run: SelectRun,
    pub search_seed: u32,
    pub iteration: u32,
    /// Groups in the set before the step.
    pub groups_before: u32,
    /// The group removed: the set without it scored best.
    pub removed: MetricGroup,
    /// The search's score of the set without `removed`.
    pub removed_auc: f64,
    /// The group whose removal scored second best.
    pub runner_up: MetricGroup,
    pub runner_up_auc: f64,
    /// The same two candidates' AUC difference on the search's holdout rows.
    pub holdout_margin: Option<f64>,
}

impl MarginRow {
    /// How far the removed group's candidate led the runner-up.
    pub fn margin(&self) -> f64 {
        self.removed_auc - self.runner_up_auc
    }
}

impl Artifact for MarginRow {
    const FILE: &'static str = MARGINS_FILE;

    fn schema() -> SchemaRef {
        Arc::new(Schema::new(vec![
            utf8_field("run"),
            u32_field("search_seed"),
            u32_field("iteration"),
            u32_field("groups_before"),
            utf8_field("removed"),
            f64_field("removed_auc"),
            utf8_field("runner_up"),
            f64_field("runner_up_auc"),
            f64_field("margin"),
            optional_f64_field("holdout_margin"),
        ]))
    }

    fn to_batch(rows: &[Self]) -> Result<RecordBatch, ArrowError> {
        RecordBatch::try_new(
            Self::schema(),
            vec![
                strings(rows.iter().map(|row| row.run.name())),
                u32s(rows.iter().map(|row| row.search_seed)),
                u32s(rows.iter().map(|row| row.iteration)),
                u32s(rows.iter().map(|row| row.groups_before)),
                strings(rows.iter().map(|row| row.removed.name())),
                f64s(rows.iter().map(|row| row.removed_auc)),
                strings(rows.iter().map(|row| row.runner_up.name())),
                f64s(rows.iter().map(|row| row.runner_up_auc)),
                f64s(rows.iter().map(MarginRow::margin)),
                optional_f64s(rows.iter().map(|row| row.holdout_margin)),
            ],
        )
    }

    fn from_batch(file: &str, batch: &RecordBatch) -> Result<Vec<Self>, TableError> {
        let table = Table::new(file, batch);
        let (run, search_seed, iteration, groups_before) = (
            table.strings("run")?,
            table.u32s("search_seed")?,
            table.u32s("iteration")?,
            table.u32s("groups_before")?,
        );
        let (removed, removed_auc, runner_up, runner_up_auc, holdout_margin) = (
            table.strings("removed")?,
            table.f64s("removed_auc")?,
            table.strings("runner_up")?,
            table.f64s("runner_up_auc")?,
            table.f64s("holdout_margin")?,
        );
        (0..table.rows())
            .map(|row| {
                Ok(MarginRow {
                    run: run.parse(row)?,
                    search_seed: search_seed.get(row)?,
                    iteration: iteration.get(row)?,
                    groups_before: groups_before.get(row)?,
                    removed: removed.parse(row)?,
                    removed_auc: removed_auc.get(row)?,
                    runner_up: runner_up.parse(row)?,
                    runner_up_auc: runner_up_auc.get(row)?,
                    holdout_margin: holdout_margin.optional(row),
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_support::{round_trip, with_strings};
    use super::*;

    fn rows() -> Vec<MarginRow> {
        let row = MarginRow {
            run: SelectRun::WithoutRangefinders,
            search_seed: 0,
            iteration: 1,
            groups_before: 5,
            removed: MetricGroup::Gravity,
            removed_auc: 0.95,
            runner_up: MetricGroup::ObjPos,
            runner_up_auc: 0.94,
            holdout_margin: Some(-0.01),
        };
        vec![
            row.clone(),
            MarginRow {
                holdout_margin: None,
                ..row
            },
        ]
    }

    #[test]
    fn rows_survive_a_round_trip() {
        round_trip(&rows());
    }

    #[test]
    fn an_unknown_group_is_located() {
        let batch = with_strings(&rows(), "runner_up", &["obj_pos", "gravitation"]);
        let error = MarginRow::from_batch("margins.parquet", &batch)
            .unwrap_err()
            .to_string();
        assert!(
            error.starts_with("margins.parquet: column `runner_up`, row 1:"),
            "{error}"
        );
    }
}
