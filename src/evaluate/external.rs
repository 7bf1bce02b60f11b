//! Figure 7's experiment: classifiers trained on noisy simulated data (Equation 3 noise of
//! level p on the training split, as in the noise stage's `train_and_test` mode) at every
//! noise level, each scored on an external dataset of measured metrics (e.g. real-robot
//! grasps), which is used as it is, without added noise.
//!
//! A measured dataset holds only some of the registry's columns, so each feature set is first
//! restricted to the columns the dataset measured ([`plan_sets`]): it trains on exactly those
//! and names the ones it dropped. This happens for every set before any forest is trained, so
//! a set with nothing measured fails at once.
//!
//! Each (level, repeat) draws its own seeded split and noise, keyed by the experiment seed as
//! in the noise stage (split by repeat; each column's noise by repeat, level and column, so a
//! column gets the same noise in every set), so the result does not depend on `--jobs`.

use rayon::prelude::*;

use super::figures::ExternalPoint;
use super::tables::level_key;
use crate::classifier::forest_params;
use crate::dataset::measured::MeasuredTable;
use crate::dataset::model::TrainingRows;
use crate::dataset::score::always_failure_accuracy;
use crate::dataset::table::gather;
use crate::dataset::{
    MetricsTable, Score, column_spans, keyed_rng, keyed_seed, perturb_columns, stratified_split,
};
use crate::engine::StageProgress;
use crate::manifest::{ClassifierSection, NoiseSection, SelectSection};
use crate::stats::MeanSd;
use crate::vocabulary::features::{FeatureItem, feature_columns, join_items};
use crate::vocabulary::registry::MetricColumn;

pub use crate::dataset::measured::LABEL_COLUMN;

/// A feature set to score: its name, its groups or columns (canonical order) and the columns
/// they stand for.
#[derive(Debug, Clone, PartialEq)]
pub struct SetSpec {
    pub name: String,
    pub items: Vec<FeatureItem>,
    pub columns: Vec<&'static MetricColumn>,
}

impl SetSpec {
    pub fn new(name: impl Into<String>, items: &[FeatureItem]) -> Self {
        let mut canonical = items.to_vec();
        canonical.sort();
        canonical.dedup();
        Self {
            name: name.into(),
            columns: feature_columns(&canonical),
            items: canonical,
        }
    }
}

/// A set restricted to the dataset's columns.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedSet {
    pub name: String,
    pub items: Vec<FeatureItem>,
    /// The set's columns the dataset measured, registry order: what the forests train on.
    pub used: Vec<&'static MetricColumn>,
    /// The set's columns the dataset does not hold.
    pub dropped: Vec<&'static str>,
}

/// A set that was not scored, and why.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SkippedSet {
    pub name: String,
    pub reason: String,
}

/// The explicitly requested set has none of its columns in the dataset.
#[derive(Debug, thiserror::Error)]
#[error(
    "[evaluate] external_feature_set {name:?} ({label}): none of its columns is in {dataset} (the scored rows measure: {measured}); choose a set with some of those columns, e.g. a [noise.feature_sets] entry listing them"
)]
pub struct NothingMeasured {
    pub name: String,
    pub label: String,
    pub dataset: String,
    pub measured: String,
}

