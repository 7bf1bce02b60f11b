//! Typed rows of the artifacts evaluate reads (`selection.parquet`, `repeats.parquet`,
//! `feature_sets.parquet`, `importances.parquet`, `survival.parquet`, `margins.parquet`,
//! `noise.parquet`; schemas under `schemas/`), parsed from Arrow batches so that the table and figure builders never see
//! column names or null handling. Errors name the file, the column and the row.

use arrow::array::{
    Array, BooleanArray, Float64Array, RecordBatch, StringArray, UInt32Array, UInt64Array,
};
use arrow::datatypes::DataType;

/// A problem with an input artifact.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    #[error(
        "{file}: column `{column}` is missing (found: {found}); re-run the stage that writes it (`graspx run --force select`)"
    )]
    MissingColumn {
        file: String,
        column: String,
        found: String,
    },
    #[error(
        "{file}: column `{column}` is {found}, expected {expected}; the file is from an incompatible graspx version, re-run with --force"
    )]
    WrongType {
        file: String,
        column: String,
        expected: DataType,
        found: DataType,
    },
    #[error("{file}: column `{column}` is empty (null) in row {row}; it must always have a value")]
    Null {
        file: String,
        column: String,
        row: usize,
    },
}

/// One forest of the selection search (`selection.parquet`).
#[derive(Debug, Clone, PartialEq)]
pub struct SelectionRow {
    pub run: String,
    /// Which search seed (0 named the feature sets).
    pub search_seed: u32,
    pub direction: String,
    pub iteration: u32,
    /// The group removed (backward) or added (forward); `None` for the start set.
    pub candidate: Option<String>,
    pub groups: String,
    pub group_count: u32,
    pub metric_count: u32,
    /// What `auc` was measured on: `out_of_bag` or `inner_split`.
    pub scored_by: String,
    /// The score the search decided by.
    pub auc: f64,
    pub accuracy: f64,
    /// The same forest on the search's holdout rows (decides nothing).
    pub holdout_auc: Option<f64>,
    pub kept: bool,
}

/// One group's survival over the search seeds of one run (`survival.parquet`).
#[derive(Debug, Clone, PartialEq)]
pub struct SurvivalRow {
    pub run: String,
    pub group: String,
    pub rangefinder: bool,
    pub seeds: u32,
    pub in_reduced: u32,
    pub in_forward: u32,
    /// Per seed, comma-joined: the size of the smallest kept set still holding the group.
    pub survived_to: String,
    pub mean_survived_to: f64,
}

/// One elimination step of one search (`margins.parquet`).
#[derive(Debug, Clone, PartialEq)]
pub struct MarginRow {
    pub run: String,
    pub search_seed: u32,
    pub iteration: u32,
    pub groups_before: u32,
    pub removed: String,
    pub removed_auc: f64,
    pub runner_up: String,
    pub runner_up_auc: f64,
    pub margin: f64,
    /// The same two candidates' AUC difference on the search's holdout rows.
    pub holdout_margin: Option<f64>,
}

/// One re-trained repeat of a kept set (`repeats.parquet`); positive = success.
#[derive(Debug, Clone, PartialEq)]
pub struct RepeatRow {
    pub run: String,
    pub direction: String,
    pub iteration: u32,
    pub groups: String,
    pub group_count: u32,
    pub metric_count: u32,
    pub repeat: u32,
    pub auc: f64,
    pub accuracy: f64,
    pub tp: u64,
    pub fp: u64,
    pub tn: u64,
    pub false_negatives: u64,
}

/// A named group set the selection found (`feature_sets.parquet`).
#[derive(Debug, Clone, PartialEq)]
pub struct FeatureSetRow {
    /// `<run>.<role>`.
    pub name: String,
    pub run: String,
    pub role: String,
    pub groups: String,
    pub group_count: u32,
    pub metric_count: u32,
}

/// Mean impurity decrease of one column in one set (`importances.parquet`).
#[derive(Debug, Clone, PartialEq)]
pub struct ImportanceRow {
    pub run: String,
    pub role: String,
    pub column: String,
    pub group: String,
    pub importance: f64,
}

/// One noise repeat of one feature set at one level: the noise stage's own row type.
pub use crate::noise::artifacts::NoiseRow;

/// Typed, located access to the columns of one batch.
struct Columns<'a> {
    file: &'a str,
    batch: &'a RecordBatch,
}

