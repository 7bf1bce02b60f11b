//! The evaluate stage on the engine: reads the artifacts of select and noise (and the metrics
//! table, for the attempt counts and Figure 7), and writes `report.md`, `summary.json`,
//! `tables/*.md|csv` and `figures/*.svg|png` (published to `results/<experiment>/`).
//!
//! Its key covers `[evaluate]`, everything Figure 7's training reads, and the blake3 hash of
//! the external dataset, so editing that file re-runs the stage.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use serde_json::json;

use super::assemble::{
    AnalysisRows, Evaluation, ExternalRun, assemble, headline_table, resolve_feature_set,
};
use super::external::{ExternalSettings, SetSpec, evaluate_external, plan_sets};
use super::predictions::{PREDICTIONS_FILE, predictions_batch, predictions_schema};
use super::quote::{CsvTable, Sources};
use super::replays;
use super::report::{ReportContext, report_markdown};
use super::success_rates::{SimulatedCounts, read_attempts, success_rate_tables};
use super::summary::AttemptCounts;
use super::table::{Cell, Column, Table};
use super::tables::level_percent;
use super::timings;
use crate::dataset::MetricsTable;
use crate::dataset::measured::{MeasuredFile, MeasuredOptions, read_measured};
use crate::dataset::model::classifier_parameters;
use crate::engine::atomic::write_file_atomic;
use crate::engine::columns::Artifact;
use crate::engine::parquet_io::{read_parquet, write_parquet_atomic};
use crate::engine::{self, Stage, StageContext, StageId, StageOutput};
use crate::extract::stage::METRICS_FILE;
use crate::manifest::SetRole;
use crate::manifest::{
    ClassifierSection, EvaluateSection, Manifest, NoiseSection, PlotFormat, SelectSection,
    SimulateSection,
};
use crate::noise::artifacts::NoiseRow;
use crate::render::gallery::{self, Gallery};
use crate::select::SelectStage;
use crate::select::artifacts::{
    FeatureSetRow, ImportanceRow, MarginRow, RepeatRow, SelectionRow, SurvivalRow,
};
use crate::simulate::replay::{self, REPLAYS_FILE};
use crate::simulate::stage::{EPISODES_FILE, SimulateStage};
use crate::vocabulary::features::FeatureItem;

/// Files at the top of the stage's output.
pub const REPORT_FILE: &str = "report.md";
pub const SUMMARY_FILE: &str = "summary.json";

/// A line of the `[evaluate] discussion` file after which the text quotes wall times: that
/// part is shown under the wall-time table, inside the block that differs between runs, and
/// only there may it quote `table:timings:…`.
pub const WALL_TIME_MARKER: &str = "<!-- wall time -->";

/// The `[evaluate] discussion` file, read when the stage is built so that its text is part of
/// the stage's key.
#[derive(Debug, Clone, PartialEq)]
pub struct Discussion {
    pub path: PathBuf,
    pub text: Result<String, String>,
}

impl Discussion {
    pub fn read(path: &Path) -> Discussion {
        Discussion {
            path: path.to_path_buf(),
            text: std::fs::read_to_string(path)
                .map_err(|error| format!("cannot read {}: {error}", path.display())),
        }
    }

    /// The text, or an error naming the manifest key and the fix.
    fn text(&self) -> anyhow::Result<&str> {
        self.text.as_deref().map_err(|problem| {
            anyhow::anyhow!(
                "[evaluate] discussion: {problem}\n  help: create the file, or correct or remove the key (paths are relative to the project root, see the README)"
            )
        })
    }
}

/// The evaluate stage of one experiment.
#[derive(Debug, Clone, PartialEq)]
pub struct EvaluateStage {
    pub name: String,
    pub description: String,
    pub seed: u64,
    pub evaluate: EvaluateSection,
    pub simulate: SimulateSection,
    pub select: SelectSection,
    pub noise: NoiseSection,
    pub classifier: ClassifierSection,
    pub external: Option<MeasuredFile>,
    pub discussion: Option<Discussion>,
}

