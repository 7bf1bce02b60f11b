//! `summary.json`: the headline numbers of an experiment, machine-readable, beside the
//! paper's. No timings, so the file depends only on the inputs.

use std::collections::BTreeMap;

use serde::Serialize;

use super::external::SkippedSet;
use super::paper;
use crate::manifest::SelectRun;
use crate::stats::MeanSd;

/// The whole file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    pub experiment: String,
    pub attempts: AttemptCounts,
    /// Per selection run: the 3-group set of its backward elimination.
    pub reduced: BTreeMap<String, SetSummary>,
    /// Per selection run: the forward-selection result.
    pub forward: BTreeMap<String, SetSummary>,
    /// The set of `confusion` and `accuracy_at_10_percent_noise`.
    pub reference_feature_set: Option<String>,
    /// `[predicted good, predicted bad][actual good, actual bad]`, fractions of each actual
    /// class.
    pub confusion: Option<[[MeanSd; 2]; 2]>,
    /// Accuracy of the reference set at noise level 0.10 on training and test data.
    pub accuracy_at_10_percent_noise: Option<MeanSd>,
    /// How the selection's searches scored and how stable their 3-group sets were.
    pub selection: SelectionSummary,
    pub external: Option<ExternalSummary>,
    /// Every simulated attempt, recorded or not (from `episodes.parquet`; the tables
    /// `success_rates` and `success_rates_by_configuration` break it down).
    pub simulated: Option<super::success_rates::SimulatedCounts>,
    /// Per selection run: its 3-group set's forests scored on the test rows of every shape
    /// but the bowls (empty when the run has no bowls).
    pub without_bowls: BTreeMap<String, super::without_bowls::SetWithoutBowls>,
    /// The simulate stage's replays of measured start poses, when the manifest asks for them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub replays: Option<super::replays::ReplaySummary>,
    pub paper: PaperNumbers,
}

/// The attempts the analysis used.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AttemptCounts {
    /// Stable attempts (the analysis rows).
    pub analysed: usize,
    pub unstable_dropped: usize,
    pub successes: usize,
    pub positive_fraction: f64,
}

/// One group set, summarised over the select stage's repeats.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SetSummary {
    pub name: String,
    pub groups: Vec<String>,
    pub metric_count: u32,
    pub auc: Option<MeanSd>,
    pub accuracy: Option<MeanSd>,
    /// Accuracy reweighted to the paper's 24 % positives (0.24 × sensitivity + 0.76 ×
    /// specificity per repeat).
    pub accuracy_at_paper_mix: Option<MeanSd>,
    /// True for a set of the "with rangefinders" run that kept no rangefinder group.
    pub kept_no_rangefinder_group: bool,
}

/// The selection's searches.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct SelectionSummary {
    /// `out_of_bag` or `inner_split`.
    pub candidate_scoring: String,
    pub search_seeds: u32,
    /// Per run, per group in at least one: how many searches kept it in the 3-group set.
    pub reduced_survival: BTreeMap<String, BTreeMap<String, u32>>,
}

/// Figure 7: the scored rows, what they measured, and each feature set's result. The
/// top-level set fields are those of `[evaluate] external_feature_set` (labelled with the set
/// actually used, should the requested default have fallen back to another).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExternalSummary {
    pub dataset: String,
    pub blake3: String,
    /// `[evaluate] external_filter`: the rows scored.
    pub filter: BTreeMap<String, String>,
    pub rows: usize,
    pub successes: usize,
    /// Whether `obj_size` was filled from the simulated objects (`fill_object_size`).
    pub object_size_filled: bool,
    /// The registry columns the scored rows hold.
    pub measured_columns: Vec<String>,
    pub feature_set: String,
    /// The set's columns the forests trained on, and those the dataset lacks.
    pub columns_used: Vec<String>,
    pub columns_dropped: Vec<String>,
    pub always_failure_accuracy: f64,
    pub always_success_accuracy: f64,
    pub best_training_noise_level: Option<f64>,
    pub best_accuracy: Option<MeanSd>,
    /// The 95 % Wilson interval of `best_accuracy`'s mean over the `rows` scored.
    pub best_accuracy_interval_95: Option<(f64, f64)>,
    /// The best single forest (the paper's 76 % is the best of its networks).
    pub best_forest: Option<BestForest>,
    /// (training noise level, accuracy) for every level.
    pub accuracy_by_level: Vec<(f64, MeanSd)>,
    /// (training noise level, AUC) for every level.
    pub auc_by_level: Vec<(f64, MeanSd)>,
    /// Every set scored, the headline set first.
    pub sets: Vec<ExternalSetSummary>,
    /// Sets not scored (no measured column, or the same columns as a scored set).
    pub skipped_sets: Vec<SkippedSet>,
    /// The paper's best real-robot accuracy and the training noise level it came from.
    pub paper_best_accuracy: f64,
    pub paper_best_training_noise_level: f64,
    /// The paper's real grasps and their successes (Section III-F).
    pub paper_rows: usize,
    pub paper_successes: usize,
}

/// One forest on the external dataset: its accuracy, where it was trained, and the 95 %
/// Wilson interval of that accuracy over the rows scored.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BestForest {
    pub accuracy: f64,
    pub training_noise_level: f64,
    pub repeat: u32,
    pub interval_95: (f64, f64),
}

/// One feature set scored on the external dataset.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExternalSetSummary {
    pub name: String,
    /// Its groups or columns, as the set lists them.
    pub groups: Vec<String>,
    pub columns_used: Vec<String>,
    pub columns_dropped: Vec<String>,
    pub best_training_noise_level: Option<f64>,
    pub best_accuracy: Option<MeanSd>,
    pub best_accuracy_interval_95: Option<(f64, f64)>,
    pub best_forest: Option<BestForest>,
    pub accuracy_by_level: Vec<(f64, MeanSd)>,
    pub auc_by_level: Vec<(f64, MeanSd)>,
}

/// The paper's corresponding numbers.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PaperNumbers {
    pub reduced_without_rangefinders: PaperModel,
    pub reduced_with_rangefinders: PaperModel,
    pub accuracy_at_10_percent_noise: f64,
    pub positive_fraction: f64,
    pub real_robot_best_accuracy: f64,
}

/// Size, AUC and accuracy of one of the paper's models.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PaperModel {
    pub metric_count: u32,
    pub auc: f64,
    pub accuracy: f64,
}

impl PaperNumbers {
    pub fn new() -> PaperNumbers {
        let model = |run| {
            let (metric_count, auc, accuracy) =
                paper::table_ii(run, 3).unwrap_or((0, f64::NAN, f64::NAN));
            PaperModel {
                metric_count,
                auc,
                accuracy,
            }
        };
        PaperNumbers {
            reduced_without_rangefinders: model(SelectRun::WithoutRangefinders),
            reduced_with_rangefinders: model(SelectRun::AllGroups),
            accuracy_at_10_percent_noise: paper::ACCURACY_AT_10_PERCENT_NOISE,
            positive_fraction: paper::POSITIVE_FRACTION,
            real_robot_best_accuracy: paper::REAL_ROBOT_BEST_ACCURACY,
        }
    }
}

impl Default for PaperNumbers {
    fn default() -> Self {
        PaperNumbers::new()
    }
}

impl Summary {
    /// Pretty JSON with a trailing newline.
    pub fn to_json(&self) -> serde_json::Result<String> {
        serde_json::to_string_pretty(self).map(|text| text + "\n")
    }
}
