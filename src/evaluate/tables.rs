//! The report's tables built from parsed artifact rows: Table II (the last group sets of each
//! elimination), Table III (the confusion matrix of one model), feature importances per
//! group, the selection path, and accuracy under noise.

use std::collections::{BTreeMap, BTreeSet};

use super::paper;
use super::table::{Cell, Column, Format, Table};
use crate::dataset::Confusion as Counts;
use crate::manifest::{NoiseMode, SelectRun, SetRole};
use crate::noise::artifacts::NoiseRow;
use crate::select::Direction;
use crate::select::artifacts::{FeatureSetRow, ImportanceRow, RepeatRow, SelectionRow};
use crate::stats::MeanSd;
use crate::vocabulary::registry::MetricGroup;

/// Decimals of AUC values in Markdown (the paper gives three).
const AUC_DECIMALS: usize = 3;

/// Human name of a selection run.
pub fn run_label(run: SelectRun) -> String {
    match run {
        SelectRun::AllGroups => "With rangefinders".to_owned(),
        SelectRun::WithoutRangefinders => "Without rangefinders".to_owned(),
    }
}

/// `[a, b, c]` → `a, b, c` (the groups in the order the artifact holds them: registry order).
pub fn groups_label(groups: &[MetricGroup]) -> String {
    groups
        .iter()
        .map(|group| group.name())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The run that was free to keep rangefinder groups.
pub const WITH_RANGEFINDERS: SelectRun = SelectRun::AllGroups;

/// Whether a set of `run` could have kept a rangefinder group (of `rangefinder`) and holds
/// none: a "with rangefinders" result that is in fact rangefinder-free. Unknown (no
/// rangefinder groups given) counts as no.
pub fn lacks_rangefinders(
    run: SelectRun,
    groups: &[MetricGroup],
    rangefinder: &BTreeSet<MetricGroup>,
) -> bool {
    run == WITH_RANGEFINDERS
        && !rangefinder.is_empty()
        && !groups.iter().any(|group| rangefinder.contains(group))
}

/// [`groups_label`], saying so when a "with rangefinders" set holds no rangefinder group.
pub fn groups_label_of(
    run: SelectRun,
    groups: &[MetricGroup],
    rangefinder: &BTreeSet<MetricGroup>,
) -> String {
    let label = groups_label(groups);
    if lacks_rangefinders(run, groups, rangefinder) {
        format!("{label} (no rangefinder group)")
    } else {
        label
    }
}

/// Accuracy of one test split reweighted to a class mix with `positive_fraction` successes:
/// `p · sensitivity + (1 − p) · specificity`, what the same classifier would score on a test
/// set with the paper's mix. `None` if the split lacks a class.
pub fn accuracy_at_mix(row: &RepeatRow, positive_fraction: f64) -> Option<f64> {
    let counts = &row.score.confusion;
    let positives = counts.true_positive + counts.false_negative;
    let negatives = counts.true_negative + counts.false_positive;
    if positives == 0 || negatives == 0 {
        return None;
    }
    let sensitivity = counts.true_positive as f64 / positives as f64;
    let specificity = counts.true_negative as f64 / negatives as f64;
    Some(positive_fraction * sensitivity + (1.0 - positive_fraction) * specificity)
}

/// What every "mean ± sd over repeats" of the select stage covers, for table notes: "over
/// N resplits of …".
pub fn repeats_cover(repeats: usize) -> String {
    format!(
        "over {repeats} resplits of one simulated dataset (a fresh seeded train/test split and forest seed each, the groups fixed); it does not cover a new simulation (other attempts) or a new selection (see the survival table for that)"
    )
}

/// One kept set of a selection run, summarised over its repeats.
#[derive(Debug, Clone, PartialEq)]
pub struct RepeatedSet {
    pub run: SelectRun,
    pub direction: Direction,
    pub iteration: u32,
    pub groups: Vec<MetricGroup>,
    pub group_count: u32,
    pub metric_count: u32,
    pub auc: MeanSd,
    pub accuracy: MeanSd,
    /// Accuracy reweighted to the paper's class mix ([`accuracy_at_mix`]).
    pub accuracy_at_paper_mix: Option<MeanSd>,
}

/// The repeated sets, ordered by run, then backward iterations, then forward.
pub fn repeated_sets(repeats: &[RepeatRow]) -> Vec<RepeatedSet> {
    // Runs in canonical order, then backward before forward.
    let mut by_set: BTreeMap<(SelectRun, Direction, u32), Vec<&RepeatRow>> = BTreeMap::new();
    for row in repeats {
        let key = (row.run, row.direction, row.iteration);
        by_set.entry(key).or_default().push(row);
    }
    by_set
        .into_values()
        .filter_map(|rows| {
            let first = rows[0];
            Some(RepeatedSet {
                run: first.run,
                direction: first.direction,
                iteration: first.iteration,
                groups: first.groups.clone(),
                group_count: first.group_count(),
                metric_count: first.metric_count(),
                auc: MeanSd::of(rows.iter().map(|r| r.score.auc))?,
                accuracy: MeanSd::of(rows.iter().map(|r| r.score.accuracy))?,
                accuracy_at_paper_mix: MeanSd::of(
                    rows.iter()
                        .filter_map(|r| accuracy_at_mix(r, paper::POSITIVE_FRACTION)),
                ),
            })
        })
        .collect()
}

/// The repeats of the set `set` names: its run's rows with the same groups, preferring the
/// forward result for the `forward` role and the elimination otherwise.
pub fn repeats_of<'a>(repeats: &'a [RepeatRow], set: &FeatureSetRow) -> Vec<&'a RepeatRow> {
    let matching = |direction_is_forward: bool| -> Vec<&RepeatRow> {
        repeats
            .iter()
            .filter(|r| r.run == set.run && r.groups == set.groups)
            .filter(|r| (r.direction == Direction::Forward) == direction_is_forward)
            .collect()
    };
    let preferred = matching(set.role == SetRole::Forward);
    let rows = if preferred.is_empty() {
        matching(set.role != SetRole::Forward)
    } else {
        preferred
    };
    // A set can be kept at several iterations only in degenerate runs; use the first.
    let Some(first) = rows.first().map(|r| (r.direction, r.iteration)) else {
        return rows;
    };
    rows.into_iter()
        .filter(|r| (r.direction, r.iteration) == first)
        .collect()
}

