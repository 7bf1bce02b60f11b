//! The select stage's tables — `selection.parquet`, `repeats.parquet`, `feature_sets.parquet`,
//! `importances.parquet`, `survival.parquet`, `margins.parquet` — as rows, Arrow schemas and
//! batches. The schemas here are the interface the noise and evaluate stages read.

use std::sync::Arc;

use arrow::array::{
    ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray, UInt32Array, UInt64Array,
};
use arrow::datatypes::{DataType, Field, Schema, SchemaRef};
use arrow::error::ArrowError;

use crate::dataset::Score;
use crate::manifest::CandidateScoring;
use crate::vocabulary::registry::MetricGroup;

pub const SELECTION_FILE: &str = "selection.parquet";
pub const REPEATS_FILE: &str = "repeats.parquet";
pub const FEATURE_SETS_FILE: &str = "feature_sets.parquet";
pub const IMPORTANCES_FILE: &str = "importances.parquet";
pub const SURVIVAL_FILE: &str = "survival.parquet";
pub const MARGINS_FILE: &str = "margins.parquet";

/// `model_<run>.json`: the run's final classifier.
pub fn model_file(run: &str) -> String {
    format!("model_{run}.json")
}

/// Group names joined with commas, in registry order.
pub fn join_groups(groups: &[MetricGroup]) -> String {
    crate::extract::table::canonical_groups(groups)
        .iter()
        .map(|group| group.name())
        .collect::<Vec<_>>()
        .join(",")
}

/// How many metric values (columns) `groups` hold.
pub fn metric_count(groups: &[MetricGroup]) -> u32 {
    groups.iter().map(|group| group.value_count() as u32).sum()
}

fn utf8(name: &str) -> Field {
    Field::new(name, DataType::Utf8, false)
}

fn u32_field(name: &str) -> Field {
    Field::new(name, DataType::UInt32, false)
}

fn f64_field(name: &str) -> Field {
    Field::new(name, DataType::Float64, false)
}

fn optional_f64_field(name: &str) -> Field {
    Field::new(name, DataType::Float64, true)
}

fn u64_field(name: &str) -> Field {
    Field::new(name, DataType::UInt64, false)
}

fn strings<'a>(values: impl Iterator<Item = &'a str>) -> ArrayRef {
    Arc::new(StringArray::from_iter_values(values))
}

fn u32s(values: impl Iterator<Item = u32>) -> ArrayRef {
    Arc::new(UInt32Array::from_iter_values(values))
}

fn u64s(values: impl Iterator<Item = u64>) -> ArrayRef {
    Arc::new(UInt64Array::from_iter_values(values))
}

fn f64s(values: impl Iterator<Item = f64>) -> ArrayRef {
    Arc::new(Float64Array::from_iter_values(values))
}

fn optional_f64s(values: impl Iterator<Item = Option<f64>>) -> ArrayRef {
    Arc::new(Float64Array::from_iter(values))
}

/// One forest of the search.
#[derive(Debug, Clone, PartialEq)]
pub struct SelectionRow {
    pub run: String,
    /// Which of `[select] search_seeds` searches (0 names the feature sets).
    pub search_seed: u32,
    pub direction: String,
    pub iteration: u32,
    pub candidate: Option<MetricGroup>,
    pub groups: Vec<MetricGroup>,
    /// What `auc` and `accuracy` were measured on (`[select] candidate_scoring`).
    pub scored_by: CandidateScoring,
    /// The score the search decided by.
    pub auc: f64,
    pub accuracy: f64,
    /// The same forest on the search split's test rows, which decide nothing.
    pub holdout: Option<Score>,
    pub kept: bool,
}

pub fn selection_schema() -> SchemaRef {
    Arc::new(Schema::new(vec![
        utf8("run"),
        u32_field("search_seed"),
        utf8("direction"),
        u32_field("iteration"),
        Field::new("candidate", DataType::Utf8, true),
        utf8("groups"),
        u32_field("group_count"),
        u32_field("metric_count"),
        utf8("scored_by"),
        f64_field("auc"),
        f64_field("accuracy"),
        optional_f64_field("holdout_auc"),
        optional_f64_field("holdout_accuracy"),
        Field::new("kept", DataType::Boolean, false),
    ]))
}

