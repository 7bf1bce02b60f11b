//! Figure 7's tables and its part of `summary.json`, from the external run: an overview of
//! every feature set beside the two constant policies and the paper's 76 %, the columns each
//! set used and dropped, and the accuracy and AUC at every training noise level.

use std::collections::BTreeMap;

use super::external::{ExternalResult, SetResult};
use super::paper;
use super::summary::{BestForest, ExternalSetSummary, ExternalSummary};
use super::table::{Cell, Column, Format, Table};
use crate::dataset::score::predicts_success;
use crate::stats::{MeanSd, wilson_95};
use crate::vocabulary::registry::{self, MetricGroup};

/// The external dataset's result and where it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct ExternalRun {
    /// The path as the manifest gives it.
    pub dataset: String,
    pub blake3: String,
    /// `[evaluate] external_filter`.
    pub filter: BTreeMap<String, String>,
    pub result: ExternalResult,
}

impl ExternalRun {
    /// The scored rows in words, e.g. "80 rows of kinova_real_grasps.csv with source = real_robot".
    pub fn rows_label(&self) -> String {
        let file = std::path::Path::new(&self.dataset)
            .file_name()
            .map_or(self.dataset.clone(), |name| {
                name.to_string_lossy().into_owned()
            });
        let mut label = format!(
            "{} rows of {file} ({} successes)",
            self.result.rows, self.result.successes
        );
        if !self.filter.is_empty() {
            let pairs: Vec<String> = self
                .filter
                .iter()
                .map(|(column, value)| format!("{column} = {value}"))
                .collect();
            label += &format!(" where {}", pairs.join(", "));
        }
        label
    }
}

/// (training noise level, mean ± sd) per level.
type ByLevel = Vec<(f64, MeanSd)>;

/// A set's accuracy and AUC by level.
fn by_level(set: &SetResult) -> (ByLevel, ByLevel) {
    (
        set.points.iter().map(|p| (p.level, p.accuracy)).collect(),
        set.points.iter().map(|p| (p.level, p.auc)).collect(),
    )
}

/// The single forest of `set` (any training level, any repeat) with the highest accuracy on
/// the scored rows (the first, on ties): the paper's 76 % is the best of the networks it
/// tried, so this is the number to set beside it, next to our mean.
pub fn best_forest(result: &ExternalResult, set: &str) -> Option<BestForest> {
    let mut correct: BTreeMap<(i64, u32), (f64, usize, usize)> = BTreeMap::new();
    for p in result.predictions.iter().filter(|p| p.feature_set == set) {
        let entry = correct
            .entry((super::tables::level_key(p.level), p.repeat))
            .or_insert((p.level, 0, 0));
        entry.1 += usize::from(predicts_success(p.probability) == p.success);
        entry.2 += 1;
    }
    correct
        .values()
        .zip(correct.keys())
        .map(|(&(level, right, rows), &(_, repeat))| BestForest {
            accuracy: right as f64 / rows.max(1) as f64,
            training_noise_level: level,
            repeat,
            interval_95: wilson_95(right as f64 / rows.max(1) as f64, rows),
        })
        .reduce(|best, f| if f.accuracy > best.accuracy { f } else { best })
}

/// The 95 % Wilson interval of `set`'s best mean accuracy over the scored rows.
fn best_interval(result: &ExternalResult, set: &SetResult) -> Option<(f64, f64)> {
    set.best().map(|p| wilson_95(p.accuracy.mean, result.rows))
}

fn names(columns: &[&str]) -> Vec<String> {
    columns.iter().map(|c| (*c).to_owned()).collect()
}

/// The `external` part of `summary.json`.
pub fn external_summary(run: &ExternalRun) -> ExternalSummary {
    let result = &run.result;
    let headline = result.headline();
    let (accuracy_by_level, auc_by_level) = by_level(headline);
    ExternalSummary {
        dataset: run.dataset.clone(),
        blake3: run.blake3.clone(),
        filter: run.filter.clone(),
        rows: result.rows,
        successes: result.successes,
        object_size_filled: result.object_size_filled,
        measured_columns: names(&result.measured),
        feature_set: headline.name.clone(),
        columns_used: names(&headline.used),
        columns_dropped: names(&headline.dropped),
        always_failure_accuracy: result.always_failure,
        always_success_accuracy: result.always_success,
        best_training_noise_level: headline.best().map(|p| p.level),
        best_accuracy: headline.best().map(|p| p.accuracy),
        best_accuracy_interval_95: best_interval(result, headline),
        best_forest: best_forest(result, &headline.name),
        accuracy_by_level,
        auc_by_level,
        sets: result
            .sets
            .iter()
            .map(|set| {
                let (accuracy_by_level, auc_by_level) = by_level(set);
                ExternalSetSummary {
                    name: set.name.clone(),
                    groups: set
                        .items
                        .iter()
                        .map(|item| item.name().to_owned())
                        .collect(),
                    columns_used: names(&set.used),
                    columns_dropped: names(&set.dropped),
                    best_training_noise_level: set.best().map(|p| p.level),
                    best_accuracy: set.best().map(|p| p.accuracy),
                    best_accuracy_interval_95: best_interval(result, set),
                    best_forest: best_forest(result, &set.name),
                    accuracy_by_level,
                    auc_by_level,
                }
            })
            .collect(),
        skipped_sets: result.skipped.clone(),
        paper_best_accuracy: paper::REAL_ROBOT_BEST_ACCURACY,
        paper_best_training_noise_level: paper::REAL_ROBOT_BEST_NOISE_LEVEL,
        paper_rows: paper::REAL_ROBOT_GRASPS,
        paper_successes: paper::REAL_ROBOT_SUCCESSES,
    }
}