impl EvaluateStage {
    pub fn new(manifest: &Manifest) -> EvaluateStage {
        EvaluateStage {
            name: manifest.experiment.name.clone(),
            description: manifest.experiment.description.clone().unwrap_or_default(),
            seed: manifest.experiment.seed,
            evaluate: manifest.evaluate.clone(),
            simulate: manifest.simulate.clone(),
            select: manifest.select.clone(),
            noise: manifest.noise.clone(),
            classifier: manifest.classifier.clone(),
            external: manifest
                .evaluate
                .external_dataset
                .as_deref()
                .map(|path| MeasuredFile::hash(&manifest.resolve(path))),
            discussion: manifest
                .evaluate
                .discussion
                .as_deref()
                .map(|path| Discussion::read(&manifest.resolve(path))),
        }
    }

    /// The manifest summary the report shows, with the attempts the run simulated.
    fn configuration(&self, simulated: &SimulatedCounts) -> Table {
        let list = |names: Vec<&str>| names.join(", ");
        let s = &self.simulate;
        let configurations = (s.shapes.len() * s.sizes.len() * s.orientations.len()) as u64;
        let levels = self.noise.levels();
        let mut rows = vec![
            ("Experiment", format!("{} (seed {})", self.name, self.seed)),
            ("Shapes", list(s.shapes.iter().map(|x| x.name()).collect())),
            ("Sizes", list(s.sizes.iter().map(|x| x.name()).collect())),
            (
                "Orientations",
                list(s.orientations.iter().map(|x| x.name()).collect()),
            ),
            (
                "Attempts",
                format!(
                    "{} per configuration × {configurations} configurations = {}{}; {} simulated, {} recorded",
                    s.attempts_per_configuration,
                    s.attempts_per_configuration * configurations,
                    if s.balance.enabled {
                        " to record (the class balance's target)"
                    } else {
                        ""
                    },
                    simulated.simulated,
                    simulated.recorded
                ),
            ),
            (
                "Selection",
                format!(
                    "runs {}; {} repeats; test fraction {}{}; forward stops below +{} AUC; candidates scored by {}; {} search seed{}",
                    list(self.select.runs.iter().map(|r| r.name()).collect()),
                    self.select.repeats,
                    self.select.test_fraction,
                    if self.select.stratify {
                        ", stratified"
                    } else {
                        ""
                    },
                    self.select.forward_min_gain,
                    self.select.candidate_scoring.name(),
                    self.select.search_seeds,
                    if self.select.search_seeds == 1 {
                        ""
                    } else {
                        "s"
                    }
                ),
            ),
            (
                "Noise",
                format!(
                    "modes {}; levels 0 to {} % in steps of {} % ({} levels); {} repeats",
                    list(self.noise.modes.iter().map(|m| m.name()).collect()),
                    level_percent(levels.last().copied().unwrap_or(0.0)),
                    level_percent(self.noise.step),
                    levels.len(),
                    self.noise.repeats
                ),
            ),
            (
                "Classifier",
                format!(
                    "random forest, {} trees, max_features {}, {}",
                    self.classifier.trees,
                    serde_json::to_string(&self.classifier.max_features).unwrap_or_default(),
                    self.classifier.criterion.name()
                ),
            ),
            (
                "Reference feature set",
                format!(
                    "`{}` (Table III, 10 % noise headline)",
                    self.evaluate.reference_feature_set
                ),
            ),
        ];
        rows.push(match &self.external {
            Some(external) => {
                let e = &self.evaluate;
                let mut value = format!(
                    "{} (blake3 {})",
                    external.path.display(),
                    external.blake3.as_deref().unwrap_or("unreadable"),
                );
                if !e.external_filter.is_empty() {
                    let pairs: Vec<String> = e
                        .external_filter
                        .iter()
                        .map(|(column, wanted)| format!("{column} = {wanted}"))
                        .collect();
                    value += &format!(", rows where {}", pairs.join(", "));
                }
                value += &format!("; feature set `{}`", e.external_feature_set);
                if e.external_include_selected {
                    value += &format!(
                        " and the selection's {} sets",
                        EXTERNAL_SELECTED_ROLES.map(SetRole::name).join("/")
                    );
                }
                if e.fill_object_size {
                    value += "; obj_size filled from the simulated objects";
                }
                ("External dataset", value)
            }
            None => ("External dataset", "none".to_owned()),
        });
        Table {
            stem: "configuration".into(),
            title: "Configuration".into(),
            note: String::new(),
            columns: vec![
                Column::new("Setting", "setting"),
                Column::new("Value", "value"),
            ],
            rows: rows
                .into_iter()
                .map(|(setting, value)| vec![Cell::text(setting), Cell::text(value)])
                .collect(),
        }
    }