pub fn selection_batch(rows: &[SelectionRow]) -> Result<RecordBatch, ArrowError> {
    let groups: Vec<String> = rows.iter().map(|row| join_groups(&row.groups)).collect();
    RecordBatch::try_new(
        selection_schema(),
        vec![
            strings(rows.iter().map(|row| row.run.as_str())),
            u32s(rows.iter().map(|row| row.search_seed)),
            strings(rows.iter().map(|row| row.direction.as_str())),
            u32s(rows.iter().map(|row| row.iteration)),
            Arc::new(StringArray::from_iter(
                rows.iter()
                    .map(|row| row.candidate.map(|group| group.name())),
            )),
            strings(groups.iter().map(String::as_str)),
            u32s(rows.iter().map(|row| row.groups.len() as u32)),
            u32s(rows.iter().map(|row| metric_count(&row.groups))),
            strings(rows.iter().map(|row| row.scored_by.name())),
            f64s(rows.iter().map(|row| row.auc)),
            f64s(rows.iter().map(|row| row.accuracy)),
            optional_f64s(rows.iter().map(|row| row.holdout.map(|h| h.auc))),
            optional_f64s(rows.iter().map(|row| row.holdout.map(|h| h.accuracy))),
            Arc::new(BooleanArray::from_iter(
                rows.iter().map(|row| Some(row.kept)),
            )),
        ],
    )
}

/// One re-training of a kept set.
#[derive(Debug, Clone, PartialEq)]
pub struct RepeatRow {
    pub run: String,
    pub direction: String,
    pub iteration: u32,
    pub groups: Vec<MetricGroup>,
    pub repeat: u32,
    pub score: Score,
}

pub fn repeats_schema() -> SchemaRef {
    Arc::new(Schema::new(vec![
        utf8("run"),
        utf8("direction"),
        u32_field("iteration"),
        utf8("groups"),
        u32_field("group_count"),
        u32_field("metric_count"),
        u32_field("repeat"),
        f64_field("auc"),
        f64_field("accuracy"),
        u64_field("tp"),
        u64_field("fp"),
        u64_field("tn"),
        u64_field("fn"),
    ]))
}

pub fn repeats_batch(rows: &[RepeatRow]) -> Result<RecordBatch, ArrowError> {
    let groups: Vec<String> = rows.iter().map(|row| join_groups(&row.groups)).collect();
    RecordBatch::try_new(
        repeats_schema(),
        vec![
            strings(rows.iter().map(|row| row.run.as_str())),
            strings(rows.iter().map(|row| row.direction.as_str())),
            u32s(rows.iter().map(|row| row.iteration)),
            strings(groups.iter().map(String::as_str)),
            u32s(rows.iter().map(|row| row.groups.len() as u32)),
            u32s(rows.iter().map(|row| metric_count(&row.groups))),
            u32s(rows.iter().map(|row| row.repeat)),
            f64s(rows.iter().map(|row| row.score.auc)),
            f64s(rows.iter().map(|row| row.score.accuracy)),
            u64s(rows.iter().map(|row| row.score.confusion.true_positive)),
            u64s(rows.iter().map(|row| row.score.confusion.false_positive)),
            u64s(rows.iter().map(|row| row.score.confusion.true_negative)),
            u64s(rows.iter().map(|row| row.score.confusion.false_negative)),
        ],
    )
}

/// A named group set the selection found.
#[derive(Debug, Clone, PartialEq)]
pub struct FeatureSetRow {
    pub run: String,
    /// `all`, `reduced`, `forward` or `eliminated_first`.
    pub role: &'static str,
    pub groups: Vec<MetricGroup>,
}

impl FeatureSetRow {
    /// `<run>.<role>`.
    pub fn name(&self) -> String {
        format!("{}.{}", self.run, self.role)
    }
}

