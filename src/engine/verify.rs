//! Verified artifacts: each stage record lists the size and blake3 of every file the stage wrote,
//! and a cached stage is checked against that list before it is used (as another stage's input
//! or as a result to publish). A missing, unlisted, resized or rewritten file makes the stored
//! entry corrupt; the run then warns, naming the file, and recomputes the stage instead of
//! serving it.
//!
//! Hashing is what the check costs, so a [`Verifier`] remembers the hash of every file it has
//! read, by file identity (device and inode: a published hard link is the stored file) and
//! stamp (size and modification time): within one command each artifact is hashed at most
//! once, however many times it is checked.

use std::collections::{BTreeMap, HashMap};
use std::fmt;
use std::fs::{self, File};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::SystemTime;

use serde::{Deserialize, Serialize};

use super::error::EngineError;
use super::publish::artifact_files;

/// What a record says about one artifact file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ArtifactDigest {
    /// Bytes.
    pub size: u64,
    /// blake3 of the contents, 64 hexadecimal digits.
    pub blake3: String,
}

/// Why a stored entry cannot be trusted.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Damage {
    /// The record lists the file, the entry does not have it.
    Missing,
    /// The entry has a file its record does not list (e.g. a record of an older graspx).
    Unlisted,
    /// The file's length differs from the record's.
    Resized { recorded: u64, found: u64 },
    /// Same length, other contents.
    Rewritten,
    /// The file could not be read.
    Unreadable(String),
}

/// A damaged file of a stored entry.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Corruption {
    /// The file in the store.
    pub file: PathBuf,
    pub damage: Damage,
}

impl fmt::Display for Corruption {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let file = self.file.display();
        match &self.damage {
            Damage::Missing => write!(f, "{file} is missing"),
            Damage::Unlisted => write!(f, "{file} is not listed in its record"),
            Damage::Resized { recorded, found } => {
                write!(f, "{file} is {found} bytes, its record says {recorded}")
            }
            Damage::Rewritten => write!(f, "{file} differs from its record (blake3)"),
            Damage::Unreadable(why) => write!(f, "{file} cannot be read: {why}"),
        }
    }
}

/// Size and blake3 of `path`.
pub fn digest_file(path: &Path) -> Result<ArtifactDigest, EngineError> {
    let file = File::open(path).map_err(|e| EngineError::io("open", path, e))?;
    hash_open_file(file).map_err(|e| EngineError::io("hash", path, e))
}

fn hash_open_file(mut file: File) -> std::io::Result<ArtifactDigest> {
    let mut hasher = blake3::Hasher::new();
    let mut buffer = vec![0u8; 1 << 20];
    let mut size = 0u64;
    loop {
        let n = file.read(&mut buffer)?;
        if n == 0 {
            break;
        }
        hasher.update(&buffer[..n]);
        size += n as u64;
    }
    Ok(ArtifactDigest {
        size,
        blake3: hasher.finalize().to_hex().to_string(),
    })
}

/// Which file, in which state: a hash taken under one stamp is valid while the stamp holds.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
struct Stamp {
    identity: FileIdentity,
    size: u64,
    modified: Option<SystemTime>,
}

#[cfg(unix)]
type FileIdentity = (u64, u64);
#[cfg(not(unix))]
type FileIdentity = PathBuf;

#[cfg(unix)]
fn identity(_path: &Path, meta: &fs::Metadata) -> FileIdentity {
    use std::os::unix::fs::MetadataExt;
    (meta.dev(), meta.ino())
}

#[cfg(not(unix))]
fn identity(path: &Path, _meta: &fs::Metadata) -> FileIdentity {
    path.to_path_buf()
}

/// Checks stored entries against their records, hashing each file at most once.
#[derive(Debug, Default)]
pub struct Verifier {
    hashes: Mutex<HashMap<Stamp, String>>,
    hashed: AtomicU64,
}

impl Verifier {
    pub fn new() -> Verifier {
        Verifier::default()
    }

    /// How many times a file was read and hashed so far.
    pub fn files_hashed(&self) -> u64 {
        self.hashed.load(Ordering::Relaxed)
    }

    /// Digests of every artifact file in `dir` (a finished stage's output, before it is stored),
    /// remembered so that checking the stored entry later in this command costs nothing.
    pub fn digest_dir(&self, dir: &Path) -> Result<BTreeMap<String, ArtifactDigest>, EngineError> {
        let mut digests = BTreeMap::new();
        for file in artifact_files(dir)? {
            let path = dir.join(&file);
            let digest = digest_file(&path)?;
            self.hashed.fetch_add(1, Ordering::Relaxed);
            if let Ok(meta) = fs::metadata(&path) {
                self.remember(stamp(&path, &meta), &digest.blake3);
            }
            digests.insert(file, digest);
        }
        Ok(digests)
    }

