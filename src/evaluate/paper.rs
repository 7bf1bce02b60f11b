//! The source paper's reported numbers, in one place, so the report and `summary.json` can
//! set ours beside them (Tables II–III and the headline claims of Sections III–IV).

use crate::manifest::SelectRun;

/// Table II: (selection run, groups remaining, total metrics, AUC, accuracy as a fraction).
pub const TABLE_II: [(&str, u32, u32, f64, f64); 6] = [
    ("all_groups", 4, 18, 0.994, 0.969),
    ("all_groups", 3, 12, 0.992, 0.967),
    ("all_groups", 2, 9, 0.987, 0.955),
    ("without_rangefinders", 4, 21, 0.992, 0.963),
    ("without_rangefinders", 3, 12, 0.991, 0.962),
    ("without_rangefinders", 2, 9, 0.982, 0.946),
];

/// Table II's feature groups per row (same order as [`TABLE_II`]), in our group names.
pub const TABLE_II_GROUPS: [&[&str]; 6] = [
    &[
        "obj_pos",
        "range_distal",
        "obj_size",
        "finger_obj_dist_distal",
    ],
    &["obj_pos", "range_distal", "obj_size"],
    &["obj_pos", "range_distal"],
    &[
        "obj_pos",
        "finger_obj_dist_distal",
        "obj_size",
        "finger_pos_distal",
    ],
    &["obj_pos", "finger_obj_dist_distal", "obj_size"],
    &["obj_pos", "finger_obj_dist_distal"],
];

/// Feature groups and metric values the paper's Section III-A states ("19 distinct feature
/// groups built from 76 total individual metric values").
pub const STATED_GROUPS: usize = 19;
pub const STATED_METRICS: usize = 76;

/// Table III, in the paper's layout: [predicted good, predicted bad] × [actual good, actual
/// bad], as (mean, sd) fractions of each actual class.
pub const TABLE_III: [[(f64, f64); 2]; 2] = [
    [(0.926, 0.004), (0.022, 0.001)],
    [(0.088, 0.003), (0.978, 0.001)],
];

/// Fraction of successful grasps in the paper's simulated data (Section III-C).
pub const POSITIVE_FRACTION: f64 = 0.24;

/// Accuracy at 10 % noise on training and test data (abstract: "about 90 %").
pub const ACCURACY_AT_10_PERCENT_NOISE: f64 = 0.90;

/// The noise level of that claim.
pub const HEADLINE_NOISE_LEVEL: f64 = 0.10;

/// Best accuracy of a simulation-trained classifier on the paper's 80 real-robot grasps (Fig. 7).
pub const REAL_ROBOT_BEST_ACCURACY: f64 = 0.76;

/// The paper's real-robot grasps and their successes (Section III-F: "a database of 80 grasps
/// (51 successful, 29 unsuccessful)").
pub const REAL_ROBOT_GRASPS: usize = 80;
pub const REAL_ROBOT_SUCCESSES: usize = 51;

/// The training noise level of that best real-robot classifier (Section V).
pub const REAL_ROBOT_BEST_NOISE_LEVEL: f64 = 0.075;

/// The feature groups of the paper's real-robot classifier (Section IV-C): Table II's
/// 21-metric set without rangefinders.
pub const REAL_ROBOT_FEATURE_GROUPS: [&str; 4] = [
    "obj_pos",
    "finger_obj_dist_distal",
    "obj_size",
    "finger_pos_distal",
];

/// Table II's numbers for `run` with `group_count` groups remaining: (metrics, AUC, accuracy).
pub fn table_ii(run: SelectRun, group_count: u32) -> Option<(u32, f64, f64)> {
    TABLE_II
        .iter()
        .find(|row| row.0 == run.name() && row.1 == group_count)
        .map(|row| (row.2, row.3, row.4))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn confusion_columns_sum_to_one_within_the_papers_rounding() {
        for actual in [0, 1] {
            let sum: f64 = TABLE_III.iter().map(|predicted| predicted[actual].0).sum();
            assert!((sum - 1.0).abs() < 0.02, "column {actual} sums to {sum}");
        }
    }

    #[test]
    fn reduced_models_are_the_twelve_metric_rows() {
        assert_eq!(
            table_ii(SelectRun::WithoutRangefinders, 3),
            Some((12, 0.991, 0.962))
        );
        assert_eq!(table_ii(SelectRun::AllGroups, 3), Some((12, 0.992, 0.967)));
        assert_eq!(table_ii(SelectRun::AllGroups, 5), None);
    }
}