pub fn feature_sets_schema() -> SchemaRef {
    Arc::new(Schema::new(vec![
        utf8("name"),
        utf8("run"),
        utf8("role"),
        utf8("groups"),
        u32_field("group_count"),
        u32_field("metric_count"),
    ]))
}

pub fn feature_sets_batch(rows: &[FeatureSetRow]) -> Result<RecordBatch, ArrowError> {
    let names: Vec<String> = rows.iter().map(FeatureSetRow::name).collect();
    let groups: Vec<String> = rows.iter().map(|row| join_groups(&row.groups)).collect();
    RecordBatch::try_new(
        feature_sets_schema(),
        vec![
            strings(names.iter().map(String::as_str)),
            strings(rows.iter().map(|row| row.run.as_str())),
            strings(rows.iter().map(|row| row.role)),
            strings(groups.iter().map(String::as_str)),
            u32s(rows.iter().map(|row| row.groups.len() as u32)),
            u32s(rows.iter().map(|row| metric_count(&row.groups))),
        ],
    )
}

/// One column's mean impurity decrease in a named set's forests.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportanceRow {
    pub run: String,
    pub role: &'static str,
    pub column: &'static str,
    pub group: MetricGroup,
    pub importance: f64,
}

pub fn importances_schema() -> SchemaRef {
    Arc::new(Schema::new(vec![
        utf8("run"),
        utf8("role"),
        utf8("column"),
        utf8("group"),
        f64_field("importance"),
    ]))
}

pub fn importances_batch(rows: &[ImportanceRow]) -> Result<RecordBatch, ArrowError> {
    RecordBatch::try_new(
        importances_schema(),
        vec![
            strings(rows.iter().map(|row| row.run.as_str())),
            strings(rows.iter().map(|row| row.role)),
            strings(rows.iter().map(|row| row.column)),
            strings(rows.iter().map(|row| row.group.name())),
            f64s(rows.iter().map(|row| row.importance)),
        ],
    )
}

/// How one group fared in one run's searches, over every search seed.
#[derive(Debug, Clone, PartialEq)]
pub struct SurvivalRow {
    pub run: String,
    pub group: MetricGroup,
    /// Whether `[select] rangefinder_groups` lists it.
    pub rangefinder: bool,
    /// Searches (search seeds) of the run.
    pub seeds: u32,
    /// Searches whose 3-group set holds the group.
    pub in_reduced: u32,
    /// Searches whose forward-selection result holds it.
    pub in_forward: u32,
    /// Per search seed, the smallest kept set of the elimination that still held it (its
    /// size; 1 = the last group left).
    pub survived_to: Vec<u32>,
}

pub fn survival_schema() -> SchemaRef {
    Arc::new(Schema::new(vec![
        utf8("run"),
        utf8("group"),
        Field::new("rangefinder", DataType::Boolean, false),
        u32_field("seeds"),
        u32_field("in_reduced"),
        u32_field("in_forward"),
        utf8("survived_to"),
        f64_field("mean_survived_to"),
    ]))
}

