//! The two group searches, independent of how a group set is scored (the stage scores with a
//! forest; tests can score with anything).
//!
//! - Backward elimination: with n groups left, score the n sets that omit one group each and
//!   keep the best (highest AUC); repeat until one group is left.
//! - Forward selection: from a seed set, score the sets that add one more group from the pool
//!   and keep the best while it raises the AUC by at least `min_gain`.
//!
//! Ties go to the candidate first in registry order, so the result never depends on thread
//! order. The candidates of one iteration are scored in parallel.

use rayon::prelude::*;

use crate::dataset::Score;
use crate::extract::registry::MetricGroup;
use crate::extract::table::canonical_groups;

/// Which search a trial belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Direction {
    Backward,
    Forward,
}

impl Direction {
    pub const fn name(self) -> &'static str {
        match self {
            Direction::Backward => "backward",
            Direction::Forward => "forward",
        }
    }
}

impl std::fmt::Display for Direction {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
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

/// A scored probe, and whether the search kept it.
#[derive(Debug, Clone, PartialEq)]
pub struct Trial {
    pub probe: Probe,
    pub score: Score,
    /// The chosen candidate of its iteration (the start set is kept).
    pub kept: bool,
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
}

/// Backward elimination from `start` down to one group.
pub fn backward_elimination<E>(start: &[MetricGroup], score: &E) -> anyhow::Result<SearchResult>
where
    E: Fn(&Probe) -> anyhow::Result<Score> + Sync,
{
    let mut current = canonical_groups(start);
    let start_probe = Probe {
        direction: Direction::Backward,
        iteration: 0,
        candidate: None,
        groups: current.clone(),
    };
    let mut trials = vec![Trial {
        score: score(&start_probe)?,
        probe: start_probe,
        kept: true,
    }];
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
pub fn forward_selection<E>(
    seed: &[MetricGroup],
    seed_score: Score,
    pool: &[MetricGroup],
    min_gain: f64,
    score: &E,
) -> anyhow::Result<SearchResult>
where
    E: Fn(&Probe) -> anyhow::Result<Score> + Sync,
{
    let mut current = canonical_groups(seed);
    let mut current_auc = seed_score.auc;
    let mut trials = vec![Trial {
        probe: Probe {
            direction: Direction::Forward,
            iteration: 0,
            candidate: None,
            groups: current.clone(),
        },
        score: seed_score,
        kept: true,
    }];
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
fn score_iteration<E>(probes: Vec<Probe>, score: &E) -> anyhow::Result<(usize, Vec<Trial>)>
where
    E: Fn(&Probe) -> anyhow::Result<Score> + Sync,
{
    let scores: Vec<Score> = probes
        .par_iter()
        .map(score)
        .collect::<anyhow::Result<_>>()?;
    let mut best = 0;
    for (index, candidate) in scores.iter().enumerate() {
        if candidate.auc > scores[best].auc {
            best = index;
        }
    }
    let trials = probes
        .into_iter()
        .zip(scores)
        .enumerate()
        .map(|(index, (probe, score))| Trial {
            probe,
            score,
            kept: index == best,
        })
        .collect();
    Ok((best, trials))
}
