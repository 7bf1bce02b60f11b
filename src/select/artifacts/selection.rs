//! `selection.parquet`: one row per forest of the search (every candidate of every iteration,
//! both directions, every search seed and run).

use arrow::array::RecordBatch;
use arrow::datatypes::{Schema, SchemaRef};
use arrow::error::ArrowError;
use std::sync::Arc;

use super::{SELECTION_FILE, join_groups, metric_count, split_groups};
use crate::engine::columns::{
    Artifact, bool_field, bools, f64_field, f64s, optional_f64_field, optional_f64s,
    optional_strings, optional_utf8_field, strings, u32_field, u32s, utf8_field,
};
use crate::engine::table::{Table, TableError};
use crate::manifest::{CandidateScoring, SelectRun};
use crate::select::Direction;
use crate::vocabulary::registry::MetricGroup;

/// One forest of the search.
#[derive(Debug, Clone, PartialEq)]
pub struct SelectionRow {
    pub run: SelectRun,
    /// Which of `[select] search_seeds` searches (0 names the feature sets).
    pub search_seed: u32,
    pub direction: Direction,
    pub iteration: u32,
    /// The group removed (backward) or added (forward); `None` for the start set.
    pub candidate: Option<MetricGroup>,
    pub groups: Vec<MetricGroup>,
    /// What `auc` and `accuracy` were measured on (`[select] candidate_scoring`).
    pub scored_by: CandidateScoring,
    /// The score the search decided by.
    pub auc: f64,
    pub accuracy: f64,
    /// The same forest on the search split's test rows, which decide nothing.
    pub holdout_auc: Option<f64>,
    pub holdout_accuracy: Option<f64>,
    pub kept: bool,
}

impl SelectionRow {
    pub fn group_count(&self) -> u32 {
        self.groups.len() as u32
    }

    pub fn metric_count(&self) -> u32 {
        metric_count(&self.groups)
    }
}

impl Artifact for SelectionRow {
    const FILE: &'static str = SELECTION_FILE;

    fn schema() -> SchemaRef {
        Arc::new(Schema::new(vec![
            utf8_field("run"),
            u32_field("search_seed"),
            utf8_field("direction"),
            u32_field("iteration"),
            optional_utf8_field("candidate"),
            utf8_field("groups"),
            u32_field("group_count"),
            u32_field("metric_count"),
            utf8_field("scored_by"),
            f64_field("auc"),
            f64_field("accuracy"),
            optional_f64_field("holdout_auc"),
            optional_f64_field("holdout_accuracy"),
            bool_field("kept"),
        ]))
    }

    fn to_batch(rows: &[Self]) -> Result<RecordBatch, ArrowError> {
        RecordBatch::try_new(
            Self::schema(),
            vec![
                strings(rows.iter().map(|row| row.run.name())),
                u32s(rows.iter().map(|row| row.search_seed)),
                strings(rows.iter().map(|row| row.direction.name())),
                u32s(rows.iter().map(|row| row.iteration)),
                optional_strings(rows.iter().map(|row| row.candidate.map(MetricGroup::name))),
                strings(rows.iter().map(|row| join_groups(&row.groups))),
                u32s(rows.iter().map(SelectionRow::group_count)),
                u32s(rows.iter().map(SelectionRow::metric_count)),
                strings(rows.iter().map(|row| row.scored_by.name())),
                f64s(rows.iter().map(|row| row.auc)),
                f64s(rows.iter().map(|row| row.accuracy)),
                optional_f64s(rows.iter().map(|row| row.holdout_auc)),
                optional_f64s(rows.iter().map(|row| row.holdout_accuracy)),
                bools(rows.iter().map(|row| row.kept)),
            ],
        )
    }

    fn from_batch(file: &str, batch: &RecordBatch) -> Result<Vec<Self>, TableError> {
        let table = Table::new(file, batch);
        let (run, search_seed, direction, iteration) = (
            table.strings("run")?,
            table.u32s("search_seed")?,
            table.strings("direction")?,
            table.u32s("iteration")?,
        );
        let (candidate, groups, scored_by) = (
            table.strings("candidate")?,
            table.strings("groups")?,
            table.strings("scored_by")?,
        );
        let (auc, accuracy, holdout_auc, holdout_accuracy, kept) = (
            table.f64s("auc")?,
            table.f64s("accuracy")?,
            table.f64s("holdout_auc")?,
            table.f64s("holdout_accuracy")?,
            table.bools("kept")?,
        );
        (0..table.rows())
            .map(|row| {
                Ok(SelectionRow {
                    run: run.parse(row)?,
                    search_seed: search_seed.get(row)?,
                    direction: direction.parse(row)?,
                    iteration: iteration.get(row)?,
                    candidate: candidate.parse_optional(row)?,
                    groups: split_groups(&groups, row)?,
                    scored_by: scored_by.parse(row)?,
                    auc: auc.get(row)?,
                    accuracy: accuracy.get(row)?,
                    holdout_auc: holdout_auc.optional(row),
                    holdout_accuracy: holdout_accuracy.optional(row),
                    kept: kept.get(row)?,
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_support::{round_trip, with_strings};
    use super::*;

    fn rows() -> Vec<SelectionRow> {
        let row = SelectionRow {
            run: SelectRun::WithoutRangefinders,
            search_seed: 1,
            direction: Direction::Backward,
            iteration: 0,
            candidate: None,
            groups: vec![MetricGroup::ObjPos, MetricGroup::ObjSize],
            scored_by: CandidateScoring::OutOfBag,
            auc: 0.91,
            accuracy: 0.87,
            holdout_auc: Some(0.9),
            holdout_accuracy: Some(0.8),
            kept: true,
        };
        let second = SelectionRow {
            direction: Direction::Forward,
            candidate: Some(MetricGroup::ObjSize),
            holdout_auc: None,
            holdout_accuracy: None,
            kept: false,
            ..row.clone()
        };
        vec![row, second]
    }

    #[test]
    fn rows_survive_a_round_trip() {
        round_trip(&rows());
    }

    #[test]
    fn a_wrong_direction_is_located() {
        let batch = with_strings(&rows(), "direction", &["backward", "sideways"]);
        let error = SelectionRow::from_batch("selection.parquet", &batch)
            .unwrap_err()
            .to_string();
        assert!(
            error.starts_with("selection.parquet: column `direction`, row 1: unknown search direction \"sideways\""),
            "{error}"
        );
    }
}
