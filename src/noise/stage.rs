//! The noise stage on the engine: for every feature set, noise level p and repeat, a forest
//! scored on Equation 3 noisy data — trained on noisy data too (`train_and_test`, one forest
//! per level) or trained clean once per repeat and tested at every level (`test_only`).
//!
//! Level 0 is clean data in both modes, so it is one forest per (set, repeat) that both modes
//! report: the two panels of Figure 6 start from the same point. Sets with the same columns
//! (e.g. a run's `reduced` and `forward`) are computed once and reported under every name;
//! forest seeds are keyed by the columns, not the name, so a result depends only on what was
//! trained.
//!
//! Each (repeat, level)'s training rows are gathered, noised and quantised once over every
//! column in use and each set's forest trains on its columns of them: the forests are the
//! ones a per-set matrix grows, since a column's noise and bins depend on that column alone.
//!
//! Repeat r has its own seeded split; v (each metric's range) comes from that split's training
//! rows; each column's noise stream is keyed by (part, repeat, level, column), so the same
//! column gets the same noise in every feature set and mode, and nothing depends on `--jobs`.

use std::collections::BTreeMap;

use anyhow::Context;
use rayon::prelude::*;
use serde_json::json;

use super::artifacts::NoiseRow;
use crate::classifier::forest_params;
use crate::dataset::model::{TrainingRows, classifier_parameters, score};
use crate::dataset::score::always_failure_accuracy;
use crate::dataset::{
    MetricsTable, Score, Split, column_spans, keyed_rng, keyed_seed, perturb_columns,
    stratified_split,
};
use crate::engine::columns::Artifact;
use crate::engine::parquet_io::write_parquet_atomic;
use crate::engine::{InputFile, Stage, StageContext, StageId, StageOutput, StageProgress};
use crate::extract::stage::METRICS_FILE;
use crate::manifest::{ClassifierSection, Manifest, NoiseMode, NoiseSection, SelectSection};
use crate::select::artifacts::FeatureSetRow;
use crate::vocabulary::features::FeatureItem;

/// The noise stage of one experiment.
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseStage {
    pub seed: u64,
    pub noise: NoiseSection,
    /// The split settings (`test_fraction`, `stratify`) come from `[select]`.
    pub select: SelectSection,
    pub classifier: ClassifierSection,
}

/// What one repeat shares across feature sets and modes.
struct Repeat {
    split: Split,
    test_labels: Vec<bool>,
    /// v of every table column over this repeat's training rows.
    spans: Vec<f64>,
    baseline: f64,
}

/// The table columns any computed set uses, in table order: the columns a repeat's training
/// rows are gathered (and noised, and quantised) over once for all of its forests.
struct Union {
    columns: Vec<usize>,
}

impl Union {
    fn of<'s>(sets: impl Iterator<Item = &'s ResolvedSet>) -> Union {
        let mut columns: Vec<usize> = sets.flat_map(|set| set.columns.iter().copied()).collect();
        columns.sort_unstable();
        columns.dedup();
        Union { columns }
    }

    /// Where each of `columns` (table indices, all in the union) sits in the union.
    fn positions(&self, columns: &[usize]) -> Vec<usize> {
        columns
            .iter()
            .map(|c| {
                self.columns
                    .binary_search(c)
                    .expect("the union holds every computed set's columns")
            })
            .collect()
    }
}

/// A feature set resolved against the table.
struct ResolvedSet {
    name: String,
    /// Its groups or columns (`noise.parquet`'s `groups`).
    items: Vec<FeatureItem>,
    columns: Vec<usize>,
}

impl NoiseStage {
    pub fn new(manifest: &Manifest) -> NoiseStage {
        NoiseStage {
            seed: manifest.experiment.seed,
            noise: manifest.noise.clone(),
            select: manifest.select.clone(),
            classifier: manifest.classifier.clone(),
        }
    }

    fn repeat(&self, table: &MetricsTable, repeat: usize) -> Repeat {
        let split = stratified_split(
            &table.strata,
            &table.labels,
            self.select.test_fraction,
            self.select.stratify,
            &mut keyed_rng(self.seed, &[&"noise", &"split", &repeat]),
        );
        let test_labels: Vec<bool> = split.test.iter().map(|&row| table.labels[row]).collect();
        Repeat {
            spans: column_spans(table.features.view(), &split.train),
            baseline: always_failure_accuracy(&test_labels),
            test_labels,
            split,
        }
    }

    /// `rows` × `columns` of `table`, with level `levels[level]` noise; `part` names the
    /// noise stream ("train" or "test"). Each column's noise depends on that column alone, so
    /// a column is the same in every matrix that holds it.
    fn noisy(
        &self,
        table: &MetricsTable,
        columns: &[usize],
        repeat: (usize, &Repeat),
        rows: &[usize],
        part: &str,
        level: usize,
    ) -> ndarray::Array2<f64> {
        let (index, shared) = repeat;
        let mut matrix = table.gather(rows, columns);
        perturb_columns(
            matrix.view_mut(),
            table,
            columns,
            &shared.spans,
            self.noise.levels()[level],
            |column| keyed_seed(self.seed, &[&"noise", &part, &index, &level, &column]),
        );
        matrix
    }