/// Table II: AUC and accuracy of the last three sets (4, 3 and 2 groups remaining) of each
/// backward elimination, with the accuracy at the paper's class mix, beside the paper's.
/// `rangefinder` names the rangefinder groups (to flag a rangefinder-free "with" set).
pub fn table_ii(repeats: &[RepeatRow], rangefinder: &BTreeSet<MetricGroup>) -> Table {
    let rows: Vec<Vec<Cell>> = repeated_sets(repeats)
        .into_iter()
        .filter(|set| set.direction == Direction::Backward && (2..=4).contains(&set.group_count))
        .map(|set| {
            let reported = paper::table_ii(set.run, set.group_count);
            vec![
                Cell::text(run_label(set.run)),
                Cell::Integer(set.group_count.into()),
                Cell::Integer(set.metric_count.into()),
                Cell::text(groups_label_of(set.run, &set.groups, rangefinder)),
                Cell::Summary(set.auc, Format::Decimals(AUC_DECIMALS)),
                Cell::Summary(set.accuracy, Format::Percent),
                Cell::summary(set.accuracy_at_paper_mix, Format::Percent),
                reported.map_or(Cell::Empty, |p| Cell::Integer(p.0.into())),
                reported.map_or(Cell::Empty, |p| {
                    Cell::Number(p.1, Format::Decimals(AUC_DECIMALS))
                }),
                reported.map_or(Cell::Empty, |p| Cell::Number(p.2, Format::Percent)),
            ]
        })
        .collect();
    let repeats_per_set = repeated_sets(repeats).first().map_or(0, |s| s.auc.n);
    Table {
        stem: "table_ii".into(),
        title: "Table II: AUC and accuracy of random forests trained on the last feature-group sets of each backward elimination".into(),
        note: format!(
            "Mean ± sd {}. Accuracy at 24 % positives: each repeat's accuracy reweighted to the paper's class mix (0.24 × sensitivity + 0.76 × specificity), so that our class mix is not read as a property of the classifier. The paper's columns give its Table II for the same number of groups remaining; its groups may differ from ours.",
            repeats_cover(repeats_per_set)
        ),
        columns: vec![
            Column::new("Selection", "run"),
            Column::new("Groups", "group_count"),
            Column::new("Total metrics", "metric_count"),
            Column::new("Feature groups", "groups"),
            Column::summary("AUC", "auc"),
            Column::summary("Accuracy", "accuracy"),
            Column::summary("Accuracy at 24 % positives", "accuracy_at_paper_mix"),
            Column::new("Paper: metrics", "paper_metric_count"),
            Column::new("Paper: AUC", "paper_auc"),
            Column::new("Paper: accuracy", "paper_accuracy"),
        ],
        rows,
    }
}

