//! The content-addressed artifact store under `<output>/.cache/`:
//!
//! ```text
//! .cache/<stage>/<key>/             finished artifacts + record.json (present ⇒ fresh)
//! .cache/<stage>/<key>.tmp-<pid>/   a run in progress; renamed to <key>/ when complete
//! .cache/<stage>/<key>.chunks/      completed chunks of an interrupted chunked run
//! ```
//!
//! A stage directory only ever appears under its final name complete, with its record,
//! so a crash at any point leaves either a fresh entry or none. What happens to it afterwards
//! (a disk error, a truncated copy, an rsync between nodes) is caught by [`ArtifactStore::lookup`],
//! which checks the files against the record's digests.

use std::fs;
use std::path::{Path, PathBuf};

use super::atomic::{TEMP_MARKER, is_temp_name, rename};
use super::error::EngineError;
use super::key::Key;
use super::record::StageRecord;
use super::stage_id::StageId;
use super::verify::{Corruption, Verifier};

/// Name of the store directory inside the output directory.
pub const CACHE_DIR: &str = ".cache";

const CHUNKS_SUFFIX: &str = ".chunks";

/// What the store holds for one (stage, key).
#[derive(Debug, Clone, PartialEq)]
pub enum Lookup {
    /// A finished run whose files match its record: safe to use and publish.
    Fresh(Box<StageRecord>),
    /// A finished run with a damaged file: to be recomputed, never used.
    Corrupt(Corruption),
    /// No finished run.
    Absent,
}

impl Lookup {
    /// The record, if the entry can be used.
    pub fn fresh(self) -> Option<StageRecord> {
        match self {
            Lookup::Fresh(record) => Some(*record),
            Lookup::Corrupt(_) | Lookup::Absent => None,
        }
    }
}

/// Paths and atomic operations of one output directory's store.
#[derive(Debug, Clone)]
pub struct ArtifactStore {
    root: PathBuf,
}

impl ArtifactStore {
    pub fn new(output_dir: &Path) -> ArtifactStore {
        ArtifactStore {
            root: output_dir.join(CACHE_DIR),
        }
    }

    /// `<output>/.cache`.
    pub fn root(&self) -> &Path {
        &self.root
    }

    pub fn stage_dir(&self, stage: StageId) -> PathBuf {
        self.root.join(stage.name())
    }

    /// Final directory of the artifacts of `stage` with `key`.
    pub fn artifact_dir(&self, stage: StageId, key: Key) -> PathBuf {
        self.stage_dir(stage).join(key.to_string())
    }

    /// Persistent directory for the chunks of an in-progress chunked run.
    pub fn chunks_dir(&self, stage: StageId, key: Key) -> PathBuf {
        self.stage_dir(stage).join(format!("{key}{CHUNKS_SUFFIX}"))
    }

    /// Persistent directory of `stage` shared by all its keys, for work that depends on less
    /// than the whole key and is named by its own content key inside (see
    /// `StageContext::reuse_dir`).
    pub fn reuse_dir(&self, stage: StageId) -> PathBuf {
        self.stage_dir(stage).join("reuse")
    }

    /// Every chunks directory of `stage`, whatever its key (shards of other manifests included).
    pub fn all_chunks_dirs(&self, stage: StageId) -> Result<Vec<PathBuf>, EngineError> {
        let dir = self.stage_dir(stage);
        let entries = match fs::read_dir(&dir) {
            Ok(entries) => entries,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
            Err(e) => return Err(EngineError::io("list", &dir, e)),
        };
        let mut dirs = Vec::new();
        for entry in entries {
            let entry = entry.map_err(|e| EngineError::io("list", &dir, e))?;
            if entry.file_name().to_string_lossy().ends_with(CHUNKS_SUFFIX) {
                dirs.push(entry.path());
            }
        }
        dirs.sort();
        Ok(dirs)
    }

    /// The record of a finished run of `stage` with `key`, if the store holds a readable one,
    /// without checking the files (for what a record says, not for using its files: see
    /// [`Self::lookup`]). An unreadable or mismatched record counts as absent.
    pub fn read_record(&self, stage: StageId, key: Key) -> Option<StageRecord> {
        let record = StageRecord::read_from(&self.artifact_dir(stage, key)).ok()??;
        (record.stage == stage && record.key == key).then_some(record)
    }

    /// The stored run of `stage` with `key`, its files checked against the record's digests.
    pub fn lookup(&self, stage: StageId, key: Key, verifier: &Verifier) -> Lookup {
        let Some(record) = self.read_record(stage, key) else {
            return Lookup::Absent;
        };
        match verifier.check_entry(&self.artifact_dir(stage, key), &record.artifacts) {
            Ok(()) => Lookup::Fresh(Box::new(record)),
            Err(corruption) => Lookup::Corrupt(corruption),
        }
    }