    fn read_rows(ctx: &StageContext) -> anyhow::Result<AnalysisRows> {
        /// The rows of artifact `A` of `stage` (errors name the file as published).
        fn rows<A: Artifact>(ctx: &StageContext, stage: StageId) -> anyhow::Result<Vec<A>> {
            let batch = read_parquet(&ctx.input_file(stage, A::FILE)?)?;
            Ok(A::from_batch(A::FILE, &batch)?)
        }
        Ok(AnalysisRows {
            selection: rows::<SelectionRow>(ctx, StageId::Select)?,
            repeats: rows::<RepeatRow>(ctx, StageId::Select)?,
            feature_sets: rows::<FeatureSetRow>(ctx, StageId::Select)?,
            importances: rows::<ImportanceRow>(ctx, StageId::Select)?,
            survival: rows::<SurvivalRow>(ctx, StageId::Select)?,
            margins: rows::<MarginRow>(ctx, StageId::Select)?,
            noise: rows::<NoiseRow>(ctx, StageId::Noise)?,
        })
    }

    /// Figure 7's experiment, when an external dataset is declared, and the notes on choices
    /// it made (a fallback feature set).
    fn external_run(
        &self,
        ctx: &StageContext,
        table: &MetricsTable,
        rows: &AnalysisRows,
    ) -> anyhow::Result<Option<(ExternalRun, Vec<String>)>> {
        let Some(external) = &self.external else {
            return Ok(None);
        };
        external.ensure_unchanged()?;
        let measured = read_measured(
            &external.path,
            MeasuredOptions {
                filter_key: "[evaluate] external_filter",
                filter: &self.evaluate.external_filter,
                fill_object_size: self.evaluate.fill_object_size,
                both_outcomes: true,
            },
        )?;
        let mut notes = Vec::new();
        let headline = self.external_headline(rows, &mut notes)?;
        let others = if self.evaluate.external_include_selected {
            rows.feature_sets
                .iter()
                .filter(|set| EXTERNAL_SELECTED_ROLES.contains(&set.role))
                .map(selected_spec)
                .collect::<anyhow::Result<_>>()?
        } else {
            Vec::new()
        };
        // Every set is restricted to the measured columns before any forest is trained.
        let (sets, skipped) = plan_sets(headline, others, &measured)?;
        let progress = ctx.progress(
            "models",
            (sets.len() * self.noise.levels().len() * self.noise.repeats) as u64,
        );
        let settings = ExternalSettings {
            seed: self.seed,
            select: &self.select,
            noise: &self.noise,
            classifier: &self.classifier,
        };
        let result = evaluate_external(table, &measured, sets, skipped, settings, &progress)?;
        progress.finish();
        Ok(Some((
            ExternalRun {
                dataset: external.path.display().to_string(),
                blake3: external.key(),
                filter: self.evaluate.external_filter.clone(),
                result,
            },
            notes,
        )))
    }

