//! The two group searches, independent of how a group set is scored (the stage scores with a
//! forest; tests can score with anything).
//!
//! - Backward elimination: with n groups left, score the n sets that omit one group each and
//!   keep the best (highest AUC); repeat until one group is left.
//! - Forward selection: from a seed set, score the sets that add one more group from the pool
//!   and keep the best while it raises the AUC by at least `min_gain`.
//!
//! Ties go to the candidate first in registry order, so the result never depends on thread
//! order. The candidates of one iteration are scored in parallel. A scorer may return a
//! holdout score beside the one the search decides by ([`Scored`]); it is only recorded.

use rayon::prelude::*;

use crate::dataset::Score;
use crate::extract::table::canonical_groups;
use crate::vocabulary::named_enum;
use crate::vocabulary::registry::MetricGroup;

named_enum! {
    /// Which search a trial belongs to (`selection.parquet`'s and `repeats.parquet`'s
    /// `direction`).
    pub enum Direction ("search direction") {
        /// Backward elimination: each iteration removes one group.
        Backward = "backward",
        /// Forward selection: each iteration adds one group.
        Forward = "forward",
    }
}

/// One group set to score: what the scorer sees (and keys its seed by).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Probe {
    pub direction: Direction,
    /// 0 = the start set; k = the k-th removal (backward) or addition (forward).
    pub iteration: u32,
    /// The group removed (backward) or added (forward); `None` for the start set.
    pub candidate: Option<MetricGroup>,
    /// The set scored, in registry order.
    pub groups: Vec<MetricGroup>,
}

/// What a scorer returns: the score the search decides by and, optionally, a score on rows
/// the search never sees, recorded as a check of its verdicts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scored {
    pub score: Score,
    pub holdout: Option<Score>,
}

impl From<Score> for Scored {
    fn from(score: Score) -> Scored {
        Scored {
            score,
            holdout: None,
        }
    }
}

/// A scored probe, and whether the search kept it.
#[derive(Debug, Clone, PartialEq)]
pub struct Trial {
    pub probe: Probe,
    /// The score the search decided by.
    pub score: Score,
    /// The scorer's holdout score, if it gave one.
    pub holdout: Option<Score>,
    /// The chosen candidate of its iteration (the start set is kept).
    pub kept: bool,
}

impl Trial {
    fn new(probe: Probe, scored: Scored, kept: bool) -> Trial {
        Trial {
            probe,
            score: scored.score,
            holdout: scored.holdout,
            kept,
        }
    }

    /// Its scores, as the scorer returned them (to seed a forward selection).
    pub fn scored(&self) -> Scored {
        Scored {
            score: self.score,
            holdout: self.holdout,
        }
    }
}

/// The outcome of one search.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchResult {
    /// Every trial, by iteration, candidates in registry order.
    pub trials: Vec<Trial>,
}

impl SearchResult {
    /// The kept trial of every iteration, in order (the search's path).
    pub fn path(&self) -> impl Iterator<Item = &Trial> {
        self.trials.iter().filter(|trial| trial.kept)
    }

    /// The last kept trial: the search's result.
    pub fn last(&self) -> Option<&Trial> {
        self.path().last()
    }

    /// The kept set with `groups` groups, if the path passes through one.
    pub fn kept_with(&self, groups: usize) -> Option<&Trial> {
        self.path().find(|trial| trial.probe.groups.len() == groups)
    }

    /// Every iteration that kept a candidate out of two or more: the kept one and the best of
    /// the others (the first in registry order among equals, as the search breaks ties).
    pub fn decisions(&self) -> Vec<Decision<'_>> {
        let mut decisions = Vec::new();
        let iterations = self.trials.iter().map(|t| t.probe.iteration).max();
        for iteration in 1..=iterations.unwrap_or(0) {
            let candidates: Vec<&Trial> = self
                .trials
                .iter()
                .filter(|t| t.probe.iteration == iteration)
                .collect();
            let kept = candidates.iter().find(|t| t.kept);
            let runner_up =
                candidates
                    .iter()
                    .filter(|t| !t.kept)
                    .fold(None, |best: Option<&&Trial>, t| match best {
                        Some(b) if b.score.auc >= t.score.auc => Some(b),
                        _ => Some(t),
                    });
            if let (Some(kept), Some(runner_up)) = (kept, runner_up) {
                decisions.push(Decision {
                    kept,
                    runner_up,
                    candidates: candidates.len(),
                });
            }
        }
        decisions
    }
}

