//! The output-directory lock: one graspx run per experiment directory at a time, so two runs
//! never publish into the same store or overwrite each other's files. The lock is an OS
//! advisory lock on `<output>/.lock` (released by the OS when the process dies, so a killed
//! run never leaves a stale lock); the file holds the owner's pid for the error message.

use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use fs4::{FileExt, TryLockError};

use super::error::EngineError;

/// Name of the lock file inside the output directory.
pub const LOCK_FILE: &str = ".lock";

/// An exclusive lock on an output directory, held until dropped.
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
        std::fs::create_dir_all(dir).map_err(|e| EngineError::io("create directory", dir, e))?;
        let path = dir.join(LOCK_FILE);
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(|e| EngineError::io("open lock file", &path, e))?;
        // Called through the trait: std's inherent `File::try_lock` has another error type.
        let attempt = match kind {
            LockKind::Exclusive => FileExt::try_lock(&file),
            LockKind::Shared => FileExt::try_lock_shared(&file),
        };
        match attempt {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                return Err(EngineError::Locked {
                    dir: dir.to_path_buf(),
                    pid: read_pid(&mut file),
                });
            }
            Err(TryLockError::Error(e)) => return Err(EngineError::io("lock", &path, e)),
        }
        if kind == LockKind::Shared {
            // Shard runs share the file; the pid is only written by an exclusive owner.
            return Ok(OutputLock {
                dir: dir.to_path_buf(),
                _file: file,
            });
        }
        file.set_len(0)
            .and_then(|()| file.seek(SeekFrom::Start(0)))
            .and_then(|_| writeln!(file, "{}", std::process::id()))
            .and_then(|()| file.flush())
            .map_err(|e| EngineError::io("write pid into lock file", &path, e))?;
        Ok(OutputLock {
            dir: dir.to_path_buf(),
            _file: file,
        })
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

fn read_pid(file: &mut File) -> Option<u32> {
    let mut text = String::new();
    file.read_to_string(&mut text).ok()?;
    text.trim().parse().ok()
}
