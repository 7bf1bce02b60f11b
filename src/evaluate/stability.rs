//! How far the selection's verdicts can be trusted, from the select stage's searches under
//! several seeds: the survival table (per group, how often it is in a run's 3-group set), the
//! margins table (per elimination step, the removed group's lead over the runner-up, beside
//! the repeats' spread) and the spread of the search's score across seeds for Figure 5.

use std::collections::BTreeMap;

use super::table::{Cell, Column, Format, Table};
use super::tables::{repeated_sets, run_label};
use crate::manifest::{CandidateScoring, SelectRun};
use crate::select::Direction;
use crate::select::artifacts::{MarginRow, RepeatRow, SelectionRow, SurvivalRow};
use crate::stats::MeanSd;

/// Decimals of AUC margins (they are often below 0.001).
const MARGIN_DECIMALS: usize = 4;

/// Human name of a `scored_by` value ("" when there was no search).
pub fn scoring_label(scored_by: Option<CandidateScoring>) -> &'static str {
    match scored_by {
        Some(CandidateScoring::OutOfBag) => "out-of-bag AUC",
        Some(CandidateScoring::InnerSplit) => "AUC on an inner validation split",
        None => "",
    }
}

/// How the searches in `selection` were scored (all rows share it); `None` without rows.
pub fn scored_by(selection: &[SelectionRow]) -> Option<CandidateScoring> {
    selection.first().map(|row| row.scored_by)
}

/// Search seeds of the selection (1 if only seed 0 ran).
pub fn search_seeds(selection: &[SelectionRow]) -> u32 {
    selection
        .iter()
        .map(|row| row.search_seed + 1)
        .max()
        .unwrap_or(0)
}

/// Per group, how often it survived into the 3-group set and the forward result over the
/// search seeds; most often first within each run.
pub fn survival_table(survival: &[SurvivalRow], scored_by: Option<CandidateScoring>) -> Table {
    let mut rows: Vec<&SurvivalRow> = survival.iter().collect();
    rows.sort_by(|a, b| {
        a.run
            .cmp(&b.run)
            .then(b.in_reduced.cmp(&a.in_reduced))
            .then(a.mean_survived_to().total_cmp(&b.mean_survived_to()))
            .then(a.group.name().cmp(b.group.name()))
    });
    let seeds = survival.first().map_or(0, |row| row.seeds);
    let share = |count: u32, of: u32| format!("{count} of {of}");
    Table {
        stem: "survival".into(),
        title: format!("Survival of each feature group over {seeds} search seeds"),
        note: format!(
            "Each search seed runs the whole search (elimination, then forward selection) on its own seeded split with its own forest seeds, scoring candidates by {}. In 3-group set: searches whose elimination kept the group among its last 3. Smallest set reached: per seed, the size of the smallest kept set that still held the group (1 = the last group left). Seed 0's search names the feature sets that the repeats, the noise study and Table II use.",
            scoring_label(scored_by)
        ),
        columns: vec![
            Column::new("Selection", "run"),
            Column::new("Group", "group"),
            Column::new("Rangefinder group", "rangefinder"),
            Column::new("In 3-group set", "in_reduced"),
            Column::new("In forward result", "in_forward"),
            Column::new("Smallest set reached, per seed", "survived_to"),
        ],
        rows: rows
            .into_iter()
            .map(|row| {
                vec![
                    Cell::text(run_label(row.run)),
                    Cell::text(row.group.name()),
                    Cell::text(if row.rangefinder { "yes" } else { "no" }),
                    Cell::text(share(row.in_reduced, row.seeds)),
                    Cell::text(share(row.in_forward, row.seeds)),
                    Cell::text(
                        row.survived_to
                            .iter()
                            .map(u32::to_string)
                            .collect::<Vec<_>>()
                            .join(", "),
                    ),
                ]
            })
            .collect(),
    }
}

