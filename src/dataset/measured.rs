//! A measured dataset (e.g. the authors' real-robot grasps): the rows a manifest's row filter
//! keeps (`[evaluate] external_filter` for Figure 7, `[simulate.replay] filter` for replays),
//! the outcome, and every registry column the dataset measured, optionally with `obj_size`
//! filled from the simulated objects (`[evaluate] fill_object_size`).
//!
//! A measured dataset rarely holds all 75 columns (a real hand has no finger-2 marker, no joint
//! encoders in the simulator's convention, …), so a column counts as measured when it has a
//! value in every kept row, and as not measured when it is absent or empty in every kept row.
//! A column empty in only some rows is an error naming the column and the first empty row:
//! training on it would need an imputation nobody chose, and dropping it silently would hide a
//! broken file. Rows count from 1 (the first data line below the header), as in every message
//! about a table.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use arrow::array::{Array, ArrayRef, AsArray, RecordBatch};
use arrow::compute::cast;
use arrow::datatypes::{DataType, Float64Type};
use ndarray::Array2;

use crate::classifier::{as_floats, finite, label_values, number, read_batch};
use crate::engine::{Table, TableError};
use crate::scene::objects::ObjectGeometry;
use crate::vocabulary::registry::{self, MetricColumn, MetricGroup};
use crate::vocabulary::{Shape, Size};

/// The label column, whether a grasp held: the measured dataset must have it, and every table of
/// attempts graspx writes calls it this (`episodes.parquet`, `metrics.parquet`,
/// `replays.parquet`, `predictions.parquet`).
pub const LABEL_COLUMN: &str = "success";
/// The columns `fill_object_size` reads the object from.
pub const SHAPE_COLUMN: &str = "shape";
pub const SIZE_COLUMN: &str = "size";

/// A measured dataset's path and content hash (or why it could not be read), taken when a stage
/// is built so that the stage's key reflects the file's content.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredFile {
    pub path: PathBuf,
    pub blake3: Result<String, String>,
}

impl MeasuredFile {
    pub fn hash(path: &Path) -> MeasuredFile {
        MeasuredFile {
            path: path.to_path_buf(),
            blake3: std::fs::read(path)
                .map(|bytes| blake3::hash(&bytes).to_hex().to_string())
                .map_err(|error| format!("cannot read {}: {error}", path.display())),
        }
    }

    /// The hash for a stage's key: the content's, or the reason it could not be read.
    pub fn key(&self) -> String {
        match &self.blake3 {
            Ok(hash) => hash.clone(),
            Err(problem) => format!("unreadable: {problem}"),
        }
    }

    /// Fails unless the file still has the content the stage's key was computed from.
    pub fn ensure_unchanged(&self) -> anyhow::Result<()> {
        let then = self.blake3.clone().map_err(anyhow::Error::msg)?;
        let now = MeasuredFile::hash(&self.path)
            .blake3
            .map_err(anyhow::Error::msg)?;
        anyhow::ensure!(
            now == then,
            "{} changed while graspx was running; run again",
            self.path.display()
        );
        Ok(())
    }
}

/// How to read the dataset.
#[derive(Debug, Clone, Copy)]
pub struct MeasuredOptions<'a> {
    /// The manifest key of `filter`, for messages (e.g. "[evaluate] external_filter").
    pub filter_key: &'static str,
    /// Column → value every kept row has.
    pub filter: &'a BTreeMap<String, String>,
    /// `fill_object_size`.
    pub fill_object_size: bool,
    /// Whether the kept rows must hold both outcomes: scoring a classifier (AUC) needs both,
    /// replays (an agreement count) do not.
    pub both_outcomes: bool,
}

/// The kept rows of the dataset, its measured registry columns and the outcome.
#[derive(Debug, Clone)]
pub struct MeasuredTable {
    pub path: PathBuf,
    /// The file's data row (from 1) of each kept row.
    pub rows: Vec<usize>,
    pub labels: Vec<bool>,
    /// The measured registry columns, in registry order; column `j` of `values`.
    pub columns: Vec<&'static MetricColumn>,
    /// Kept rows × measured columns, all finite.
    pub values: Array2<f64>,
    /// Whether `obj_size` was filled from the simulated objects.
    pub object_size_filled: bool,
}

