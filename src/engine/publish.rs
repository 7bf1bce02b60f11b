//! Publishing: the human-facing copy of the latest run of each stage in the output root
//! (e.g. `results/smoke/episodes.parquet`), plus `state.json` naming which stored run each
//! stage's published files come from. Files are hard-linked from the store (copied where
//! links are impossible) and renamed into place, so readers never see a partial file.
//!
//! `state.json`: `{"stages": {"simulate": {"key": "<hex>", "files": ["episodes.parquet"]}}}`;
//! the file lists are what `clean` removes, so it never touches files the engine did not write.
//!
//! A run publishes only once every stage it runs has succeeded, all stages together, so the
//! output folder holds the results of one successful run or, after a failure, the previous one
//! untouched. `state.json` says when that happened (`failed`: a run failed and published
//! nothing) and when a publish was cut short (`publishing`: a kill left files of two runs),
//! for `graspx status` to report.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::atomic::{is_temp_name, rename, temp_sibling, write_json_atomic};
use super::error::EngineError;
use super::key::Key;
use super::record::RECORD_FILE;
use super::stage_id::StageId;
use super::store::{list_dir, remove_file_if_present};

/// Name of the state file in the output directory.
pub const STATE_FILE: &str = "state.json";

/// What is currently published in an output directory.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PublishedState {
    pub stages: BTreeMap<StageId, PublishedStage>,
    /// The latest run failed, so what is published is from an earlier run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failed: Option<FailedRun>,
    /// Set while a run publishes; still set afterwards only if that publish was cut short.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub publishing: bool,
}

/// A run that failed, leaving the output folder as an earlier run published it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FailedRun {
    /// The stage that failed.
    pub stage: StageId,
    /// When it failed (RFC 3339, UTC).
    pub at: String,
}

/// The published run of one stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PublishedStage {
    pub key: Key,
    /// Paths relative to the output directory, `/`-separated, sorted.
    pub files: Vec<String>,
}

impl PublishedState {
    /// Reads `<output>/state.json`; empty if there is none yet.
    pub fn load(output_dir: &Path) -> Result<PublishedState, EngineError> {
        let path = output_dir.join(STATE_FILE);
        match fs::read_to_string(&path) {
            Ok(text) => serde_json::from_str(&text).map_err(|error| EngineError::Json {
                action: "parse",
                path,
                error,
            }),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(PublishedState::default()),
            Err(e) => Err(EngineError::io("read", &path, e)),
        }
    }

    /// Writes `<output>/state.json` atomically.
    pub fn save(&self, output_dir: &Path) -> Result<(), EngineError> {
        let path = output_dir.join(STATE_FILE);
        write_json_atomic(&path, self)
    }

    /// The key published for `stage`, if any.
    pub fn key(&self, stage: StageId) -> Option<Key> {
        self.stages.get(&stage).map(|s| s.key)
    }
}

/// The files of a store directory, relative and `/`-separated, without the record, sorted.
pub fn artifact_files(artifact_dir: &Path) -> Result<Vec<String>, EngineError> {
    let mut files = Vec::new();
    collect_files(artifact_dir, "", &mut files)?;
    files.retain(|f| f != RECORD_FILE);
    files.sort();
    Ok(files)
}

fn collect_files(dir: &Path, prefix: &str, out: &mut Vec<String>) -> Result<(), EngineError> {
    for entry in list_dir(dir)? {
        let name = entry
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let relative = format!("{prefix}{name}");
        let meta =
            fs::symlink_metadata(&entry).map_err(|e| EngineError::io("inspect", &entry, e))?;
        if meta.is_dir() {
            collect_files(&entry, &format!("{relative}/"), out)?;
        } else {
            out.push(relative);
        }
    }
    Ok(())
}

/// Whether every file published for `stage` under `key` is still present.
pub fn is_published(output_dir: &Path, state: &PublishedState, stage: StageId, key: Key) -> bool {
    state.stages.get(&stage).is_some_and(|published| {
        published.key == key && published.files.iter().all(|f| output_dir.join(f).is_file())
    })
}

/// Publishes the files of `artifact_dir` (run `key` of `stage`) into `output_dir`, removes
/// files this stage published before and no longer has, and updates `state` (not saved).
pub fn publish_stage(
    output_dir: &Path,
    state: &mut PublishedState,
    stage: StageId,
    key: Key,
    artifact_dir: &Path,
) -> Result<(), EngineError> {
    let files = artifact_files(artifact_dir)?;
    for file in &files {
        let owner = state
            .stages
            .iter()
            .find(|(other, published)| **other != stage && published.files.contains(file));
        if let Some((other, _)) = owner {
            return Err(EngineError::PublishCollision {
                file: file.clone(),
                first: *other,
                second: stage,
            });
        }
    }
    for file in &files {
        link_or_copy_atomic(&artifact_dir.join(file), &output_dir.join(file))?;
    }
    if let Some(previous) = state.stages.get(&stage) {
        for stale in previous.files.iter().filter(|f| !files.contains(f)) {
            remove_published(output_dir, stale)?;
        }
    }
    state.stages.insert(stage, PublishedStage { key, files });
    Ok(())
}

/// Removes one published file and the directories it leaves empty (up to `output_dir`).
pub fn remove_published(output_dir: &Path, file: &str) -> Result<bool, EngineError> {
    let path = output_dir.join(file);
    let removed = remove_file_if_present(&path)?;
    let mut dir: Option<PathBuf> = path.parent().map(Path::to_path_buf);
    while let Some(current) = dir {
        if current == output_dir || !current.starts_with(output_dir) {
            break;
        }
        // A directory that still holds anything (e.g. the user's own files) stays.
        if fs::remove_dir(&current).is_err() {
            break;
        }
        dir = current.parent().map(Path::to_path_buf);
    }
    Ok(removed)
}

fn link_or_copy_atomic(source: &Path, dest: &Path) -> Result<(), EngineError> {
    if let Some(parent) = dest.parent() {
        fs::create_dir_all(parent).map_err(|e| EngineError::io("create directory", parent, e))?;
    }
    let temp = temp_sibling(dest);
    if fs::hard_link(source, &temp).is_err()
        && let Err(e) = fs::copy(source, &temp)
    {
        let _ = fs::remove_file(&temp);
        return Err(EngineError::io("copy into the output directory", source, e));
    }
    let renamed = rename(&temp, dest);
    if renamed.is_err() {
        let _ = fs::remove_file(&temp);
    }
    renamed
}

/// Removes temporaries a killed publish left in the output root or beside published files.
/// Only call while holding the output lock.
pub fn sweep_output_temporaries(
    output_dir: &Path,
    state: &PublishedState,
) -> Result<Vec<PathBuf>, EngineError> {
    let mut dirs: Vec<PathBuf> = vec![output_dir.to_path_buf()];
    for published in state.stages.values() {
        for file in &published.files {
            if let Some(parent) = output_dir.join(file).parent() {
                dirs.push(parent.to_path_buf());
            }
        }
    }
    dirs.sort();
    dirs.dedup();
    let mut removed = Vec::new();
    for dir in dirs {
        for entry in list_dir(&dir)? {
            let name = entry
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            if name.starts_with('.') && is_temp_name(&name) && entry.is_file() {
                remove_file_if_present(&entry)?;
                removed.push(entry);
            }
        }
    }
    Ok(removed)
}