/// The confusion matrix of one model as in the paper's Table III: columns are the actual
/// class, rows the prediction, each column a percentage of its actual class (sums to 100 %).
#[derive(Debug, Clone, PartialEq)]
pub struct Confusion {
    /// `[predicted good, predicted bad][actual good, actual bad]`.
    pub cells: [[MeanSd; 2]; 2],
    pub repeats: usize,
}

/// The confusion matrix over `rows` (the repeats of one set); `None` if no repeat had test
/// attempts of both classes.
pub fn confusion(rows: &[&RepeatRow]) -> Option<Confusion> {
    let per_class = |hit: fn(&Counts) -> u64, miss: fn(&Counts) -> u64| {
        let rates: Vec<f64> = rows
            .iter()
            .map(|r| &r.score.confusion)
            .filter(|c| hit(c) + miss(c) > 0)
            .map(|c| hit(c) as f64 / (hit(c) + miss(c)) as f64)
            .collect();
        MeanSd::of(rates)
    };
    let good_predicted_good = per_class(|c| c.true_positive, |c| c.false_negative)?;
    let good_predicted_bad = per_class(|c| c.false_negative, |c| c.true_positive)?;
    let bad_predicted_good = per_class(|c| c.false_positive, |c| c.true_negative)?;
    let bad_predicted_bad = per_class(|c| c.true_negative, |c| c.false_positive)?;
    Some(Confusion {
        cells: [
            [good_predicted_good, bad_predicted_good],
            [good_predicted_bad, bad_predicted_bad],
        ],
        repeats: rows.len(),
    })
}

/// Table III for the set `set` (see [`confusion`]), beside the paper's.
pub fn table_iii(repeats: &[RepeatRow], set: &FeatureSetRow) -> Table {
    let rows_of_set = repeats_of(repeats, set);
    let matrix = confusion(&rows_of_set);
    let rows = ["Predicted good", "Predicted bad"]
        .iter()
        .enumerate()
        .map(|(predicted, label)| {
            let ours = |actual: usize| {
                Cell::summary(
                    matrix.as_ref().map(|m| m.cells[predicted][actual]),
                    Format::Percent,
                )
            };
            let reported = |actual: usize| {
                let (mean, sd) = paper::TABLE_III[predicted][actual];
                Cell::Summary(MeanSd { mean, sd, n: 0 }, Format::Percent)
            };
            vec![
                Cell::text(*label),
                ours(0),
                ours(1),
                reported(0),
                reported(1),
            ]
        })
        .collect();
    Table {
        stem: "table_iii".into(),
        title: format!(
            "Table III: confusion matrix of the `{}` model ({} metrics: {})",
            set.name(),
            set.metric_count(),
            groups_label(&set.groups)
        ),
        note: format!(
            "Each column is a percentage of the attempts of that actual class in the test split (columns sum to 100 %); mean ± sd over {} repeats. Good grasp = success (lifted). The paper's matrix is of its 21-metric model without rangefinders.",
            matrix.map_or(0, |m| m.repeats)
        ),
        columns: vec![
            Column::new("", "predicted"),
            Column::summary("Actual good grasp", "actual_good"),
            Column::summary("Actual bad grasp", "actual_bad"),
            Column::summary("Paper: good grasp", "paper_actual_good"),
            Column::summary("Paper: bad grasp", "paper_actual_bad"),
        ],
        rows,
    }
}

