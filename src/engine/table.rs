//! Typed, located reading of Arrow tables: the one place where a column is looked up by name,
//! checked for its type and read row by row.
//!
//! Every table reader goes through [`Table`], so a missing column, a column of the wrong type,
//! an empty cell or a name that is not in the vocabulary all come back as one [`TableError`] that
//! names the file, the column and (where it applies) the row, with the fix. What the fix is, and
//! how rows are numbered, depends on who wrote the table ([`Origin`]): for an artifact, re-run
//! the stage that writes the file; for a table the user supplied, edit it. Writers build their batches from the same row types (see each artifact's
//! module); this module only reads.
//!
//! `serde_arrow` would derive this mapping, but its newest release (0.15) supports Arrow up to
//! 59 and graspx is on Arrow 60, so the accessors are written here, once.

use std::fmt::Display;
use std::str::FromStr;

use arrow::array::{
    Array, ArrayRef, BooleanArray, FixedSizeListArray, Float64Array, RecordBatch, StringArray,
    UInt32Array, UInt64Array,
};

use crate::suggest::did_you_mean;

/// Who wrote a table: decides how its errors number rows and which fix they suggest.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Origin {
    /// An artifact a graspx stage wrote. Rows are numbered by their index from 0 (as `episode`
    /// and `config_index` are); the fix is to re-run the stage that writes the file.
    Artifact,
    /// A table the user supplied (a CSV or Parquet file given on the command line or in the
    /// manifest). Rows are numbered from 1, the first data line below the header, as a
    /// spreadsheet shows them; the fix is to edit the file or what is asked of it.
    Supplied,
}

impl Origin {
    /// How messages number the row at `index`.
    pub fn row_number(self, index: usize) -> usize {
        match self {
            Origin::Artifact => index,
            Origin::Supplied => index + 1,
        }
    }

    fn missing_fix(self) -> &'static str {
        match self {
            Origin::Artifact => {
                "the file was written by another graspx version or another stage: re-run the stage that writes it (`graspx run --force <stage>`)"
            }
            Origin::Supplied => "add the column to the file, or name a column it has",
        }
    }

    fn type_fix(self) -> &'static str {
        match self {
            Origin::Artifact => {
                "the file is from an incompatible graspx version: re-run the stage that writes it (`graspx run --force <stage>`)"
            }
            Origin::Supplied => "convert the column, or select only columns of that type",
        }
    }

    fn null_fix(self) -> &'static str {
        match self {
            Origin::Artifact => "it must always have a value",
            Origin::Supplied => "fill or drop the row",
        }
    }
}

/// Most column names a message lists; a wide table (120 metric columns) gets a count instead.
const NAMES_SHOWN: usize = 12;

/// `a, b, c`, or the first [`NAMES_SHOWN`] and how many more.
fn shown_names(names: &[&str]) -> String {
    if names.len() <= NAMES_SHOWN {
        return names.join(", ");
    }
    format!(
        "{}, … and {} more",
        names[..NAMES_SHOWN].join(", "),
        names.len() - NAMES_SHOWN
    )
}

/// Why a table could not be read. Rows are numbered as the table's [`Origin`] says.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TableError {
    #[error(
        "{file}: column `{column}` is missing (found: {found}){hint}; {fix}",
        hint = suggestion.as_ref().map(|near| format!(" (did you mean `{near}`?)")).unwrap_or_default(),
        fix = origin.missing_fix()
    )]
    MissingColumn {
        file: String,
        column: String,
        found: String,
        /// The found column closest to `column`, if one is close enough to be a typo.
        suggestion: Option<String>,
        origin: Origin,
    },
    #[error(
        "{file}: column `{column}` is {found}, expected {expected}; {fix}",
        fix = origin.type_fix()
    )]
    WrongType {
        file: String,
        column: String,
        expected: String,
        found: String,
        origin: Origin,
    },
    #[error(
        "{file}: column `{column}` is empty (null) in row {row}; {fix}",
        fix = origin.null_fix()
    )]
    Null {
        file: String,
        column: String,
        row: usize,
        origin: Origin,
    },
    #[error("{file}: column `{column}`, row {row}: {problem}")]
    Invalid {
        file: String,
        column: String,
        row: usize,
        problem: String,
    },
}

