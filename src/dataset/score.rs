//! How well a classifier's P(success) scores separate a test split: AUC, accuracy with the
//! forest's own decision rule, and the confusion counts (positive = success).

use crate::forest::ForestError;
use crate::forest::metrics::{ConfusionCounts, accuracy, roc_auc};

/// Confusion counts, positive = success.
pub type Confusion = ConfusionCounts;

/// A model's scores on one test split.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Score {
    pub auc: f64,
    pub accuracy: f64,
    pub confusion: Confusion,
}

impl Score {
    /// Scores P(success) `probabilities` against `truth`. A row is predicted successful when
    /// P > 0.5, the rule `RandomForest::predict` uses (a tie predicts failure).
    pub fn of(probabilities: &[f64], truth: &[bool]) -> Result<Score, ForestError> {
        let predicted: Vec<bool> = probabilities.iter().map(|&p| predicts_success(p)).collect();
        Ok(Score {
            auc: roc_auc(probabilities, truth)?,
            accuracy: accuracy(&predicted, truth),
            confusion: ConfusionCounts::tally(&predicted, truth)?,
        })
    }
}

/// The decision rule of [`Score::of`] (and `RandomForest::predict`): success when P > 0.5.
pub fn predicts_success(probability: f64) -> bool {
    probability > 0.5
}

/// Accuracy of always predicting failure: the failure share of `truth`.
pub fn always_failure_accuracy(truth: &[bool]) -> f64 {
    if truth.is_empty() {
        return 0.0;
    }
    truth.iter().filter(|&&label| !label).count() as f64 / truth.len() as f64
}
