//! From parsed artifact rows to everything evaluate publishes except the report text: the
//! tables, the figures and the summary, plus notes on choices the data forced (e.g. a
//! fallback feature set). Pure: no files, so it is tested on in-memory rows.

use std::collections::BTreeMap;

pub use super::external_tables::ExternalRun;
use super::external_tables::{
    external_columns_table, external_overview_table, external_summary, external_table,
};
use super::figures::{figure_5, figure_6, figure_7};
use super::inputs::{FeatureSetRow, ImportanceRow, NoiseRow, RepeatRow, SelectionRow};
use super::paper;
use super::plot::Figure;
use super::stats::MeanSd;
use super::summary::{AttemptCounts, PaperNumbers, SetSummary, Summary};
use super::table::{Cell, Column, Format, Table};
use super::tables::{
    confusion, importances_table, level_key, noise_overview_table, noise_points, noise_table,
    repeats_of, run_label, selection_path_table, table_ii, table_iii,
};
use crate::manifest::{DEFAULT_EVALUATE_FEATURE_SET, NoiseMode};

/// The parsed artifacts of select and noise.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AnalysisRows {
    pub selection: Vec<SelectionRow>,
    pub repeats: Vec<RepeatRow>,
    pub feature_sets: Vec<FeatureSetRow>,
    pub importances: Vec<ImportanceRow>,
    pub noise: Vec<NoiseRow>,
}

/// Everything evaluate publishes besides `report.md`.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// The headline comparison with the paper (first in the report).
    pub headline: Table,
    /// Tables in report order, keyed by stem.
    pub tables: BTreeMap<String, Table>,
    pub figures: Vec<Figure>,
    pub summary: Summary,
    /// Choices the data forced, for the report.
    pub notes: Vec<String>,
}

/// A feature set that is not in `feature_sets.parquet`.
#[derive(Debug, thiserror::Error)]
#[error(
    "[evaluate] {key} = {name:?} is not a feature set of the select stage (found: {found}); set it to one of those"
)]
pub struct UnknownFeatureSet {
    pub key: &'static str,
    pub name: String,
    pub found: String,
}

/// The set named `name` (manifest key `key`); the default name falls back to the first
/// forward set (with a note) when its run was not selected.
pub fn resolve_feature_set<'a>(
    sets: &'a [FeatureSetRow],
    key: &'static str,
    name: &str,
    notes: &mut Vec<String>,
) -> Result<&'a FeatureSetRow, UnknownFeatureSet> {
    if let Some(set) = sets.iter().find(|s| s.name == name) {
        return Ok(set);
    }
    let fallback = (name == DEFAULT_EVALUATE_FEATURE_SET)
        .then(|| sets.iter().find(|s| s.role == "forward"))
        .flatten();
    match fallback {
        Some(set) => {
            notes.push(format!(
                "`[evaluate] {key}` defaults to `{name}`, which this experiment did not select; `{}` is used instead.",
                set.name
            ));
            Ok(set)
        }
        None => Err(UnknownFeatureSet {
            key,
            name: name.to_owned(),
            found: sets
                .iter()
                .map(|s| s.name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
        }),
    }
}

fn set_summary(repeats: &[RepeatRow], set: &FeatureSetRow) -> SetSummary {
    let rows = repeats_of(repeats, set);
    SetSummary {
        name: set.name.clone(),
        groups: set.groups.split(',').map(str::to_owned).collect(),
        metric_count: set.metric_count,
        auc: MeanSd::of(rows.iter().map(|r| r.auc)),
        accuracy: MeanSd::of(rows.iter().map(|r| r.accuracy)),
    }
}

fn sets_of_role(rows: &AnalysisRows, role: &str) -> BTreeMap<String, SetSummary> {
    rows.feature_sets
        .iter()
        .filter(|s| s.role == role)
        .map(|s| (s.run.clone(), set_summary(&rows.repeats, s)))
        .collect()
}

/// Builds every table, figure and the summary. `reference` is `[evaluate]
/// reference_feature_set`.
pub fn assemble(
    experiment: &str,
    rows: &AnalysisRows,
    attempts: AttemptCounts,
    reference: &str,
    external: Option<&ExternalRun>,
) -> Result<Evaluation, UnknownFeatureSet> {
    let mut notes = Vec::new();
    let reference = resolve_feature_set(
        &rows.feature_sets,
        "reference_feature_set",
        reference,
        &mut notes,
    )?;
    let points = noise_points(&rows.noise);
    let reference_rows = repeats_of(&rows.repeats, reference);
    let at_10_percent = points
        .iter()
        .find(|p| {
            p.mode == NoiseMode::TrainAndTest.name()
                && p.feature_set == reference.name
                && level_key(p.level) == level_key(paper::HEADLINE_NOISE_LEVEL)
        })
        .map(|p| p.accuracy);
    let summary = Summary {
        experiment: experiment.to_owned(),
        attempts,
        reduced: sets_of_role(rows, "reduced"),
        forward: sets_of_role(rows, "forward"),
        reference_feature_set: Some(reference.name.clone()),
        confusion: confusion(&reference_rows).map(|c| c.cells),
        accuracy_at_10_percent_noise: at_10_percent,
        external: external.map(external_summary),
        paper: PaperNumbers::new(),
    };

    let mut tables: BTreeMap<String, Table> = BTreeMap::new();
    let mut add = |table: Table| {
        tables.insert(table.stem.clone(), table);
    };
    add(table_ii(&rows.repeats));
    add(table_iii(&rows.repeats, reference));
    add(importances_table(&rows.importances));
    add(selection_path_table(&rows.selection));
    add(feature_sets_table(&rows.feature_sets));
    if !points.is_empty() {
        add(noise_table(&points));
        add(noise_overview_table(&points));
    }
    if let Some(run) = external {
        add(external_overview_table(run));
        add(external_columns_table(run));
        add(external_table(run));
    }

    let sets = super::tables::repeated_sets(&rows.repeats);
    let modes: Vec<&str> = NoiseMode::ALL.iter().map(|m| m.name()).collect();
    let mut figures = vec![figure_5(&sets)];
    if !points.is_empty() {
        figures.push(figure_6(&points, &modes));
    }
    if let Some(run) = external {
        figures.push(figure_7(&run.result, &run.dataset));
    }
    Ok(Evaluation {
        headline: headline_table(&summary),
        tables,
        figures,
        summary,
        notes,
    })
}

