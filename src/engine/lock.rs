//! The output-directory lock: one graspx run per experiment directory at a time, so two runs
//! never publish into the same store or overwrite each other's files. The lock is an OS
//! advisory lock on `<output>/.lock` (released by the OS when the process dies, so a killed
//! run never leaves a stale lock); an exclusive owner writes its pid into the file for the
//! error message, shard runs (which share the lock) write nothing.
//!
//! `graspx clean` deletes the lock file while holding it. A run that opened the file just
//! before would then lock a file no longer in the directory, and a later run would lock a new
//! one: two owners. So after locking, a run checks that its file is still the one at the path,
//! and starts again if not.

use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use fs4::{FileExt, TryLockError};

use super::error::EngineError;

/// Name of the lock file inside the output directory.
pub const LOCK_FILE: &str = ".lock";

/// How often a run re-opens a lock file that was deleted under it before giving up.
const ATTEMPTS: usize = 16;

/// A lock on an output directory, held until dropped.
#[derive(Debug)]
pub struct OutputLock {
    dir: PathBuf,
    // Kept open: closing the file releases the lock.
    _file: File,
}

impl OutputLock {
    /// Takes the lock, creating `dir` if needed; fails at once if another run holds it.
    pub fn acquire(dir: &Path) -> Result<OutputLock, EngineError> {
        OutputLock::take(dir, LockKind::Exclusive)
    }

    /// Takes the lock shared with other shard runs (which write disjoint chunks), so a full
    /// run or a merge cannot start while shards are still writing on this machine. Advisory
    /// locks on a network file system may not reach across nodes; the merge job's dependency
    /// on the whole array is what orders them there.
    pub fn acquire_shared(dir: &Path) -> Result<OutputLock, EngineError> {
        OutputLock::take(dir, LockKind::Shared)
    }

    fn take(dir: &Path, kind: LockKind) -> Result<OutputLock, EngineError> {
        let path = dir.join(LOCK_FILE);
        for _ in 0..ATTEMPTS {
            std::fs::create_dir_all(dir)
                .map_err(|e| EngineError::io("create directory", dir, e))?;
            let file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(|e| EngineError::io("open lock file", &path, e))?;
            if let Some(lock) = OutputLock::lock_opened(dir, file, kind)? {
                return Ok(lock);
            }
        }
        Err(EngineError::io(
            "lock",
            &path,
            std::io::Error::other("the lock file was deleted each time it was locked"),
        ))
    }

    /// Locks `file`, opened from `dir`'s lock file; `None` if the file was deleted or replaced
    /// between the opening and the locking (the caller opens it again).
    fn lock_opened(
        dir: &Path,
        mut file: File,
        kind: LockKind,
    ) -> Result<Option<OutputLock>, EngineError> {
        let path = dir.join(LOCK_FILE);
        // Called through the trait: std's inherent `File::try_lock` has another error type.
        let attempt = match kind {
            LockKind::Exclusive => FileExt::try_lock(&file),
            LockKind::Shared => FileExt::try_lock_shared(&file),
        };
        match attempt {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => return Err(conflict(dir, &mut file, kind)),
            Err(TryLockError::Error(e)) => return Err(EngineError::io("lock", &path, e)),
        }
        if !is_at(&file, &path) {
            return Ok(None);
        }
        if kind == LockKind::Exclusive {
            file.set_len(0)
                .and_then(|()| file.seek(SeekFrom::Start(0)))
                .and_then(|_| writeln!(file, "{}", std::process::id()))
                .and_then(|()| file.flush())
                .map_err(|e| EngineError::io("write pid into lock file", &path, e))?;
        }
        Ok(Some(OutputLock {
            dir: dir.to_path_buf(),
            _file: file,
        }))
    }

    /// The locked directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum LockKind {
    Exclusive,
    Shared,
}

/// The error for a lock held by someone else: shard runs (shared holders, who leave no pid)
/// or one run whose pid the file holds.
fn conflict(dir: &Path, file: &mut File, wanted: LockKind) -> EngineError {
    // An exclusive request fails against shard runs too; a shared probe tells them apart,
    // so the pid an earlier run left in the file is never reported for them.
    if wanted == LockKind::Exclusive && FileExt::try_lock_shared(&*file).is_ok() {
        let _ = FileExt::unlock(&*file);
        return EngineError::LockedByShards {
            dir: dir.to_path_buf(),
        };
    }
    EngineError::Locked {
        dir: dir.to_path_buf(),
        pid: read_pid(file),
    }
}

fn read_pid(file: &mut File) -> Option<u32> {
    let mut text = String::new();
    file.read_to_string(&mut text).ok()?;
    text.trim().parse().ok()
}

/// Whether the open `file` is still the file at `path`.
#[cfg(unix)]
fn is_at(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(open), Ok(named)) => open.dev() == named.dev() && open.ino() == named.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn is_at(_file: &File, path: &Path) -> bool {
    path.is_file()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lock_file_deleted_before_it_was_locked_is_opened_again() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        OutputLock::acquire(&out).unwrap();
        // A run opens the lock file, then `clean` takes the lock, deletes the file and the
        // empty directory, and lets go, all before the run locks its (now deleted) file.
        let opened = File::open(out.join(LOCK_FILE)).unwrap();
        crate::engine::clean_output(&out, crate::engine::CleanOptions::default()).unwrap();
        assert!(!out.exists());
        let stale = OutputLock::lock_opened(&out, opened, LockKind::Exclusive).unwrap();
        assert!(stale.is_none(), "a deleted lock file was taken as the lock");
        // The run starts again on the new file, and is then the only owner.
        let held = OutputLock::acquire(&out).unwrap();
        assert!(matches!(
            OutputLock::acquire(&out),
            Err(EngineError::Locked { .. })
        ));
        drop(held);
    }

    #[test]
    fn shard_runs_are_reported_as_such_not_with_an_old_pid() {
        let dir = tempfile::tempdir().unwrap();
        // An earlier full run left its pid in the file.
        drop(OutputLock::acquire(dir.path()).unwrap());
        let first = OutputLock::acquire_shared(dir.path()).unwrap();
        let second = OutputLock::acquire_shared(dir.path()).unwrap();
        let error = OutputLock::acquire(dir.path()).unwrap_err();
        assert!(
            matches!(&error, EngineError::LockedByShards { dir: d } if d == dir.path()),
            "{error:?}"
        );
        assert!(!error.to_string().contains("pid"), "{error}");
        drop((first, second));
        OutputLock::acquire(dir.path()).unwrap();
    }
}