/// One group's share of one set's importances.
#[derive(Debug, Default)]
struct GroupImportance {
    total: f64,
    columns: u64,
    strongest_column: String,
    strongest: f64,
}

/// Feature importances summed per group (mean impurity decrease, mean over repeats), for each
/// run's `reduced` and `forward` sets, largest first, with each group's strongest column.
pub fn importances_table(importances: &[ImportanceRow]) -> Table {
    // Keyed by (run, role name, group name): runs in canonical order, roles and groups by
    // name.
    let mut by_group: BTreeMap<(SelectRun, &str, &str), GroupImportance> = BTreeMap::new();
    for row in importances {
        let key = (row.run, row.role.name(), row.group.name());
        let entry = by_group.entry(key).or_insert_with(|| GroupImportance {
            strongest: f64::NEG_INFINITY,
            ..GroupImportance::default()
        });
        entry.total += row.importance;
        entry.columns += 1;
        if row.importance > entry.strongest {
            entry.strongest_column = row.column.to_owned();
            entry.strongest = row.importance;
        }
    }
    let mut rows: Vec<_> = by_group.into_iter().collect();
    // Within one (run, role): largest importance first; ties by group name.
    rows.sort_by(|(a, va), (b, vb)| {
        (a.0, a.1)
            .cmp(&(b.0, b.1))
            .then(vb.total.total_cmp(&va.total))
            .then(a.2.cmp(b.2))
    });
    Table {
        stem: "importances".into(),
        title: "Feature importances per group".into(),
        note: "Mean impurity decrease of the group's columns summed (each forest's importances sum to 100 %), mean over the select stage's repeats.".into(),
        columns: vec![
            Column::new("Selection", "run"),
            Column::new("Set", "role"),
            Column::new("Group", "group"),
            Column::new("Columns", "columns"),
            Column::new("Importance", "importance"),
            Column::new("Strongest column", "strongest_column"),
            Column::new("Its importance", "strongest_importance"),
        ],
        rows: rows
            .into_iter()
            .map(|((run, role, group), importance)| {
                vec![
                    Cell::text(run_label(run)),
                    Cell::text(role),
                    Cell::text(group),
                    Cell::Integer(importance.columns),
                    Cell::Number(importance.total, Format::Percent),
                    Cell::text(format!("`{}`", importance.strongest_column)),
                    Cell::Number(importance.strongest, Format::Percent),
                ]
            })
            .collect(),
    }
}