    fn row(
        &self,
        mode: NoiseMode,
        set: &ResolvedSet,
        level: usize,
        repeat: (usize, &Repeat),
        score: Score,
    ) -> NoiseRow {
        NoiseRow {
            mode,
            feature_set: set.name.clone(),
            groups: set.items.clone(),
            metric_count: set.columns.len() as u32,
            level: self.noise.levels()[level],
            repeat: repeat.0 as u32,
            accuracy: score.accuracy,
            auc: score.auc,
            baseline_accuracy: repeat.1.baseline,
        }
    }

    /// What the forest seeds of `set` are keyed by: its columns.
    fn set_key(table: &MetricsTable, set: &ResolvedSet) -> String {
        table.column_key(&set.columns)
    }

    /// The clean forest of `set` in `repeat` (trained on `fit`: the repeat's training rows
    /// over `union`'s columns), scored on the clean test rows (level 0 of both modes) and,
    /// under `test_only`, on the noisy test rows of every other level.
    fn clean(
        &self,
        table: &MetricsTable,
        set: &ResolvedSet,
        (fit, union): (&TrainingRows, &Union),
        repeat: (usize, &Repeat),
        progress: &StageProgress,
    ) -> anyhow::Result<Vec<Score>> {
        let shared = repeat.1;
        let seed = keyed_seed(
            self.seed,
            &[
                &"noise",
                &"forest",
                &"clean",
                &Self::set_key(table, set),
                &repeat.0,
            ],
        );
        let clean_test = table.gather(&shared.split.test, &set.columns);
        let model = fit.fit_and_score(
            &forest_params(&self.classifier, seed),
            &union.positions(&set.columns),
            clean_test.view(),
            &shared.test_labels,
        )?;
        progress.inc(1);
        let mut scores = vec![model.score];
        if self.noise.modes.contains(&NoiseMode::TestOnly) {
            for level in 1..self.noise.levels().len() {
                let test = self.noisy(
                    table,
                    &set.columns,
                    repeat,
                    &shared.split.test,
                    "test",
                    level,
                );
                scores.push(score(&model.forest, test.view(), &shared.test_labels)?);
            }
        }
        Ok(scores)
    }

    /// `train_and_test` at `level` ≥ 1: a forest trained on noisy data (`fit`: the repeat's
    /// noisy training rows over `union`'s columns) and tested on noisy data.
    fn train_and_test(
        &self,
        table: &MetricsTable,
        set: &ResolvedSet,
        (fit, union): (&TrainingRows, &Union),
        level: usize,
        repeat: (usize, &Repeat),
        progress: &StageProgress,
    ) -> anyhow::Result<Score> {
        let shared = repeat.1;
        let test = self.noisy(
            table,
            &set.columns,
            repeat,
            &shared.split.test,
            "test",
            level,
        );
        let seed = keyed_seed(
            self.seed,
            &[
                &"noise",
                &"forest",
                &NoiseMode::TrainAndTest.name(),
                &Self::set_key(table, set),
                &level,
                &repeat.0,
            ],
        );
        let model = fit.fit_and_score(
            &forest_params(&self.classifier, seed),
            &union.positions(&set.columns),
            test.view(),
            &shared.test_labels,
        )?;
        progress.inc(1);
        Ok(model.score)
    }

    /// The sets to test: the selection's (if `include_selected`), then the manifest's.
    fn feature_sets(
        &self,
        ctx: &StageContext,
        table: &MetricsTable,
    ) -> anyhow::Result<Vec<ResolvedSet>> {
        let context = |name: &str| {
            format!("feature set {name:?} ([noise.feature_sets] or feature_sets.parquet)")
        };
        let mut sets = Vec::new();
        if self.noise.include_selected {
            let path = ctx.input_file(StageId::Select, FeatureSetRow::FILE)?;
            for set in FeatureSetRow::read(&path)? {
                let columns = table
                    .column_indices(&set.groups)
                    .with_context(|| context(&set.name()))?;
                sets.push(ResolvedSet {
                    items: set.groups.iter().copied().map(FeatureItem::Group).collect(),
                    name: set.name(),
                    columns,
                });
            }
        }
        for (name, items) in &self.noise.feature_sets {
            sets.push(ResolvedSet {
                name: name.clone(),
                items: items.clone(),
                columns: table
                    .feature_indices(items)
                    .with_context(|| context(name))?,
            });
        }
        Ok(sets)
    }
}

impl Stage for NoiseStage {
    fn id(&self) -> StageId {
        StageId::Noise
    }

    /// 2: level 0 is one clean forest both modes report; sets with equal columns computed
    /// once; forest seeds keyed by the columns instead of the set's name.
    fn code_version(&self) -> u32 {
        2
    }

    fn reads(&self) -> Option<Vec<InputFile>> {
        Some(vec![
            InputFile::new(StageId::Extract, METRICS_FILE),
            InputFile::new(StageId::Select, FeatureSetRow::FILE),
        ])
    }

