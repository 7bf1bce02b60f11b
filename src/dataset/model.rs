//! Training one forest on a training matrix and scoring it on a test matrix: the unit of work
//! the select and noise stages run hundreds of times in parallel. A stage that trains many
//! forests on the same training rows quantises them once ([`TrainingRows`]) and fits every
//! column subset from there: the same forests, without re-binning the rows for each.

use linfa::Dataset;
use linfa::traits::Fit;
use ndarray::{Array1, Array2, ArrayView2};
use std::sync::atomic::{AtomicU64, Ordering};

use super::error::DatasetError;
use super::score::Score;
use super::split::Split;
use super::table::MetricsTable;
use crate::engine::key::section_key;
use crate::forest::{QuantisedTable, RandomForest, RandomForestParams};
use crate::manifest::ClassifierSection;

/// The `[classifier]` section as it enters a stage's cache key: everything but `threads`,
/// which never changes a result, plus the forest's algorithm version, which does.
pub fn classifier_parameters(section: &ClassifierSection) -> serde_json::Value {
    let mut value = section_key!(
        section,
        ClassifierSection {
            key: [
                trees,
                max_features,
                criterion,
                max_depth,
                min_samples_split,
                min_samples_leaf,
                class_weight
            ],
            // Results do not depend on the thread count.
            not_in_key: [threads],
        }
    );
    if let Some(map) = value.as_object_mut() {
        map.insert(
            "forest_algorithm".to_owned(),
            serde_json::Value::from(crate::forest::ALGORITHM_VERSION),
        );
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

/// Training rows quantised once for every forest a stage trains on them: `matrix`'s rows with
/// their labels, any subset of its columns fitted by [`fit`](Self::fit).
pub struct TrainingRows {
    quantised: QuantisedTable,
    labels: Array1<bool>,
}

impl TrainingRows {
    /// `matrix` (training rows × columns) and its labels.
    pub fn new(matrix: ArrayView2<f64>, labels: Array1<bool>) -> TrainingRows {
        TrainingRows {
            quantised: QuantisedTable::new(matrix),
            labels,
        }
    }

    /// `table`'s `rows` over all of its columns (column indices are the table's).
    pub fn of_table(table: &MetricsTable, rows: &[usize]) -> TrainingRows {
        let all: Vec<usize> = (0..table.columns.len()).collect();
        TrainingRows::new(table.gather(rows, &all).view(), table.labels_of(rows))
    }

    /// Fits `params` on `columns` (indices into the matrix these rows were built from): the
    /// forest [`fit`] trains on those columns of the matrix.
    pub fn fit(
        &self,
        params: &RandomForestParams,
        columns: &[usize],
    ) -> Result<RandomForest, DatasetError> {
        both_classes("training", &self.labels.to_vec())?;
        Ok(params.fit_quantised(&self.quantised, columns, self.labels.view())?)
    }

    /// [`fit`](Self::fit), scored on (`test`, `test_labels`) — which must hold both outcomes.
    pub fn fit_and_score(
        &self,
        params: &RandomForestParams,
        columns: &[usize],
        test: ArrayView2<f64>,
        test_labels: &[bool],
    ) -> Result<FittedModel, DatasetError> {
        both_classes("test", test_labels)?;
        let forest = self.fit(params, columns)?;
        let score = score(&forest, test, test_labels)?;
        Ok(FittedModel { forest, score })
    }
}

/// How many forests a stage trained and how many results it took from an earlier, identical
/// fit (same columns, rows and seed) instead: the numbers its record reports.
#[derive(Debug, Default)]
pub struct ForestCount {
    trained: AtomicU64,
    reused: AtomicU64,
}

impl ForestCount {
    pub fn trained(&self) {
        self.trained.fetch_add(1, Ordering::Relaxed);
    }

    pub fn reused(&self) {
        self.reused.fetch_add(1, Ordering::Relaxed);
    }

    /// (trained, reused) so far.
    pub fn totals(&self) -> (u64, u64) {
        (
            self.trained.load(Ordering::Relaxed),
            self.reused.load(Ordering::Relaxed),
        )
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_classifier_key_is_every_setting_but_the_threads() {
        let section = ClassifierSection {
            max_depth: Some(7),
            threads: Some(3),
            ..ClassifierSection::default()
        };
        let mut expected = serde_json::to_value(&section).unwrap();
        let map = expected.as_object_mut().unwrap();
        assert!(map.remove("threads").is_some());
        map.insert(
            "forest_algorithm".to_owned(),
            serde_json::Value::from(crate::forest::ALGORITHM_VERSION),
        );
        assert_eq!(classifier_parameters(&section), expected);
        assert_eq!(
            classifier_parameters(&section)["max_depth"],
            serde_json::json!(7)
        );
    }
}