    /// The gallery: each shape's first success and first failure, drawn (or why not), from
    /// `episodes` (the simulate stage's episodes.parquet, at `file`).
    fn gallery(&self, ctx: &StageContext, episodes: &engine::Table<'_>) -> anyhow::Result<Gallery> {
        // The design depends on the seed and the section only, not on the replays' dataset.
        let design = SimulateStage {
            seed: self.seed,
            section: self.simulate.clone(),
            replay_dataset: None,
        }
        .design();
        let candidates = gallery::candidates(episodes)?;
        let picked = gallery::pick(&self.simulate.shapes, &candidates);
        let drawable = picked.iter().filter(|(_, _, pick)| pick.is_some()).count();
        let progress = ctx.progress("pictures", drawable as u64);
        let drawn = gallery::render(&design, &picked, &|| progress.inc(1));
        progress.finish();
        Ok(match drawn {
            Ok(entries) => Gallery::Drawn(entries),
            Err(error) => Gallery::Omitted(error.to_string()),
        })
    }

    /// `[evaluate] external_feature_set`: a `[noise.feature_sets]` entry or a set of the
    /// selection (named as the set actually used, should the default fall back).
    fn external_headline(
        &self,
        rows: &AnalysisRows,
        notes: &mut Vec<String>,
    ) -> anyhow::Result<SetSpec> {
        let name = &self.evaluate.external_feature_set;
        if let Some(items) = self.noise.feature_sets.get(name) {
            return Ok(SetSpec::new(name.clone(), items));
        }
        let set = resolve_feature_set(&rows.feature_sets, "external_feature_set", name, notes)?;
        selected_spec(set)
    }

    /// Writes the tables, figures, pictures, summary and report; returns (file, rows) for each.
    fn write(
        &self,
        ctx: &StageContext,
        evaluation: &Evaluation,
        gallery: &Gallery,
        report: &str,
    ) -> anyhow::Result<Vec<(String, u64)>> {
        let mut written = Vec::new();
        let mut put = |name: String, bytes: &[u8], rows: u64| -> anyhow::Result<()> {
            let path = ctx.output_file(&name);
            if let Some(parent) = path.parent() {
                std::fs::create_dir_all(parent)
                    .with_context(|| format!("create {}", parent.display()))?;
            }
            write_file_atomic(&path, bytes)?;
            written.push((name, rows));
            Ok(())
        };
        for table in std::iter::once(&evaluation.headline).chain(evaluation.tables.values()) {
            let rows = table.rows.len() as u64;
            put(
                format!("tables/{}.md", table.stem),
                table.to_markdown().as_bytes(),
                rows,
            )?;
            put(
                format!("tables/{}.csv", table.stem),
                table.to_csv().as_bytes(),
                rows,
            )?;
        }
        for figure in &evaluation.figures {
            for format in &self.evaluate.plot_formats {
                let bytes = match format {
                    PlotFormat::Svg => figure.to_svg()?.into_bytes(),
                    PlotFormat::Png => figure.to_png()?,
                };
                put(
                    format!("figures/{}.{}", figure.stem, format.name()),
                    &bytes,
                    1,
                )?;
            }
        }
        if let Gallery::Drawn(entries) = gallery {
            for entry in entries {
                for (camera, png) in &entry.pictures {
                    put(entry.file(*camera), png, 1)?;
                }
            }
        }
        put(
            SUMMARY_FILE.to_owned(),
            evaluation.summary.to_json()?.as_bytes(),
            1,
        )?;
        put(REPORT_FILE.to_owned(), report.as_bytes(), 1)?;
        Ok(written)
    }
}

impl EvaluateStage {
    /// Each run's 3-group set without the bowls (see [`super::without_bowls`]), into the
    /// summary and the headline.
    fn without_bowls(
        &self,
        ctx: &StageContext,
        table: &MetricsTable,
        rows: &AnalysisRows,
        evaluation: &mut Evaluation,
    ) -> anyhow::Result<()> {
        let select = SelectStage {
            seed: self.seed,
            select: self.select.clone(),
            classifier: self.classifier.clone(),
        };
        let reduced: Vec<&FeatureSetRow> = rows
            .feature_sets
            .iter()
            .filter(|set| set.role == SetRole::Reduced)
            .collect();
        let progress = ctx.progress("without bowls", reduced.len() as u64);
        for set in reduced {
            if let Some(scored) =
                super::without_bowls::without_bowls(&select, table, &rows.repeats, set)?
            {
                evaluation
                    .summary
                    .without_bowls
                    .insert(set.run.name().to_owned(), scored);
            }
            progress.inc(1);
        }
        progress.finish();
        evaluation.headline = headline_table(&evaluation.summary);
        Ok(())
    }