    fn parameters(&self) -> serde_json::Value {
        json!({
            "seed": self.seed,
            "noise": self.noise,
            "split": { "test_fraction": self.select.test_fraction, "stratify": self.select.stratify },
            "classifier": classifier_parameters(&self.classifier),
        })
    }

    fn run(&self, ctx: &StageContext) -> anyhow::Result<StageOutput> {
        let table = MetricsTable::read(&ctx.input_file(StageId::Extract, METRICS_FILE)?)?;
        let sets = self.feature_sets(ctx, &table)?;
        let repeats: Vec<Repeat> = (0..self.noise.repeats)
            .map(|r| self.repeat(&table, r))
            .collect();
        let levels = self.noise.levels().len();
        let repeat_count = repeats.len();
        let train_and_test = self.noise.modes.contains(&NoiseMode::TrainAndTest);
        // Each set's representative: the first set with the same columns.
        let representative: Vec<usize> = (0..sets.len())
            .map(|s| {
                (0..s)
                    .find(|&earlier| sets[earlier].columns == sets[s].columns)
                    .unwrap_or(s)
            })
            .collect();
        let distinct: Vec<usize> = (0..sets.len())
            .filter(|&s| representative[s] == s)
            .collect();
        let noisy_levels = if train_and_test { levels - 1 } else { 0 };
        let progress = ctx.progress(
            "models",
            (distinct.len() * repeat_count * (1 + noisy_levels)) as u64,
        );

        // Per (repeat, level): its training rows over every column in use, noised (above
        // level 0) and quantised once, then each set's forest side by side.
        let union = Union::of(distinct.iter().map(|&s| &sets[s]));
        let mut clean: BTreeMap<(usize, usize), Vec<Score>> = BTreeMap::new();
        let mut noisy: BTreeMap<(usize, usize, usize), Score> = BTreeMap::new();
        for (r, repeat) in repeats.iter().enumerate() {
            let labels = table.labels_of(&repeat.split.train);
            let fit = TrainingRows::new(
                table.gather(&repeat.split.train, &union.columns).view(),
                labels.clone(),
            );
            let scored: Vec<(usize, Vec<Score>)> = distinct
                .par_iter()
                .map(|&s| {
                    let scores =
                        self.clean(&table, &sets[s], (&fit, &union), (r, repeat), &progress)?;
                    Ok((s, scores))
                })
                .collect::<anyhow::Result<_>>()?;
            clean.extend(scored.into_iter().map(|(s, scores)| ((s, r), scores)));
            drop(fit);
            for l in 1..=noisy_levels {
                let train = self.noisy(
                    &table,
                    &union.columns,
                    (r, repeat),
                    &repeat.split.train,
                    "train",
                    l,
                );
                let fit = TrainingRows::new(train.view(), labels.clone());
                drop(train);
                let scored: Vec<(usize, Score)> = distinct
                    .par_iter()
                    .map(|&s| {
                        let scored = self.train_and_test(
                            &table,
                            &sets[s],
                            (&fit, &union),
                            l,
                            (r, repeat),
                            &progress,
                        )?;
                        Ok((s, scored))
                    })
                    .collect::<anyhow::Result<_>>()?;
                noisy.extend(scored.into_iter().map(|(s, score)| ((s, l, r), score)));
            }
        }

        // Rows by (mode, set, level, repeat); a set reports its representative's scores.
        let mut rows: Vec<NoiseRow> = Vec::new();
        for &mode in &self.noise.modes {
            for (s, set) in sets.iter().enumerate() {
                let computed = representative[s];
                for level in 0..levels {
                    for r in 0..repeat_count {
                        let scored = match (mode, level) {
                            (_, 0) => clean[&(computed, r)][0],
                            (NoiseMode::TrainAndTest, _) => noisy[&(computed, level, r)],
                            (NoiseMode::TestOnly, _) => clean[&(computed, r)][level],
                        };
                        rows.push(self.row(mode, set, level, (r, &repeats[r]), scored));
                    }
                }
            }
        }
        let forests = progress.position();
        progress.finish();
        let written = write_parquet_atomic(
            &ctx.output_file(NoiseRow::FILE),
            &NoiseRow::schema(),
            &[NoiseRow::to_batch(&rows)?],
        )?;
        Ok(StageOutput::new()
            .with_file(NoiseRow::FILE, written)
            .with_extra(json!({
                "rows": table.rows(),
                "unstable_dropped": table.unstable_dropped,
                "forests": forests,
                "feature_sets": sets.iter().map(|s| s.name.clone()).collect::<Vec<_>>(),
                // Sets reported with another set's results: (name, the set computed).
                "same_columns_as": (0..sets.len())
                    .filter(|&s| representative[s] != s)
                    .map(|s| (sets[s].name.clone(), sets[representative[s]].name.clone()))
                    .collect::<Vec<_>>(),
                "levels": self.noise.levels(),
            })))
    }
}
