//! Figure 7's experiment: classifiers trained on noisy simulated data (Equation 3 noise of
//! level p on the training split, as in the noise stage's `train_and_test` mode) at every
//! noise level, each scored on an external dataset of measured metrics (e.g. real-robot
//! grasps), which is used as it is, without added noise.
//!
//! Each (level, repeat) draws its own seeded split and noise, keyed by the experiment seed, so
//! the result does not depend on `--jobs`.

use std::path::Path;

use rayon::prelude::*;

use super::figures::ExternalPoint;
use super::stats::MeanSd;
use crate::classifier::{FeatureTable, forest_params};
use crate::dataset::score::always_failure_accuracy;
use crate::dataset::{
    MetricsTable, Perturbation, column_spans, fit_and_score, keyed_rng, keyed_seed,
    stratified_split,
};
use crate::engine::StageProgress;
use crate::manifest::{ClassifierSection, NoiseSection, SelectSection};

/// The label column the external dataset must have (as in `metrics.parquet`).
pub const LABEL_COLUMN: &str = "success";

/// Figure 7's numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct ExternalResult {
    pub feature_set: String,
    pub metric_count: u32,
    /// Rows of the external dataset and how many of them are successes.
    pub rows: usize,
    pub successes: usize,
    /// Accuracy of always predicting failure on the external dataset.
    pub baseline: f64,
    /// Per training noise level: accuracy on the external dataset, mean ± sd over repeats.
    pub points: Vec<ExternalPoint>,
    /// Per training noise level: AUC on the external dataset, mean ± sd over repeats.
    pub auc: Vec<MeanSd>,
}

impl ExternalResult {
    /// The level with the highest mean accuracy (the first, on ties).
    pub fn best(&self) -> Option<&ExternalPoint> {
        self.points.iter().reduce(|best, p| {
            if p.accuracy.mean > best.accuracy.mean {
                p
            } else {
                best
            }
        })
    }
}

/// What the experiment needs from the manifest.
#[derive(Debug, Clone, Copy)]
pub struct ExternalSettings<'a> {
    pub seed: u64,
    pub select: &'a SelectSection,
    pub noise: &'a NoiseSection,
    pub classifier: &'a ClassifierSection,
}

/// Trains the set's classifiers on `table` at every noise level and scores them on the dataset
/// at `dataset` (CSV or Parquet with the set's columns and [`LABEL_COLUMN`]).
pub fn evaluate_external(
    table: &MetricsTable,
    set_name: &str,
    columns: &[usize],
    dataset: &Path,
    settings: ExternalSettings<'_>,
    progress: &StageProgress,
) -> anyhow::Result<ExternalResult> {
    let names: Vec<String> = columns
        .iter()
        .map(|&c| table.columns[c].name.to_owned())
        .collect();
    let external = FeatureTable::read(dataset, Some(&names), Some(LABEL_COLUMN))?;
    let truth: Vec<bool> = external
        .labels
        .as_ref()
        .map(|labels| labels.to_vec())
        .unwrap_or_default();
    let levels = settings.noise.levels();
    let repeats = settings.noise.repeats;
    let jobs: Vec<(usize, usize)> = (0..levels.len())
        .flat_map(|level| (0..repeats).map(move |repeat| (level, repeat)))
        .collect();
    let scores: Vec<(usize, f64, f64)> = jobs
        .par_iter()
        .map(|&(level, repeat)| -> anyhow::Result<(usize, f64, f64)> {
            let split = stratified_split(
                &table.strata,
                &table.labels,
                settings.select.test_fraction,
                settings.select.stratify,
                &mut keyed_rng(
                    settings.seed,
                    &[&"evaluate", &"external", &"split", &repeat],
                ),
            );
            let spans = column_spans(table.features.view(), &split.train);
            let mut train = table.gather(&split.train, columns);
            let perturbation = Perturbation {
                level: levels[level],
                spans: columns.iter().map(|&c| spans[c]).collect(),
                bounds: columns.iter().map(|&c| table.columns[c].range).collect(),
            };
            let noise_seeds: Vec<u64> = columns
                .iter()
                .map(|&c| {
                    let column = table.columns[c].name;
                    keyed_seed(
                        settings.seed,
                        &[&"evaluate", &"external", &"train", &repeat, &level, &column],
                    )
                })
                .collect();
            perturbation.apply(train.view_mut(), &noise_seeds);
            let forest_seed = keyed_seed(
                settings.seed,
                &[
                    &"evaluate",
                    &"external",
                    &"forest",
                    &set_name,
                    &level,
                    &repeat,
                ],
            );
            let model = fit_and_score(
                &forest_params(settings.classifier, forest_seed),
                train,
                table.labels_of(&split.train),
                external.records.view(),
                &truth,
            )
            .map_err(|error| anyhow::anyhow!("{}: {error}", dataset.display()))?;
            progress.inc(1);
            Ok((level, model.score.accuracy, model.score.auc))
        })
        .collect::<anyhow::Result<_>>()?;
    let of_level = |level: usize, pick: fn(&(usize, f64, f64)) -> f64| {
        MeanSd::of(scores.iter().filter(|s| s.0 == level).map(pick))
    };
    let mut points = Vec::new();
    let mut auc = Vec::new();
    for (index, &level) in levels.iter().enumerate() {
        if let (Some(accuracy), Some(area)) = (of_level(index, |s| s.1), of_level(index, |s| s.2)) {
            points.push(ExternalPoint { level, accuracy });
            auc.push(area);
        }
    }
    Ok(ExternalResult {
        feature_set: set_name.to_owned(),
        metric_count: columns.len() as u32,
        rows: truth.len(),
        successes: truth.iter().filter(|&&t| t).count(),
        baseline: always_failure_accuracy(&truth),
        points,
        auc,
    })
}