impl TableError {
    /// The column the error is about.
    pub fn column(&self) -> &str {
        match self {
            TableError::MissingColumn { column, .. }
            | TableError::WrongType { column, .. }
            | TableError::Null { column, .. }
            | TableError::Invalid { column, .. } => column,
        }
    }
}

/// One Arrow batch and the file it came from (named in every error).
#[derive(Debug, Clone, Copy)]
pub struct Table<'a> {
    file: &'a str,
    batch: &'a RecordBatch,
    origin: Origin,
}

impl<'a> Table<'a> {
    /// An artifact graspx wrote; `file` is how errors name the table: usually its path, or
    /// the artifact's file name.
    pub fn new(file: &'a str, batch: &'a RecordBatch) -> Self {
        Self {
            file,
            batch,
            origin: Origin::Artifact,
        }
    }

    /// A table the user supplied (rows numbered from 1, fixes that say to edit the file).
    pub fn supplied(file: &'a str, batch: &'a RecordBatch) -> Self {
        Self {
            origin: Origin::Supplied,
            ..Self::new(file, batch)
        }
    }

    pub fn origin(&self) -> Origin {
        self.origin
    }

    pub fn file(&self) -> &'a str {
        self.file
    }

    pub fn rows(&self) -> usize {
        self.batch.num_rows()
    }

    /// Whether the table has a column of this name.
    pub fn has(&self, column: &str) -> bool {
        self.batch.column_by_name(column).is_some()
    }

    /// The table's column names, in order.
    pub fn names(&self) -> Vec<&'a str> {
        let fields = self.batch.schema_ref().fields();
        fields.iter().map(|f| f.name().as_str()).collect()
    }

    /// The column's array, of any type (for readers that accept several types).
    pub fn any(&self, column: &str) -> Result<&'a ArrayRef, TableError> {
        self.batch
            .column_by_name(column)
            .ok_or_else(|| self.missing(column))
    }

    /// The error for a column the table does not have.
    pub fn missing(&self, column: &str) -> TableError {
        let names = self.names();
        TableError::MissingColumn {
            file: self.file.to_owned(),
            column: column.to_owned(),
            suggestion: did_you_mean(column, names.iter().copied()).map(str::to_owned),
            found: shown_names(&names),
            origin: self.origin,
        }
    }

    /// The column's array as `A`, or a located type error.
    pub fn array<A: TypedArray>(&self, column: &str) -> Result<&'a A, TableError> {
        let array = self.any(column)?;
        array
            .as_any()
            .downcast_ref::<A>()
            .ok_or_else(|| self.wrong_type(column, A::EXPECTED, array))
    }

    /// The column, read row by row with located errors.
    pub fn column<A: TypedArray>(&self, column: &str) -> Result<Column<'a, A>, TableError> {
        Ok(Column {
            table: *self,
            name: column.to_owned(),
            array: self.array::<A>(column)?,
        })
    }

    pub fn strings(&self, column: &str) -> Result<Column<'a, StringArray>, TableError> {
        self.column(column)
    }

    pub fn f64s(&self, column: &str) -> Result<Column<'a, Float64Array>, TableError> {
        self.column(column)
    }

    pub fn u32s(&self, column: &str) -> Result<Column<'a, UInt32Array>, TableError> {
        self.column(column)
    }

    pub fn u64s(&self, column: &str) -> Result<Column<'a, UInt64Array>, TableError> {
        self.column(column)
    }

    pub fn bools(&self, column: &str) -> Result<Column<'a, BooleanArray>, TableError> {
        self.column(column)
    }

    /// A `FixedSizeList<Float64, width>` column as one flat slice of `rows × width` values
    /// (row `r` is `[r·width, (r + 1)·width)`).
    pub fn fixed_f64_lists(&self, column: &str, width: usize) -> Result<&'a [f64], TableError> {
        let expected = format!("FixedSizeList<Float64, {width}>");
        let any = self.any(column)?;
        let wrong = || self.wrong_type(column, &expected, any);
        let list = any
            .as_any()
            .downcast_ref::<FixedSizeListArray>()
            .ok_or_else(wrong)?;
        if list.value_length() as usize != width {
            return Err(wrong());
        }
        let values = list
            .values()
            .as_any()
            .downcast_ref::<Float64Array>()
            .ok_or_else(wrong)?;
        Ok(&values.values()[list.offset() * width..(list.offset() + list.len()) * width])
    }

    /// The error for a column whose type is not `expected`.
    pub fn wrong_type(&self, column: &str, expected: &str, found: &ArrayRef) -> TableError {
        TableError::WrongType {
            file: self.file.to_owned(),
            column: column.to_owned(),
            expected: expected.to_owned(),
            found: found.data_type().to_string(),
            origin: self.origin,
        }
    }

    /// The error for an empty cell (`row` is the row's index).
    pub fn null(&self, column: &str, row: usize) -> TableError {
        TableError::Null {
            file: self.file.to_owned(),
            column: column.to_owned(),
            row: self.origin.row_number(row),
            origin: self.origin,
        }
    }

    /// The error for a cell whose value is present but not acceptable (`row` is the row's
    /// index).
    pub fn invalid(&self, column: &str, row: usize, problem: impl Display) -> TableError {
        TableError::Invalid {
            file: self.file.to_owned(),
            column: column.to_owned(),
            row: self.origin.row_number(row),
            problem: problem.to_string(),
        }
    }
}

