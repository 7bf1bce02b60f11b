//! The headline without the bowls: the select stage's own 3-group forests (re-trained from
//! the same seeds on the same splits, which reproduces them exactly) scored on the test rows
//! of every other shape. The bowls never succeed in our simulation, so they are easy
//! failures that lift accuracy; this says by how much, without training anything new.
//!
//! Re-training rather than storing the select stage's predictions keeps select's artifacts as
//! they are; each forest's score on the whole test split is checked against select's, so a
//! forest that is not the same one is an error, not a silently different number.

use serde::Serialize;

use crate::dataset::MetricsTable;
use crate::dataset::model::score;
use crate::select::SelectStage;
use crate::select::artifacts::{FeatureSetRow, RepeatRow};
use crate::stats::MeanSd;
use crate::vocabulary::Shape;

use super::tables::repeats_of;

/// One set's forests on the test rows of the shapes that are not bowls.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SetWithoutBowls {
    pub name: String,
    /// Analysis rows of every shape that is not a bowl, and of the bowls.
    pub rows: usize,
    pub bowl_rows: usize,
    /// Mean test rows per repeat once the bowls are left out.
    pub test_rows: f64,
    pub positive_fraction: f64,
    pub accuracy: Option<MeanSd>,
    pub auc: Option<MeanSd>,
}

/// Whether analysis row `row` of `table` is a bowl's.
fn is_bowl(table: &MetricsTable, row: usize) -> bool {
    let (shape, _) = &table.strata_names[table.strata[row] as usize];
    shape.parse::<Shape>().map(Shape::is_bowl).unwrap_or(false)
}

/// `set`'s repeats re-trained and scored without the bowls; None when the table has no bowl
/// rows (then the headline already is without them).
pub fn without_bowls(
    select: &SelectStage,
    table: &MetricsTable,
    repeats: &[RepeatRow],
    set: &FeatureSetRow,
) -> anyhow::Result<Option<SetWithoutBowls>> {
    let bowl: Vec<bool> = (0..table.rows()).map(|row| is_bowl(table, row)).collect();
    let bowl_rows = bowl.iter().filter(|&&b| b).count();
    if bowl_rows == 0 {
        return Ok(None);
    }
    let kept_rows = table.rows() - bowl_rows;
    let positives = (0..table.rows())
        .filter(|&row| !bowl[row] && table.labels[row])
        .count();
    let columns = table.column_indices(&set.groups)?;
    let mut scores = Vec::new();
    let mut test_rows = 0usize;
    for stored in repeats_of(repeats, set) {
        let repeat = stored.repeat as usize;
        let split = select.split(table, repeat);
        let seed = select.repeat_seed(set.run, stored.direction, stored.iteration, repeat);
        let model = select.train(table, &split, &set.groups, seed)?;
        anyhow::ensure!(
            model.score.auc == stored.score.auc && model.score.accuracy == stored.score.accuracy,
            "re-training repeat {repeat} of `{}` gave AUC {} and accuracy {}, select's repeats.parquet has {} and {}: the select stage's cached result is not this code's\n  help: run `graspx run --force select` on the manifest",
            set.name(),
            model.score.auc,
            model.score.accuracy,
            stored.score.auc,
            stored.score.accuracy
        );
        let test: Vec<usize> = split.test.iter().copied().filter(|&r| !bowl[r]).collect();
        let labels: Vec<bool> = test.iter().map(|&r| table.labels[r]).collect();
        test_rows += test.len();
        scores.push(score(
            &model.forest,
            table.gather(&test, &columns).view(),
            &labels,
        )?);
    }
    Ok(Some(SetWithoutBowls {
        name: set.name(),
        rows: kept_rows,
        bowl_rows,
        test_rows: test_rows as f64 / scores.len().max(1) as f64,
        positive_fraction: positives as f64 / kept_rows.max(1) as f64,
        accuracy: MeanSd::of(scores.iter().map(|s| s.accuracy)),
        auc: MeanSd::of(scores.iter().map(|s| s.auc)),
    }))
}
