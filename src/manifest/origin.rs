//! Where a manifest came from: its text, so that checks made after loading (of the data files it
//! names) can point at the key's line, and its project root, so that the paths it holds
//! resolve the same from any working directory.
//!
//! The project root is found from the manifest as cargo finds `Cargo.toml`: the nearest folder,
//! from the manifest's own upwards, that holds a file named [`PROJECT_MARKER`]; without one,
//! the manifest's own folder. Every relative path in a manifest (`experiment.output`, the
//! datasets, the discussion) is relative to that root. A manifest parsed from text (not a file)
//! has no root: its paths stay relative to the current directory.

use std::path::{Path, PathBuf};

use toml::de::DeTable;

use super::ManifestError;
use super::diagnose::{self, KeyPath, Source};

/// The file that marks a project's root folder (its content is not read).
pub const PROJECT_MARKER: &str = "graspx.root";

/// A manifest's file label, text and project root. Not part of what the manifest means: two
/// manifests that say the same thing are equal wherever they were read from.
#[derive(Debug, Clone, Default)]
pub struct ManifestOrigin {
    /// How messages name the manifest (the path as given).
    pub label: String,
    pub text: String,
    /// The folder relative paths resolve against: empty when it is the current directory (the
    /// paths stay relative), else absolute.
    pub root: PathBuf,
}

impl PartialEq for ManifestOrigin {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl ManifestOrigin {
    /// The diagnostic for a data file named at `key` (e.g. `["evaluate", "external_dataset"]`):
    /// `message` is the headline, `found` what is wrong in the file.
    pub fn data_file_error(
        &self,
        key: &[&str],
        message: String,
        found: String,
        allowed: Option<String>,
    ) -> ManifestError {
        let source = Source {
            label: &self.label,
            text: &self.text,
        };
        // The text parsed when the manifest was loaded, so it parses again.
        let root = DeTable::parse(&self.text)
            .unwrap_or_else(|_| toml::Spanned::new(0..0, DeTable::default()));
        diagnose::data_file_error(source, &root, &KeyPath::keys(key), message, found, allowed)
    }
}

/// The project root of the manifest at `path` (see the module docs), as [`ManifestOrigin::root`]
/// holds it. `None` when the manifest's folder cannot be resolved (the paths then stay relative
/// to the current directory, as they were).
pub fn project_root(path: &Path) -> Option<PathBuf> {
    let manifest = std::fs::canonicalize(path).ok()?;
    let folder = manifest.parent()?;
    let root = folder
        .ancestors()
        .find(|dir| dir.join(PROJECT_MARKER).is_file())
        .unwrap_or(folder);
    // The same (relative) paths as before for the usual case of running from the project root;
    // absolute ones from anywhere else.
    let cwd = std::env::current_dir().and_then(std::fs::canonicalize).ok();
    Some(if cwd.as_deref() == Some(root) {
        PathBuf::new()
    } else {
        root.to_path_buf()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_root_is_the_nearest_marked_folder_or_the_manifests_own() {
        let dir = tempfile::tempdir().unwrap();
        let base = std::fs::canonicalize(dir.path()).unwrap();
        let nested = base.join("project/experiments/deep");
        std::fs::create_dir_all(&nested).unwrap();
        let manifest = nested.join("m.toml");
        std::fs::write(&manifest, "").unwrap();
        // The test's current directory is the crate, outside the temporary folder.
        assert_eq!(project_root(&manifest).unwrap(), nested);
        std::fs::write(base.join("project").join(PROJECT_MARKER), "").unwrap();
        assert_eq!(project_root(&manifest).unwrap(), base.join("project"));
        assert_eq!(project_root(&base.join("absent.toml")), None);
    }
}
