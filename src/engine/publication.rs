//! Whether an output folder shows the manifest's current results: a run publishes only after
//! every stage succeeded (see [`super::publish`]), so after a failed or killed run the store
//! holds newer stage runs than the folder shows. `graspx status` prints this note under its
//! stage lines, so nobody reads an older report as the current one.

use std::path::Path;

use super::plan::PlannedStage;
use super::publish::PublishedState;
use super::stage_id::StageId;
use super::store::ArtifactStore;
use super::verify::Verifier;

/// `None` when the folder shows the current stored run of every stage that has one; else what
/// the folder holds instead, and the fix.
pub fn publication_note(
    output_dir: &Path,
    store: &ArtifactStore,
    state: &PublishedState,
    plan: &[PlannedStage],
    verifier: &Verifier,
) -> Option<String> {
    let folder = output_dir.display();
    if state.publishing {
        return Some(format!(
            "{folder} mixes two runs: a run was stopped while publishing its results; `graspx run` publishes the current ones (nothing is recomputed)"
        ));
    }
    // Stages computed for the current manifest whose results the folder does not show.
    let unpublished: Vec<StageId> = plan
        .iter()
        .filter(|planned| state.key(planned.stage) != Some(planned.key))
        .filter(|planned| {
            store
                .lookup(planned.stage, planned.key, verifier)
                .fresh()
                .is_some()
        })
        .map(|planned| planned.stage)
        .collect();
    let names = || {
        unpublished
            .iter()
            .map(|stage| stage.name())
            .collect::<Vec<_>>()
            .join(", ")
    };
    match (&state.failed, unpublished.is_empty()) {
        (Some(failed), _) => Some(format!(
            "the last run failed at {} ({}); {folder} still holds the previous run's results, not this manifest's{}; fix the failure and run again",
            failed.stage,
            failed.at,
            if unpublished.is_empty() {
                String::new()
            } else {
                format!(" (computed but not published: {})", names())
            }
        )),
        (None, false) => Some(format!(
            "{folder} holds an earlier run's results: the current runs of {} are stored but not published (a run was stopped); `graspx run` publishes them",
            names()
        )),
        (None, true) => None,
    }
}