/// The groups kept at every iteration of search seed 0 of every selection (one row per kept
/// forest), with the search's score and the holdout check.
pub fn selection_path_table(selection: &[SelectionRow]) -> Table {
    let mut kept: Vec<&SelectionRow> = selection
        .iter()
        .filter(|r| r.kept && r.search_seed == 0)
        .collect();
    kept.sort_by_key(|r| (r.run, r.direction, r.iteration));
    let change = |row: &SelectionRow| match (row.candidate, row.direction) {
        (None, _) => "start".to_owned(),
        (Some(group), Direction::Backward) => format!("− {group}"),
        (Some(group), _) => format!("+ {group}"),
    };
    let scoring = super::stability::scoring_label(super::stability::scored_by(selection));
    Table {
        stem: "selection_path".into(),
        title: "Selection path: the set kept at each iteration (search seed 0)".into(),
        note: format!(
            "AUC and accuracy: the search's score ({scoring}) of the single forest that chose the set, on the training rows of the search's own split. Holdout AUC: the same forest on that split's test rows, which no decision used. Table II and Figure 5 use the repeats, which never reuse the search's split."
        ),
        columns: vec![
            Column::new("Selection", "run"),
            Column::new("Direction", "direction"),
            Column::new("Iteration", "iteration"),
            Column::new("Change", "change"),
            Column::new("Groups", "group_count"),
            Column::new("Metrics", "metric_count"),
            Column::new("AUC", "auc"),
            Column::new("Accuracy", "accuracy"),
            Column::new("Holdout AUC", "holdout_auc"),
            Column::new("Groups kept", "groups"),
        ],
        rows: kept
            .into_iter()
            .map(|row| {
                vec![
                    Cell::text(run_label(row.run)),
                    Cell::text(row.direction.name()),
                    Cell::Integer(row.iteration.into()),
                    Cell::text(change(row)),
                    Cell::Integer(row.group_count().into()),
                    Cell::Integer(row.metric_count().into()),
                    Cell::Number(row.auc, Format::Decimals(AUC_DECIMALS)),
                    Cell::Number(row.accuracy, Format::Percent),
                    row.holdout_auc.map_or(Cell::Empty, |auc| {
                        Cell::Number(auc, Format::Decimals(AUC_DECIMALS))
                    }),
                    Cell::text(groups_label(&row.groups)),
                ]
            })
            .collect(),
    }
}

/// Key of a noise level that is exact for levels computed as multiples of a step.
pub fn level_key(level: f64) -> i64 {
    (level * 1e6).round() as i64
}

/// A noise level in percent without binary-fraction residue (0.30000000000000004 → 30).
pub fn level_percent(level: f64) -> f64 {
    level_key(level) as f64 / 1e4
}

/// Accuracy, AUC and the always-failure baseline of one feature set at one noise level.
#[derive(Debug, Clone, PartialEq)]
pub struct NoisePoint {
    pub mode: NoiseMode,
    pub feature_set: String,
    pub metric_count: u32,
    pub level: f64,
    pub accuracy: MeanSd,
    pub auc: MeanSd,
    pub baseline: MeanSd,
}

/// The noise results summarised per (mode, feature set, level); modes and sets in order of
/// first appearance, levels ascending.
pub fn noise_points(noise: &[NoiseRow]) -> Vec<NoisePoint> {
    let mut order: Vec<(NoiseMode, &str)> = Vec::new();
    let mut by_point: BTreeMap<(usize, i64), Vec<&NoiseRow>> = BTreeMap::new();
    for row in noise {
        let series = (row.mode, row.feature_set.as_str());
        let index = order.iter().position(|s| *s == series).unwrap_or_else(|| {
            order.push(series);
            order.len() - 1
        });
        by_point
            .entry((index, level_key(row.level)))
            .or_default()
            .push(row);
    }
    by_point
        .into_values()
        .filter_map(|rows| {
            let first = rows[0];
            Some(NoisePoint {
                mode: first.mode,
                feature_set: first.feature_set.clone(),
                metric_count: first.metric_count,
                level: first.level,
                accuracy: MeanSd::of(rows.iter().map(|r| r.accuracy))?,
                auc: MeanSd::of(rows.iter().map(|r| r.auc))?,
                baseline: MeanSd::of(rows.iter().map(|r| r.baseline_accuracy))?,
            })
        })
        .collect()
}