/// An Arrow array type a [`Column`] can read, with the value one cell holds.
pub trait TypedArray: Array + 'static {
    /// How a type error names the expected type.
    const EXPECTED: &'static str;
    type Value<'v>
    where
        Self: 'v;
    fn value_at(&self, row: usize) -> Self::Value<'_>;
}

macro_rules! typed_array {
    ($array:ty, $expected:literal, $value:ty) => {
        impl TypedArray for $array {
            const EXPECTED: &'static str = $expected;
            type Value<'v> = $value;
            fn value_at(&self, row: usize) -> $value {
                self.value(row)
            }
        }
    };
}

typed_array!(Float64Array, "Float64", f64);
typed_array!(UInt32Array, "UInt32", u32);
typed_array!(UInt64Array, "UInt64", u64);
typed_array!(BooleanArray, "Boolean", bool);

impl TypedArray for StringArray {
    const EXPECTED: &'static str = "Utf8";
    type Value<'v> = &'v str;
    fn value_at(&self, row: usize) -> &str {
        self.value(row)
    }
}

/// One column of a [`Table`], read cell by cell; errors name the file, column and row.
#[derive(Debug, Clone)]
pub struct Column<'a, A> {
    table: Table<'a>,
    name: String,
    array: &'a A,
}

impl<'a, A: TypedArray> Column<'a, A> {
    pub fn array(&self) -> &'a A {
        self.array
    }

    pub fn len(&self) -> usize {
        self.array.len()
    }

    pub fn is_empty(&self) -> bool {
        self.array.is_empty()
    }

    /// The cell's value; an empty (null) cell is an error.
    pub fn get(&self, row: usize) -> Result<A::Value<'a>, TableError> {
        if self.array.is_null(row) {
            Err(self.table.null(&self.name, row))
        } else {
            Ok(self.array.value_at(row))
        }
    }

    /// The cell's value, or `None` for an empty cell.
    pub fn optional(&self, row: usize) -> Option<A::Value<'a>> {
        (!self.array.is_null(row)).then(|| self.array.value_at(row))
    }

    /// The whole array, once no cell is empty (the first empty one is the error): for readers
    /// that then take values at rows they pick.
    pub fn complete(&self) -> Result<&'a A, TableError> {
        match (0..self.array.len()).find(|&row| self.array.is_null(row)) {
            Some(row) => self.get(row).map(|_| self.array),
            None => Ok(self.array),
        }
    }

    /// Every cell's value; any empty cell is an error.
    pub fn values(&self) -> Result<Vec<A::Value<'a>>, TableError> {
        (0..self.array.len()).map(|row| self.get(row)).collect()
    }

    /// The error for a cell whose value is present but not acceptable (`row` is the row's
    /// index).
    pub fn invalid(&self, row: usize, problem: impl Display) -> TableError {
        self.table.invalid(&self.name, row, problem)
    }
}

impl<'a> Column<'a, StringArray> {
    /// The cell parsed as `T` (a vocabulary name, say): an empty cell or a value `T` rejects is
    /// a located error carrying `T`'s message (for names: the allowed ones, did-you-mean).
    pub fn parse<T>(&self, row: usize) -> Result<T, TableError>
    where
        T: FromStr,
        T::Err: Display,
    {
        let text = self.get(row)?;
        text.parse().map_err(|e| self.invalid(row, e))
    }

