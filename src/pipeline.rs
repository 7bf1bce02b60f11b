//! The experiment's pipeline: the manifest's sections turned into the engine's ordered stages.
//!
//! This is the one place that knows which stage implements which [`StageId`]; the CLI, the
//! tests and the benchmarks build their pipelines here. It also lists the Arrow schemas of the
//! intermediate artifacts ([`artifact_schemas`]), which `graspx schema --artifacts` writes to
//! `schemas/`.

use std::path::{Path, PathBuf};

use arrow::datatypes::SchemaRef;

use crate::engine::atomic::write_file_atomic;
use crate::engine::columns::Artifact;
use crate::engine::parquet_io::schema_to_json;
use crate::engine::{EngineError, Pipeline, ProgressFactory, Stage};
use crate::evaluate::EvaluateStage;
use crate::extract::stage::ExtractStage;
use crate::manifest::Manifest;
use crate::noise::NoiseStage;
use crate::select::SelectStage;
use crate::simulate::stage::SimulateStage;
use crate::vocabulary::registry::MetricGroup;
use crate::{evaluate, extract, noise, select, simulate};

/// The stages of `manifest`, in pipeline order.
pub fn stages(manifest: &Manifest) -> Vec<Box<dyn Stage>> {
    vec![
        Box::new(SimulateStage::new(manifest)),
        Box::new(ExtractStage::new(manifest.extract.clone())),
        Box::new(SelectStage::new(manifest)),
        Box::new(NoiseStage::new(manifest)),
        Box::new(EvaluateStage::new(manifest)),
    ]
}

/// The Arrow schema of every intermediate artifact, as `(schema file name, schema)`, in pipeline
/// order. Adding a stage's artifact is one line here. Artifacts whose columns depend on the
/// manifest are listed at their widest (the metrics table with all 19 groups).
pub fn artifact_schemas() -> Vec<(&'static str, SchemaRef)> {
    vec![
        (
            "episodes.arrow.json",
            simulate::table::schema(simulate::design::NQ, simulate::design::NV),
        ),
        (
            "metrics.arrow.json",
            extract::table::metrics_schema(&MetricGroup::ALL),
        ),
        ("replays.arrow.json", simulate::replay::replays_schema()),
        (
            "selection.arrow.json",
            select::artifacts::SelectionRow::schema(),
        ),
        ("repeats.arrow.json", select::artifacts::RepeatRow::schema()),
        (
            "feature_sets.arrow.json",
            select::artifacts::FeatureSetRow::schema(),
        ),
        (
            "importances.arrow.json",
            select::artifacts::ImportanceRow::schema(),
        ),
        (
            "survival.arrow.json",
            select::artifacts::SurvivalRow::schema(),
        ),
        ("margins.arrow.json", select::artifacts::MarginRow::schema()),
        ("noise.arrow.json", noise::artifacts::NoiseRow::schema()),
        (
            "external_predictions.arrow.json",
            evaluate::predictions::predictions_schema(),
        ),
    ]
}

/// The text of each artifact's schema file: [`schema_to_json`] of its schema.
pub fn artifact_schema_files() -> Vec<(&'static str, String)> {
    artifact_schemas()
        .into_iter()
        .map(|(file, schema)| (file, schema_to_json(&schema)))
        .collect()
}

/// Writes every artifact's schema file into `dir` (atomically; `dir` is created if missing) and
/// returns the paths written.
pub fn write_artifact_schemas(dir: &Path) -> Result<Vec<PathBuf>, EngineError> {
    std::fs::create_dir_all(dir).map_err(|error| EngineError::io("create", dir, error))?;
    artifact_schema_files()
        .into_iter()
        .map(|(file, text)| {
            let path = dir.join(file);
            write_file_atomic(&path, text.as_bytes())?;
            Ok(path)
        })
        .collect()
}

/// The pipeline of `manifest`, writing into its output directory (relative paths resolve
/// against `base`, normally the current directory).
pub fn pipeline(
    manifest: &Manifest,
    base: &Path,
    progress: ProgressFactory,
) -> Result<Pipeline, EngineError> {
    let output = base.join(manifest.output_dir());
    Ok(Pipeline::new(stages(manifest), output)?.with_progress(progress))
}
