//! Cleaning an output directory: removes exactly what the engine wrote there (the store, the
//! published files listed in `state.json`, `state.json` itself, temporaries and the lock
//! file) and leaves anything else, such as the user's notes, in place.

use std::path::{Path, PathBuf};

use super::error::EngineError;
use super::lock::{LOCK_FILE, OutputLock};
use super::publish::{PublishedState, STATE_FILE, remove_published, sweep_output_temporaries};
use super::store::{ArtifactStore, remove_dir_if_present, remove_file_if_present};

/// What `clean_output` removed.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CleanReport {
    pub removed: Vec<PathBuf>,
}

/// Removes the engine's files from `output_dir` (waiting for nobody: fails if a run holds the
/// lock). Removes `output_dir` itself if that leaves it empty.
pub fn clean_output(output_dir: &Path) -> Result<CleanReport, EngineError> {
    let mut report = CleanReport::default();
    if !output_dir.exists() {
        return Ok(report);
    }
    let lock = OutputLock::acquire(output_dir)?;
    let state = PublishedState::load(output_dir)?;
    report
        .removed
        .extend(sweep_output_temporaries(output_dir, &state)?);
    for published in state.stages.values() {
        for file in &published.files {
            if remove_published(output_dir, file)? {
                report.removed.push(output_dir.join(file));
            }
        }
    }
    let state_path = output_dir.join(STATE_FILE);
    if remove_file_if_present(&state_path)? {
        report.removed.push(state_path);
    }
    let store = ArtifactStore::new(output_dir);
    if store.root().exists() {
        remove_dir_if_present(store.root())?;
        report.removed.push(store.root().to_path_buf());
    }
    // Safe while held: a run that opened the file meanwhile sees, once it has locked it, that
    // the file is no longer at its path, and opens the new one (see `lock`).
    let lock_path = output_dir.join(LOCK_FILE);
    remove_file_if_present(&lock_path)?;
    drop(lock);
    // Fails harmlessly when the user keeps other files there.
    let _ = std::fs::remove_dir(output_dir);
    Ok(report)
}