impl MeasuredTable {
    /// The measured columns' names.
    pub fn column_names(&self) -> Vec<&'static str> {
        self.columns.iter().map(|column| column.name).collect()
    }

    /// The matrix column of `column`, if it was measured.
    pub fn position(&self, column: &str) -> Option<usize> {
        self.columns.iter().position(|c| c.name == column)
    }
}

/// A problem with the external dataset, naming the file, the column, the row and the fix.
#[derive(Debug, thiserror::Error)]
pub enum MeasuredError {
    #[error(transparent)]
    Read(#[from] crate::classifier::ClassifierError),
    #[error(transparent)]
    Table(#[from] TableError),
    /// A table problem, with what needed the column.
    #[error("{error}; {purpose} needs `{column}`{hint}", column = error.column())]
    Needs {
        purpose: &'static str,
        /// What the column holds or how to fix it, e.g. ` (each grasp's outcome, true/false)`.
        hint: &'static str,
        error: Box<TableError>,
    },
    #[error(
        "{path}: no row matches {key} {filter} (values of the filtered columns: {seen}); correct the filter"
    )]
    NoRows {
        path: PathBuf,
        key: &'static str,
        filter: String,
        seen: String,
    },
    #[error(
        "{path}: the {rows} rows kept by {key} are all {class}; scoring needs both outcomes (widen the filter)"
    )]
    OneClass {
        path: PathBuf,
        key: &'static str,
        rows: usize,
        class: &'static str,
    },
    #[error(
        "{path}: column `{column}` is empty in {empty} of the {rows} scored rows (first: row {row}); a column must have a value in every scored row or in none (fill the cells, drop the column, or narrow {key})"
    )]
    PartlyEmpty {
        path: PathBuf,
        key: &'static str,
        column: String,
        empty: usize,
        rows: usize,
        row: usize,
    },
    #[error("{path}: {purpose} needs a `{column}` column{hint}")]
    RequiredColumn {
        path: PathBuf,
        column: &'static str,
        purpose: &'static str,
        hint: String,
    },
}

impl MeasuredError {
    /// `error`, saying that `purpose` needs its column (and, in `hint`, what for).
    pub fn needs(
        purpose: &'static str,
        hint: &'static str,
    ) -> impl Fn(TableError) -> MeasuredError {
        move |error| MeasuredError::Needs {
            purpose,
            hint,
            error: Box::new(error),
        }
    }
}

/// Reads the dataset at `path` (CSV with a header row, or Parquet).
pub fn read_measured(
    path: &Path,
    options: MeasuredOptions<'_>,
) -> Result<MeasuredTable, MeasuredError> {
    measured_from_batch(path, &read_batch(path)?, options)
}