/// Every noise point (mode, feature set, level) with accuracy, AUC and the baseline.
pub fn noise_table(points: &[NoisePoint]) -> Table {
    Table {
        stem: "noise".into(),
        title: "Accuracy under noise (Equation 3) per feature set and noise level".into(),
        note: "Mean ± sd over the noise stage's repeats: resplits of one simulated dataset with fresh noise draws (not a new simulation or selection). Baseline: accuracy of always predicting failure on the same test splits.".into(),
        columns: vec![
            Column::new("Noise on", "mode"),
            Column::new("Feature set", "feature_set"),
            Column::new("Metrics", "metric_count"),
            Column::new("Noise level", "level"),
            Column::summary("Accuracy", "accuracy"),
            Column::summary("AUC", "auc"),
            Column::summary("Baseline accuracy", "baseline_accuracy"),
        ],
        rows: points
            .iter()
            .map(|p| {
                vec![
                    Cell::text(mode_label(p.mode)),
                    Cell::text(p.feature_set.clone()),
                    Cell::Integer(p.metric_count.into()),
                    Cell::Number(p.level, Format::Percent),
                    Cell::Summary(p.accuracy, Format::Percent),
                    Cell::Summary(p.auc, Format::Decimals(AUC_DECIMALS)),
                    Cell::Summary(p.baseline, Format::Percent),
                ]
            })
            .collect(),
    }
}

/// Levels shown in the report's overview of the noise results: multiples of 5 %.
fn overview_level(level: f64) -> bool {
    level_key(level) % level_key(0.05) == 0
}

/// The noise results at a glance: one row per (mode, feature set), mean accuracy at every
/// multiple of 5 % noise (the full table is [`noise_table`]).
pub fn noise_overview_table(points: &[NoisePoint]) -> Table {
    let mut levels: Vec<i64> = points
        .iter()
        .filter(|p| overview_level(p.level))
        .map(|p| level_key(p.level))
        .collect();
    levels.sort_unstable();
    levels.dedup();
    let mut series: Vec<(NoiseMode, &str, u32)> = Vec::new();
    for p in points {
        if !series.iter().any(|s| s.0 == p.mode && s.1 == p.feature_set) {
            series.push((p.mode, &p.feature_set, p.metric_count));
        }
    }
    let mut columns = vec![
        Column::new("Noise on", "mode"),
        Column::new("Feature set", "feature_set"),
        Column::new("Metrics", "metric_count"),
    ];
    columns.extend(levels.iter().map(|&key| {
        let percent = key as f64 / 1e4;
        Column::new(
            &format!("{percent} %"),
            &format!("accuracy_at_{percent}_percent"),
        )
    }));
    let rows = series
        .iter()
        .map(|(mode, set, metrics)| {
            let mut row = vec![
                Cell::text(mode_label(*mode)),
                Cell::text(*set),
                Cell::Integer((*metrics).into()),
            ];
            row.extend(levels.iter().map(|&key| {
                points
                    .iter()
                    .find(|p| p.mode == *mode && p.feature_set == *set && level_key(p.level) == key)
                    .map_or(Cell::Empty, |p| {
                        Cell::Number(p.accuracy.mean, Format::Percent)
                    })
            }));
            row
        })
        .collect();
    Table {
        stem: "noise_overview".into(),
        title: "Accuracy under noise at a glance (mean over repeats; columns: noise level p)"
            .into(),
        note: "Every level, with sd, AUC and the baseline, is in the noise table (noise.md, noise.csv).".into(),
        columns,
        rows,
    }
}

