//! Training one forest on a training matrix and scoring it on a test matrix: the unit of work
//! the select and noise stages run hundreds of times in parallel.

use linfa::Dataset;
use linfa::traits::Fit;
use ndarray::{Array1, Array2, ArrayView2};

use super::error::DatasetError;
use super::score::Score;
use super::split::Split;
use super::table::MetricsTable;
use crate::forest::{RandomForest, RandomForestParams};
use crate::manifest::ClassifierSection;

/// The `[classifier]` section as it enters a stage's cache key: everything but `threads`,
/// which never changes a result.
pub fn classifier_parameters(section: &ClassifierSection) -> serde_json::Value {
    let mut value = serde_json::to_value(section).unwrap_or_default();
    if let Some(map) = value.as_object_mut() {
        map.remove("threads");
    }
    value
}

/// A trained forest and its test score.
#[derive(Debug, Clone)]
pub struct FittedModel {
    pub forest: RandomForest,
    pub score: Score,
}

/// Fits `params` on (`train`, `train_labels`) and scores it on (`test`, `test_labels`).
/// Both parts must hold both outcomes, or AUC means nothing.
pub fn fit_and_score(
    params: &RandomForestParams,
    train: Array2<f64>,
    train_labels: Array1<bool>,
    test: ArrayView2<f64>,
    test_labels: &[bool],
) -> Result<FittedModel, DatasetError> {
    both_classes("test", test_labels)?;
    let forest = fit(params, train, train_labels)?;
    let probabilities = forest.try_predict_proba(test)?.to_vec();
    let score = Score::of(&probabilities, test_labels)?;
    Ok(FittedModel { forest, score })
}

/// Fits `params` on (`train`, `train_labels`), which must hold both outcomes.
pub fn fit(
    params: &RandomForestParams,
    train: Array2<f64>,
    train_labels: Array1<bool>,
) -> Result<RandomForest, DatasetError> {
    both_classes("training", &train_labels.to_vec())?;
    Ok(params.fit(&Dataset::new(train, train_labels))?)
}

/// Fits `params` on `table`'s `columns` over `split.train` and scores it on `split.test`.
pub fn fit_on_split(
    table: &MetricsTable,
    split: &Split,
    columns: &[usize],
    params: &RandomForestParams,
) -> Result<FittedModel, DatasetError> {
    let test = table.gather(&split.test, columns);
    let test_labels: Vec<bool> = split.test.iter().map(|&row| table.labels[row]).collect();
    fit_and_score(
        params,
        table.gather(&split.train, columns),
        table.labels_of(&split.train),
        test.view(),
        &test_labels,
    )
}

/// Scores an already trained forest on another test matrix (the noise stage's test-only mode).
pub fn score(
    forest: &RandomForest,
    test: ArrayView2<f64>,
    test_labels: &[bool],
) -> Result<Score, DatasetError> {
    both_classes("test", test_labels)?;
    let probabilities = forest.try_predict_proba(test)?.to_vec();
    Ok(Score::of(&probabilities, test_labels)?)
}

fn both_classes(part: &'static str, labels: &[bool]) -> Result<(), DatasetError> {
    let successes = labels.iter().filter(|&&label| label).count();
    let class = if successes == 0 {
        "failed"
    } else if successes == labels.len() {
        "successful"
    } else {
        return Ok(());
    };
    Err(DatasetError::OneClass {
        part,
        class,
        rows: labels.len(),
    })
}