/// One row per feature set (best accuracy, its level and AUC, accuracy at the paper's best
/// level), then the constant policies and the paper's result.
pub fn external_overview_table(run: &ExternalRun) -> Table {
    let result = &run.result;
    let paper_level = paper::REAL_ROBOT_BEST_NOISE_LEVEL;
    let mut rows: Vec<Vec<Cell>> = result
        .sets
        .iter()
        .map(|set| {
            let best = set.best();
            let forest = best_forest(result, &set.name);
            vec![
                Cell::text(format!("`{}`", set.name)),
                Cell::text(format!(
                    "{} of {}",
                    set.used.len(),
                    set.used.len() + set.dropped.len()
                )),
                Cell::summary(best.map(|p| p.accuracy), Format::Percent),
                best_interval(result, set).map_or(Cell::Empty, |(low, high)| {
                    Cell::text(format!("{:.1}–{:.1} %", low * 100.0, high * 100.0))
                }),
                forest.map_or(Cell::Empty, |f| Cell::Number(f.accuracy, Format::Percent)),
                forest.map_or(Cell::Empty, |f| {
                    Cell::Number(f.training_noise_level, Format::Percent)
                }),
                best.map_or(Cell::Empty, |p| Cell::Number(p.level, Format::Percent)),
                Cell::summary(best.map(|p| p.auc), Format::Decimals(3)),
                Cell::summary(set.at(paper_level).map(|p| p.accuracy), Format::Percent),
            ]
        })
        .collect();
    let constant = |label: &str, accuracy: f64| {
        vec![
            Cell::text(label),
            Cell::Integer(0),
            Cell::Number(accuracy, Format::Percent),
            Cell::Empty,
            Cell::Empty,
            Cell::Empty,
            Cell::Empty,
            Cell::Number(0.5, Format::Decimals(3)),
            Cell::Number(accuracy, Format::Percent),
        ]
    };
    rows.push(constant("always predict success", result.always_success));
    rows.push(constant("always predict failure", result.always_failure));
    rows.push(vec![
        Cell::text(format!(
            "paper: {} (its 80 real grasps)",
            paper::REAL_ROBOT_FEATURE_GROUPS.join(", ")
        )),
        Cell::Integer(21),
        // The paper gives its best network, not a mean over networks.
        Cell::Empty,
        {
            let (low, high) = wilson_95(paper::REAL_ROBOT_BEST_ACCURACY, paper::REAL_ROBOT_GRASPS);
            Cell::text(format!("{:.1}–{:.1} %", low * 100.0, high * 100.0))
        },
        Cell::Number(paper::REAL_ROBOT_BEST_ACCURACY, Format::Percent),
        Cell::Number(paper_level, Format::Percent),
        Cell::Empty,
        Cell::Empty,
        Cell::Number(paper::REAL_ROBOT_BEST_ACCURACY, Format::Percent),
    ]);
    let filled = if result.object_size_filled {
        " `obj_size` is filled from the simulated object of each row's shape and size (`[evaluate] fill_object_size`)."
    } else {
        ""
    };
    Table {
        stem: "external_overview".into(),
        title: format!(
            "Best accuracy on {} of classifiers trained on the simulation with noise",
            run.rows_label()
        ),
        note: format!(
            "Columns = the set's columns the dataset holds, of all its columns (the forests train on exactly those; the table of columns below names the dropped ones). Best = the training noise level with the highest mean accuracy; mean ± sd over repeats (a fresh split and noise each), and the 95 % Wilson interval of that mean over the {} scored rows: how closely {} grasps can pin an accuracy down. Best forest = the single forest (any level, any repeat) with the highest accuracy, the counterpart of the paper's 76 %, which is the best of the networks it tried; a maximum over many forests is biased upward. The scored rows hold {} successes; the paper's {} real grasps held {}. The paper's classifier is its 21-metric set on its own data.{filled} Dataset blake3: `{}`.",
            result.rows,
            result.rows,
            result.successes,
            paper::REAL_ROBOT_GRASPS,
            paper::REAL_ROBOT_SUCCESSES,
            run.blake3
        ),
        columns: vec![
            Column::new("Feature set", "feature_set"),
            Column::new("Columns", "columns"),
            Column::summary("Best accuracy", "best_accuracy"),
            Column::new("95 % interval (Wilson)", "best_accuracy_interval_95"),
            Column::new("Best forest", "best_forest_accuracy"),
            Column::new("its training noise", "best_forest_level"),
            Column::new("at training noise", "best_level"),
            Column::summary("AUC there", "best_auc"),
            Column::summary(
                &format!("Accuracy at {} % noise", paper_level * 100.0),
                "accuracy_at_paper_level",
            ),
        ],
        rows,
    }
}

