//! `graspx export`: writes a model JSON from `graspx train` (or the select stage's
//! `model_<run>.json`) in a format other runtimes load; today ONNX (see [`crate::export`]).

use std::path::PathBuf;

use anyhow::Context;

use super::Failure;
use crate::classifier::TrainedClassifier;
use crate::engine::atomic::write_file_atomic;
use crate::export::OnnxExport;

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ExportFormat {
    /// ONNX-ML TreeEnsembleClassifier (ONNX Runtime, tract, …).
    Onnx,
}

#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    /// A model JSON written by `graspx train` or the select stage.
    #[arg(long, value_name = "MODEL")]
    pub model: PathBuf,
    /// The format to write.
    #[arg(long, value_enum, default_value = "onnx")]
    pub format: ExportFormat,
    /// Where to write the exported model (e.g. model.onnx).
    #[arg(long, value_name = "FILE")]
    pub output: PathBuf,
}

pub fn run(args: &ExportArgs) -> Result<(), Failure> {
    let model = TrainedClassifier::load(&args.model).map_err(Failure::input)?;
    match args.format {
        ExportFormat::Onnx => {
            let export = OnnxExport::new(&model)
                .with_context(|| format!("{}", args.model.display()))
                .map_err(Failure::input)?;
            write_file_atomic(&args.output, &export.bytes)
                .with_context(|| format!("writing {}", args.output.display()))?;
            eprintln!(
                "wrote {}: {} trees, {} nodes; inputs {} (float32 [N, 1] each), outputs label, \
                 probabilities",
                args.output.display(),
                export.trees,
                export.nodes,
                model.columns.join(", ")
            );
        }
    }
    Ok(())
}
