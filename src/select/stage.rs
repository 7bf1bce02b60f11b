//! The select stage on the engine: `metrics.parquet` in; the searches, the repeats of search
//! seed 0's kept sets, the named feature sets, importances, survival and margins over every
//! search seed, and each run's final model out.
//!
//! Every forest's seed is keyed by what it trains on (the set's columns and search seed s, or
//! the set's columns and repeat r), search seed s's split by s and repeat r's split by r, so
//! the tables are the same at any `--jobs`. A forest is therefore fixed by its columns and
//! rows, and none is trained twice: the runs of one search seed share its scores (the run
//! with rangefinders meets the one without once it has dropped them; forward selection
//! revisits sets the elimination scored), and a set on both runs' paths is repeated once.
//! Each seed's (and repeat's) training rows are quantised once for all of its forests. The
//! searches score candidates on their own splits ([`super::scoring`]); no repeat reuses one.
//!
//! Search seeds 1.. (the survival study) run side by side, each running its runs in turn so
//! that its shared scores are looked up in a fixed order (the counts of forests trained and
//! reused are the same at any thread count); within a search the candidates of an iteration
//! and the trees of each forest keep both cores busy.

use std::collections::{BTreeMap, HashMap};
use std::sync::Mutex;
use std::time::Instant;

use anyhow::Context;
use rayon::prelude::*;
use serde_json::json;

use super::artifacts::{
    self, Artifact, FeatureSetRow, ImportanceRow, MarginRow, RepeatRow, SelectionRow, SurvivalRow,
    join_groups,
};
use super::scoring::SearchRows;
use super::search::{
    Direction, Probe, Scored, SearchResult, backward_elimination, forward_selection,
};
use super::stability::{REDUCED_GROUPS, SeedSearch, survival};
use crate::classifier::{TrainedClassifier, forest_params};
use crate::dataset::model::classifier_parameters;
use crate::dataset::model::{ForestCount, TrainingRows};
use crate::dataset::{FittedModel, MetricsTable, Split, keyed_rng, keyed_seed};
use crate::engine::parquet_io::write_parquet_atomic;
use crate::engine::{InputFile, Stage, StageContext, StageId, StageOutput, StageProgress};
use crate::extract::stage::METRICS_FILE;
use crate::extract::table::canonical_groups;
use crate::forest::RandomForest;
use crate::manifest::{
    CandidateScoring, ClassifierSection, Manifest, SelectRun, SelectSection, SetRole,
};
use crate::stats::MeanSd;
use crate::vocabulary::registry::MetricGroup;

/// Groups the forward selection starts from: the elimination's last two.
const FORWARD_SEED_GROUPS: usize = 2;
/// The `eliminated_first` set: the first groups the elimination removed.
const ELIMINATED_FIRST_GROUPS: usize = 3;

/// The select stage of one experiment.
#[derive(Debug, Clone, PartialEq)]
pub struct SelectStage {
    pub seed: u64,
    pub select: SelectSection,
    pub classifier: ClassifierSection,
}

impl SelectStage {
    pub fn new(manifest: &Manifest) -> SelectStage {
        SelectStage {
            seed: manifest.experiment.seed,
            select: manifest.select.clone(),
            classifier: manifest.classifier.clone(),
        }
    }

    /// The groups `run` starts from, given the groups the table holds.
    pub fn start_groups(&self, run: SelectRun, extracted: &[MetricGroup]) -> Vec<MetricGroup> {
        match run {
            SelectRun::AllGroups => extracted.to_vec(),
            SelectRun::WithoutRangefinders => extracted
                .iter()
                .copied()
                .filter(|group| !self.select.rangefinder_groups.contains(group))
                .collect(),
        }
    }

    /// Repeat `repeat`'s train/test split.
    pub fn split(&self, table: &MetricsTable, repeat: usize) -> Split {
        crate::dataset::stratified_split(
            &table.strata,
            &table.labels,
            self.select.test_fraction,
            self.select.stratify,
            &mut keyed_rng(self.seed, &[&"select", &"split", &repeat]),
        )
    }