impl<'a> Columns<'a> {
    fn array<T: Array + 'static>(
        &self,
        column: &str,
        expected: DataType,
    ) -> Result<&'a T, InputError> {
        let array = self
            .batch
            .column_by_name(column)
            .ok_or_else(|| InputError::MissingColumn {
                file: self.file.to_owned(),
                column: column.to_owned(),
                found: self
                    .batch
                    .schema()
                    .fields()
                    .iter()
                    .map(|f| f.name().as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })?;
        array
            .as_any()
            .downcast_ref::<T>()
            .ok_or_else(|| InputError::WrongType {
                file: self.file.to_owned(),
                column: column.to_owned(),
                expected,
                found: array.data_type().clone(),
            })
    }

    fn null(&self, column: &str, row: usize) -> InputError {
        InputError::Null {
            file: self.file.to_owned(),
            column: column.to_owned(),
            row,
        }
    }

    fn text(
        &self,
        column: &str,
    ) -> Result<impl Fn(usize) -> Result<String, InputError> + '_, InputError> {
        let array: &StringArray = self.array(column, DataType::Utf8)?;
        let column = column.to_owned();
        Ok(move |row| {
            if array.is_null(row) {
                Err(self.null(&column, row))
            } else {
                Ok(array.value(row).to_owned())
            }
        })
    }

    fn optional_text(
        &self,
        column: &str,
    ) -> Result<impl Fn(usize) -> Option<String> + '_, InputError> {
        let array: &StringArray = self.array(column, DataType::Utf8)?;
        Ok(move |row| (!array.is_null(row)).then(|| array.value(row).to_owned()))
    }
}

/// Defines a typed getter for a primitive column (value or located null error).
macro_rules! primitive_getter {
    ($name:ident, $array:ty, $data_type:expr, $value:ty) => {
        impl<'a> Columns<'a> {
            fn $name(
                &self,
                column: &str,
            ) -> Result<impl Fn(usize) -> Result<$value, InputError> + '_, InputError> {
                let array: &$array = self.array(column, $data_type)?;
                let column = column.to_owned();
                Ok(move |row| {
                    if array.is_null(row) {
                        Err(self.null(&column, row))
                    } else {
                        Ok(array.value(row))
                    }
                })
            }
        }
    };
}

primitive_getter!(real, Float64Array, DataType::Float64, f64);

impl<'a> Columns<'a> {
    fn optional_real(
        &self,
        column: &str,
    ) -> Result<impl Fn(usize) -> Option<f64> + '_, InputError> {
        let array: &Float64Array = self.array(column, DataType::Float64)?;
        Ok(move |row| (!array.is_null(row)).then(|| array.value(row)))
    }
}
primitive_getter!(count32, UInt32Array, DataType::UInt32, u32);
primitive_getter!(count64, UInt64Array, DataType::UInt64, u64);
primitive_getter!(flag, BooleanArray, DataType::Boolean, bool);

/// Rows of `selection.parquet` (`file` labels errors).
pub fn selection_rows(file: &str, batch: &RecordBatch) -> Result<Vec<SelectionRow>, InputError> {
    let c = Columns { file, batch };
    let (run, search_seed, direction, iteration, candidate) = (
        c.text("run")?,
        c.count32("search_seed")?,
        c.text("direction")?,
        c.count32("iteration")?,
        c.optional_text("candidate")?,
    );
    let (groups, group_count, metric_count) = (
        c.text("groups")?,
        c.count32("group_count")?,
        c.count32("metric_count")?,
    );
    let (auc, accuracy, kept) = (c.real("auc")?, c.real("accuracy")?, c.flag("kept")?);
    let (scored_by, holdout_auc) = (c.text("scored_by")?, c.optional_real("holdout_auc")?);
    (0..batch.num_rows())
        .map(|row| {
            Ok(SelectionRow {
                run: run(row)?,
                search_seed: search_seed(row)?,
                direction: direction(row)?,
                iteration: iteration(row)?,
                candidate: candidate(row),
                groups: groups(row)?,
                group_count: group_count(row)?,
                metric_count: metric_count(row)?,
                scored_by: scored_by(row)?,
                auc: auc(row)?,
                accuracy: accuracy(row)?,
                holdout_auc: holdout_auc(row),
                kept: kept(row)?,
            })
        })
        .collect()
}

/// Rows of `repeats.parquet`.
pub fn repeat_rows(file: &str, batch: &RecordBatch) -> Result<Vec<RepeatRow>, InputError> {
    let c = Columns { file, batch };
    let (run, direction, iteration, groups) = (
        c.text("run")?,
        c.text("direction")?,
        c.count32("iteration")?,
        c.text("groups")?,
    );
    let (group_count, metric_count, repeat) = (
        c.count32("group_count")?,
        c.count32("metric_count")?,
        c.count32("repeat")?,
    );
    let (auc, accuracy) = (c.real("auc")?, c.real("accuracy")?);
    let (tp, fp, tn, false_negatives) = (
        c.count64("tp")?,
        c.count64("fp")?,
        c.count64("tn")?,
        c.count64("fn")?,
    );
    (0..batch.num_rows())
        .map(|row| {
            Ok(RepeatRow {
                run: run(row)?,
                direction: direction(row)?,
                iteration: iteration(row)?,
                groups: groups(row)?,
                group_count: group_count(row)?,
                metric_count: metric_count(row)?,
                repeat: repeat(row)?,
                auc: auc(row)?,
                accuracy: accuracy(row)?,
                tp: tp(row)?,
                fp: fp(row)?,
                tn: tn(row)?,
                false_negatives: false_negatives(row)?,
            })
        })
        .collect()
}