/// Human name of a noise mode.
pub fn mode_label(mode: NoiseMode) -> String {
    match mode {
        NoiseMode::TrainAndTest => "training and test data".to_owned(),
        NoiseMode::TestOnly => "test data only".to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dataset::{Confusion, Score};
    use crate::vocabulary::registry::MetricGroup::{
        HandSlides, JointDistal, JointProximal, ObjPos, ObjSize, RangeLocation, WristPos,
    };

    /// Five groups of 3 metrics each, in registry order: the synthetic elimination's start
    /// set, which drops its last group at every step.
    const GROUPS: [MetricGroup; 5] = [WristPos, ObjPos, HandSlides, JointProximal, JointDistal];

    fn repeat(
        run: SelectRun,
        direction: Direction,
        iteration: u32,
        groups: &[MetricGroup],
        repeat: u32,
        accuracy: f64,
    ) -> RepeatRow {
        RepeatRow {
            run,
            direction,
            iteration,
            groups: groups.to_vec(),
            repeat,
            score: Score {
                auc: accuracy + 0.02,
                accuracy,
                // 100 test attempts: 25 successes.
                confusion: Confusion {
                    true_positive: 20 + u64::from(repeat),
                    false_negative: 5 - u64::from(repeat),
                    false_positive: 3,
                    true_negative: 72,
                },
            },
        }
    }

    fn elimination() -> Vec<RepeatRow> {
        let mut rows = Vec::new();
        for run in [SelectRun::WithoutRangefinders, SelectRun::AllGroups] {
            for iteration in 0..GROUPS.len() {
                for r in 0..3 {
                    rows.push(repeat(
                        run,
                        Direction::Backward,
                        iteration as u32,
                        &GROUPS[..GROUPS.len() - iteration],
                        r,
                        0.9 + 0.01 * r as f64,
                    ));
                }
            }
            for r in 0..3 {
                rows.push(repeat(run, Direction::Forward, 0, &GROUPS[..3], r, 0.95));
            }
        }
        rows
    }

    #[test]
    fn table_ii_keeps_the_last_three_backward_sets_of_each_run_in_run_order() {
        let table = table_ii(&elimination(), &BTreeSet::new());
        let counts: Vec<(String, String)> = table
            .rows
            .iter()
            .map(|row| (row[0].markdown(), row[1].markdown()))
            .collect();
        let expected: Vec<(String, String)> = ["With rangefinders", "Without rangefinders"]
            .iter()
            .flat_map(|run| ["4", "3", "2"].map(|n| (run.to_string(), n.to_string())))
            .collect();
        assert_eq!(counts, expected);
        let markdown = table.to_markdown();
        assert!(
            markdown.contains(
                "| wrist_pos, obj_pos, hand_slides | 0.930 ± 0.010 | 91.0 ± 1.0 % | 93.1 ± 1.0 % | 12 | 0.991 | 96.2 % |"
            ),
            "{markdown}"
        );
    }

    #[test]
    fn a_with_rangefinders_set_without_one_says_so_and_accuracy_follows_the_paper_mix() {
        let rangefinder: BTreeSet<MetricGroup> = [RangeLocation].into();
        let mut rows = elimination();
        for row in &mut rows {
            if row.run == SelectRun::AllGroups && row.group_count() == 2 {
                row.groups = vec![ObjPos, RangeLocation];
            }
        }
        let markdown = table_ii(&rows, &rangefinder).to_markdown();
        assert!(
            markdown.contains("| With rangefinders | 3 | 9 | wrist_pos, obj_pos, hand_slides (no rangefinder group) |"),
            "{markdown}"
        );
        assert!(
            markdown.contains("| With rangefinders | 2 | 6 | obj_pos, range_location |"),
            "{markdown}"
        );
        assert!(
            markdown.contains("| Without rangefinders | 3 | 9 | wrist_pos, obj_pos, hand_slides |")
        );
        assert!(markdown.contains("resplits of one simulated dataset"));
        // 20 of 25 successes and 72 of 75 failures right: 0.24 · 0.8 + 0.76 · 0.96.
        let row = &rows[0];
        let at_mix = accuracy_at_mix(row, 0.24).unwrap();
        assert!((at_mix - (0.24 * 0.8 + 0.76 * 0.96)).abs() < 1e-12);
        // At the test split's own mix (25 %) the reweighting gives the plain accuracy.
        let counts = row.score.confusion;
        let plain = (counts.true_positive + counts.true_negative) as f64 / 100.0;
        assert!((accuracy_at_mix(row, 0.25).unwrap() - plain).abs() < 1e-12);
        let mut no_successes = row.clone();
        no_successes.score.confusion.true_positive = 0;
        no_successes.score.confusion.false_negative = 0;
        assert_eq!(accuracy_at_mix(&no_successes, 0.24), None);
    }

    #[test]
    fn confusion_columns_are_percentages_of_the_actual_class() {
        let rows = elimination();
        let set = FeatureSetRow {
            run: SelectRun::WithoutRangefinders,
            role: SetRole::Forward,
            groups: GROUPS[..3].to_vec(),
        };
        let chosen = repeats_of(&rows, &set);
        assert_eq!(chosen.len(), 3);
        assert!(chosen.iter().all(|r| r.direction == Direction::Forward));
        let matrix = confusion(&chosen).unwrap();
        for actual in 0..2 {
            let sum = matrix.cells[0][actual].mean + matrix.cells[1][actual].mean;
            assert!((sum - 1.0).abs() < 1e-12);
        }
        // tp = 20, 21, 22 of 25 successes.
        assert!((matrix.cells[0][0].mean - 0.84).abs() < 1e-12);
        assert!((matrix.cells[0][1].mean - 3.0 / 75.0).abs() < 1e-12);
        let markdown = table_iii(&rows, &set).to_markdown();
        assert!(
            markdown.contains(
                "| Predicted good | 84.0 ± 4.0 % | 4.0 ± 0.0 % | 92.6 ± 0.4 % | 2.2 ± 0.1 % |"
            ),
            "{markdown}"
        );
    }

    #[test]
    fn importances_sum_per_group_largest_first() {
        let row = |column: &'static str, group: MetricGroup, importance: f64| ImportanceRow {
            run: SelectRun::AllGroups,
            role: SetRole::Reduced,
            column,
            group,
            importance,
        };
        let table = importances_table(&[
            row("obj_pos.x", ObjPos, 0.1),
            row("obj_pos.y", ObjPos, 0.15),
            row("obj_size.x", ObjSize, 0.5),
            row("obj_size.y", ObjSize, 0.25),
        ]);
        let groups: Vec<String> = table.rows.iter().map(|r| r[2].markdown()).collect();
        assert_eq!(groups, ["obj_size", "obj_pos"]);
        assert_eq!(table.rows[0][4].markdown(), "75.0 %");
        assert_eq!(table.rows[1][5].markdown(), "`obj_pos.y`");
    }

    #[test]
    fn noise_points_average_repeats_per_level() {
        let row = |set: &str, level: f64, repeat: u32, accuracy: f64| NoiseRow {
            mode: NoiseMode::TrainAndTest,
            feature_set: set.into(),
            groups: vec![crate::vocabulary::features::FeatureItem::Group(ObjPos)],
            metric_count: 3,
            level,
            repeat,
            accuracy,
            auc: 0.9,
            baseline_accuracy: 0.76,
        };
        let points = noise_points(&[
            row("z", 0.0, 0, 0.9),
            row("z", 0.1, 0, 0.8),
            row("a", 0.0, 0, 0.7),
            row("z", 0.1, 1, 0.6),
            row("z", 0.0, 1, 0.9),
        ]);
        let summary: Vec<(&str, i64, f64)> = points
            .iter()
            .map(|p| (p.feature_set.as_str(), level_key(p.level), p.accuracy.mean))
            .collect();
        assert_eq!(summary.len(), 3);
        assert_eq!(summary[0], ("z", 0, 0.9));
        assert_eq!(summary[1].0, "z");
        assert!((summary[1].2 - 0.7).abs() < 1e-12);
        assert_eq!(summary[2], ("a", 0, 0.7));
    }
}