    /// The forest seed of repeat `repeat` of the set of `columns` (table column indices): the
    /// seed [`Self::train_repeats`] trains it with, and what evaluate re-trains to score the
    /// same forests on part of the test rows.
    pub fn repeat_seed(&self, table: &MetricsTable, columns: &[usize], repeat: usize) -> u64 {
        keyed_seed(
            self.seed,
            &[&"select", &"repeat", &table.column_key(columns), &repeat],
        )
    }

    /// Repeat `repeat`'s forest of `groups`, trained on its split's training rows and scored on
    /// its test rows: the forest the stage trained (quantising the rows once per repeat grows
    /// the same trees as this one-off fit).
    pub fn train(
        &self,
        table: &MetricsTable,
        split: &Split,
        groups: &[MetricGroup],
        repeat: usize,
    ) -> anyhow::Result<FittedModel> {
        let columns = table.column_indices(groups)?;
        let params = forest_params(&self.classifier, self.repeat_seed(table, &columns, repeat));
        Ok(crate::dataset::model::fit_on_split(
            table, split, &columns, &params,
        )?)
    }

    /// Every run's search (elimination, then forward selection) under search seed
    /// `search_seed`, scored on `rows`; the runs in turn, sharing the seed's scores by column
    /// set.
    fn search_seed(
        &self,
        table: &MetricsTable,
        rows: &SearchRows,
        search_seed: usize,
        runs: &[(SelectRun, Vec<MetricGroup>)],
        count: &ForestCount,
        progress: &StageProgress,
    ) -> anyhow::Result<Vec<SeedSearch>> {
        let fit = rows.quantise(table);
        let scored = Mutex::new(HashMap::new());
        runs.iter()
            .map(|(run, start)| {
                self.search(
                    table,
                    (rows, &fit, &scored),
                    search_seed,
                    *run,
                    start,
                    count,
                    progress,
                )
            })
            .collect()
    }

    /// `run`'s search under search seed `search_seed`: scored on the seed's rows, its fit rows
    /// quantised, and the scores of the column sets scored so far under this seed (no two
    /// candidates scored at once share columns: an iteration's candidates differ by a group).
    #[allow(clippy::too_many_arguments)]
    fn search(
        &self,
        table: &MetricsTable,
        (rows, fit, scored): (
            &SearchRows,
            &TrainingRows,
            &Mutex<HashMap<Vec<usize>, Scored>>,
        ),
        search_seed: usize,
        run: SelectRun,
        start: &[MetricGroup],
        count: &ForestCount,
        progress: &StageProgress,
    ) -> anyhow::Result<SeedSearch> {
        let lock = || {
            scored
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
        };
        let score = |probe: &Probe| -> anyhow::Result<Scored> {
            let columns = table.column_indices(&probe.groups)?;
            progress.inc(1);
            if let Some(&known) = lock().get(&columns) {
                count.reused();
                return Ok(known);
            }
            let seed = keyed_seed(
                self.seed,
                &[
                    &"select",
                    &"search",
                    &search_seed,
                    &table.column_key(&columns),
                ],
            );
            let result =
                rows.score(table, fit, &columns, &forest_params(&self.classifier, seed))?;
            count.trained();
            lock().insert(columns, result);
            Ok(result)
        };
        let backward = backward_elimination(start, &score)?;
        let forward_seed = backward
            .kept_with(start.len().min(FORWARD_SEED_GROUPS))
            .context("the elimination path always reaches its two-group set")?;
        let forward = forward_selection(
            &forward_seed.probe.groups,
            forward_seed.scored(),
            start,
            self.select.forward_min_gain,
            &score,
        )?;
        Ok(SeedSearch {
            run,
            seed: search_seed,
            start: start.to_vec(),
            backward,
            forward,
        })
    }

