//! The one error a manifest can fail with, rendered like a compiler diagnostic so a researcher
//! can go straight to the file, line and key and see what to write instead.

use std::fmt;

/// Which class of mistake a [`ManifestError`] reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// The file could not be read at all (no position: line and column are 0).
    Unreadable,
    /// The text is not valid TOML.
    Syntax,
    /// A key that the section does not have.
    UnknownKey,
    /// A name outside a closed list (shape, size, orientation, metric group, mode, …).
    UnknownName,
    /// A value of the wrong type (e.g. a string where a number belongs).
    WrongType,
    /// A required key is absent.
    MissingKey,
    /// A value of the right type that is not allowed: out of range, repeated, badly formed,
    /// or inconsistent with another key.
    InvalidValue,
    /// A data file the key names (a replay or external dataset, a discussion) is missing or
    /// cannot be used; `found` says what is wrong inside it, at which of its lines.
    DataFile,
}

/// A manifest problem, located in the file. Boxed so `Result<Manifest, ManifestError>` stays
/// small; its fields are read through `Deref` (`error.line`, `error.key`, …).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct ManifestError(Box<Diagnostic>);

impl ManifestError {
    pub fn new(diagnostic: Diagnostic) -> Self {
        Self(Box::new(diagnostic))
    }

    pub fn into_diagnostic(self) -> Diagnostic {
        *self.0
    }
}

impl std::ops::Deref for ManifestError {
    type Target = Diagnostic;

    fn deref(&self) -> &Diagnostic {
        &self.0
    }
}

/// What a [`ManifestError`] says: where the problem is and what to write instead.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Diagnostic {
    pub kind: ErrorKind,
    /// The file label given when loading (usually the path as the user typed it).
    pub file: String,
    /// 1-based line of the offending text (0 only for [`ErrorKind::Unreadable`]).
    pub line: usize,
    /// 1-based column, counted in characters (0 only for [`ErrorKind::Unreadable`]).
    pub column: usize,
    /// Dotted key path such as `simulate.shapes[1]`; empty when the problem has no key
    /// (syntax errors, unreadable files).
    pub key: String,
    /// One-line summary, e.g. `unknown shape "cylindr"`.
    pub message: String,
    /// What was written (a name, or the offending TOML text), when there is something to show.
    pub found: Option<String>,
    /// What would be accepted there.
    pub allowed: Option<String>,
    /// The allowed name closest to what was written, when one is a likely typo.
    pub suggestion: Option<String>,
}

impl Diagnostic {
    /// Whether `message` already shows `found`, so the rendering need not repeat it.
    fn message_shows_found(&self) -> bool {
        matches!(self.kind, ErrorKind::UnknownKey | ErrorKind::UnknownName)
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.kind == ErrorKind::Unreadable {
            write!(f, "error: {} ({})", self.message, self.file)?;
        } else {
            write!(
                f,
                "error: {} in {}:{}:{}",
                self.message, self.file, self.line, self.column
            )?;
            if !self.key.is_empty() {
                write!(f, " (key {})", self.key)?;
            }
        }
        if let Some(found) = self.found.as_ref().filter(|_| !self.message_shows_found()) {
            write!(f, "\n  found: {found}")?;
        }
        if let Some(allowed) = &self.allowed {
            write!(f, "\n  allowed: {allowed}")?;
        }
        if let Some(suggestion) = &self.suggestion {
            write!(f, "\n  help: did you mean \"{suggestion}\"?")?;
        }
        Ok(())
    }
}