    /// The discussion with its placeholders filled from the run ([`super::quote`]): the part
    /// before [`WALL_TIME_MARKER`], and the part after it (which may quote the wall times).
    fn render_discussion(
        &self,
        text: &str,
        evaluation: &Evaluation,
        timings: &Table,
    ) -> anyhow::Result<(String, Option<String>)> {
        let file = self
            .discussion
            .as_ref()
            .map_or(String::new(), |d| d.path.display().to_string());
        let sources = Sources::of(
            &evaluation.summary,
            std::iter::once(&evaluation.headline).chain(evaluation.tables.values()),
        )?;
        let (main, wall) = match text.find(WALL_TIME_MARKER) {
            Some(at) => (&text[..at], Some(&text[at + WALL_TIME_MARKER.len()..])),
            None => (text, None),
        };
        let main = sources.render(&file, main)?;
        let wall = match wall {
            Some(wall) => {
                let mut with_timings = sources;
                with_timings
                    .tables
                    .insert(timings.stem.clone(), CsvTable::parse(&timings.to_csv()));
                let first_line = text[..text.len() - wall.len()].matches('\n').count() + 1;
                Some(with_timings.render_from(&file, wall, first_line)?)
            }
            None => None,
        };
        Ok((main, wall))
    }
}

/// The roles of the select stage's sets that Figure 7 also scores (with
/// `external_include_selected`): each run's start set, its 3-group set and its forward result.
pub const EXTERNAL_SELECTED_ROLES: [SetRole; 3] =
    [SetRole::All, SetRole::Reduced, SetRole::Forward];

/// A set of `feature_sets.parquet` as Figure 7 scores it.
fn selected_spec(set: &FeatureSetRow) -> anyhow::Result<SetSpec> {
    let groups: Vec<FeatureItem> = set.groups.iter().copied().map(FeatureItem::Group).collect();
    Ok(SetSpec::new(set.name(), &groups))
}

impl Stage for EvaluateStage {
    fn id(&self) -> StageId {
        StageId::Evaluate
    }

    /// 2: legend columns fitted to the labels; Figure 7 titled by the file name.
    /// 3: the `[evaluate] discussion` section; noise levels without float residue.
    /// 4: Figure 7 on the dataset's own columns (several sets, AUC, both constant policies,
    ///    external_predictions.parquet), labelled with the set used; CSV summary columns aligned.
    /// 5: survival and margins tables, Figure 5's spread over search seeds, accuracy at the
    ///    paper's class mix, the correction notes.
    /// 6: the gallery of rendered attempts.
    /// 7: the discussion's placeholders filled from the run; success-rate tables; the
    ///    headline without the bowls; simulated and recorded attempts in the configuration and
    ///    summary; Figure 6 in distinct colours and markers; Figure 7's Wilson intervals and
    ///    best single forest.
    /// 8: the saved states' touching and near shares in the summary.
    fn code_version(&self) -> u32 {
        8
    }

    fn parameters(&self) -> serde_json::Value {
        json!({
            "experiment": { "name": self.name, "description": self.description, "seed": self.seed },
            "evaluate": self.evaluate,
            "external_dataset_blake3": self.external.as_ref().map(MeasuredFile::key),
            "discussion_blake3": self.discussion.as_ref().map(|d| match &d.text {
                Ok(text) => blake3::hash(text.as_bytes()).to_hex().to_string(),
                Err(problem) => format!("unreadable: {problem}"),
            }),
            // What Figure 7 trains with; only matters with an external dataset.
            "figure_7": self.external.as_ref().map(|_| json!({
                "split": { "test_fraction": self.select.test_fraction, "stratify": self.select.stratify },
                "noise": { "levels": self.noise.levels(), "repeats": self.noise.repeats },
                "classifier": classifier_parameters(&self.classifier),
                "feature_set": self.noise.feature_sets.get(&self.evaluate.external_feature_set),
            })),
        })
    }

