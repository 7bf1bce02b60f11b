//! Stage status without running anything: fresh (its key is in the store and its files match
//! their record), corrupt (stored, but a file is damaged: which), stale (a run was published
//! before but something it depends on changed, and what), or missing (never run).

use std::fmt;

use super::key::Key;
use super::plan::PlannedStage;
use super::publish::PublishedState;
use super::stage::InputFile;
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
    /// These parameters changed (`key: was → now`, dotted paths into the stage's parameters;
    /// an input file's digest is one of them), or, if empty, something that no key shows.
    ParametersChanged(Vec<ParameterChange>),
    CodeVersionChanged {
        was: u32,
        now: u32,
    },
    InputChanged(StageId),
    /// Only inputs changed, and the stage declares the files it reads: if they come out
    /// byte-identical, the next run serves it from its stored run (early cut-off).
    ServedIfUnchanged(Vec<InputFile>),
    /// The stored run behind the published files is gone (e.g. `.cache` was deleted).
    CachedRunMissing,
}

/// One parameter whose value differs from the published run's.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParameterChange {
    /// Dotted path, e.g. `repeats` or `external.blake3`.
    pub key: String,
    /// The values as JSON text (`absent` when the key is new or gone), shortened.
    pub was: String,
    pub now: String,
}

/// Most changes named in one status line; the rest are counted.
const CHANGES_SHOWN: usize = 5;

impl fmt::Display for StaleReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StaleReason::ParametersChanged(changes) if changes.is_empty() => {
                f.write_str("parameters changed")
            }
            StaleReason::ParametersChanged(changes) => {
                let shown: Vec<String> = changes
                    .iter()
                    .take(CHANGES_SHOWN)
                    .map(|c| format!("{} {} → {}", c.key, c.was, c.now))
                    .collect();
                write!(f, "parameters changed: {}", shown.join(", "))?;
                if changes.len() > CHANGES_SHOWN {
                    write!(f, " and {} more", changes.len() - CHANGES_SHOWN)?;
                }
                Ok(())
            }
            StaleReason::CodeVersionChanged { was, now } => {
                write!(f, "code version changed ({was} → {now})")
            }
            StaleReason::InputChanged(stage) => write!(f, "input {stage} changed"),
            StaleReason::ServedIfUnchanged(reads) => {
                let files: Vec<String> = reads
                    .iter()
                    .map(|r| format!("{}'s {}", r.stage, r.file))
                    .collect();
                let verb = if files.len() == 1 { "comes" } else { "come" };
                write!(
                    f,
                    "served from the cache if {} {verb} out unchanged",
                    files.join(" and ")
                )
            }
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
        let mut changes = Vec::new();
        parameter_changes("", &previous.parameters, &planned.parameters, &mut changes);
        reasons.push(StaleReason::ParametersChanged(changes));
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
    let only_inputs = reasons.is_empty() && !changed_inputs.is_empty();
    reasons.extend(changed_inputs.into_iter().map(StaleReason::InputChanged));
    if let (true, Some(reads)) = (only_inputs, &planned.reads) {
        reasons.push(StaleReason::ServedIfUnchanged(reads.clone()));
    }
    if reasons.is_empty() {
        // Same ingredients but another key: only a change of the key encoding itself.
        reasons.push(StaleReason::CachedRunMissing);
    }
    StageStatus::Stale { reasons }
}

/// The leaves where `was` and `now` differ, as dotted paths under `prefix` (array items as
/// `[i]`); an object compared with a non-object is one change.
fn parameter_changes(
    prefix: &str,
    was: &serde_json::Value,
    now: &serde_json::Value,
    out: &mut Vec<ParameterChange>,
) {
    use serde_json::Value;
    let join = |key: &str| {
        if prefix.is_empty() {
            key.to_owned()
        } else {
            format!("{prefix}.{key}")
        }
    };
    match (was, now) {
        (Value::Object(a), Value::Object(b)) => {
            let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
            keys.sort();
            keys.dedup();
            for key in keys {
                let path = join(key);
                match (a.get(key), b.get(key)) {
                    (Some(x), Some(y)) => parameter_changes(&path, x, y, out),
                    (x, y) => out.push(ParameterChange {
                        key: path,
                        was: x.map_or("absent".into(), shown),
                        now: y.map_or("absent".into(), shown),
                    }),
                }
            }
        }
        (Value::Array(a), Value::Array(b)) if a.len() == b.len() => {
            for (index, (x, y)) in a.iter().zip(b).enumerate() {
                parameter_changes(&format!("{prefix}[{index}]"), x, y, out);
            }
        }
        (x, y) if x != y => out.push(ParameterChange {
            key: if prefix.is_empty() {
                "(all)".into()
            } else {
                prefix.to_owned()
            },
            was: shown(x),
            now: shown(y),
        }),
        _ => {}
    }
}

/// A value as short JSON text (long ones cut with an ellipsis).
fn shown(value: &serde_json::Value) -> String {
    const MAX: usize = 40;
    let text = value.to_string();
    match text.char_indices().nth(MAX) {
        Some((cut, _)) => format!("{}…", &text[..cut]),
        None => text,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn changed_parameters_are_named_with_both_values() {
        let mut changes = Vec::new();
        parameter_changes(
            "",
            &json!({"repeats": 3, "external": {"path": "a.csv", "blake3": "00"}, "g": [1, 2]}),
            &json!({"repeats": 2, "external": {"path": "a.csv", "blake3": "ff"}, "g": [1, 3],
                    "new": true}),
            &mut changes,
        );
        let text = StaleReason::ParametersChanged(changes).to_string();
        assert_eq!(
            text,
            "parameters changed: external.blake3 \"00\" → \"ff\", g[1] 2 → 3, new absent → \
             true, repeats 3 → 2"
        );
    }
}
