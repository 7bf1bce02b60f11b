//! Typed, located reading of Arrow tables: the one place where a column is looked up by name,
//! checked for its type and read row by row.
//!
//! Every artifact reader goes through [`Table`], so a missing column, a column of the wrong type,
//! an empty cell or a name that is not in the vocabulary all come back as one [`TableError`] that
//! names the file, the column and (where it applies) the row, with the fix: re-run the stage that
//! writes the file. Writers build their batches from the same row types (see each artifact's
//! module); this module only reads.
//!
//! `serde_arrow` would derive this mapping, but its newest release (0.15) supports Arrow up to
//! 59 and graspx is on Arrow 60, so the accessors are written here, once.

use std::borrow::Cow;
use std::fmt::Display;
use std::str::FromStr;

use arrow::array::{
    Array, ArrayRef, BooleanArray, FixedSizeListArray, Float64Array, Int64Array, RecordBatch,
    StringArray, UInt32Array, UInt64Array,
};

/// Why a table could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TableError {
    #[error(
        "{file}: column `{column}` is missing (found: {found}); the file was written by another graspx version or another stage: re-run the stage that writes it (`graspx run --force <stage>`)"
    )]
    MissingColumn {
        file: String,
        column: String,
        found: String,
    },
    #[error(
        "{file}: column `{column}` is {found}, expected {expected}; the file is from an incompatible graspx version: re-run the stage that writes it (`graspx run --force <stage>`)"
    )]
    WrongType {
        file: String,
        column: String,
        expected: String,
        found: String,
    },
    #[error("{file}: column `{column}` is empty (null) in row {row}; it must always have a value")]
    Null {
        file: String,
        column: String,
        row: usize,
    },
    #[error("{file}: column `{column}`, row {row}: {problem}")]
    Invalid {
        file: String,
        column: String,
        row: usize,
        problem: String,
    },
}

/// One Arrow batch and the file it came from (named in every error).
#[derive(Debug, Clone, Copy)]
pub struct Table<'a> {
    file: &'a str,
    batch: &'a RecordBatch,
}

impl<'a> Table<'a> {
    /// `file` is how errors name the table: usually its path, or an artifact's file name.
    pub fn new(file: &'a str, batch: &'a RecordBatch) -> Self {
        Self { file, batch }
    }

    pub fn file(&self) -> &'a str {
        self.file
    }

    pub fn batch(&self) -> &'a RecordBatch {
        self.batch
    }

    pub fn rows(&self) -> usize {
        self.batch.num_rows()
    }

    /// Whether the table has a column of this name.
    pub fn has(&self, column: &str) -> bool {
        self.batch.column_by_name(column).is_some()
    }

    /// The column's array, of any type (for readers that accept several types).
    pub fn any(&self, column: &str) -> Result<&'a ArrayRef, TableError> {
        self.batch
            .column_by_name(column)
            .ok_or_else(|| TableError::MissingColumn {
                file: self.file.to_owned(),
                column: column.to_owned(),
                found: self
                    .batch
                    .schema_ref()
                    .fields()
                    .iter()
                    .map(|f| f.name().as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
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
            file: self.file,
            name: Cow::Owned(column.to_owned()),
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

    pub fn i64s(&self, column: &str) -> Result<Column<'a, Int64Array>, TableError> {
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
        }
    }

    /// The error for a cell whose value is present but not acceptable.
    pub fn invalid(&self, column: &str, row: usize, problem: impl Display) -> TableError {
        TableError::Invalid {
            file: self.file.to_owned(),
            column: column.to_owned(),
            row,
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
typed_array!(Int64Array, "Int64", i64);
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
    file: &'a str,
    name: Cow<'a, str>,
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
            Err(TableError::Null {
                file: self.file.to_owned(),
                column: self.name.clone().into_owned(),
                row,
            })
        } else {
            Ok(self.array.value_at(row))
        }
    }

    /// The cell's value, or `None` for an empty cell.
    pub fn optional(&self, row: usize) -> Option<A::Value<'a>> {
        (!self.array.is_null(row)).then(|| self.array.value_at(row))
    }

    /// Every cell's value; any empty cell is an error.
    pub fn values(&self) -> Result<Vec<A::Value<'a>>, TableError> {
        (0..self.array.len()).map(|row| self.get(row)).collect()
    }

    /// The error for a cell whose value is present but not acceptable.
    pub fn invalid(&self, row: usize, problem: impl Display) -> TableError {
        TableError::Invalid {
            file: self.file.to_owned(),
            column: self.name.clone().into_owned(),
            row,
            problem: problem.to_string(),
        }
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
                row: 1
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
            table.fixed_f64_lists("pair", 2).unwrap(),
            &[1.0, 2.0, 3.0, 4.0]
        );
        assert!(table.fixed_f64_lists("pair", 3).is_err());
    }
}