    /// The sets seed 0's search of a run re-trains for mean ± sd: every elimination step and
    /// the forward result (last).
    fn repeated_sets(search: &SeedSearch) -> anyhow::Result<Vec<&Probe>> {
        let mut sets: Vec<&Probe> = search.backward.path().map(|trial| &trial.probe).collect();
        let forward_last = search
            .forward_result()
            .context("forward selection keeps at least its seed")?;
        sets.push(&forward_last.probe);
        Ok(sets)
    }

    /// Every repeat of every distinct column set the runs' searches re-train, each trained
    /// once (a set on both runs' paths is shared), by (columns, repeat). The repeats in turn,
    /// each quantised once, its sets side by side.
    fn train_repeats(
        &self,
        table: &MetricsTable,
        splits: &[Split],
        searches: &[SeedSearch],
        count: &ForestCount,
        progress: &StageProgress,
    ) -> anyhow::Result<HashMap<(Vec<usize>, usize), FittedModel>> {
        let mut distinct: Vec<Vec<usize>> = Vec::new();
        let mut requested = 0usize;
        for search in searches {
            for probe in Self::repeated_sets(search)? {
                let columns = table.column_indices(&probe.groups)?;
                requested += 1;
                if !distinct.contains(&columns) {
                    distinct.push(columns);
                }
            }
        }
        let mut models = HashMap::new();
        for (repeat, split) in splits.iter().enumerate() {
            let fit = TrainingRows::of_table(table, &split.train);
            let test_labels: Vec<bool> = split.test.iter().map(|&row| table.labels[row]).collect();
            let trained: Vec<(Vec<usize>, FittedModel)> = distinct
                .par_iter()
                .map(|columns| -> anyhow::Result<_> {
                    let seed = self.repeat_seed(table, columns, repeat);
                    let test = table.gather(&split.test, columns);
                    let model = fit.fit_and_score(
                        &forest_params(&self.classifier, seed),
                        columns,
                        test.view(),
                        &test_labels,
                    )?;
                    count.trained();
                    Ok((columns.clone(), model))
                })
                .collect::<anyhow::Result<_>>()?;
            for (columns, model) in trained {
                models.insert((columns, repeat), model);
            }
            for _ in 0..requested - distinct.len() {
                count.reused();
            }
            progress.inc(requested as u64);
        }
        Ok(models)
    }

