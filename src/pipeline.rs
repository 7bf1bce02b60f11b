//! The experiment's pipeline: the manifest's sections turned into the engine's ordered stages.
//!
//! This is the one place that knows which stage implements which [`StageId`]; the CLI, the
//! tests and the benchmarks build their pipelines here.

use std::path::Path;

use crate::engine::{EngineError, Pipeline, ProgressFactory, Stage};
use crate::manifest::Manifest;
use crate::simulate::stage::SimulateStage;

/// The stages of `manifest`, in pipeline order.
pub fn stages(manifest: &Manifest) -> Vec<Box<dyn Stage>> {
    vec![Box::new(SimulateStage::new(manifest))]
}

/// The pipeline of `manifest`, writing into its output directory (relative paths resolve
/// against `base`, normally the current directory).
pub fn pipeline(manifest: &Manifest, base: &Path, progress: ProgressFactory) -> Result<Pipeline, EngineError> {
    let output = base.join(manifest.output_dir());
    Ok(Pipeline::new(stages(manifest), output)?.with_progress(progress))
}