/// Restricts `headline` (the requested set) and `others` (the selection's) to the columns of
/// `measured`. The headline set comes first and must keep a column; another set that keeps
/// none, or keeps the same columns as a set before it, is skipped.
pub fn plan_sets(
    headline: SetSpec,
    others: Vec<SetSpec>,
    measured: &MeasuredTable,
) -> Result<(Vec<PlannedSet>, Vec<SkippedSet>), NothingMeasured> {
    let restrict = |spec: SetSpec| {
        let (used, dropped): (Vec<&'static MetricColumn>, Vec<&'static MetricColumn>) = spec
            .columns
            .iter()
            .partition(|column| measured.position(column.name).is_some());
        PlannedSet {
            name: spec.name,
            items: spec.items,
            used,
            dropped: dropped.iter().map(|column| column.name).collect(),
        }
    };
    let first = restrict(headline);
    if first.used.is_empty() {
        return Err(NothingMeasured {
            name: first.name,
            label: join_items(&first.items),
            dataset: measured.path.display().to_string(),
            measured: measured.column_names().join(", "),
        });
    }
    let mut planned = vec![first];
    let mut skipped = Vec::new();
    for spec in others {
        let set = restrict(spec);
        if planned.iter().any(|p| p.name == set.name) {
            continue;
        }
        if set.used.is_empty() {
            skipped.push(SkippedSet {
                reason: format!(
                    "none of its {} columns is in the dataset",
                    set.dropped.len()
                ),
                name: set.name,
            });
        } else if let Some(twin) = planned.iter().find(|p| p.used == set.used) {
            skipped.push(SkippedSet {
                reason: format!("the same measured columns as `{}`", twin.name),
                name: set.name,
            });
        } else {
            planned.push(set);
        }
    }
    Ok((planned, skipped))
}

/// One set's numbers on the external dataset.
#[derive(Debug, Clone, PartialEq)]
pub struct SetResult {
    pub name: String,
    pub items: Vec<FeatureItem>,
    pub used: Vec<&'static str>,
    pub dropped: Vec<&'static str>,
    /// Per training noise level: accuracy and AUC, mean ± sd over repeats.
    pub points: Vec<ExternalPoint>,
}

impl SetResult {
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

    /// The point at `level` (compared as the tables compare levels).
    pub fn at(&self, level: f64) -> Option<&ExternalPoint> {
        self.points
            .iter()
            .find(|p| level_key(p.level) == level_key(level))
    }
}

/// One forest's P(success) for one external row.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    pub feature_set: String,
    pub level: f64,
    pub repeat: u32,
    /// The dataset's data row (from 1).
    pub row: u64,
    pub success: bool,
    pub probability: f64,
}

/// Figure 7's numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct ExternalResult {
    /// Rows scored and how many of them are successes.
    pub rows: usize,
    pub successes: usize,
    /// Accuracy of always predicting failure, and success, on the scored rows.
    pub always_failure: f64,
    pub always_success: f64,
    pub object_size_filled: bool,
    /// The registry columns the dataset measured (after any filling).
    pub measured: Vec<&'static str>,
    /// The headline set first.
    pub sets: Vec<SetResult>,
    pub skipped: Vec<SkippedSet>,
    /// Every forest's prediction for every scored row: by set, level, repeat, row.
    pub predictions: Vec<Prediction>,
}