    /// The repeats, named sets, importances and model of seed 0's search of a run.
    fn report_run(
        &self,
        table: &MetricsTable,
        trained: &HashMap<(Vec<usize>, usize), FittedModel>,
        search: &SeedSearch,
    ) -> anyhow::Result<RunResult> {
        let (run, start) = (search.run, search.start.as_slice());
        let path: Vec<&super::search::Trial> = search.backward.path().collect();
        let forward_last = search
            .forward_result()
            .context("forward selection keeps at least its seed")?;

        // The sets re-trained for mean ± sd: every elimination step and the forward result.
        let sets = Self::repeated_sets(search)?;
        let forward_set = sets.len() - 1;
        let mut repeats: Vec<(usize, usize, &FittedModel)> = Vec::new();
        for (set, probe) in sets.iter().enumerate() {
            let columns = table.column_indices(&probe.groups)?;
            for repeat in 0..self.select.repeats {
                let model = trained
                    .get(&(columns.clone(), repeat))
                    .context("every repeated set is trained before the runs are reported")?;
                repeats.push((set, repeat, model));
            }
        }

        let reduced_size = start.len().min(REDUCED_GROUPS);
        let reduced_set = sets
            .iter()
            .position(|probe| {
                probe.direction == Direction::Backward && probe.groups.len() == reduced_size
            })
            .context("the elimination path always reaches its three-group set")?;
        let importances = |set: usize, role: SetRole| -> Vec<ImportanceRow> {
            // A forest's importances follow its columns: the set's groups in registry order.
            let columns = canonical_groups(&sets[set].groups)
                .into_iter()
                .flat_map(|group| group.columns().iter().map(move |column| (group, column)));
            let models: Vec<&FittedModel> = repeats
                .iter()
                .filter(|(s, _, _)| *s == set)
                .map(|&(_, _, model)| model)
                .collect();
            columns
                .enumerate()
                .map(|(index, (group, column))| ImportanceRow {
                    run,
                    role,
                    column: column.name,
                    group,
                    importance: mean(
                        models
                            .iter()
                            .map(|model| model.forest.feature_importances()[index]),
                    ),
                })
                .collect()
        };
        let mut importance_rows = importances(reduced_set, SetRole::Reduced);
        importance_rows.extend(importances(forward_set, SetRole::Forward));

        let removed: Vec<MetricGroup> = path
            .iter()
            .filter_map(|trial| trial.probe.candidate)
            .collect();
        let mut feature_sets = vec![
            set_row(run, SetRole::All, &path[0].probe.groups),
            set_row(run, SetRole::Reduced, &sets[reduced_set].groups),
            set_row(run, SetRole::Forward, &forward_last.probe.groups),
        ];
        if !removed.is_empty() {
            let first: Vec<MetricGroup> = removed
                .iter()
                .copied()
                .take(ELIMINATED_FIRST_GROUPS)
                .collect();
            feature_sets.push(set_row(run, SetRole::EliminatedFirst, &first));
        }

        let repeat_rows = repeats
            .iter()
            .map(|(set, repeat, model)| RepeatRow {
                run,
                direction: sets[*set].direction,
                iteration: sets[*set].iteration,
                groups: sets[*set].groups.clone(),
                repeat: *repeat as u32,
                score: model.score,
            })
            .collect();
        let final_model = repeats
            .iter()
            .find(|(set, repeat, _)| *set == forward_set && *repeat == 0)
            .map(|(_, _, model)| model.forest.clone())
            .context("repeat 0 of the forward set is always trained")?;
        let final_columns = table
            .column_indices(&forward_last.probe.groups)?
            .iter()
            .map(|&column| table.columns[column].name.to_owned())
            .collect();
        Ok(RunResult {
            run,
            repeats: repeat_rows,
            feature_sets,
            importances: importance_rows,
            model: final_model,
            model_columns: final_columns,
            summary: json!({
                "start": join_groups(start),
                "reduced": join_groups(&sets[reduced_set].groups),
                "forward": join_groups(&forward_last.probe.groups),
                "reduced_mean_accuracy": mean(repeats.iter().filter(|(s, _, _)| *s == reduced_set).map(|(_, _, m)| m.score.accuracy)),
                "forward_mean_accuracy": mean(repeats.iter().filter(|(s, _, _)| *s == forward_set).map(|(_, _, m)| m.score.accuracy)),
            }),
        })
    }

    /// Forests trained for a run starting with `groups` groups, if forward selection stops
    /// after its first iteration (the usual case; the bar's total is an estimate).
    fn expected_models(&self, groups: usize) -> u64 {
        let search = groups * (groups + 1) / 2 + groups.saturating_sub(FORWARD_SEED_GROUPS);
        let repeated = (groups + 1) * self.select.repeats;
        (search * self.select.search_seeds + repeated) as u64
    }
}

struct RunResult {
    run: SelectRun,
    repeats: Vec<RepeatRow>,
    feature_sets: Vec<FeatureSetRow>,
    importances: Vec<ImportanceRow>,
    model: RandomForest,
    model_columns: Vec<String>,
    summary: serde_json::Value,
}

fn set_row(run: SelectRun, role: SetRole, groups: &[MetricGroup]) -> FeatureSetRow {
    FeatureSetRow {
        run,
        role,
        groups: groups.to_vec(),
    }
}

