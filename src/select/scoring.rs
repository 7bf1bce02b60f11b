//! How the search scores a candidate group set, on rows no reported number is computed from.
//!
//! Each search seed draws its own stratified split of the table (keyed by the seed, never one
//! of the repeats' splits). Candidates are trained on its training rows and scored by
//! `[select] candidate_scoring`: the forest's out-of-bag votes on those rows, or an inner
//! validation split of them. The split's test rows — the holdout — score every trial once
//! more; that score decides nothing and is published so a reader can see whether the search's
//! verdicts hold on data it never saw.

use anyhow::Context;

use super::search::Scored;
use crate::dataset::model::TrainingRows;
use crate::dataset::{MetricsTable, Score, keyed_rng, stratified_split, stratified_split_of};
use crate::forest::{RandomForest, RandomForestParams};
use crate::manifest::{CandidateScoring, SelectSection};

/// The rows one search seed trains, scores and checks its candidates on.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchRows {
    pub scoring: CandidateScoring,
    /// Rows every candidate forest is trained on.
    pub fit: Vec<usize>,
    /// Rows that score a candidate under `inner_split`; empty under `out_of_bag`, where the
    /// out-of-bag rows of `fit` do.
    pub validation: Vec<usize>,
    /// The search split's test rows: scored once per trial, never deciding.
    pub holdout: Vec<usize>,
}

impl SearchRows {
    /// The rows of search seed `search_seed` of the experiment seeded `seed`.
    pub fn new(
        table: &MetricsTable,
        select: &SelectSection,
        seed: u64,
        search_seed: usize,
    ) -> SearchRows {
        let outer = stratified_split(
            &table.strata,
            &table.labels,
            select.test_fraction,
            select.stratify,
            &mut keyed_rng(seed, &[&"select", &"search", &"split", &search_seed]),
        );
        let (fit, validation) = match select.candidate_scoring {
            CandidateScoring::OutOfBag => (outer.train, Vec::new()),
            CandidateScoring::InnerSplit => {
                let inner = stratified_split_of(
                    &outer.train,
                    &table.strata,
                    &table.labels,
                    select.test_fraction,
                    select.stratify,
                    &mut keyed_rng(seed, &[&"select", &"search", &"inner", &search_seed]),
                );
                (inner.train, inner.test)
            }
        };
        SearchRows {
            scoring: select.candidate_scoring,
            fit,
            validation,
            holdout: outer.test,
        }
    }

    /// The fit rows over every column of `table`, quantised once for all of this seed's
    /// candidates.
    pub fn quantise(&self, table: &MetricsTable) -> TrainingRows {
        TrainingRows::of_table(table, &self.fit)
    }

    /// Trains `params` on `columns` of the fit rows (`fit`, from [`quantise`](Self::quantise));
    /// returns the deciding score and the holdout score.
    pub fn score(
        &self,
        table: &MetricsTable,
        fit: &TrainingRows,
        columns: &[usize],
        params: &RandomForestParams,
    ) -> anyhow::Result<Scored> {
        let (score, forest) = match self.scoring {
            CandidateScoring::InnerSplit => {
                let validation = table.gather(&self.validation, columns);
                let model = fit.fit_and_score(
                    params,
                    columns,
                    validation.view(),
                    &labels(table, &self.validation),
                )?;
                (model.score, model.forest)
            }
            CandidateScoring::OutOfBag => {
                let forest = fit.fit(&params.clone().oob(true), columns)?;
                (
                    out_of_bag_score(&forest, &labels(table, &self.fit))?,
                    forest,
                )
            }
        };
        let holdout = table.gather(&self.holdout, columns);
        let holdout =
            crate::dataset::model::score(&forest, holdout.view(), &labels(table, &self.holdout))?;
        Ok(Scored {
            score,
            holdout: Some(holdout),
        })
    }
}

fn labels(table: &MetricsTable, rows: &[usize]) -> Vec<bool> {
    rows.iter().map(|&row| table.labels[row]).collect()
}

/// The score of `forest`'s out-of-bag votes on its training rows, labelled `truth`.
pub fn out_of_bag_score(forest: &RandomForest, truth: &[bool]) -> anyhow::Result<Score> {
    let out_of_bag = forest
        .out_of_bag()
        .context("a forest trained with oob(true) keeps its out-of-bag votes")?;
    // A row that every tree drew has no out-of-bag vote (about 0.63^trees of the rows).
    let (probabilities, truth): (Vec<f64>, Vec<bool>) = out_of_bag
        .proba()
        .iter()
        .zip(out_of_bag.trees())
        .zip(truth)
        .filter(|((_, trees), _)| **trees > 0)
        .map(|((&p, _), &label)| (p, label))
        .unzip();
    Ok(Score::of(&probabilities, &truth)?)
}