/// [`read_measured`] on the already-read contents of `path`, for callers that need the file's
/// other columns too.
pub fn measured_from_batch(
    path: &Path,
    batch: &RecordBatch,
    options: MeasuredOptions<'_>,
) -> Result<MeasuredTable, MeasuredError> {
    let file = path.display().to_string();
    let table = Table::supplied(&file, batch);
    let kept = kept_rows(&table, options.filter, options.filter_key)?;
    let all_labels = label_values(&table, LABEL_COLUMN).map_err(MeasuredError::needs(
        "the measured dataset",
        " (the outcome of each measured grasp, true/false)",
    ))?;
    let labels: Vec<bool> = kept.iter().map(|&row| all_labels[row]).collect();
    let successes = labels.iter().filter(|&&l| l).count();
    if options.both_outcomes && (successes == 0 || successes == labels.len()) {
        return Err(MeasuredError::OneClass {
            path: path.to_path_buf(),
            key: options.filter_key,
            rows: labels.len(),
            class: if successes == 0 {
                "failures"
            } else {
                "successes"
            },
        });
    }

    // Every registry column's kept cells, or None where the dataset did not measure it.
    let mut cells: Vec<Option<Vec<f64>>> = registry::all_columns()
        .iter()
        .map(|column| match table.any(column.name).ok() {
            Some(array) => measured_cells(&table, options.filter_key, column.name, array, &kept),
            None => Ok(None),
        })
        .collect::<Result<_, _>>()?;
    let is_size =
        |column: &MetricColumn| registry::group_of(column.name) == Some(MetricGroup::ObjSize);
    let object_size_filled = options.fill_object_size
        && registry::all_columns()
            .iter()
            .zip(&cells)
            .all(|(column, cells)| !is_size(column) || cells.is_none());
    if object_size_filled {
        let dimensions = object_dimensions(&table, &kept)?;
        let sizes = registry::all_columns().iter().zip(cells.iter_mut());
        for (axis, (_, cells)) in sizes.filter(|(column, _)| is_size(column)).enumerate() {
            *cells = Some(dimensions.iter().map(|d| d[axis]).collect());
        }
    }
    let (columns, values): (Vec<&'static MetricColumn>, Vec<Vec<f64>>) = registry::all_columns()
        .iter()
        .zip(cells)
        .filter_map(|(column, cells)| cells.map(|cells| (column, cells)))
        .unzip();
    let matrix = Array2::from_shape_fn((kept.len(), columns.len()), |(i, j)| values[j][i]);
    Ok(MeasuredTable {
        path: path.to_path_buf(),
        rows: kept.iter().map(|row| row + 1).collect(),
        labels,
        columns,
        values: matrix,
        object_size_filled,
    })
}

/// Text of each cell of `array` (`None` for an empty cell), for columns of any type that reads
/// as text (text, numbers, booleans).
fn cell_texts(
    table: &Table<'_>,
    column: &str,
    array: &ArrayRef,
) -> Result<Vec<Option<String>>, TableError> {
    let text = cast(array, &DataType::Utf8)
        .map_err(|_| table.wrong_type(column, "text (or numbers)", array))?;
    let text = text.as_string::<i32>();
    Ok((0..text.len())
        .map(|row| {
            (!text.is_null(row))
                .then(|| text.value(row).trim().to_owned())
                .filter(|cell| !cell.is_empty())
        })
        .collect())
}

/// The 0-based rows every filter pair matches, in file order.
pub fn kept_rows(
    table: &Table<'_>,
    filter: &BTreeMap<String, String>,
    key: &'static str,
) -> Result<Vec<usize>, MeasuredError> {
    let mut keep = vec![true; table.rows()];
    let mut seen = Vec::new();
    for (column, wanted) in filter {
        let array = table.any(column).map_err(MeasuredError::needs(
            key,
            " (filter on a column the file has)",
        ))?;
        let cells = cell_texts(table, column, array)?;
        let mut values: Vec<&str> = cells.iter().flatten().map(String::as_str).collect();
        values.sort_unstable();
        values.dedup();
        seen.push(format!("{column}: {}", values.join(", ")));
        for (row, cell) in cells.iter().enumerate() {
            keep[row] &= cell.as_deref() == Some(wanted.as_str());
        }
    }
    let kept: Vec<usize> = (0..keep.len()).filter(|&row| keep[row]).collect();
    if kept.is_empty() {
        return Err(MeasuredError::NoRows {
            path: PathBuf::from(table.file()),
            key,
            filter: filter
                .iter()
                .map(|(column, value)| format!("{column} = {value:?}"))
                .collect::<Vec<_>>()
                .join(", "),
            seen: if seen.is_empty() {
                "the file has no rows".to_owned()
            } else {
                seen.join("; ")
            },
        });
    }
    Ok(kept)
}

/// The kept cells of a registry column: `Some` when every one has a value, `None` when none
/// has; an error when only some have, or a value is not a finite number.
fn measured_cells(
    table: &Table<'_>,
    key: &'static str,
    column: &str,
    array: &ArrayRef,
    kept: &[usize],
) -> Result<Option<Vec<f64>>, MeasuredError> {
    let numbers: Vec<Option<f64>> = match array.data_type() {
        DataType::Utf8 | DataType::LargeUtf8 | DataType::Null => {
            let cells = cell_texts(table, column, array)?;
            kept.iter()
                .map(|&row| {
                    cells[row]
                        .as_deref()
                        .map(|text| number(table, column, row, text))
                        .transpose()
                })
                .collect::<Result<_, _>>()?
        }
        _ => {
            let floats = as_floats(table, column, array)?;
            let floats = floats.as_primitive::<Float64Type>();
            kept.iter()
                .map(|&row| (!floats.is_null(row)).then(|| floats.value(row)))
                .collect()
        }
    };
    let empty: Vec<usize> = (0..kept.len()).filter(|&i| numbers[i].is_none()).collect();
    if empty.len() == kept.len() {
        return Ok(None);
    }
    if let Some(&first) = empty.first() {
        return Err(MeasuredError::PartlyEmpty {
            path: PathBuf::from(table.file()),
            key,
            column: column.to_owned(),
            empty: empty.len(),
            rows: kept.len(),
            row: table.origin().row_number(kept[first]),
        });
    }
    let values: Vec<f64> = numbers.into_iter().flatten().collect();
    for (&row, &value) in kept.iter().zip(&values) {
        finite(table, column, row, value)?;
    }
    Ok(Some(values))
}

/// The simulated object's bounding-box extents (what the simulation writes into `obj_size`)
/// for each kept row's `shape` and `size`.
fn object_dimensions(table: &Table<'_>, kept: &[usize]) -> Result<Vec<[f64; 3]>, MeasuredError> {
    let purpose = "[evaluate] fill_object_size (or set fill_object_size = false)";
    Ok(row_objects(table, kept, purpose)?
        .into_iter()
        .map(|(shape, size)| ObjectGeometry::new(shape, size).dimensions)
        .collect())
}

/// The (shape, size) each kept row names in its `shape` and `size` columns; `purpose` says in
/// messages what needs them.
pub fn row_objects(
    table: &Table<'_>,
    kept: &[usize],
    purpose: &'static str,
) -> Result<Vec<(Shape, Size)>, MeasuredError> {
    let shapes: Vec<Shape> = parsed_cells(table, kept, SHAPE_COLUMN, purpose)?;
    let sizes: Vec<Size> = parsed_cells(table, kept, SIZE_COLUMN, purpose)?;
    Ok(shapes.into_iter().zip(sizes).collect())
}

/// The text of `column` in each kept row, every cell required.
pub fn required_cells(
    table: &Table<'_>,
    kept: &[usize],
    column: &'static str,
    purpose: &'static str,
) -> Result<Vec<String>, MeasuredError> {
    let needs = MeasuredError::needs(purpose, " in every kept row");
    let array = table.any(column).map_err(&needs)?;
    let cells = cell_texts(table, column, array).map_err(&needs)?;
    kept.iter()
        .map(|&row| {
            cells[row]
                .clone()
                .ok_or_else(|| needs(table.null(column, row)))
        })
        .collect()
}

/// [`required_cells`] parsed as a vocabulary name (shape, size, orientation).
pub fn parsed_cells<T>(
    table: &Table<'_>,
    kept: &[usize],
    column: &'static str,
    purpose: &'static str,
) -> Result<Vec<T>, MeasuredError>
where
    T: std::str::FromStr<Err = crate::vocabulary::UnknownName>,
{
    let cells = required_cells(table, kept, column, purpose)?;
    kept.iter()
        .zip(cells)
        .map(|(&row, cell)| {
            cell.parse().map_err(|e: crate::vocabulary::UnknownName| {
                MeasuredError::needs(purpose, " in every kept row")(table.invalid(column, row, e))
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, text: &str) -> PathBuf {
        let path = dir.join("measured.csv");
        std::fs::write(&path, text).unwrap();
        path
    }

    const TABLE: &str = "source,shape,size,success,obj_pos.x,obj_pos.y,finger_pos_distal.f2_x,obj_size.x\n\
        robot,box,large,true,0.01,0.1,,\n\
        sim,box,small,false,0.02,0.2,0.5,0.3\n\
        robot,vase,small,false,0.03,0.3,,\n";

    #[test]
    fn the_filter_keeps_matching_rows_and_empty_columns_are_not_measured() {
        let dir = tempfile::tempdir().unwrap();
        let path = write(dir.path(), TABLE);
        let filter = BTreeMap::from([("source".to_owned(), "robot".to_owned())]);
        let table = read_measured(
            &path,
            MeasuredOptions {
                filter_key: "[evaluate] external_filter",
                filter: &filter,
                fill_object_size: false,
                both_outcomes: true,
            },
        )
        .unwrap();
        assert_eq!(table.rows, [1, 3]);
        assert_eq!(table.labels, [true, false]);
        assert_eq!(table.column_names(), ["obj_pos.x", "obj_pos.y"]);
        assert_eq!(table.values.column(1).to_vec(), [0.1, 0.3]);
        assert!(!table.object_size_filled);

        let filled = read_measured(
            &path,
            MeasuredOptions {
                filter_key: "[evaluate] external_filter",
                filter: &filter,
                fill_object_size: true,
                both_outcomes: true,
            },
        )
        .unwrap();
        assert_eq!(
            filled.column_names(),
            [
                "obj_pos.x",
                "obj_pos.y",
                "obj_size.x",
                "obj_size.y",
                "obj_size.z"
            ]
        );
        let vase = ObjectGeometry::new(Shape::Vase, Size::Small).dimensions;
        let row = filled.values.row(1).to_vec();
        assert_eq!(row[2..], vase);
        assert_eq!(
            filled.values.row(0).to_vec()[2..],
            ObjectGeometry::new(Shape::Box, Size::Large).dimensions
        );
    }

    #[test]
    fn a_partly_empty_column_and_a_filter_matching_nothing_are_located_errors() {
        let dir = tempfile::tempdir().unwrap();
        let path = write(dir.path(), TABLE);
        let none = BTreeMap::new();
        let error = read_measured(
            &path,
            MeasuredOptions {
                filter_key: "[evaluate] external_filter",
                filter: &none,
                fill_object_size: false,
                both_outcomes: true,
            },
        )
        .unwrap_err()
        .to_string();
        assert!(
            error.contains(
                "`finger_pos_distal.f2_x` is empty in 2 of the 3 scored rows (first: row 1)"
            ),
            "{error}"
        );
        let wrong = BTreeMap::from([("source".to_owned(), "robto".to_owned())]);
        let error = read_measured(
            &path,
            MeasuredOptions {
                filter_key: "[evaluate] external_filter",
                filter: &wrong,
                fill_object_size: false,
                both_outcomes: true,
            },
        )
        .unwrap_err()
        .to_string();
        assert!(error.contains("source: robot, sim"), "{error}");
        let typo = BTreeMap::from([("sorce".to_owned(), "robot".to_owned())]);
        let error = read_measured(
            &path,
            MeasuredOptions {
                filter_key: "[evaluate] external_filter",
                filter: &typo,
                fill_object_size: false,
                both_outcomes: true,
            },
        )
        .unwrap_err()
        .to_string();
        assert!(error.contains("did you mean `source`"), "{error}");
    }

    #[test]
    fn a_missing_or_unreadable_label_is_located_and_says_what_needs_it() {
        let dir = tempfile::tempdir().unwrap();
        let none = BTreeMap::new();
        let options = MeasuredOptions {
            filter_key: "[evaluate] external_filter",
            filter: &none,
            fill_object_size: false,
            both_outcomes: true,
        };
        let path = write(
            dir.path(),
            "shape,size,succes,obj_pos.x\nbox,small,true,0.1\n",
        );
        let error = read_measured(&path, options).unwrap_err().to_string();
        assert!(
            error.contains("column `success` is missing (found: shape, size, succes, obj_pos.x) (did you mean `succes`?)"),
            "{error}"
        );
        assert!(
            error.contains("the measured dataset needs `success`"),
            "{error}"
        );

        let path = write(
            dir.path(),
            "shape,size,success,obj_pos.x\nbox,small,true,0.1\nbox,small,maybe,0.2\n",
        );
        let error = read_measured(&path, options).unwrap_err().to_string();
        assert!(
            error.contains("measured.csv: column `success`, row 2: `maybe` is not a label"),
            "{error}"
        );

        let path = write(
            dir.path(),
            "shape,size,success,obj_pos.x\nbox,small,true,0.1\nbox,small,false,inf\n",
        );
        let error = read_measured(&path, options).unwrap_err().to_string();
        assert!(
            error.contains("column `obj_pos.x`, row 2: inf is not a finite number"),
            "{error}"
        );
    }
}
