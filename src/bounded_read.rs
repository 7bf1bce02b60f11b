//! Bounded reads of the files a user names (manifests, models, tables): only regular files (a
//! FIFO would block forever, `/dev/zero` would be read until memory runs out, a directory has no
//! content), and at most a stated size, checked before reading and enforced while reading (a
//! file that grows meanwhile is still cut off). Messages leave the path to the caller, which
//! names it in its own way (the manifest's diagnostic, a table's `path: …` prefix).

use std::fs::File;
use std::io::Read;
use std::path::Path;

/// Largest manifest read (bytes): the paper's is 3 kB.
pub const MANIFEST_LIMIT: u64 = 1 << 20;
/// Largest model JSON read (bytes): a 500-tree forest fully grown on the paper's 126 000 rows
/// is about 60 MB.
pub const MODEL_LIMIT: u64 = 1 << 30;
/// Largest table (CSV or Parquet) read (bytes): the paper's metrics are 60 MB.
pub const TABLE_LIMIT: u64 = 16 << 30;

/// Why a named file was not read.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    #[error("cannot read {what}: {error}")]
    Io {
        what: &'static str,
        path: std::path::PathBuf,
        error: std::io::Error,
    },
    #[error(
        "cannot read {what}: it is {kind}, not a regular file; give the path of a file (copy \
         a stream to a file first)"
    )]
    NotRegular {
        what: &'static str,
        path: std::path::PathBuf,
        kind: &'static str,
    },
    #[error(
        "cannot read {what}: it is {size} bytes, more than the {limit} bytes graspx reads as \
         {what}; is it the right file?"
    )]
    TooLarge {
        what: &'static str,
        path: std::path::PathBuf,
        size: u64,
        limit: u64,
    },
}

impl InputError {
    /// The message without its "cannot read <what>: " lead, for a caller that says that itself.
    pub fn reason(&self) -> String {
        let text = self.to_string();
        let what = match self {
            InputError::Io { what, .. }
            | InputError::NotRegular { what, .. }
            | InputError::TooLarge { what, .. } => what,
        };
        text.strip_prefix(&format!("cannot read {what}: "))
            .unwrap_or(&text)
            .to_owned()
    }
}

/// Opens `path` for reading if it is a regular file (symlinks followed) of at most `limit`
/// bytes; `what` names it in messages ("the manifest", "the model", "the table").
pub fn open_regular(path: &Path, what: &'static str, limit: u64) -> Result<File, InputError> {
    let io = |error| InputError::Io {
        what,
        path: path.to_path_buf(),
        error,
    };
    // Checked on the path before opening: opening a FIFO for reading blocks until a writer
    // comes.
    let metadata = std::fs::metadata(path).map_err(io)?;
    if !metadata.is_file() {
        return Err(InputError::NotRegular {
            what,
            path: path.to_path_buf(),
            kind: file_kind(&metadata.file_type()),
        });
    }
    if metadata.len() > limit {
        return Err(InputError::TooLarge {
            what,
            path: path.to_path_buf(),
            size: metadata.len(),
            limit,
        });
    }
    File::open(path).map_err(io)
}

/// The whole of a regular file of at most `limit` bytes.
pub fn read_regular(path: &Path, what: &'static str, limit: u64) -> Result<Vec<u8>, InputError> {
    let file = open_regular(path, what, limit)?;
    let mut bytes = Vec::new();
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|error| InputError::Io {
            what,
            path: path.to_path_buf(),
            error,
        })?;
    if bytes.len() as u64 > limit {
        return Err(InputError::TooLarge {
            what,
            path: path.to_path_buf(),
            size: bytes.len() as u64,
            limit,
        });
    }
    Ok(bytes)
}

/// What a non-regular file is, for messages.
pub fn file_kind(kind: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if kind.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if kind.is_char_device() {
            return "a character device";
        }
        if kind.is_block_device() {
            return "a block device";
        }
        if kind.is_socket() {
            return "a socket";
        }
    }
    if kind.is_dir() {
        "a directory"
    } else if kind.is_symlink() {
        "a symbolic link"
    } else if kind.is_file() {
        "a regular file"
    } else {
        "a special file"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_directories_and_oversized_files_are_refused() {
        let zero = read_regular(Path::new("/dev/zero"), "the manifest", MANIFEST_LIMIT);
        assert!(
            matches!(zero, Err(InputError::NotRegular { kind, .. }) if kind == "a character device")
        );
        let dir = tempfile::tempdir().unwrap();
        let directory = read_regular(dir.path(), "the table", TABLE_LIMIT).unwrap_err();
        assert!(directory.to_string().contains("a directory"), "{directory}");
        let big = dir.path().join("big.toml");
        std::fs::write(&big, vec![b'#'; 11]).unwrap();
        let error = read_regular(&big, "the manifest", 10).unwrap_err();
        assert!(error.to_string().contains("11 bytes"), "{error}");
        assert_eq!(read_regular(&big, "the manifest", 11).unwrap().len(), 11);
    }
}
