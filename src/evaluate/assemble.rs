//! From parsed artifact rows to everything evaluate publishes except the report text: the
//! tables, the figures and the summary, plus notes on choices the data forced (e.g. a
//! fallback feature set). Pure: no files, so it is tested on in-memory rows.

use std::collections::{BTreeMap, BTreeSet};

pub use super::external_tables::ExternalRun;
use super::external_tables::{
    external_columns_table, external_overview_table, external_summary, external_table,
};
use super::figures::{SearchSpread, figure_5, figure_6, figure_7};
use super::paper;
use super::plot::Figure;
use super::stability::{
    margins_table, scored_by, scoring_label, search_seeds, search_spread, survival_table,
};
use super::summary::{AttemptCounts, PaperNumbers, SelectionSummary, SetSummary, Summary};
use super::table::{Cell, Column, Format, Table};
use super::tables::{
    WITH_RANGEFINDERS, accuracy_at_mix, confusion, groups_label, importances_table,
    lacks_rangefinders, level_key, noise_overview_table, noise_points, noise_table, repeats_cover,
    repeats_of, run_label, selection_path_table, table_ii, table_iii,
};
use crate::manifest::{DEFAULT_EVALUATE_FEATURE_SET, NoiseMode, SelectRun, SetRole};
use crate::noise::artifacts::NoiseRow;
use crate::select::artifacts::{
    FeatureSetRow, ImportanceRow, MarginRow, RepeatRow, SelectionRow, SurvivalRow,
};
use crate::stats::MeanSd;
use crate::vocabulary::registry::MetricGroup;

/// The parsed artifacts of select and noise.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AnalysisRows {
    pub selection: Vec<SelectionRow>,
    pub repeats: Vec<RepeatRow>,
    pub feature_sets: Vec<FeatureSetRow>,
    pub importances: Vec<ImportanceRow>,
    pub survival: Vec<SurvivalRow>,
    pub margins: Vec<MarginRow>,
    pub noise: Vec<NoiseRow>,
}

impl AnalysisRows {
    /// The rangefinder groups, as `survival.parquet` flags them.
    pub fn rangefinder_groups(&self) -> BTreeSet<MetricGroup> {
        self.survival
            .iter()
            .filter(|row| row.rangefinder)
            .map(|row| row.group)
            .collect()
    }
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
    if let Some(set) = sets.iter().find(|s| s.name() == name) {
        return Ok(set);
    }
    let fallback = (name == DEFAULT_EVALUATE_FEATURE_SET)
        .then(|| sets.iter().find(|s| s.role == SetRole::Forward))
        .flatten();
    match fallback {
        Some(set) => {
            notes.push(format!(
                "`[evaluate] {key}` defaults to `{name}`, which this experiment did not select; `{}` is used instead.",
                set.name()
            ));
            Ok(set)
        }
        None => Err(UnknownFeatureSet {
            key,
            name: name.to_owned(),
            found: sets
                .iter()
                .map(FeatureSetRow::name)
                .collect::<Vec<_>>()
                .join(", "),
        }),
    }
}

fn set_summary(
    repeats: &[RepeatRow],
    set: &FeatureSetRow,
    rangefinder: &BTreeSet<MetricGroup>,
) -> SetSummary {
    let rows = repeats_of(repeats, set);
    SetSummary {
        name: set.name(),
        groups: set.groups.iter().map(|g| g.name().to_owned()).collect(),
        metric_count: set.metric_count(),
        auc: MeanSd::of(rows.iter().map(|r| r.score.auc)),
        accuracy: MeanSd::of(rows.iter().map(|r| r.score.accuracy)),
        accuracy_at_paper_mix: MeanSd::of(
            rows.iter()
                .filter_map(|r| accuracy_at_mix(r, paper::POSITIVE_FRACTION)),
        ),
        kept_no_rangefinder_group: lacks_rangefinders(set.run, &set.groups, rangefinder),
    }
}

/// The sets of `role`, keyed by run name (`summary.json`'s keys).
fn sets_of_role(rows: &AnalysisRows, role: SetRole) -> BTreeMap<String, SetSummary> {
    let rangefinder = rows.rangefinder_groups();
    rows.feature_sets
        .iter()
        .filter(|s| s.role == role)
        .map(|s| {
            let summary = set_summary(&rows.repeats, s, &rangefinder);
            (s.run.name().to_owned(), summary)
        })
        .collect()
}

/// The search's settings and how often each group reached a run's 3-group set.
fn selection_summary(rows: &AnalysisRows) -> SelectionSummary {
    let mut reduced_survival: BTreeMap<String, BTreeMap<String, u32>> = BTreeMap::new();
    for row in rows.survival.iter().filter(|r| r.in_reduced > 0) {
        reduced_survival
            .entry(row.run.name().to_owned())
            .or_default()
            .insert(row.group.name().to_owned(), row.in_reduced);
    }
    SelectionSummary {
        candidate_scoring: scored_by(&rows.selection)
            .map_or("", |s| s.name())
            .to_owned(),
        search_seeds: search_seeds(&rows.selection),
        reduced_survival,
    }
}

