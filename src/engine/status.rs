//! Stage status without running anything: fresh (its key is in the store and its files match
//! their record), corrupt (stored, but a file is damaged: which), stale (a run was published
//! before but something it depends on changed, and what), or missing (never run).

use std::fmt;

use super::key::Key;
use super::plan::PlannedStage;
use super::publish::PublishedState;
use super::stage_id::StageId;
use super::store::{ArtifactStore, Lookup};
use super::verify::{Corruption, Verifier};

/// Whether a stage would run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum StageStatus {
    /// A finished run with the current key is stored; `run` would reuse it.
    Fresh,
    /// A finished run with the current key is stored, but this file of it is damaged; `run`
    /// would recompute it.
    Corrupt(Corruption),
    /// The published run no longer matches; `reasons` says why.
    Stale { reasons: Vec<StaleReason> },
    /// Never run in this output directory.
    Missing,
}

/// Why a published run is out of date.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum StaleReason {
    ParametersChanged,
    CodeVersionChanged {
        was: u32,
        now: u32,
    },
    InputChanged(StageId),
    /// The stored run behind the published files is gone (e.g. `.cache` was deleted).
    CachedRunMissing,
}

impl fmt::Display for StaleReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StaleReason::ParametersChanged => f.write_str("parameters changed"),
            StaleReason::CodeVersionChanged { was, now } => {
                write!(f, "code version changed ({was} → {now})")
            }
            StaleReason::InputChanged(stage) => write!(f, "input {stage} changed"),
            StaleReason::CachedRunMissing => f.write_str("its cached run was removed"),
        }
    }
}

impl fmt::Display for StageStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StageStatus::Fresh => f.write_str("fresh"),
            StageStatus::Missing => f.write_str("missing"),
            StageStatus::Corrupt(corruption) => {
                write!(f, "corrupt ({corruption}; the next run recomputes it)")
            }
            StageStatus::Stale { reasons } => {
                let why: Vec<String> = reasons.iter().map(ToString::to_string).collect();
                write!(f, "stale ({})", why.join("; "))
            }
        }
    }
}

/// The status of one stage.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StatusLine {
    pub stage: StageId,
    /// The key the stage has now.
    pub key: Key,
    pub status: StageStatus,
}

/// Status of every planned stage against the store and the published state.
pub fn stage_statuses(
    store: &ArtifactStore,
    state: &PublishedState,
    plan: &[PlannedStage],
    verifier: &Verifier,
) -> Vec<StatusLine> {
    plan.iter()
        .map(|planned| StatusLine {
            stage: planned.stage,
            key: planned.key,
            status: status_of(store, state, planned, verifier),
        })
        .collect()
}

fn status_of(
    store: &ArtifactStore,
    state: &PublishedState,
    planned: &PlannedStage,
    verifier: &Verifier,
) -> StageStatus {
    match store.lookup(planned.stage, planned.key, verifier) {
        Lookup::Fresh(_) => return StageStatus::Fresh,
        Lookup::Corrupt(corruption) => return StageStatus::Corrupt(corruption),
        Lookup::Absent => {}
    }
    let Some(published_key) = state.key(planned.stage) else {
        return StageStatus::Missing;
    };
    // Only what the old record says is read here, not its files.
    let Some(previous) = store.read_record(planned.stage, published_key) else {
        return StageStatus::Stale {
            reasons: vec![StaleReason::CachedRunMissing],
        };
    };
    let mut reasons = Vec::new();
    // Re-keying with the old code version and inputs isolates the parameters, and avoids
    // comparing floats that went through a JSON text round trip.
    let previous_inputs: Vec<(StageId, Key)> =
        previous.inputs.iter().map(|(s, k)| (*s, *k)).collect();
    let rekeyed = Key::for_stage(
        planned.stage,
        previous.code_version,
        &planned.parameters,
        &previous_inputs,
    );
    if rekeyed != previous.key {
        reasons.push(StaleReason::ParametersChanged);
    }
    if previous.code_version != planned.code_version {
        reasons.push(StaleReason::CodeVersionChanged {
            was: previous.code_version,
            now: planned.code_version,
        });
    }
    let mut changed_inputs: Vec<StageId> = planned
        .inputs
        .iter()
        .filter(|(stage, key)| previous.inputs.get(stage) != Some(key))
        .map(|(stage, _)| *stage)
        .collect();
    changed_inputs.extend(
        previous
            .inputs
            .keys()
            .filter(|stage| !planned.inputs.contains_key(stage)),
    );
    changed_inputs.sort();
    changed_inputs.dedup();
    reasons.extend(changed_inputs.into_iter().map(StaleReason::InputChanged));
    if reasons.is_empty() {
        // Same ingredients but another key: only a change of the key encoding itself.
        reasons.push(StaleReason::CachedRunMissing);
    }
    StageStatus::Stale { reasons }
}
