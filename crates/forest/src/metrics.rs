//! Classification metrics for the analysis: tie-aware ROC AUC, accuracy, and the confusion
//! counts (positive = true).
//!
//! Why not linfa 0.8.1's `BinaryClassification::roc(..).area_under_curve()`: it casts scores to
//! f32 (merging probabilities that differ below ~1e-7 into false ties), returns an f32 area,
//! and unwraps on non-contiguous arrays; a forest's averaged leaf fractions tie often, so the
//! AUC here is the exact Mann–Whitney statistic with average ranks for ties (what
//! scikit-learn's `roc_auc_score` computes), in f64 with O(n log n) cost. linfa's confusion
//! matrix has no raw-count accessors (the analysis tables need tp/fp/tn/fn), so the counts are
//! tallied here; [`ConfusionCounts::to_linfa`] gives linfa's matrix for its derived scores.

use linfa::metrics::{ConfusionMatrix, ToConfusionMatrix};
use ndarray::Array1;

use crate::error::ForestError;

/// Area under the ROC curve of `scores` (higher = more positive) against `labels`.
pub fn roc_auc(scores: &[f64], labels: &[bool]) -> Result<f64, ForestError> {
    if scores.len() != labels.len() {
        return Err(ForestError::LengthMismatch {
            what: "AUC scores against labels",
            left: scores.len(),
            right: labels.len(),
        });
    }
    if let Some((index, &value)) = scores.iter().enumerate().find(|(_, s)| !s.is_finite()) {
        return Err(ForestError::NonFiniteScore { index, value });
    }
    let positives = labels.iter().filter(|&&l| l).count();
    let negatives = labels.len() - positives;
    if positives == 0 || negatives == 0 {
        return Err(ForestError::AucUndefined {
            positives,
            negatives,
        });
    }
    let mut order: Vec<usize> = (0..scores.len()).collect();
    order.sort_unstable_by(|&a, &b| scores[a].total_cmp(&scores[b]));
    // Sum of the positives' ranks (1-based), tied scores sharing their average rank.
    let mut positive_rank_sum = 0.0;
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && scores[order[end]] == scores[order[start]] {
            end += 1;
        }
        let average_rank = (start + end + 1) as f64 / 2.0;
        let tied_positives = order[start..end].iter().filter(|&&i| labels[i]).count();
        positive_rank_sum += average_rank * tied_positives as f64;
        start = end;
    }
    let p = positives as f64;
    Ok((positive_rank_sum - p * (p + 1.0) / 2.0) / (p * negatives as f64))
}

/// Fraction of `predicted` equal to `truth` (0 for empty input).
///
/// # Panics
/// If the lengths differ (a programming error: both come from the same test split).
pub fn accuracy(predicted: &[bool], truth: &[bool]) -> f64 {
    assert_eq!(
        predicted.len(),
        truth.len(),
        "accuracy: one prediction per label"
    );
    if truth.is_empty() {
        return 0.0;
    }
    let correct = predicted.iter().zip(truth).filter(|(p, t)| p == t).count();
    correct as f64 / truth.len() as f64
}

/// Confusion counts with positive = true.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ConfusionCounts {
    pub true_positive: u64,
    pub false_positive: u64,
    pub true_negative: u64,
    pub false_negative: u64,
}

impl ConfusionCounts {
    pub fn tally(predicted: &[bool], truth: &[bool]) -> Result<ConfusionCounts, ForestError> {
        if predicted.len() != truth.len() {
            return Err(ForestError::LengthMismatch {
                what: "predictions against labels",
                left: predicted.len(),
                right: truth.len(),
            });
        }
        let mut counts = ConfusionCounts::default();
        for (&p, &t) in predicted.iter().zip(truth) {
            match (p, t) {
                (true, true) => counts.true_positive += 1,
                (true, false) => counts.false_positive += 1,
                (false, false) => counts.true_negative += 1,
                (false, true) => counts.false_negative += 1,
            }
        }
        Ok(counts)
    }

    pub fn accuracy(&self) -> f64 {
        let total =
            self.true_positive + self.false_positive + self.true_negative + self.false_negative;
        if total == 0 {
            0.0
        } else {
            (self.true_positive + self.true_negative) as f64 / total as f64
        }
    }

    /// linfa's confusion matrix of the same predictions (precision, recall, F1, MCC).
    pub fn to_linfa(
        predicted: &[bool],
        truth: &[bool],
    ) -> Result<ConfusionMatrix<bool>, ForestError> {
        let predicted = Array1::from(predicted.to_vec());
        let truth = Array1::from(truth.to_vec());
        Ok(predicted.confusion_matrix(&truth)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// AUC by brute force over all positive/negative pairs (ties count one half).
    fn pairwise_auc(scores: &[f64], labels: &[bool]) -> f64 {
        let (mut wins, mut pairs) = (0.0, 0.0);
        for (i, &si) in scores.iter().enumerate() {
            for (j, &sj) in scores.iter().enumerate() {
                if labels[i] && !labels[j] {
                    pairs += 1.0;
                    wins += if si > sj {
                        1.0
                    } else if si == sj {
                        0.5
                    } else {
                        0.0
                    };
                }
            }
        }
        wins / pairs
    }

    #[test]
    fn auc_matches_pairwise_definition_with_ties() {
        let scores = [0.1, 0.4, 0.35, 0.8, 0.4, 0.4, 0.1, 0.9, 0.35];
        let labels = [false, false, true, true, true, false, true, true, false];
        let auc = roc_auc(&scores, &labels).unwrap();
        assert!(
            (auc - pairwise_auc(&scores, &labels)).abs() < 1e-12,
            "{auc}"
        );
    }

    #[test]
    fn auc_extremes_and_errors() {
        assert_eq!(roc_auc(&[0.1, 0.9], &[false, true]).unwrap(), 1.0);
        assert_eq!(roc_auc(&[0.9, 0.1], &[false, true]).unwrap(), 0.0);
        assert_eq!(roc_auc(&[0.5, 0.5], &[false, true]).unwrap(), 0.5);
        assert!(matches!(
            roc_auc(&[0.1, 0.2], &[true, true]),
            Err(ForestError::AucUndefined { .. })
        ));
        assert!(matches!(
            roc_auc(&[f64::NAN, 0.2], &[true, false]),
            Err(ForestError::NonFiniteScore { index: 0, .. })
        ));
        assert!(roc_auc(&[0.1], &[true, false]).is_err());
    }

    #[test]
    fn confusion_counts_agree_with_linfa() {
        let predicted = [true, true, false, false, true];
        let truth = [true, false, false, true, true];
        let counts = ConfusionCounts::tally(&predicted, &truth).unwrap();
        assert_eq!(
            (
                counts.true_positive,
                counts.false_positive,
                counts.true_negative,
                counts.false_negative
            ),
            (2, 1, 1, 1)
        );
        let linfa = ConfusionCounts::to_linfa(&predicted, &truth).unwrap();
        assert!((linfa.accuracy() as f64 - counts.accuracy()).abs() < 1e-6);
        assert!((linfa.precision() - 2.0 / 3.0).abs() < 1e-6);
        assert_eq!(accuracy(&predicted, &truth), 0.6);
    }
}
