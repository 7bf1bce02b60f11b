//! `repeats.parquet`: one row per re-training of a kept set of search seed 0 (every
//! elimination step and the forward result), each on a fresh split.

use std::sync::Arc;

use arrow::array::RecordBatch;
use arrow::datatypes::{Schema, SchemaRef};
use arrow::error::ArrowError;

use super::{REPEATS_FILE, join_groups, metric_count, split_groups};
use crate::dataset::Confusion;
use crate::dataset::Score;
use crate::engine::columns::{
    Artifact, f64_field, f64s, strings, u32_field, u32s, u64_field, u64s, utf8_field,
};
use crate::engine::table::{Table, TableError};
use crate::manifest::SelectRun;
use crate::select::Direction;
use crate::vocabulary::registry::MetricGroup;

/// One re-training of a kept set; positive = success.
#[derive(Debug, Clone, PartialEq)]
pub struct RepeatRow {
    pub run: SelectRun,
    pub direction: Direction,
    pub iteration: u32,
    pub groups: Vec<MetricGroup>,
    pub repeat: u32,
    pub score: Score,
}

impl RepeatRow {
    pub fn group_count(&self) -> u32 {
        self.groups.len() as u32
    }

    pub fn metric_count(&self) -> u32 {
        metric_count(&self.groups)
    }
}

impl Artifact for RepeatRow {
    const FILE: &'static str = REPEATS_FILE;

    fn schema() -> SchemaRef {
        Arc::new(Schema::new(vec![
            utf8_field("run"),
            utf8_field("direction"),
            u32_field("iteration"),
            utf8_field("groups"),
            u32_field("group_count"),
            u32_field("metric_count"),
            u32_field("repeat"),
            f64_field("auc"),
            f64_field("accuracy"),
            u64_field("tp"),
            u64_field("fp"),
            u64_field("tn"),
            u64_field("fn"),
        ]))
    }

    fn to_batch(rows: &[Self]) -> Result<RecordBatch, ArrowError> {
        let confusion = |get: fn(&Confusion) -> u64| {
            u64s(rows.iter().map(move |row| get(&row.score.confusion)))
        };
        RecordBatch::try_new(
            Self::schema(),
            vec![
                strings(rows.iter().map(|row| row.run.name())),
                strings(rows.iter().map(|row| row.direction.name())),
                u32s(rows.iter().map(|row| row.iteration)),
                strings(rows.iter().map(|row| join_groups(&row.groups))),
                u32s(rows.iter().map(RepeatRow::group_count)),
                u32s(rows.iter().map(RepeatRow::metric_count)),
                u32s(rows.iter().map(|row| row.repeat)),
                f64s(rows.iter().map(|row| row.score.auc)),
                f64s(rows.iter().map(|row| row.score.accuracy)),
                confusion(|c| c.true_positive),
                confusion(|c| c.false_positive),
                confusion(|c| c.true_negative),
                confusion(|c| c.false_negative),
            ],
        )
    }

    fn from_batch(file: &str, batch: &RecordBatch) -> Result<Vec<Self>, TableError> {
        let table = Table::new(file, batch);
        let (run, direction, iteration, groups, repeat) = (
            table.strings("run")?,
            table.strings("direction")?,
            table.u32s("iteration")?,
            table.strings("groups")?,
            table.u32s("repeat")?,
        );
        let (auc, accuracy) = (table.f64s("auc")?, table.f64s("accuracy")?);
        let (tp, fp, tn, false_negatives) = (
            table.u64s("tp")?,
            table.u64s("fp")?,
            table.u64s("tn")?,
            table.u64s("fn")?,
        );
        (0..table.rows())
            .map(|row| {
                Ok(RepeatRow {
                    run: run.parse(row)?,
                    direction: direction.parse(row)?,
                    iteration: iteration.get(row)?,
                    groups: split_groups(&groups, row)?,
                    repeat: repeat.get(row)?,
                    score: Score {
                        auc: auc.get(row)?,
                        accuracy: accuracy.get(row)?,
                        confusion: Confusion {
                            true_positive: tp.get(row)?,
                            false_positive: fp.get(row)?,
                            true_negative: tn.get(row)?,
                            false_negative: false_negatives.get(row)?,
                        },
                    },
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_support::{round_trip, with_strings};
    use super::*;

    fn rows() -> Vec<RepeatRow> {
        vec![RepeatRow {
            run: SelectRun::AllGroups,
            direction: Direction::Forward,
            iteration: 2,
            groups: vec![MetricGroup::ObjSize, MetricGroup::ObjPos],
            repeat: 3,
            score: Score {
                auc: 0.93,
                accuracy: 0.9,
                confusion: Confusion {
                    true_positive: 20,
                    false_positive: 3,
                    true_negative: 72,
                    false_negative: 5,
                },
            },
        }]
    }

    #[test]
    fn rows_survive_a_round_trip() {
        // Groups are stored in registry order, so the round trip gives them sorted.
        let mut rows = rows();
        rows[0].groups = crate::extract::table::canonical_groups(&rows[0].groups);
        round_trip(&rows);
    }

    #[test]
    fn an_unknown_group_is_located() {
        let batch = with_strings(&rows(), "groups", &["obj_pos,obj_sise"]);
        let error = RepeatRow::from_batch("repeats.parquet", &batch)
            .unwrap_err()
            .to_string();
        assert!(
            error.starts_with("repeats.parquet: column `groups`, row 0:")
                && error.contains("obj_size"),
            "{error}"
        );
    }
}