/// Rows of `feature_sets.parquet`.
pub fn feature_set_rows(file: &str, batch: &RecordBatch) -> Result<Vec<FeatureSetRow>, InputError> {
    let c = Columns { file, batch };
    let (name, run, role, groups) = (
        c.text("name")?,
        c.text("run")?,
        c.text("role")?,
        c.text("groups")?,
    );
    let (group_count, metric_count) = (c.count32("group_count")?, c.count32("metric_count")?);
    (0..batch.num_rows())
        .map(|row| {
            Ok(FeatureSetRow {
                name: name(row)?,
                run: run(row)?,
                role: role(row)?,
                groups: groups(row)?,
                group_count: group_count(row)?,
                metric_count: metric_count(row)?,
            })
        })
        .collect()
}

/// Rows of `importances.parquet`.
pub fn importance_rows(file: &str, batch: &RecordBatch) -> Result<Vec<ImportanceRow>, InputError> {
    let c = Columns { file, batch };
    let (run, role, column, group, importance) = (
        c.text("run")?,
        c.text("role")?,
        c.text("column")?,
        c.text("group")?,
        c.real("importance")?,
    );
    (0..batch.num_rows())
        .map(|row| {
            Ok(ImportanceRow {
                run: run(row)?,
                role: role(row)?,
                column: column(row)?,
                group: group(row)?,
                importance: importance(row)?,
            })
        })
        .collect()
}

/// Rows of `survival.parquet`.
pub fn survival_rows(file: &str, batch: &RecordBatch) -> Result<Vec<SurvivalRow>, InputError> {
    let c = Columns { file, batch };
    let (run, group, rangefinder, seeds) = (
        c.text("run")?,
        c.text("group")?,
        c.flag("rangefinder")?,
        c.count32("seeds")?,
    );
    let (in_reduced, in_forward, survived_to, mean_survived_to) = (
        c.count32("in_reduced")?,
        c.count32("in_forward")?,
        c.text("survived_to")?,
        c.real("mean_survived_to")?,
    );
    (0..batch.num_rows())
        .map(|row| {
            Ok(SurvivalRow {
                run: run(row)?,
                group: group(row)?,
                rangefinder: rangefinder(row)?,
                seeds: seeds(row)?,
                in_reduced: in_reduced(row)?,
                in_forward: in_forward(row)?,
                survived_to: survived_to(row)?,
                mean_survived_to: mean_survived_to(row)?,
            })
        })
        .collect()
}

/// Rows of `margins.parquet`.
pub fn margin_rows(file: &str, batch: &RecordBatch) -> Result<Vec<MarginRow>, InputError> {
    let c = Columns { file, batch };
    let (run, search_seed, iteration, groups_before) = (
        c.text("run")?,
        c.count32("search_seed")?,
        c.count32("iteration")?,
        c.count32("groups_before")?,
    );
    let (removed, removed_auc, runner_up, runner_up_auc) = (
        c.text("removed")?,
        c.real("removed_auc")?,
        c.text("runner_up")?,
        c.real("runner_up_auc")?,
    );
    let (margin, holdout_margin) = (c.real("margin")?, c.optional_real("holdout_margin")?);
    (0..batch.num_rows())
        .map(|row| {
            Ok(MarginRow {
                run: run(row)?,
                search_seed: search_seed(row)?,
                iteration: iteration(row)?,
                groups_before: groups_before(row)?,
                removed: removed(row)?,
                removed_auc: removed_auc(row)?,
                runner_up: runner_up(row)?,
                runner_up_auc: runner_up_auc(row)?,
                margin: margin(row)?,
                holdout_margin: holdout_margin(row),
            })
        })
        .collect()
}

/// Rows of `noise.parquet`.
pub fn noise_rows(file: &str, batch: &RecordBatch) -> Result<Vec<NoiseRow>, InputError> {
    let c = Columns { file, batch };
    let (mode, feature_set, groups, metric_count) = (
        c.text("mode")?,
        c.text("feature_set")?,
        c.text("groups")?,
        c.count32("metric_count")?,
    );
    let (level, repeat, accuracy, auc, baseline) = (
        c.real("level")?,
        c.count32("repeat")?,
        c.real("accuracy")?,
        c.real("auc")?,
        c.real("baseline_accuracy")?,
    );
    (0..batch.num_rows())
        .map(|row| {
            Ok(NoiseRow {
                mode: mode(row)?,
                feature_set: feature_set(row)?,
                groups: groups(row)?,
                metric_count: metric_count(row)?,
                level: level(row)?,
                repeat: repeat(row)?,
                accuracy: accuracy(row)?,
                auc: auc(row)?,
                baseline_accuracy: baseline(row)?,
            })
        })
        .collect()
}