    /// Whether `dir` holds exactly the files of `listed`, each with its recorded size and hash.
    pub fn check_entry(
        &self,
        dir: &Path,
        listed: &BTreeMap<String, ArtifactDigest>,
    ) -> Result<(), Corruption> {
        for (file, digest) in listed {
            let path = dir.join(file);
            self.check_file(&path, digest)
                .map_err(|damage| Corruption {
                    file: path.clone(),
                    damage,
                })?;
        }
        let present = artifact_files(dir).map_err(|error| Corruption {
            file: dir.to_path_buf(),
            damage: Damage::Unreadable(error.to_string()),
        })?;
        if let Some(extra) = present.iter().find(|file| !listed.contains_key(*file)) {
            return Err(Corruption {
                file: dir.join(extra),
                damage: Damage::Unlisted,
            });
        }
        Ok(())
    }

    /// Whether the file at `path` has `expected`'s size and hash.
    pub fn check_file(&self, path: &Path, expected: &ArtifactDigest) -> Result<(), Damage> {
        let meta = match fs::metadata(path) {
            Ok(meta) if meta.is_file() => meta,
            Ok(_) => return Err(Damage::Missing),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Err(Damage::Missing),
            Err(e) => return Err(Damage::Unreadable(e.to_string())),
        };
        if meta.len() != expected.size {
            return Err(Damage::Resized {
                recorded: expected.size,
                found: meta.len(),
            });
        }
        let stamp = stamp(path, &meta);
        let known = self.known(&stamp);
        let hash = match known {
            Some(hash) => hash,
            None => {
                let file = File::open(path).map_err(|e| Damage::Unreadable(e.to_string()))?;
                let digest = hash_open_file(file).map_err(|e| Damage::Unreadable(e.to_string()))?;
                self.hashed.fetch_add(1, Ordering::Relaxed);
                self.remember(stamp, &digest.blake3);
                digest.blake3
            }
        };
        if hash == expected.blake3 {
            Ok(())
        } else {
            Err(Damage::Rewritten)
        }
    }

    fn known(&self, stamp: &Stamp) -> Option<String> {
        self.hashes
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
            .get(stamp)
            .cloned()
    }

    fn remember(&self, stamp: Stamp, hash: &str) {
        self.hashes
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
            .insert(stamp, hash.to_owned());
    }
}

fn stamp(path: &Path, meta: &fs::Metadata) -> Stamp {
    Stamp {
        identity: identity(path, meta),
        size: meta.len(),
        modified: meta.modified().ok(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_is_hashed_once_while_unchanged() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("a.bin"), b"0123456789").unwrap();
        let verifier = Verifier::new();
        let listed = verifier.digest_dir(dir.path()).unwrap();
        assert_eq!(listed["a.bin"].size, 10);
        assert_eq!(verifier.files_hashed(), 1);
        verifier.check_entry(dir.path(), &listed).unwrap();
        verifier.check_entry(dir.path(), &listed).unwrap();
        assert_eq!(verifier.files_hashed(), 1);
        // A hard link (a published copy) is the same file: no second hash.
        #[cfg(unix)]
        {
            std::fs::hard_link(dir.path().join("a.bin"), dir.path().join("link.bin")).unwrap();
            verifier
                .check_file(&dir.path().join("link.bin"), &listed["a.bin"])
                .unwrap();
            assert_eq!(verifier.files_hashed(), 1);
        }
        // A fresh verifier (the next command) hashes again.
        let next = Verifier::new();
        next.check_file(&dir.path().join("a.bin"), &listed["a.bin"])
            .unwrap();
        assert_eq!(next.files_hashed(), 1);
    }

    #[test]
    fn every_kind_of_damage_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.bin");
        std::fs::write(&path, b"0123456789").unwrap();
        let listed = Verifier::new().digest_dir(dir.path()).unwrap();
        let damage = |verifier: &Verifier| verifier.check_entry(dir.path(), &listed).unwrap_err();

        std::fs::write(&path, b"01234").unwrap();
        let resized = damage(&Verifier::new());
        assert_eq!(
            resized.damage,
            Damage::Resized {
                recorded: 10,
                found: 5
            }
        );
        assert!(
            resized
                .to_string()
                .ends_with("a.bin is 5 bytes, its record says 10")
        );

        std::fs::write(&path, b"9876543210").unwrap();
        assert_eq!(damage(&Verifier::new()).damage, Damage::Rewritten);

        std::fs::remove_file(&path).unwrap();
        assert_eq!(damage(&Verifier::new()).damage, Damage::Missing);

        std::fs::write(&path, b"0123456789").unwrap();
        std::fs::write(dir.path().join("b.bin"), b"extra").unwrap();
        let unlisted = damage(&Verifier::new());
        assert_eq!(unlisted.damage, Damage::Unlisted);
        assert_eq!(unlisted.file, dir.path().join("b.bin"));
    }
}