    /// Like [`Column::parse`], with an empty cell read as `None`.
    pub fn parse_optional<T>(&self, row: usize) -> Result<Option<T>, TableError>
    where
        T: FromStr,
        T::Err: Display,
    {
        match self.optional(row) {
            None => Ok(None),
            Some(text) => text.parse().map(Some).map_err(|e| self.invalid(row, e)),
        }
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use arrow::array::{ArrayRef, FixedSizeListArray, Float64Array, StringArray, UInt32Array};
    use arrow::datatypes::{DataType, Field};

    use super::*;

    /// A vocabulary of one name (the engine knows none of graspx's own).
    #[derive(Debug, PartialEq)]
    enum Flavour {
        Box,
    }

    impl std::str::FromStr for Flavour {
        type Err = String;
        fn from_str(text: &str) -> Result<Self, String> {
            match text {
                "box" => Ok(Flavour::Box),
                other => Err(format!("not a flavour: {other}")),
            }
        }
    }

    fn batch() -> RecordBatch {
        let list = FixedSizeListArray::new(
            Arc::new(Field::new("item", DataType::Float64, false)),
            2,
            Arc::new(Float64Array::from(vec![1.0, 2.0, 3.0, 4.0])),
            None,
        );
        RecordBatch::try_from_iter([
            (
                "shape",
                Arc::new(StringArray::from(vec![Some("box"), Some("cylindr")])) as ArrayRef,
            ),
            (
                "count",
                Arc::new(UInt32Array::from(vec![Some(3), None])) as ArrayRef,
            ),
            ("pair", Arc::new(list) as ArrayRef),
        ])
        .unwrap()
    }

    #[test]
    fn reads_typed_values_and_locates_every_problem() {
        let batch = batch();
        let table = Table::new("x.parquet", &batch);
        let shapes = table.strings("shape").unwrap();
        assert_eq!(shapes.parse::<Flavour>(0).unwrap(), Flavour::Box);
        let invalid = shapes.parse::<Flavour>(1).unwrap_err().to_string();
        assert_eq!(
            invalid,
            "x.parquet: column `shape`, row 1: not a flavour: cylindr"
        );

        let counts = table.u32s("count").unwrap();
        assert_eq!(counts.get(0).unwrap(), 3);
        assert_eq!(counts.optional(1), None);
        assert_eq!(
            counts.get(1).unwrap_err(),
            TableError::Null {
                file: "x.parquet".into(),
                column: "count".into(),
                row: 1,
                origin: Origin::Artifact,
            }
        );

        let missing = table.f64s("auc").unwrap_err().to_string();
        assert!(
            missing.contains("`auc` is missing (found: shape, count, pair)"),
            "{missing}"
        );
        let wrong = table.f64s("count").unwrap_err();
        assert!(
            matches!(wrong, TableError::WrongType { ref expected, .. } if expected == "Float64")
        );

        assert_eq!(
            counts.complete().unwrap_err(),
            counts.get(1).unwrap_err(),
            "the first empty cell is the error"
        );
        assert_eq!(table.strings("shape").unwrap().complete().unwrap().len(), 2);

        assert_eq!(
            table.fixed_f64_lists("pair", 2).unwrap(),
            &[1.0, 2.0, 3.0, 4.0]
        );
        assert!(table.fixed_f64_lists("pair", 3).is_err());
    }

    #[test]
    fn a_supplied_table_numbers_rows_from_one_and_suggests_the_column_meant() {
        let batch = batch();
        let table = Table::supplied("grasps.csv", &batch);
        let missing = table.strings("shap").unwrap_err().to_string();
        assert!(
            missing.starts_with(
                "grasps.csv: column `shap` is missing (found: shape, count, pair) (did you mean `shape`?); add the column"
            ),
            "{missing}"
        );
        let null = table.u32s("count").unwrap().get(1).unwrap_err().to_string();
        assert_eq!(
            null,
            "grasps.csv: column `count` is empty (null) in row 2; fill or drop the row"
        );
        let invalid = table
            .strings("shape")
            .unwrap()
            .parse::<Flavour>(1)
            .unwrap_err();
        assert_eq!(
            invalid.to_string(),
            "grasps.csv: column `shape`, row 2: not a flavour: cylindr"
        );
        let wrong = table.bools("shape").unwrap_err().to_string();
        assert!(
            wrong.contains("`shape` is Utf8, expected Boolean; convert the column"),
            "{wrong}"
        );
    }
}