/// Per run and elimination step: seed 0's verdict with its margin and holdout margin, the
/// margins of every seed at the same step, and the repeats' AUC sd of seed 0's kept set.
pub fn margins_table(
    margins: &[MarginRow],
    repeats: &[RepeatRow],
    scored_by: Option<CandidateScoring>,
) -> Table {
    let mut steps: BTreeMap<(SelectRun, u32), Vec<&MarginRow>> = BTreeMap::new();
    for row in margins {
        steps
            .entry((row.run, row.groups_before))
            .or_default()
            .push(row);
    }
    let repeat_sd: BTreeMap<(SelectRun, u32), f64> = repeated_sets(repeats)
        .into_iter()
        .filter(|set| set.direction == Direction::Backward)
        .map(|set| ((set.run, set.group_count), set.auc.sd))
        .collect();
    let seeds = margins.iter().map(|r| r.search_seed + 1).max().unwrap_or(0);
    // Larger sets first, as the elimination ran.
    let mut ordered: Vec<_> = steps.into_iter().collect();
    ordered.sort_by(|((ra, na), _), ((rb, nb), _)| (ra, nb).cmp(&(rb, na)));
    let rows = ordered
        .into_iter()
        .map(|((run, before), rows)| {
            let seed_0 = rows.iter().find(|r| r.search_seed == 0);
            let text = |get: fn(&MarginRow) -> &'static str| {
                seed_0.map_or(Cell::Empty, |r| Cell::text(get(r)))
            };
            let margin = MeanSd::of(rows.iter().map(|r| r.margin()));
            let smallest = rows
                .iter()
                .map(|r| r.margin())
                .fold(f64::INFINITY, f64::min);
            vec![
                Cell::text(run_label(run)),
                Cell::text(format!("{before} → {}", before - 1)),
                text(|r| r.removed.name()),
                text(|r| r.runner_up.name()),
                seed_0.map_or(Cell::Empty, |r| {
                    Cell::Number(r.margin(), Format::Decimals(MARGIN_DECIMALS))
                }),
                seed_0
                    .and_then(|r| r.holdout_margin)
                    .map_or(Cell::Empty, |m| {
                        Cell::Number(m, Format::Decimals(MARGIN_DECIMALS))
                    }),
                Cell::summary(margin, Format::Decimals(MARGIN_DECIMALS)),
                Cell::Number(smallest, Format::Decimals(MARGIN_DECIMALS)),
                repeat_sd
                    .get(&(run, before - 1))
                    .map_or(Cell::Empty, |&sd| {
                        Cell::Number(sd, Format::Decimals(MARGIN_DECIMALS))
                    }),
            ]
        })
        .collect();
    Table {
        stem: "margins".into(),
        title: "Elimination margins: how far the removed group's candidate led the runner-up"
            .into(),
        note: format!(
            "At each step the search removes the group whose removal scores best ({}); the margin is that score minus the runner-up's (the best removal not chosen). Holdout margin: the same two forests on the search split's test rows, which no decision used (negative: the holdout would have removed the runner-up). Over {seeds} seeds: mean ± sd and smallest margin at the same step (each seed's sets differ). Repeats' AUC sd: the spread over the repeats of seed 0's kept set after the step; a margin below it is within resampling noise.",
            scoring_label(scored_by)
        ),
        columns: vec![
            Column::new("Selection", "run"),
            Column::new("Groups", "groups"),
            Column::new("Removed (seed 0)", "removed"),
            Column::new("Runner-up (seed 0)", "runner_up"),
            Column::new("Margin (seed 0)", "margin"),
            Column::new("Holdout margin (seed 0)", "holdout_margin"),
            Column::summary("Margin over seeds", "margin_over_seeds"),
            Column::new("Smallest margin", "smallest_margin"),
            Column::new("Repeats' AUC sd", "repeats_auc_sd"),
        ],
        rows,
    }
}

/// Per run, the search's AUC of its kept set at each group count, mean ± sd over the search
/// seeds: (run, [(groups remaining, AUC)]), runs in canonical order.
pub fn search_spread(selection: &[SelectionRow]) -> Vec<(SelectRun, Vec<(f64, MeanSd)>)> {
    let mut by_run: BTreeMap<SelectRun, BTreeMap<u32, Vec<f64>>> = BTreeMap::new();
    for row in selection
        .iter()
        .filter(|r| r.kept && r.direction == Direction::Backward)
    {
        by_run
            .entry(row.run)
            .or_default()
            .entry(row.group_count())
            .or_default()
            .push(row.auc);
    }
    by_run
        .into_iter()
        .map(|(run, counts)| {
            let points = counts
                .into_iter()
                .rev()
                .filter_map(|(count, aucs)| Some((f64::from(count), MeanSd::of(aucs)?)))
                .collect();
            (run, points)
        })
        .collect()
}
