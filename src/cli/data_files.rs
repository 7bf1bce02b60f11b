//! The data files a manifest names, opened and checked the way the stages will read them, by
//! `graspx validate` and before `graspx run` (and `merge`) starts any stage: a missing replay
//! or external dataset, a wrong format, a missing or mistyped column, a non-finite number or a
//! duplicated column name is bad input (exit 2) found in a second, not after an hour of
//! simulation. The diagnostic points at the manifest's file, line and key, and at the data
//! file's line (as an editor counts it; Parquet files have rows, not lines).

use std::path::Path;

use crate::classifier::ClassifierError;
use crate::dataset::lines::record_lines;
use crate::dataset::measured::{MeasuredError, MeasuredOptions, read_measured};
use crate::engine::TableError;
use crate::engine::table::Origin;
use crate::manifest::{Manifest, ManifestError};
use crate::simulate::replay::read_start_poses;

/// Checks every data file `manifest` names; the first problem is the error.
pub fn check_data_files(manifest: &Manifest) -> Result<(), ManifestError> {
    if let Some(dataset) = &manifest.simulate.replay.dataset {
        let path = manifest.resolve(dataset);
        read_start_poses(&path, &manifest.simulate.replay).map_err(|error| {
            located(
                manifest,
                &["simulate", "replay", "dataset"],
                "the replay dataset",
                &path,
                &error,
            )
        })?;
    }
    let evaluate = &manifest.evaluate;
    if let Some(dataset) = &evaluate.external_dataset {
        let path = manifest.resolve(dataset);
        let options = MeasuredOptions {
            filter_key: "[evaluate] external_filter",
            filter: &evaluate.external_filter,
            fill_object_size: evaluate.fill_object_size,
            both_outcomes: true,
        };
        read_measured(&path, options).map_err(|error| {
            located(
                manifest,
                &["evaluate", "external_dataset"],
                "the external dataset",
                &path,
                &error,
            )
        })?;
    }
    if let Some(discussion) = &evaluate.discussion {
        let path = manifest.resolve(discussion);
        if let Err(error) = std::fs::read_to_string(&path) {
            return Err(manifest.origin.data_file_error(
                &["evaluate", "discussion"],
                format!("cannot read the discussion {}", path.display()),
                error.to_string(),
                Some(help(manifest)),
            ));
        }
    }
    Ok(())
}

/// `error` in the data file `path` (named at `key` for `what`), located in both files.
fn located(
    manifest: &Manifest,
    key: &[&str],
    what: &str,
    path: &Path,
    error: &MeasuredError,
) -> ManifestError {
    let fix =
        if matches!(error, MeasuredError::Read(ClassifierError::Read { .. })) && !path.is_file() {
            Some(help(manifest))
        } else {
            None
        };
    let place = match data_line(path, error) {
        Some(Place::Line(line)) => format!("line {line}: "),
        Some(Place::Row(row)) => format!("row {row}: "),
        None => String::new(),
    };
    manifest.origin.data_file_error(
        key,
        format!("{what} {} cannot be used", path.display()),
        format!("{place}{error}"),
        fix,
    )
}

/// How relative paths resolve, for a file that is not there.
fn help(manifest: &Manifest) -> String {
    let root = &manifest.origin.root;
    let root = if root.as_os_str().is_empty() {
        "the current directory".to_owned()
    } else {
        root.display().to_string()
    };
    format!(
        "an existing file; relative paths start at the project root, {root} (the nearest folder above the manifest with a `{}` file, else the manifest's folder)",
        crate::manifest::PROJECT_MARKER
    )
}

/// Where in the data file a problem is.
#[derive(Debug, PartialEq)]
enum Place {
    /// The line in a CSV file (from 1, the header's).
    Line(usize),
    /// The data row in a Parquet file (from 1).
    Row(usize),
}

/// The data file's line (CSV) or row (Parquet) that `error` is about, if it is about one; a
/// column problem (missing, mistyped, named twice) is on the header line.
fn data_line(path: &Path, error: &MeasuredError) -> Option<Place> {
    let lines = record_lines(path);
    let row = match row_of(error)? {
        Some(row) => row,
        None => return lines.map(|_| Place::Line(1)),
    };
    // Rows as messages number them, back to the record's index.
    let index = row.checked_sub(Origin::Supplied.row_number(0))?;
    Some(match lines {
        Some(lines) => Place::Line(*lines.get(index)?),
        None => Place::Row(index + 1),
    })
}

/// `Some(Some(row))` for a problem in a row (as messages number it), `Some(None)` for one in
/// the header, `None` for one about the whole file or the filter.
fn row_of(error: &MeasuredError) -> Option<Option<usize>> {
    fn of_table(error: &TableError) -> Option<Option<usize>> {
        match error {
            TableError::Null { row, .. } | TableError::Invalid { row, .. } => Some(Some(*row)),
            TableError::MissingColumn { .. } | TableError::WrongType { .. } => Some(None),
        }
    }
    match error {
        MeasuredError::Table(error) | MeasuredError::Read(ClassifierError::Table(error)) => {
            of_table(error)
        }
        MeasuredError::Needs { error, .. } => of_table(error),
        MeasuredError::PartlyEmpty { row, .. } => Some(Some(*row)),
        MeasuredError::Read(ClassifierError::DuplicatedName { .. })
        | MeasuredError::RequiredColumn { .. } => Some(None),
        _ => None,
    }
}