/// One iteration's verdict: the kept candidate against the best one not kept.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decision<'a> {
    pub kept: &'a Trial,
    pub runner_up: &'a Trial,
    /// How many candidates the iteration scored.
    pub candidates: usize,
}

impl Decision<'_> {
    /// AUC of the kept candidate minus the runner-up's (≥ 0: the search keeps the best).
    pub fn margin(&self) -> f64 {
        self.kept.score.auc - self.runner_up.score.auc
    }
}

/// Backward elimination from `start` down to one group.
pub fn backward_elimination<E, S>(start: &[MetricGroup], score: &E) -> anyhow::Result<SearchResult>
where
    E: Fn(&Probe) -> anyhow::Result<S> + Sync,
    S: Into<Scored> + Send,
{
    let mut current = canonical_groups(start);
    let start_probe = Probe {
        direction: Direction::Backward,
        iteration: 0,
        candidate: None,
        groups: current.clone(),
    };
    let start_score = score(&start_probe)?.into();
    let mut trials = vec![Trial::new(start_probe, start_score, true)];
    let mut iteration = 1;
    while current.len() > 1 {
        let probes: Vec<Probe> = current
            .iter()
            .map(|&removed| Probe {
                direction: Direction::Backward,
                iteration,
                candidate: Some(removed),
                groups: current.iter().copied().filter(|&g| g != removed).collect(),
            })
            .collect();
        let (best, scored) = score_iteration(probes, score)?;
        current = scored[best].probe.groups.clone();
        trials.extend(scored);
        iteration += 1;
    }
    Ok(SearchResult { trials })
}

/// Forward selection from `seed` (already scored as `seed_score`), adding groups of `pool`
/// while the best addition raises the AUC by at least `min_gain`. The last iteration's
/// trials are recorded even when none of them is kept.
pub fn forward_selection<E, S>(
    seed: &[MetricGroup],
    seed_score: impl Into<Scored>,
    pool: &[MetricGroup],
    min_gain: f64,
    score: &E,
) -> anyhow::Result<SearchResult>
where
    E: Fn(&Probe) -> anyhow::Result<S> + Sync,
    S: Into<Scored> + Send,
{
    let mut current = canonical_groups(seed);
    let seed_score: Scored = seed_score.into();
    let mut current_auc = seed_score.score.auc;
    let mut trials = vec![Trial::new(
        Probe {
            direction: Direction::Forward,
            iteration: 0,
            candidate: None,
            groups: current.clone(),
        },
        seed_score,
        true,
    )];
    let mut iteration = 1;
    loop {
        let probes: Vec<Probe> = canonical_groups(pool)
            .into_iter()
            .filter(|group| !current.contains(group))
            .map(|added| {
                let mut groups = current.clone();
                groups.push(added);
                Probe {
                    direction: Direction::Forward,
                    iteration,
                    candidate: Some(added),
                    groups: canonical_groups(&groups),
                }
            })
            .collect();
        if probes.is_empty() {
            break;
        }
        let (best, mut scored) = score_iteration(probes, score)?;
        let gain = scored[best].score.auc - current_auc;
        if gain < min_gain {
            scored[best].kept = false;
            trials.extend(scored);
            break;
        }
        current = scored[best].probe.groups.clone();
        current_auc = scored[best].score.auc;
        trials.extend(scored);
        iteration += 1;
    }
    Ok(SearchResult { trials })
}

/// Scores `probes` in parallel; returns the index of the best (highest AUC, first on ties)
/// and the trials with that one marked kept.
fn score_iteration<E, S>(probes: Vec<Probe>, score: &E) -> anyhow::Result<(usize, Vec<Trial>)>
where
    E: Fn(&Probe) -> anyhow::Result<S> + Sync,
    S: Into<Scored> + Send,
{
    let scores: Vec<Scored> = probes
        .par_iter()
        .map(|probe| score(probe).map(Into::into))
        .collect::<anyhow::Result<_>>()?;
    let mut best = 0;
    for (index, candidate) in scores.iter().enumerate() {
        if candidate.score.auc > scores[best].score.auc {
            best = index;
        }
    }
    let trials = probes
        .into_iter()
        .zip(scores)
        .enumerate()
        .map(|(index, (probe, scored))| Trial::new(probe, scored, index == best))
        .collect();
    Ok((best, trials))
}
