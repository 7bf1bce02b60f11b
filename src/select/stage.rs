//! The select stage on the engine: `metrics.parquet` in; the searches, the repeats of search
//! seed 0's kept sets, the named feature sets, importances, survival and margins over every
//! search seed, and each run's final model out.
//!
//! Every forest's seed is keyed by what it is (run, search seed, direction, iteration,
//! candidate; or run, set, repeat), search seed s's split by s and repeat r's split by r, so
//! the tables are the same at any `--jobs`. The searches score candidates on their own splits
//! ([`super::scoring`]); no repeat reuses one.

use std::collections::BTreeMap;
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
use crate::dataset::{FittedModel, MetricsTable, Split, keyed_rng, keyed_seed};
use crate::engine::parquet_io::write_parquet_atomic;
use crate::engine::{Stage, StageContext, StageId, StageOutput, StageProgress};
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

    /// The forest seed of repeat `repeat` of the set kept at (`direction`, `iteration`) of
    /// `run`'s search seed 0: what evaluate re-trains to score the same forests on part of
    /// the test rows.
    pub fn repeat_seed(
        &self,
        run: SelectRun,
        direction: Direction,
        iteration: u32,
        repeat: usize,
    ) -> u64 {
        keyed_seed(
            self.seed,
            &[
                &"select",
                &"repeat",
                &run.name(),
                &direction,
                &iteration,
                &repeat,
            ],
        )
    }

    /// A forest of `seed` on `groups`, trained on `split.train` and scored on `split.test`.
    pub fn train(
        &self,
        table: &MetricsTable,
        split: &Split,
        groups: &[MetricGroup],
        seed: u64,
    ) -> anyhow::Result<FittedModel> {
        let columns = table.column_indices(groups)?;
        let params = forest_params(&self.classifier, seed);
        Ok(crate::dataset::model::fit_on_split(
            table, split, &columns, &params,
        )?)
    }

    /// `run`'s search (elimination, then forward selection) under search seed `search_seed`,
    /// scored on `rows`.
    fn search(
        &self,
        table: &MetricsTable,
        rows: &SearchRows,
        search_seed: usize,
        run: SelectRun,
        start: &[MetricGroup],
        progress: &StageProgress,
    ) -> anyhow::Result<SeedSearch> {
        let score = |probe: &Probe| -> anyhow::Result<Scored> {
            let candidate = probe.candidate.map_or("start", |group| group.name());
            let seed = keyed_seed(
                self.seed,
                &[
                    &"select",
                    &"search",
                    &run.name(),
                    &search_seed,
                    &probe.direction,
                    &probe.iteration,
                    &candidate,
                ],
            );
            let columns = table.column_indices(&probe.groups)?;
            let scored = rows.score(table, &columns, &forest_params(&self.classifier, seed))?;
            progress.inc(1);
            Ok(scored)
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

    /// The repeats, named sets, importances and model of seed 0's search of a run.
    fn report_run(
        &self,
        table: &MetricsTable,
        splits: &[Split],
        search: &SeedSearch,
        progress: &StageProgress,
    ) -> anyhow::Result<RunResult> {
        let (run, start) = (search.run, search.start.as_slice());
        let path: Vec<&super::search::Trial> = search.backward.path().collect();
        let forward_last = search
            .forward_result()
            .context("forward selection keeps at least its seed")?;

        // The sets re-trained for mean ± sd: every elimination step and the forward result.
        let mut sets: Vec<&Probe> = path.iter().map(|trial| &trial.probe).collect();
        sets.push(&forward_last.probe);
        let forward_set = sets.len() - 1;
        let jobs: Vec<(usize, usize)> = (0..sets.len())
            .flat_map(|set| (0..self.select.repeats).map(move |repeat| (set, repeat)))
            .collect();
        let repeats: Vec<(usize, usize, FittedModel)> = jobs
            .par_iter()
            .map(|&(set, repeat)| -> anyhow::Result<_> {
                let probe = sets[set];
                let seed = self.repeat_seed(run, probe.direction, probe.iteration, repeat);
                let model = self.train(table, &splits[repeat], &probe.groups, seed)?;
                progress.inc(1);
                Ok((set, repeat, model))
            })
            .collect::<anyhow::Result<_>>()?;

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
                .map(|(_, _, model)| model)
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
    fn code_version(&self) -> u32 {
        2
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
        let primary: Vec<SeedSearch> = runs
            .par_iter()
            .map(|(run, start)| self.search(&table, &search_rows[0], 0, *run, start, &progress))
            .collect::<anyhow::Result<_>>()?;
        let results: Vec<RunResult> = primary
            .par_iter()
            .map(|search| self.report_run(&table, &splits, search, &progress))
            .collect::<anyhow::Result<_>>()?;
        let primary_seconds = started.elapsed().as_secs_f64();
        let started = Instant::now();
        let jobs: Vec<(usize, &(SelectRun, Vec<MetricGroup>))> = (1..self.select.search_seeds)
            .flat_map(|seed| runs.iter().map(move |run| (seed, run)))
            .collect();
        let extra: Vec<SeedSearch> = jobs
            .par_iter()
            .map(|&(seed, (run, start))| {
                self.search(&table, &search_rows[seed], seed, *run, start, &progress)
            })
            .collect::<anyhow::Result<_>>()?;
        let extra_seconds = started.elapsed().as_secs_f64();
        let trained = progress.position();
        progress.finish();

        // Every search, by run then seed.
        let mut searches: Vec<SeedSearch> = primary.into_iter().chain(extra).collect();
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
            "forests": trained,
            "candidate_scoring": self.select.candidate_scoring.name(),
            "search_seeds": self.select.search_seeds,
            // Wall time of seed 0's searches with the repeats, and of the other seeds'.
            "seed_0_seconds": primary_seconds,
            "extra_seeds_seconds": extra_seconds,
            "runs": summaries,
        })))
    }
}
