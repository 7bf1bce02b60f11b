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
        let model = select.train(table, &split, &set.groups, repeat)?;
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

#[cfg(test)]
mod tests {
    use ndarray::Array2;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::manifest::{ClassifierSection, SelectRun, SelectSection, SetRole};
    use crate::select::Direction;
    use crate::vocabulary::registry::MetricGroup;

    /// Boxes succeed when obj_pos.x < 0.5 (with 20 % of labels flipped); bowls never do.
    fn table() -> MetricsTable {
        let groups = [MetricGroup::ObjPos, MetricGroup::ObjSize];
        let columns: Vec<_> = groups.iter().flat_map(|g| g.columns()).collect();
        let rows = 1200;
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let features = Array2::from_shape_fn((rows, columns.len()), |_| rng.r#gen::<f64>());
        let mut features = features;
        let strata: Vec<u32> = (0..rows).map(|r| (r % 3 == 0) as u32).collect();
        // A bowl is larger than any box (its first obj_size column), so a forest tells them apart.
        for r in (0..rows).filter(|&r| strata[r] == 1) {
            features[[r, 3]] += 2.0;
        }
        let labels = (0..rows)
            .map(|r| strata[r] == 0 && (features[[r, 0]] < 0.5) != (rng.r#gen::<f64>() < 0.2))
            .collect();
        MetricsTable {
            path: "bowls.parquet".into(),
            columns,
            features,
            labels,
            episodes: (0..rows as u64).collect(),
            strata,
            strata_names: vec![
                ("box".to_owned(), "large".to_owned()),
                ("rounded_bowl".to_owned(), "large".to_owned()),
            ],
            unstable_dropped: 0,
        }
    }

    #[test]
    fn the_select_stages_forests_are_rescored_without_the_bowls() {
        let table = table();
        let select = SelectStage {
            seed: 3,
            select: SelectSection {
                repeats: 2,
                ..SelectSection::default()
            },
            classifier: ClassifierSection::default(),
        };
        let set = FeatureSetRow {
            run: SelectRun::AllGroups,
            role: SetRole::Reduced,
            groups: vec![MetricGroup::ObjPos, MetricGroup::ObjSize],
        };
        // What the select stage stores for the set's repeats.
        let stored: Vec<RepeatRow> = (0..2)
            .map(|repeat| {
                let split = select.split(&table, repeat);
                RepeatRow {
                    run: set.run,
                    direction: Direction::Backward,
                    iteration: 4,
                    groups: set.groups.clone(),
                    repeat: repeat as u32,
                    score: select
                        .train(&table, &split, &set.groups, repeat)
                        .unwrap()
                        .score,
                }
            })
            .collect();
        let scored = without_bowls(&select, &table, &stored, &set)
            .unwrap()
            .expect("the table has bowl rows");
        assert_eq!((scored.rows, scored.bowl_rows), (800, 400));
        let all = MeanSd::of(stored.iter().map(|r| r.score.accuracy)).unwrap();
        let without = scored.accuracy.unwrap();
        assert_eq!(without.n, 2);
        // The bowls are easy failures: leaving them out lowers accuracy.
        assert!(without.mean < all.mean, "{without:?} against {all:?}");
        assert!(scored.test_rows > 100.0 && scored.test_rows < 800.0);

        // A stored score that is not this forest's is an error with the fix.
        let mut changed = stored.clone();
        changed[1].score.accuracy += 0.01;
        let error = without_bowls(&select, &table, &changed, &set)
            .unwrap_err()
            .to_string();
        assert!(error.contains("graspx run --force select"), "{error}");

        // No bowls: nothing to leave out.
        let mut boxes = table.clone();
        boxes.strata_names[1].0 = "cylinder".into();
        assert_eq!(without_bowls(&select, &boxes, &stored, &set).unwrap(), None);
    }
}