pub fn survival_batch(rows: &[SurvivalRow]) -> Result<RecordBatch, ArrowError> {
    let survived: Vec<String> = rows
        .iter()
        .map(|row| {
            row.survived_to
                .iter()
                .map(u32::to_string)
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect();
    RecordBatch::try_new(
        survival_schema(),
        vec![
            strings(rows.iter().map(|row| row.run.as_str())),
            strings(rows.iter().map(|row| row.group.name())),
            Arc::new(BooleanArray::from_iter(
                rows.iter().map(|row| Some(row.rangefinder)),
            )),
            u32s(rows.iter().map(|row| row.seeds)),
            u32s(rows.iter().map(|row| row.in_reduced)),
            u32s(rows.iter().map(|row| row.in_forward)),
            strings(survived.iter().map(String::as_str)),
            f64s(rows.iter().map(|row| {
                let sum: u32 = row.survived_to.iter().sum();
                f64::from(sum) / row.survived_to.len().max(1) as f64
            })),
        ],
    )
}

/// One elimination step of one search: the group removed against the runner-up.
#[derive(Debug, Clone, PartialEq)]
pub struct MarginRow {
    pub run: String,
    pub search_seed: u32,
    pub iteration: u32,
    /// Groups in the set before the step.
    pub groups_before: u32,
    /// The group removed: the set without it scored best.
    pub removed: MetricGroup,
    pub removed_score: Score,
    pub removed_holdout: Option<Score>,
    /// The group whose removal scored second best.
    pub runner_up: MetricGroup,
    pub runner_up_score: Score,
    pub runner_up_holdout: Option<Score>,
}

pub fn margins_schema() -> SchemaRef {
    Arc::new(Schema::new(vec![
        utf8("run"),
        u32_field("search_seed"),
        u32_field("iteration"),
        u32_field("groups_before"),
        utf8("removed"),
        f64_field("removed_auc"),
        utf8("runner_up"),
        f64_field("runner_up_auc"),
        f64_field("margin"),
        optional_f64_field("holdout_margin"),
    ]))
}

pub fn margins_batch(rows: &[MarginRow]) -> Result<RecordBatch, ArrowError> {
    RecordBatch::try_new(
        margins_schema(),
        vec![
            strings(rows.iter().map(|row| row.run.as_str())),
            u32s(rows.iter().map(|row| row.search_seed)),
            u32s(rows.iter().map(|row| row.iteration)),
            u32s(rows.iter().map(|row| row.groups_before)),
            strings(rows.iter().map(|row| row.removed.name())),
            f64s(rows.iter().map(|row| row.removed_score.auc)),
            strings(rows.iter().map(|row| row.runner_up.name())),
            f64s(rows.iter().map(|row| row.runner_up_score.auc)),
            f64s(
                rows.iter()
                    .map(|row| row.removed_score.auc - row.runner_up_score.auc),
            ),
            optional_f64s(
                rows.iter()
                    .map(|row| Some(row.removed_holdout?.auc - row.runner_up_holdout?.auc)),
            ),
        ],
    )
}

/// A `feature_sets.parquet` row as the later stages read it: its name and groups.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedSet {
    pub name: String,
    pub groups: Vec<MetricGroup>,
}

/// Why `feature_sets.parquet` could not be read.
#[derive(Debug, thiserror::Error)]
pub enum FeatureSetsError {
    // Carries its cause's text, so not also as `source()` (it would print twice).
    #[error("could not read {path}: {error}")]
    Read {
        path: std::path::PathBuf,
        error: Box<crate::engine::EngineError>,
    },
    #[error("{path}: column {column:?} is missing or not Utf8 (re-run the select stage)")]
    Column {
        path: std::path::PathBuf,
        column: &'static str,
    },
    #[error("{path}: row {row} names unknown group {group:?} (re-run the select stage)")]
    UnknownGroup {
        path: std::path::PathBuf,
        row: usize,
        group: String,
    },
}

/// The named sets of `feature_sets.parquet`, in file order.
pub fn read_feature_sets(path: &std::path::Path) -> Result<Vec<NamedSet>, FeatureSetsError> {
    let batch =
        crate::engine::parquet_io::read_parquet(path).map_err(|error| FeatureSetsError::Read {
            path: path.to_path_buf(),
            error: Box::new(error),
        })?;
    let column = |column: &'static str| {
        batch
            .column_by_name(column)
            .and_then(|array| array.as_any().downcast_ref::<StringArray>())
            .ok_or_else(|| FeatureSetsError::Column {
                path: path.to_path_buf(),
                column,
            })
    };
    let (names, groups) = (column("name")?, column("groups")?);
    (0..batch.num_rows())
        .map(|row| {
            let groups = groups
                .value(row)
                .split(',')
                .map(|name| {
                    name.parse::<MetricGroup>()
                        .map_err(|_| FeatureSetsError::UnknownGroup {
                            path: path.to_path_buf(),
                            row,
                            group: name.to_owned(),
                        })
                })
                .collect::<Result<_, _>>()?;
            Ok(NamedSet {
                name: names.value(row).to_owned(),
                groups,
            })
        })
        .collect()
}