fn selection_rows(search: &SeedSearch, scored_by: CandidateScoring) -> Vec<SelectionRow> {
    let trials = |result: &SearchResult| result.trials.clone();
    trials(&search.backward)
        .into_iter()
        .chain(trials(&search.forward))
        .map(|trial| SelectionRow {
            run: search.run,
            search_seed: search.seed as u32,
            direction: trial.probe.direction,
            iteration: trial.probe.iteration,
            candidate: trial.probe.candidate,
            groups: trial.probe.groups.clone(),
            scored_by,
            auc: trial.score.auc,
            accuracy: trial.score.accuracy,
            holdout_auc: trial.holdout.map(|holdout| holdout.auc),
            holdout_accuracy: trial.holdout.map(|holdout| holdout.accuracy),
            kept: trial.kept,
        })
        .collect()
}

/// The mean of `values`, 0 when there are none (an empty repeat set reports 0, not NaN).
fn mean(values: impl Iterator<Item = f64>) -> f64 {
    MeanSd::of(values).map_or(0.0, |summary| summary.mean)
}

impl Stage for SelectStage {
    fn id(&self) -> StageId {
        StageId::Select
    }

    /// 2: candidates scored out-of-bag or on an inner split of the search's own split (was:
    /// repeat 0's test split); several search seeds; survival and margins tables.
    /// 3: forest seeds keyed by the set's columns (and search seed or repeat) instead of the
    /// run, direction and iteration, so a set met twice is trained once.
    fn code_version(&self) -> u32 {
        3
    }

    fn reads(&self) -> Option<Vec<InputFile>> {
        Some(vec![InputFile::new(StageId::Extract, METRICS_FILE)])
    }

    fn parameters(&self) -> serde_json::Value {
        json!({
            "seed": self.seed,
            "select": self.select,
            "classifier": classifier_parameters(&self.classifier),
        })
    }