    fn run(&self, ctx: &StageContext) -> anyhow::Result<StageOutput> {
        let started = Instant::now();
        let discussion = self.discussion.as_ref().map(Discussion::text).transpose()?;
        let table = MetricsTable::read(&ctx.input_file(StageId::Extract, METRICS_FILE)?)?;
        let successes = table.labels.iter().filter(|&&l| l).count();
        let attempts = AttemptCounts {
            analysed: table.labels.len(),
            unstable_dropped: table.unstable_dropped,
            successes,
            positive_fraction: successes as f64 / table.labels.len().max(1) as f64,
        };
        let rows = Self::read_rows(ctx)?;
        let external = self.external_run(ctx, &table, &rows)?;
        let mut evaluation = assemble(
            &self.name,
            &rows,
            attempts,
            &self.evaluate.reference_feature_set,
            external.as_ref().map(|(run, _)| run),
        )?;
        if let Some((_, notes)) = &external {
            evaluation.notes.extend(notes.iter().cloned());
        }
        if self.simulate.replay.dataset.is_some() {
            let path = ctx.input_file(StageId::Simulate, REPLAYS_FILE)?;
            let (batch, file) = (read_parquet(&path)?, path.display().to_string());
            let outcomes = replay::read_outcomes(&engine::Table::new(&file, &batch))?;
            let (table, summary) =
                replays::replay_table(&outcomes, self.simulate.replay.closing_speed);
            evaluation.tables.insert(table.stem.clone(), table);
            evaluation.summary.replays = Some(summary);
        }
        let path = ctx.input_file(StageId::Simulate, EPISODES_FILE)?;
        let (batch, file) = (read_parquet(&path)?, path.display().to_string());
        let episodes = engine::Table::new(&file, &batch);
        let (rates, by_configuration, simulated) = success_rate_tables(&read_attempts(
            &episodes,
            self.simulate.near_contact_distance,
        )?);
        for table in [rates, by_configuration] {
            evaluation.tables.insert(table.stem.clone(), table);
        }
        evaluation.summary.simulated = Some(simulated);
        self.without_bowls(ctx, &table, &rows, &mut evaluation)?;
        let gallery = self.gallery(ctx, &episodes)?;
        let timings = timings::timings(ctx, started)?;
        let (discussion, wall_time) = match discussion {
            Some(text) => {
                let (main, wall) = self.render_discussion(text, &evaluation, &timings)?;
                (Some(main), wall)
            }
            None => (None, None),
        };
        let context = ReportContext {
            experiment: &self.name,
            description: &self.description,
            configuration: self.configuration(&simulated),
            timings,
            plot_formats: &self.evaluate.plot_formats,
            discussion: discussion.as_deref(),
            wall_time_discussion: wall_time.as_deref(),
            gallery: Some(&gallery),
        };
        let report = report_markdown(&evaluation, &context);
        let mut written = self.write(ctx, &evaluation, &gallery, &report)?;
        if let Some((run, _)) = &external {
            let rows = write_parquet_atomic(
                &ctx.output_file(PREDICTIONS_FILE),
                &predictions_schema(),
                &[predictions_batch(&run.result.predictions)?],
            )?;
            written.push((PREDICTIONS_FILE.to_owned(), rows));
        }
        let output = written
            .iter()
            .fold(StageOutput::new(), |output, (file, rows)| {
                output.with_file(file, *rows)
            });
        Ok(output.with_extra(serde_json::to_value(&evaluation.summary)?))
    }
}
