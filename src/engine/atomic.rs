//! Atomic file writes: content goes to a hidden temporary sibling, is flushed to disk, then
//! renamed over the final name, so a reader (or a run after a crash) sees either the old
//! file or the whole new one, never a partial file. Temporary names carry [`TEMP_MARKER`]
//! so leftovers of a killed run are recognised and swept by the next run.

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use super::error::EngineError;

/// Substring present in every temporary name the engine creates, and in no final name.
pub const TEMP_MARKER: &str = ".tmp-";

static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Whether a directory entry name is an engine temporary (a leftover if no run is active).
pub fn is_temp_name(name: &str) -> bool {
    name.contains(TEMP_MARKER)
}

/// A fresh temporary sibling of `path`: `.<name>.tmp-<pid>-<n>` in the same directory, so the
/// final rename never crosses file systems.
pub fn temp_sibling(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
    path.with_file_name(format!(".{name}{TEMP_MARKER}{}-{n}", std::process::id()))
}

/// Writes `bytes` to `path` atomically, creating the parent directory if needed.
pub fn write_file_atomic(path: &Path, bytes: &[u8]) -> Result<(), EngineError> {
    write_atomic_with(path, |writer| {
        writer
            .write_all(bytes)
            .map_err(|e| EngineError::io("write", path, e))
    })
}

/// Writes `value` as pretty JSON with a final newline to `path`, atomically.
pub fn write_json_atomic(path: &Path, value: &impl serde::Serialize) -> Result<(), EngineError> {
    let mut text = serde_json::to_string_pretty(value).map_err(|error| EngineError::Json {
        action: "serialise",
        path: path.to_path_buf(),
        error,
    })?;
    text.push('\n');
    write_file_atomic(path, text.as_bytes())
}

/// Runs `fill` on a buffered writer to a temporary sibling of `path`, then publishes it under
/// `path`. If `fill` fails, the temporary is removed and `path` is left as it was.
pub fn write_atomic_with<F>(path: &Path, fill: F) -> Result<(), EngineError>
where
    F: FnOnce(&mut BufWriter<File>) -> Result<(), EngineError>,
{
    let parent = parent_dir(path);
    fs::create_dir_all(&parent).map_err(|e| EngineError::io("create directory", &parent, e))?;
    let temp = temp_sibling(path);
    let result = (|| {
        let file = File::create(&temp).map_err(|e| EngineError::io("create", &temp, e))?;
        let mut writer = BufWriter::new(file);
        fill(&mut writer)?;
        let file = writer
            .into_inner()
            .map_err(|e| EngineError::io("write", &temp, e.into_error()))?;
        file.sync_all()
            .map_err(|e| EngineError::io("flush to disk", &temp, e))?;
        rename(&temp, path)
    })();
    if result.is_err() {
        // Best effort: the temp name is also swept by the next run.
        let _ = fs::remove_file(&temp);
    }
    result
}

/// Renames `from` to `to` (replacing a file at `to`) and makes the rename durable.
pub fn rename(from: &Path, to: &Path) -> Result<(), EngineError> {
    fs::rename(from, to).map_err(|e| EngineError::io("rename into place", to, e))?;
    sync_dir(&parent_dir(to))
}

/// Flushes a directory's entries to disk so renames into it survive a power cut.
pub fn sync_dir(dir: &Path) -> Result<(), EngineError> {
    #[cfg(unix)]
    {
        File::open(dir)
            .and_then(|d| d.sync_all())
            .map_err(|e| EngineError::io("flush directory", dir, e))?;
    }
    #[cfg(not(unix))]
    let _ = dir;
    Ok(())
}

fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failed_fill_leaves_old_content_and_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("state.json");
        write_file_atomic(&path, b"old").unwrap();
        let err = write_atomic_with(&path, |w| {
            w.write_all(b"partial").unwrap();
            Err(EngineError::InvalidKey {
                text: "boom".into(),
            })
        });
        assert!(err.is_err());
        assert_eq!(fs::read(&path).unwrap(), b"old");
        let names: Vec<String> = fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, vec!["state.json".to_owned()]);
    }

    #[test]
    fn temporaries_are_hidden_siblings_with_the_marker() {
        let temp = temp_sibling(Path::new("/x/y/episodes.parquet"));
        let name = temp.file_name().unwrap().to_string_lossy().into_owned();
        assert!(name.starts_with(".episodes.parquet.tmp-"), "{name}");
        assert!(is_temp_name(&name));
        assert!(!is_temp_name("episodes.parquet"));
        assert_eq!(temp.parent(), Some(Path::new("/x/y")));
    }
}