    fn run(&self, ctx: &StageContext) -> anyhow::Result<StageOutput> {
        let input = ctx.input_file(StageId::Extract, METRICS_FILE)?;
        let table = MetricsTable::read(&input)?;
        let extracted = table.groups();
        let runs: Vec<(SelectRun, Vec<MetricGroup>)> = self
            .select
            .runs
            .iter()
            .map(|&run| {
                let start = self.start_groups(run, &extracted);
                if start.is_empty() {
                    anyhow::bail!(
                        "select run {} has no groups to select from: {} holds only {} (extract more groups in [extract] or change [select] rangefinder_groups)",
                        run.name(),
                        input.display(),
                        join_groups(&extracted)
                    );
                }
                Ok((run, start))
            })
            .collect::<anyhow::Result<_>>()?;
        let splits: Vec<Split> = (0..self.select.repeats)
            .map(|repeat| self.split(&table, repeat))
            .collect();
        let expected = runs
            .iter()
            .map(|(_, start)| self.expected_models(start.len()))
            .sum();
        let progress = ctx.progress("models", expected);
        let search_rows: Vec<SearchRows> = (0..self.select.search_seeds)
            .map(|search_seed| SearchRows::new(&table, &self.select, self.seed, search_seed))
            .collect();
        // Seed 0 and its repeats first, then the extra seeds, so the record can say what
        // the survival study added to the stage's time.
        let started = Instant::now();
        let primary_count = ForestCount::default();
        let primary =
            self.search_seed(&table, &search_rows[0], 0, &runs, &primary_count, &progress)?;
        let trained = self.train_repeats(&table, &splits, &primary, &primary_count, &progress)?;
        let results: Vec<RunResult> = primary
            .iter()
            .map(|search| self.report_run(&table, &trained, search))
            .collect::<anyhow::Result<_>>()?;
        drop(trained);
        let primary_seconds = started.elapsed().as_secs_f64();
        let started = Instant::now();
        let extra_count = ForestCount::default();
        let extra: Vec<Vec<SeedSearch>> = (1..self.select.search_seeds)
            .into_par_iter()
            .map(|seed| {
                self.search_seed(
                    &table,
                    &search_rows[seed],
                    seed,
                    &runs,
                    &extra_count,
                    &progress,
                )
            })
            .collect::<anyhow::Result<_>>()?;
        let extra_seconds = started.elapsed().as_secs_f64();
        progress.finish();
        let (primary_trained, primary_reused) = primary_count.totals();
        let (extra_trained, extra_reused) = extra_count.totals();

        // Every search, by run then seed.
        let mut searches: Vec<SeedSearch> = primary
            .into_iter()
            .chain(extra.into_iter().flatten())
            .collect();
        searches.sort_by_key(|search| (search.run, search.seed));
        let mut output = StageOutput::new();
        let selection: Vec<SelectionRow> = searches
            .iter()
            .flat_map(|search| selection_rows(search, self.select.candidate_scoring))
            .collect();
        let margins: Vec<MarginRow> = searches.iter().flat_map(SeedSearch::margins).collect();
        let survival_rows: Vec<SurvivalRow> = runs
            .iter()
            .flat_map(|(run, _)| survival(*run, &searches, &self.select.rangefinder_groups))
            .collect();
        let repeats: Vec<RepeatRow> = results.iter().flat_map(|r| r.repeats.clone()).collect();
        let sets: Vec<FeatureSetRow> = results
            .iter()
            .flat_map(|r| r.feature_sets.clone())
            .collect();
        let importances: Vec<ImportanceRow> =
            results.iter().flat_map(|r| r.importances.clone()).collect();
        let tables = [
            (
                SelectionRow::FILE,
                SelectionRow::schema(),
                SelectionRow::to_batch(&selection)?,
            ),
            (
                RepeatRow::FILE,
                RepeatRow::schema(),
                RepeatRow::to_batch(&repeats)?,
            ),
            (
                FeatureSetRow::FILE,
                FeatureSetRow::schema(),
                FeatureSetRow::to_batch(&sets)?,
            ),
            (
                ImportanceRow::FILE,
                ImportanceRow::schema(),
                ImportanceRow::to_batch(&importances)?,
            ),
            (
                SurvivalRow::FILE,
                SurvivalRow::schema(),
                SurvivalRow::to_batch(&survival_rows)?,
            ),
            (
                MarginRow::FILE,
                MarginRow::schema(),
                MarginRow::to_batch(&margins)?,
            ),
        ];
        for (file, schema, batch) in tables {
            let rows = write_parquet_atomic(&ctx.output_file(file), &schema, &[batch])?;
            output = output.with_file(file, rows);
        }
        let mut summaries = BTreeMap::new();
        for result in &results {
            let file = artifacts::model_file(result.run.name());
            let classifier = TrainedClassifier {
                columns: result.model_columns.clone(),
                label: crate::dataset::measured::LABEL_COLUMN.to_owned(),
                forest: result.model.clone(),
            };
            classifier
                .save(&ctx.output_file(&file))
                .with_context(|| format!("saving the {} model", result.run.name()))?;
            output = output.with_file(&file, 1);
            summaries.insert(result.run.name(), result.summary.clone());
        }
        Ok(output.with_extra(json!({
            "rows": table.rows(),
            "unstable_dropped": table.unstable_dropped,
            // Forests trained, and results taken from an identical earlier fit instead.
            "forests": primary_trained + extra_trained,
            "forests_trained": primary_trained + extra_trained,
            "forests_reused": primary_reused + extra_reused,
            "seed_0_forests_trained": primary_trained,
            "seed_0_forests_reused": primary_reused,
            "extra_seeds_forests_trained": extra_trained,
            "extra_seeds_forests_reused": extra_reused,
            "candidate_scoring": self.select.candidate_scoring.name(),
            "search_seeds": self.select.search_seeds,
            // Wall time of seed 0's searches with the repeats, and of the other seeds'.
            "seed_0_seconds": primary_seconds,
            "extra_seeds_seconds": extra_seconds,
            "runs": summaries,
        })))
    }
}