/// The columns each set used and dropped, and the sets that were not scored.
pub fn external_columns_table(run: &ExternalRun) -> Table {
    let result = &run.result;
    let mut rows: Vec<Vec<Cell>> = result
        .sets
        .iter()
        .map(|set| {
            vec![
                Cell::text(format!("`{}`", set.name)),
                Cell::text(
                    set.items
                        .iter()
                        .map(|item| item.name())
                        .collect::<Vec<_>>()
                        .join(", "),
                ),
                Cell::text(compact_columns(&set.used)),
                Cell::text(if set.dropped.is_empty() {
                    "none".to_owned()
                } else {
                    compact_columns(&set.dropped)
                }),
            ]
        })
        .collect();
    rows.extend(result.skipped.iter().map(|skipped| {
        vec![
            Cell::text(format!("`{}`", skipped.name)),
            Cell::Empty,
            Cell::text(format!("not scored: {}", skipped.reason)),
            Cell::Empty,
        ]
    }));
    Table {
        stem: "external_columns".into(),
        title: "Columns of each feature set on the external dataset".into(),
        note: format!(
            "A group's name stands for all its columns, `group (items)` for some of them. The scored rows measure {} registry columns: {}.",
            result.measured.len(),
            compact_columns(&result.measured)
        ),
        columns: vec![
            Column::new("Feature set", "feature_set"),
            Column::new("Groups or columns", "groups"),
            Column::new("Used", "used"),
            Column::new("Dropped (not in the dataset)", "dropped"),
        ],
        rows,
    }
}

/// Column names grouped by metric group: a group's name when all its columns are listed,
/// `group (item, item)` when some are, e.g. "obj_pos, finger_pos_distal (f1_x, f3_x)".
pub fn compact_columns(columns: &[&str]) -> String {
    let mut parts: Vec<(MetricGroup, Vec<&str>)> = Vec::new();
    let mut unknown = Vec::new();
    for column in columns {
        match (registry::group_of(column), column.split_once('.')) {
            (Some(group), Some((_, item))) => match parts.iter_mut().find(|(g, _)| *g == group) {
                Some((_, items)) => items.push(item),
                None => parts.push((group, vec![item])),
            },
            _ => unknown.push((*column).to_owned()),
        }
    }
    parts
        .into_iter()
        .map(|(group, items)| {
            if items.len() == group.value_count() {
                group.name().to_owned()
            } else {
                format!("{} ({})", group.name(), items.join(", "))
            }
        })
        .chain(unknown)
        .collect::<Vec<_>>()
        .join(", ")
}

/// Accuracy and AUC of every set at every training noise level.
pub fn external_table(run: &ExternalRun) -> Table {
    let rows = run
        .result
        .sets
        .iter()
        .flat_map(|set| {
            set.points.iter().map(|p| {
                vec![
                    Cell::text(set.name.clone()),
                    Cell::Integer(set.used.len() as u64),
                    Cell::Number(p.level, Format::Percent),
                    Cell::Summary(p.accuracy, Format::Percent),
                    Cell::Summary(p.auc, Format::Decimals(3)),
                ]
            })
        })
        .collect();
    Table {
        stem: "external".into(),
        title: format!(
            "Accuracy and AUC on {} at every training noise level",
            run.rows_label()
        ),
        note: format!(
            "Mean ± sd over repeats (fresh split and noise each). Always predicting success scores {:.1} %, always predicting failure {:.1} %. Every forest's prediction for every row: external_predictions.parquet.",
            run.result.always_success * 100.0,
            run.result.always_failure * 100.0
        ),
        columns: vec![
            Column::new("Feature set", "feature_set"),
            Column::new("Metrics", "metric_count"),
            Column::new("Training noise level", "level"),
            Column::summary("Accuracy", "accuracy"),
            Column::summary("AUC", "auc"),
        ],
        rows,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_are_grouped_and_whole_groups_named_alone() {
        assert_eq!(
            compact_columns(&[
                "obj_pos.x",
                "obj_pos.y",
                "obj_pos.z",
                "finger_pos_distal.f1_x",
                "finger_pos_distal.f3_x",
                "not_a_column",
            ]),
            "obj_pos, finger_pos_distal (f1_x, f3_x), not_a_column"
        );
    }
}