/// The corrections the report states under the headline: what ± sd covers, a "with
/// rangefinders" set that has none, the class mix, and the metric count.
fn correction_notes(rows: &AnalysisRows, summary: &Summary) -> Vec<String> {
    let mut notes = Vec::new();
    let repeats = rows.repeats.iter().map(|r| r.repeat + 1).max().unwrap_or(0);
    notes.push(format!(
        "Every \"mean ± sd\" of the selection (headline, Table II, Table III, Figure 5) is a mean ± sd {}. The noise results' sd is likewise over resplits (with fresh noise draws) of the same dataset.",
        repeats_cover(repeats as usize)
    ));
    for role in [SetRole::Reduced, SetRole::Forward] {
        let set = rows
            .feature_sets
            .iter()
            .find(|s| s.run == WITH_RANGEFINDERS && s.role == role);
        if let Some(set) =
            set.filter(|s| lacks_rangefinders(s.run, &s.groups, &rows.rangefinder_groups()))
        {
            notes.push(format!(
                "The \"with rangefinders\" run's {} set `{}` ({}) contains no rangefinder group: the run could keep one and did not, so its numbers are those of a rangefinder-free set.",
                if role == SetRole::Reduced { "3-group" } else { "forward-selection" },
                set.name(),
                groups_label(&set.groups)
            ));
        }
    }
    notes.push(format!(
        "Class mix: {:.1} % of our attempts succeed, {:.0} % of the paper's. Accuracy depends on that mix, so Table II and the headline also give each repeat's accuracy reweighted to 24 % positives (0.24 × sensitivity + 0.76 × specificity): what the same classifiers would score on a test set with the paper's mix.",
        summary.attempts.positive_fraction * 100.0,
        paper::POSITIVE_FRACTION * 100.0
    ));
    notes.push(super::metric_count::metric_count_note());
    notes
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
            p.mode == NoiseMode::TrainAndTest
                && p.feature_set == reference.name()
                && level_key(p.level) == level_key(paper::HEADLINE_NOISE_LEVEL)
        })
        .map(|p| p.accuracy);
    let summary = Summary {
        experiment: experiment.to_owned(),
        attempts,
        reduced: sets_of_role(rows, SetRole::Reduced),
        forward: sets_of_role(rows, SetRole::Forward),
        reference_feature_set: Some(reference.name()),
        confusion: confusion(&reference_rows).map(|c| c.cells),
        accuracy_at_10_percent_noise: at_10_percent,
        selection: selection_summary(rows),
        external: external.map(external_summary),
        simulated: None,
        without_bowls: BTreeMap::new(),
        replays: None,
        paper: PaperNumbers::new(),
    };

    let mut tables: BTreeMap<String, Table> = BTreeMap::new();
    let mut add = |table: Table| {
        tables.insert(table.stem.clone(), table);
    };
    let scoring = scored_by(&rows.selection);
    add(table_ii(&rows.repeats, &rows.rangefinder_groups()));
    add(table_iii(&rows.repeats, reference));
    add(importances_table(&rows.importances));
    add(selection_path_table(&rows.selection));
    if !rows.survival.is_empty() {
        add(survival_table(&rows.survival, scoring));
    }
    if !rows.margins.is_empty() {
        add(margins_table(&rows.margins, &rows.repeats, scoring));
    }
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
    let spread = SearchSpread {
        runs: search_spread(&rows.selection),
        seeds: search_seeds(&rows.selection),
        scoring: scoring_label(scoring).to_owned(),
    };
    let mut figures = vec![figure_5(&sets, &spread)];
    if !points.is_empty() {
        figures.push(figure_6(&points, &NoiseMode::ALL));
    }
    if let Some(run) = external {
        figures.push(figure_7(&run.result, &run.dataset));
    }
    notes.extend(correction_notes(rows, &summary));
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
        (
            SelectRun::WithoutRangefinders,
            paper.reduced_without_rangefinders,
        ),
        (SelectRun::AllGroups, paper.reduced_with_rangefinders),
    ] {
        let ours = summary.reduced.get(run.name());
        let detail = ours.map_or(String::from("not selected"), |s| {
            format!(
                "{}: {} metrics ({}){}",
                s.name,
                s.metric_count,
                s.groups.join(", "),
                if s.kept_no_rangefinder_group {
                    "; contains no rangefinder group"
                } else {
                    ""
                }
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
        rows.push(vec![
            Cell::text(format!(
                "Accuracy at the paper's class mix (24 % positives), 3-group set, {}",
                run_label(run).to_lowercase()
            )),
            Cell::summary(ours.and_then(|s| s.accuracy_at_paper_mix), Format::Percent),
            Cell::Number(reported.accuracy, Format::Percent),
            Cell::text(format!(
                "each repeat reweighted to 24 % positives (ours: {:.1} %)",
                summary.attempts.positive_fraction * 100.0
            )),
        ]);
        if let Some(without) = summary.without_bowls.get(run.name()) {
            let label = run_label(run).to_lowercase();
            let detail = format!(
                "the same forests on the test rows of the other shapes ({} of {} rows, {:.1} % positives; about {:.0} test rows per repeat)",
                without.rows,
                without.rows + without.bowl_rows,
                without.positive_fraction * 100.0,
                without.test_rows
            );
            rows.push(vec![
                Cell::text(format!("Accuracy, 3-group set, {label}, without the bowls")),
                Cell::summary(without.accuracy, Format::Percent),
                Cell::Empty,
                Cell::text(detail),
            ]);
            rows.push(vec![
                Cell::text(format!("AUC, 3-group set, {label}, without the bowls")),
                Cell::summary(without.auc, Format::Decimals(3)),
                Cell::Empty,
                Cell::text("as above"),
            ]);
        }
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
        note: "Ours: mean ± sd over the repeats (resplits of one simulated dataset; see the notes below).".into(),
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
                    Cell::text(s.name()),
                    Cell::Integer(s.group_count().into()),
                    Cell::Integer(s.metric_count().into()),
                    Cell::text(super::tables::groups_label(&s.groups)),
                ]
            })
            .collect(),
    }
}