/// Our headline numbers beside the paper's.
pub fn headline_table(summary: &Summary) -> Table {
    let paper = &summary.paper;
    let mut rows = Vec::new();
    for (run, reported) in [
        ("without_rangefinders", paper.reduced_without_rangefinders),
        ("all_groups", paper.reduced_with_rangefinders),
    ] {
        let ours = summary.reduced.get(run);
        let detail = ours.map_or(String::from("not selected"), |s| {
            format!(
                "{}: {} metrics ({})",
                s.name,
                s.metric_count,
                s.groups.join(", ")
            )
        });
        rows.push(vec![
            Cell::text(format!(
                "Accuracy, 3-group set, {}",
                run_label(run).to_lowercase()
            )),
            Cell::summary(ours.and_then(|s| s.accuracy), Format::Percent),
            Cell::Number(reported.accuracy, Format::Percent),
            Cell::text(detail.clone()),
        ]);
        rows.push(vec![
            Cell::text(format!(
                "AUC, 3-group set, {}",
                run_label(run).to_lowercase()
            )),
            Cell::summary(ours.and_then(|s| s.auc), Format::Decimals(3)),
            Cell::Number(reported.auc, Format::Decimals(3)),
            Cell::text(format!("paper: {} metrics", reported.metric_count)),
        ]);
    }
    let reference = summary.reference_feature_set.clone().unwrap_or_default();
    rows.push(vec![
        Cell::text("Accuracy at 10 % noise on training and test data"),
        Cell::summary(summary.accuracy_at_10_percent_noise, Format::Percent),
        Cell::Number(paper.accuracy_at_10_percent_noise, Format::Percent),
        Cell::text(format!("{reference} (paper: \"about 90 %\")")),
    ]);
    rows.push(vec![
        Cell::text("Successful attempts (positives)"),
        Cell::Number(summary.attempts.positive_fraction, Format::Percent),
        Cell::Number(paper.positive_fraction, Format::Percent),
        Cell::text(format!(
            "{} of {} stable attempts ({} unstable dropped)",
            summary.attempts.successes,
            summary.attempts.analysed,
            summary.attempts.unstable_dropped
        )),
    ]);
    if let Some(external) = &summary.external {
        rows.push(vec![
            Cell::text("Best accuracy on the external dataset"),
            Cell::summary(external.best_accuracy, Format::Percent),
            Cell::Number(paper.real_robot_best_accuracy, Format::Percent),
            Cell::text(format!(
                "{}, {} of its columns, {} rows; trained at {} noise; always predicting success scores {:.1} % (paper: 80 real-robot grasps, best at {} %)",
                external.feature_set,
                external.columns_used.len(),
                external.rows,
                external
                    .best_training_noise_level
                    .map_or("–".to_owned(), |l| format!("{:.1} %", l * 100.0)),
                external.always_success_accuracy * 100.0,
                external.paper_best_training_noise_level * 100.0
            )),
        ]);
    }
    Table {
        stem: "headline".into(),
        title: "Headline numbers: ours beside the paper's".into(),
        note: "Ours: mean ± sd over repeats.".into(),
        columns: vec![
            Column::new("Quantity", "quantity"),
            Column::summary("Ours", "ours"),
            Column::new("Paper", "paper"),
            Column::new("Detail", "detail"),
        ],
        rows,
    }
}

/// The named sets the selection found.
fn feature_sets_table(sets: &[FeatureSetRow]) -> Table {
    Table {
        stem: "feature_sets".into(),
        title: "Feature sets found by the selection (used by the noise experiment)".into(),
        note: "all = the run's start set; reduced = the 3-group set of the elimination; forward = the forward-selection result; eliminated_first = the first 3 groups the elimination removed.".into(),
        columns: vec![
            Column::new("Name", "name"),
            Column::new("Groups", "group_count"),
            Column::new("Metrics", "metric_count"),
            Column::new("Feature groups", "groups"),
        ],
        rows: sets
            .iter()
            .map(|s| {
                vec![
                    Cell::text(s.name.clone()),
                    Cell::Integer(s.group_count.into()),
                    Cell::Integer(s.metric_count.into()),
                    Cell::text(super::tables::groups_label(&s.groups)),
                ]
            })
            .collect(),
    }
}
