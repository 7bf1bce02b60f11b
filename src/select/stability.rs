//! How firm the search's verdicts are: the same search under several seeds (each with its own
//! split and forest seeds) and, per group, how often it survives into a run's 3-group set; per
//! elimination step, how far the removed group's candidate scored above the runner-up's.
//! Pure functions of finished searches, so the counts are tested without forests.

use super::artifacts::{MarginRow, SurvivalRow};
use super::search::{SearchResult, Trial};
use crate::manifest::SelectRun;
use crate::vocabulary::registry::MetricGroup;

/// Groups in the `reduced` set: the paper's 3 groups (12 metrics).
pub const REDUCED_GROUPS: usize = 3;

/// One run's search under one search seed.
#[derive(Debug, Clone, PartialEq)]
pub struct SeedSearch {
    pub run: SelectRun,
    pub seed: usize,
    pub start: Vec<MetricGroup>,
    pub backward: SearchResult,
    pub forward: SearchResult,
}

impl SeedSearch {
    /// The elimination's 3-group set (the start set if it has fewer groups).
    pub fn reduced(&self) -> Option<&Trial> {
        self.backward
            .kept_with(self.start.len().min(REDUCED_GROUPS))
    }

    /// Forward selection's result.
    pub fn forward_result(&self) -> Option<&Trial> {
        self.forward.last()
    }

    /// The size of the smallest kept set of the elimination that holds `group`.
    pub fn survived_to(&self, group: MetricGroup) -> Option<u32> {
        self.backward
            .path()
            .filter(|trial| trial.probe.groups.contains(&group))
            .map(|trial| trial.probe.groups.len() as u32)
            .min()
    }

    /// The elimination's steps, removed group against runner-up.
    pub fn margins(&self) -> Vec<MarginRow> {
        self.backward
            .decisions()
            .into_iter()
            .filter_map(|decision| {
                Some(MarginRow {
                    run: self.run,
                    search_seed: self.seed as u32,
                    iteration: decision.kept.probe.iteration,
                    groups_before: decision.kept.probe.groups.len() as u32 + 1,
                    removed: decision.kept.probe.candidate?,
                    removed_auc: decision.kept.score.auc,
                    runner_up: decision.runner_up.probe.candidate?,
                    runner_up_auc: decision.runner_up.score.auc,
                    holdout_margin: decision
                        .kept
                        .holdout
                        .zip(decision.runner_up.holdout)
                        .map(|(removed, runner_up)| removed.auc - runner_up.auc),
                })
            })
            .collect()
    }
}

/// Per group of `run`'s start set (registry order): its survival over the run's searches in
/// `searches` (one per seed, in seed order).
pub fn survival(
    run: SelectRun,
    searches: &[SeedSearch],
    rangefinder_groups: &[MetricGroup],
) -> Vec<SurvivalRow> {
    let of_run: Vec<&SeedSearch> = searches.iter().filter(|s| s.run == run).collect();
    let Some(first) = of_run.first() else {
        return Vec::new();
    };
    let holds = |trial: Option<&Trial>, group: MetricGroup| {
        trial.is_some_and(|t| t.probe.groups.contains(&group))
    };
    first
        .start
        .iter()
        .map(|&group| SurvivalRow {
            run,
            group,
            rangefinder: rangefinder_groups.contains(&group),
            seeds: of_run.len() as u32,
            in_reduced: of_run.iter().filter(|s| holds(s.reduced(), group)).count() as u32,
            in_forward: of_run
                .iter()
                .filter(|s| holds(s.forward_result(), group))
                .count() as u32,
            survived_to: of_run
                .iter()
                .map(|s| s.survived_to(group).unwrap_or(0))
                .collect(),
        })
        .collect()
}