    /// Creates an empty temporary directory for a new run of `stage` with `key`.
    pub fn begin(&self, stage: StageId, key: Key) -> Result<PathBuf, EngineError> {
        let temp = self
            .stage_dir(stage)
            .join(format!("{key}{TEMP_MARKER}{}", std::process::id()));
        remove_dir_if_present(&temp)?;
        fs::create_dir_all(&temp).map_err(|e| EngineError::io("create directory", &temp, e))?;
        Ok(temp)
    }

    /// Writes `record` into the run's temporary directory and renames it to its final name,
    /// replacing an older entry for the same key (a forced re-run). Removes the chunks.
    pub fn commit(&self, temp: &Path, record: &StageRecord) -> Result<PathBuf, EngineError> {
        record.write_into(temp)?;
        make_files_read_only(temp)?;
        let target = self.artifact_dir(record.stage, record.key);
        if target.exists() {
            let old = PathBuf::from(format!(
                "{}{TEMP_MARKER}{}-old",
                target.display(),
                std::process::id()
            ));
            remove_dir_if_present(&old)?;
            rename(&target, &old)?;
            rename(temp, &target)?;
            remove_dir_if_present(&old)?;
        } else {
            rename(temp, &target)?;
        }
        remove_dir_if_present(&self.chunks_dir(record.stage, record.key))?;
        Ok(target)
    }

    /// Removes leftovers of runs that died: temporary directories and partial chunk files.
    /// Only call while holding the output lock, when no other run can own them.
    pub fn sweep_temporaries(&self) -> Result<Vec<PathBuf>, EngineError> {
        let mut removed = Vec::new();
        for stage in StageId::ALL {
            let stage_dir = self.stage_dir(stage);
            for entry in list_dir(&stage_dir)? {
                let name = entry.file_name().map(|n| n.to_string_lossy().into_owned());
                let name = name.unwrap_or_default();
                if is_temp_name(&name) {
                    remove_path(&entry)?;
                    removed.push(entry);
                } else if name.ends_with(CHUNKS_SUFFIX) {
                    for chunk in list_dir(&entry)? {
                        let chunk_name =
                            chunk.file_name().map(|n| n.to_string_lossy().into_owned());
                        if is_temp_name(&chunk_name.unwrap_or_default()) {
                            remove_path(&chunk)?;
                            removed.push(chunk);
                        }
                    }
                }
            }
        }
        Ok(removed)
    }
}

/// Stored artifacts are shared by hard link with the published copies; read-only files stop
/// an in-place overwrite of a published file (e.g. pandas `to_parquet` onto the same path)
/// from silently corrupting the cache. Deleting and renaming still work.
fn make_files_read_only(dir: &Path) -> Result<(), EngineError> {
    for entry in list_dir(dir)? {
        let meta =
            fs::symlink_metadata(&entry).map_err(|e| EngineError::io("inspect", &entry, e))?;
        if meta.is_dir() {
            make_files_read_only(&entry)?;
        } else if meta.is_file() {
            let mut permissions = meta.permissions();
            permissions.set_readonly(true);
            fs::set_permissions(&entry, permissions)
                .map_err(|e| EngineError::io("make read-only", &entry, e))?;
        }
    }
    Ok(())
}

/// Entries of `dir`, sorted; empty if `dir` does not exist.
pub(crate) fn list_dir(dir: &Path) -> Result<Vec<PathBuf>, EngineError> {
    let entries = match fs::read_dir(dir) {
        Ok(entries) => entries,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(EngineError::io("list directory", dir, e)),
    };
    let mut paths = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| EngineError::io("list directory", dir, e))?;
        paths.push(entry.path());
    }
    paths.sort();
    Ok(paths)
}

pub(crate) fn remove_dir_if_present(dir: &Path) -> Result<(), EngineError> {
    match fs::remove_dir_all(dir) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(EngineError::io("remove directory", dir, e)),
    }
}

pub(crate) fn remove_file_if_present(path: &Path) -> Result<bool, EngineError> {
    match fs::remove_file(path) {
        Ok(()) => Ok(true),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(false),
        Err(e) => Err(EngineError::io("remove", path, e)),
    }
}

fn remove_path(path: &Path) -> Result<(), EngineError> {
    let is_dir = fs::symlink_metadata(path).is_ok_and(|m| m.is_dir());
    if is_dir {
        remove_dir_if_present(path)
    } else {
        remove_file_if_present(path).map(|_| ())
    }
}
