//! Cleaning an output directory: removes exactly what the engine wrote there (the store, the
//! published files listed in `state.json`, `state.json` itself, temporaries and the lock
//! file) and leaves anything else, such as the user's notes, in place. The stages' reuse
//! folders (`.cache/<stage>/reuse`: the attempt cache, the paper's hour of simulation, shared
//! by every manifest with the same physics) are kept unless [`CleanOptions::all`]; a dry run
//! lists what would go and removes nothing.
//!
//! [`collect_garbage`] (`graspx gc`) removes only stored runs (`.cache/<stage>/<key>` and
//! their chunk folders) whose key is neither a current key of the manifests given nor
//! published: what edits to a manifest leave behind.

use std::path::{Path, PathBuf};

use super::error::EngineError;
use super::key::Key;
use super::lock::{LOCK_FILE, OutputLock};
use super::publish::{PublishedState, STATE_FILE, remove_published, sweep_output_temporaries};
use super::stage_id::StageId;
use super::store::{ArtifactStore, remove_dir_if_present, remove_file_if_present};

/// What `clean_output` and `collect_garbage` removed (or, in a dry run, would remove).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CleanReport {
    pub removed: Vec<PathBuf>,
    /// What was left on purpose (the reuse folders, without `all`).
    pub kept: Vec<PathBuf>,
    /// Bytes in `removed`.
    pub bytes: u64,
}

/// How much `clean_output` removes.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CleanOptions {
    /// Also the reuse folders (the attempt cache).
    pub all: bool,
    /// List, remove nothing.
    pub dry_run: bool,
}

impl CleanReport {
    fn remove(&mut self, path: PathBuf, dry_run: bool) -> Result<(), EngineError> {
        self.bytes += size_of(&path);
        if !dry_run {
            if path.is_dir() {
                remove_dir_if_present(&path)?;
            } else {
                remove_file_if_present(&path)?;
            }
        }
        self.removed.push(path);
        Ok(())
    }
}

/// Bytes under `path` (a file, or a folder's files), symlinks not followed.
fn size_of(path: &Path) -> u64 {
    let Ok(meta) = std::fs::symlink_metadata(path) else {
        return 0;
    };
    if !meta.is_dir() {
        return meta.len();
    }
    std::fs::read_dir(path)
        .map(|entries| entries.flatten().map(|e| size_of(&e.path())).sum())
        .unwrap_or(0)
}

fn entries(dir: &Path) -> Result<Vec<PathBuf>, EngineError> {
    let list = match std::fs::read_dir(dir) {
        Ok(list) => list,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(EngineError::io("list", dir, e)),
    };
    let mut paths = Vec::new();
    for entry in list {
        paths.push(entry.map_err(|e| EngineError::io("list", dir, e))?.path());
    }
    paths.sort();
    Ok(paths)
}

/// The name of the reuse folder in each stage's store folder.
const REUSE_DIR: &str = "reuse";
/// The suffix of a stored run's chunk folder.
const CHUNKS_SUFFIX: &str = ".chunks";

/// Removes every stored run of `output_dir` whose (stage, key) is not in `keep` and not
/// published, with its chunk folder; reuse folders stay.
pub fn collect_garbage(
    output_dir: &Path,
    keep: &std::collections::BTreeSet<(StageId, Key)>,
    dry_run: bool,
) -> Result<CleanReport, EngineError> {
    let mut report = CleanReport::default();
    let store = ArtifactStore::new(output_dir);
    if !store.root().exists() {
        return Ok(report);
    }
    let _lock = if dry_run {
        None
    } else {
        Some(OutputLock::acquire(output_dir)?)
    };
    let state = PublishedState::load(output_dir)?;
    for stage in StageId::ALL {
        for path in entries(&store.stage_dir(stage))? {
            let name = path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            if name == REUSE_DIR {
                continue;
            }
            let Ok(key) = name.trim_end_matches(CHUNKS_SUFFIX).parse::<Key>() else {
                continue; // not a stored run (a temporary is swept by the next run)
            };
            if keep.contains(&(stage, key)) || state.key(stage) == Some(key) {
                continue;
            }
            report.remove(path, dry_run)?;
        }
    }
    Ok(report)
}

/// Removes the engine's files from `output_dir` (waiting for nobody: fails if a run holds the
/// lock), the reuse folders only with `options.all`. Removes `output_dir` itself if that leaves
/// it empty. A dry run lists what would go (temporaries aside) and touches nothing.
pub fn clean_output(output_dir: &Path, options: CleanOptions) -> Result<CleanReport, EngineError> {
    let mut report = CleanReport::default();
    if !output_dir.exists() {
        return Ok(report);
    }
    let dry_run = options.dry_run;
    let lock = if dry_run {
        None
    } else {
        Some(OutputLock::acquire(output_dir)?)
    };
    let state = PublishedState::load(output_dir)?;
    if !dry_run {
        report
            .removed
            .extend(sweep_output_temporaries(output_dir, &state)?);
    }
    for published in state.stages.values() {
        for file in &published.files {
            let path = output_dir.join(file);
            if dry_run {
                if path.exists() {
                    report.remove(path, true)?;
                }
            } else {
                let bytes = size_of(&path);
                if remove_published(output_dir, file)? {
                    report.bytes += bytes;
                    report.removed.push(path);
                }
            }
        }
    }
    let state_path = output_dir.join(STATE_FILE);
    if state_path.exists() {
        report.remove(state_path, dry_run)?;
    }
    let store = ArtifactStore::new(output_dir);
    if store.root().exists() {
        if options.all {
            report.remove(store.root().to_path_buf(), dry_run)?;
        } else {
            for stage_dir in entries(store.root())? {
                if !stage_dir.is_dir() {
                    report.remove(stage_dir, dry_run)?;
                    continue;
                }
                for path in entries(&stage_dir)? {
                    if path.file_name().is_some_and(|n| n == REUSE_DIR) {
                        report.kept.push(path);
                    } else {
                        report.remove(path, dry_run)?;
                    }
                }
                if !dry_run {
                    // Only if nothing was kept in it.
                    let _ = std::fs::remove_dir(&stage_dir);
                }
            }
            if !dry_run {
                let _ = std::fs::remove_dir(store.root());
            }
        }
    }
    if dry_run {
        return Ok(report);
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