impl ExternalResult {
    /// The requested set's result.
    pub fn headline(&self) -> &SetResult {
        &self.sets[0]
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

/// Trains each planned set's classifiers on `table` at every noise level and scores them on
/// `measured`.
pub fn evaluate_external(
    table: &MetricsTable,
    measured: &MeasuredTable,
    sets: Vec<PlannedSet>,
    skipped: Vec<SkippedSet>,
    settings: ExternalSettings<'_>,
    progress: &StageProgress,
) -> anyhow::Result<ExternalResult> {
    // Per set: its columns in the simulated table, and the external rows × those columns.
    let all_rows: Vec<usize> = (0..measured.labels.len()).collect();
    let resolved: Vec<(Vec<usize>, ndarray::Array2<f64>)> = sets
        .iter()
        .map(|set| -> anyhow::Result<_> {
            let train = table.indices_of(&set.used).map_err(|error| {
                anyhow::anyhow!(
                    "[evaluate] feature set {:?} on the simulated metrics: {error}",
                    set.name
                )
            })?;
            let test_columns: Vec<usize> = set
                .used
                .iter()
                .map(|c| {
                    measured
                        .position(c.name)
                        .expect("planned from the measured columns")
                })
                .collect();
            let test = gather(measured.values.view(), &all_rows, &test_columns);
            Ok((train, test))
        })
        .collect::<anyhow::Result<_>>()?;
    let levels = settings.noise.levels();
    let repeats = settings.noise.repeats;
    let splits: Vec<_> = (0..repeats)
        .into_par_iter()
        .map(|repeat| {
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
            (split, spans)
        })
        .collect();
    let jobs: Vec<(usize, usize, usize)> = (0..sets.len())
        .flat_map(|set| {
            (0..levels.len())
                .flat_map(move |level| (0..repeats).map(move |repeat| (set, level, repeat)))
        })
        .collect();
    let truth = &measured.labels;
    // Every column any set trains on, in table order: each (level, repeat)'s training rows
    // are gathered, noised and quantised once over them, and each set's forest trains on its
    // columns of that (the same forest as on a matrix of its own: a column's noise and bins
    // depend on that column alone).
    let mut union: Vec<usize> = resolved
        .iter()
        .flat_map(|(c, _)| c.iter().copied())
        .collect();
    union.sort_unstable();
    union.dedup();
    let mut by_job: std::collections::HashMap<(usize, usize, usize), (Score, Vec<f64>)> =
        std::collections::HashMap::new();
    for (level, &noise_level) in levels.iter().enumerate() {
        for (repeat, (split, spans)) in splits.iter().enumerate() {
            let mut train = table.gather(&split.train, &union);
            perturb_columns(
                train.view_mut(),
                table,
                &union,
                spans,
                noise_level,
                |column| {
                    keyed_seed(
                        settings.seed,
                        &[&"evaluate", &"external", &"train", &repeat, &level, &column],
                    )
                },
            );
            let fit = TrainingRows::new(train.view(), table.labels_of(&split.train));
            drop(train);
            let scored: Vec<(usize, Score, Vec<f64>)> = (0..sets.len())
                .into_par_iter()
                .map(|set| -> anyhow::Result<_> {
                    let (columns, test) = &resolved[set];
                    let positions: Vec<usize> = columns
                        .iter()
                        .map(|c| {
                            union
                                .binary_search(c)
                                .expect("the union holds every set's columns")
                        })
                        .collect();
                    let forest_seed = keyed_seed(
                        settings.seed,
                        &[
                            &"evaluate",
                            &"external",
                            &"forest",
                            &sets[set].name,
                            &level,
                            &repeat,
                        ],
                    );
                    let model = fit
                        .fit_and_score(
                            &forest_params(settings.classifier, forest_seed),
                            &positions,
                            test.view(),
                            truth,
                        )
                        .map_err(|error| anyhow::anyhow!("{}: {error}", measured.path.display()))?;
                    let probabilities = model.forest.try_predict_proba(test.view())?.to_vec();
                    progress.inc(1);
                    Ok((set, model.score, probabilities))
                })
                .collect::<anyhow::Result<_>>()?;
            for (set, score, probabilities) in scored {
                by_job.insert((set, level, repeat), (score, probabilities));
            }
        }
    }
    let scores: Vec<(Score, Vec<f64>)> = jobs
        .iter()
        .map(|job| by_job.remove(job).expect("every job is scored above"))
        .collect();

    let mut results = Vec::new();
    let mut predictions = Vec::new();
    for (index, set) in sets.into_iter().enumerate() {
        let of_level = |level: usize| {
            jobs.iter()
                .zip(&scores)
                .filter(move |((s, l, _), _)| *s == index && *l == level)
                .map(|(_, (score, _))| *score)
        };
        let points = (0..levels.len())
            .filter_map(|level| {
                let accuracy = MeanSd::of(of_level(level).map(|s| s.accuracy))?;
                let auc = MeanSd::of(of_level(level).map(|s| s.auc))?;
                Some(ExternalPoint {
                    level: levels[level],
                    accuracy,
                    auc,
                })
            })
            .collect();
        for ((_, level, repeat), (_, probabilities)) in jobs
            .iter()
            .zip(&scores)
            .filter(|((s, _, _), _)| *s == index)
        {
            predictions.extend(probabilities.iter().enumerate().map(|(i, &probability)| {
                Prediction {
                    feature_set: set.name.clone(),
                    level: levels[*level],
                    repeat: *repeat as u32,
                    row: measured.rows[i] as u64,
                    success: truth[i],
                    probability,
                }
            }));
        }
        results.push(SetResult {
            used: set.used.iter().map(|c| c.name).collect(),
            name: set.name,
            items: set.items,
            dropped: set.dropped,
            points,
        });
    }
    let always_failure = always_failure_accuracy(truth);
    Ok(ExternalResult {
        rows: truth.len(),
        successes: truth.iter().filter(|&&t| t).count(),
        always_failure,
        always_success: 1.0 - always_failure,
        object_size_filled: measured.object_size_filled,
        measured: measured.column_names(),
        sets: results,
        skipped,
        predictions,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vocabulary::features::FeatureItem;

    fn measured(columns: &[&str]) -> MeasuredTable {
        let columns: Vec<&'static MetricColumn> = crate::vocabulary::registry::all_columns()
            .iter()
            .filter(|c| columns.contains(&c.name))
            .collect();
        MeasuredTable {
            path: "measured.csv".into(),
            rows: vec![1, 2],
            labels: vec![true, false],
            values: ndarray::Array2::zeros((2, columns.len())),
            columns,
            object_size_filled: false,
        }
    }

    fn spec(name: &str, items: &[&str]) -> SetSpec {
        let items: Vec<FeatureItem> = items.iter().map(|i| i.parse().unwrap()).collect();
        SetSpec::new(name, &items)
    }

    #[test]
    fn sets_keep_the_measured_columns_and_name_the_dropped_ones() {
        let table = measured(&[
            "obj_pos.x",
            "obj_pos.y",
            "obj_pos.z",
            "finger_pos_distal.f1_x",
        ]);
        let (planned, skipped) = plan_sets(
            spec(
                "mine",
                &[
                    "obj_pos",
                    "finger_pos_distal.f1_x",
                    "finger_pos_distal.f2_x",
                ],
            ),
            vec![
                spec("joints", &["joint_proximal"]),
                spec("same", &["obj_pos", "finger_pos_distal", "obj_size"]),
                spec("position", &["obj_pos"]),
                spec("mine", &["obj_pos"]),
            ],
            &table,
        )
        .unwrap();
        let names: Vec<&str> = planned.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["mine", "position"]);
        let used: Vec<&str> = planned[0].used.iter().map(|c| c.name).collect();
        assert_eq!(
            used,
            [
                "finger_pos_distal.f1_x",
                "obj_pos.x",
                "obj_pos.y",
                "obj_pos.z"
            ]
        );
        assert_eq!(planned[0].dropped, ["finger_pos_distal.f2_x"]);
        assert_eq!(planned[1].dropped, Vec::<&str>::new());
        assert_eq!(
            skipped,
            [
                SkippedSet {
                    name: "joints".into(),
                    reason: "none of its 3 columns is in the dataset".into()
                },
                SkippedSet {
                    name: "same".into(),
                    reason: "the same measured columns as `mine`".into()
                },
            ]
        );
        let dropped = &planned.iter().find(|p| p.name == "mine").unwrap().dropped;
        assert!(
            !dropped.contains(&"obj_size.x"),
            "obj_size is not in `mine`"
        );
    }

    #[test]
    fn a_requested_set_with_nothing_measured_is_an_error_naming_it() {
        let table = measured(&["obj_pos.x"]);
        let error = plan_sets(
            spec("joints", &["joint_proximal", "joint_distal"]),
            vec![],
            &table,
        )
        .unwrap_err()
        .to_string();
        assert!(
            error.starts_with(
                "[evaluate] external_feature_set \"joints\" (joint_proximal,joint_distal): none of its columns is in measured.csv (the scored rows measure: obj_pos.x)"
            ),
            "{error}"
        );
    }
}
