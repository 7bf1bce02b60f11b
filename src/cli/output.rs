//! The file a command writes because the user named it (`--output` of `train`, `predict`,
//! `export`, `render`), checked before any work so nothing the user holds is destroyed:
//!
//! - an output that is one of the command's inputs (the same file, by device and inode, so a
//!   hard link or a symlink to it counts too) is refused;
//! - only a regular file is replaced; a FIFO, a device node, a directory or a socket is refused
//!   (`--output /dev/full` as root would otherwise "write" nothing);
//! - a symbolic link is written through: its target gets the new content (atomically, in the
//!   target's folder) and the link stays; a link to nothing is refused;
//! - a missing parent folder is created, and the summary line says so.

use std::path::{Path, PathBuf};

use super::Failure;
use crate::bounded_read::file_kind;

/// Where to write an output, once checked.
#[derive(Debug, Clone)]
pub struct OutputFile {
    /// The path as the user gave it (for messages).
    pub given: PathBuf,
    /// The file to replace: `given`, or the target of the symlink `given`.
    pub target: PathBuf,
    /// The folder that does not exist yet and will be created for it.
    pub new_folder: Option<PathBuf>,
}

impl OutputFile {
    /// Checks `given` (named by `flag`, e.g. `--output`) against the rules above; `inputs` are
    /// the command's input files with their flags.
    pub fn check(
        flag: &str,
        given: &Path,
        inputs: &[(&str, &Path)],
    ) -> Result<OutputFile, Failure> {
        let refuse =
            |why: String| Failure::input(anyhow::anyhow!("{flag} {}: {why}", given.display()));
        let target = match std::fs::symlink_metadata(given) {
            Err(error) if error.kind() == std::io::ErrorKind::NotFound => given.to_path_buf(),
            Err(error) => return Err(refuse(format!("cannot inspect it: {error}"))),
            Ok(meta) if meta.file_type().is_symlink() => match std::fs::canonicalize(given) {
                Ok(target) => target,
                Err(_) => {
                    return Err(refuse(
                        "is a symbolic link to nothing; remove the link or give another file"
                            .into(),
                    ));
                }
            },
            Ok(_) => given.to_path_buf(),
        };
        if let Ok(meta) = std::fs::metadata(&target) {
            if !meta.is_file() {
                return Err(refuse(format!(
                    "is {}; graspx replaces only regular files: give a file name",
                    file_kind(&meta.file_type())
                )));
            }
            for (input_flag, input) in inputs {
                if same_file(&meta, input) {
                    return Err(refuse(format!(
                        "is the input {input_flag} {}; writing it would destroy the input: give \
                         another file name",
                        input.display()
                    )));
                }
            }
        }
        let new_folder = match target.parent() {
            Some(parent) if !parent.as_os_str().is_empty() && !parent.exists() => {
                Some(parent.to_path_buf())
            }
            _ => None,
        };
        Ok(OutputFile {
            given: given.to_path_buf(),
            target,
            new_folder,
        })
    }

    /// How the summary line names what was written: the path, the symlink's target, the folder
    /// created.
    pub fn describe(&self) -> String {
        let mut text = self.given.display().to_string();
        if self.target != self.given {
            text.push_str(&format!(
                " (a link; wrote its target {})",
                self.target.display()
            ));
        }
        if let Some(folder) = &self.new_folder {
            text.push_str(&format!(" (created the folder {})", folder.display()));
        }
        text
    }
}

#[cfg(unix)]
fn same_file(output: &std::fs::Metadata, input: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    std::fs::metadata(input)
        .is_ok_and(|meta| meta.dev() == output.dev() && meta.ino() == output.ino())
}

#[cfg(not(unix))]
fn same_file(_output: &std::fs::Metadata, _input: &Path) -> bool {
    // No inode to compare: the caller's canonical paths are the next best check.
    false
}
