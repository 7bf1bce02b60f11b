//! `graspx export`: writes a model JSON from `graspx train` (or the select stage's
//! `model_<run>.json`) in a format other runtimes load; today ONNX (see [`crate::export`]).

use std::path::PathBuf;

use anyhow::Context;

use super::Failure;
use super::output::OutputFile;
use crate::classifier::TrainedClassifier;
use crate::engine::atomic::write_file_atomic;
use crate::export::{OnnxExport, Precision};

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
    /// Inputs and thresholds: double (float64: the same branches as `graspx predict` for every
    /// input; ONNX Runtime) or float (float32: every ONNX-ML runtime, tract included; the same
    /// branches for float32 inputs only).
    #[arg(long, value_enum, default_value = "double")]
    pub precision: Precision,
    /// Where to write the exported model (e.g. model.onnx).
    #[arg(long, value_name = "FILE")]
    pub output: PathBuf,
}

pub fn run(args: &ExportArgs) -> Result<(), Failure> {
    let output = OutputFile::check("--output", &args.output, &[("--model", &args.model)])?;
    let model = TrainedClassifier::load(&args.model).map_err(Failure::input)?;
    match args.format {
        ExportFormat::Onnx => {
            let export = OnnxExport::new(&model, args.precision)
                .with_context(|| format!("{}", args.model.display()))
                .map_err(Failure::input)?;
            write_file_atomic(&output.target, &export.bytes)
                .with_context(|| format!("writing {}", output.target.display()))?;
            eprintln!(
                "wrote {}: {} trees, {} nodes; input `{}` ({} [N, {}]: the columns {} in this \
                 order, also in the metadata `{}`), outputs label, probabilities",
                output.describe(),
                export.trees,
                export.nodes,
                crate::export::onnx::FEATURES_INPUT,
                args.precision.element_name(),
                model.columns.len(),
                model.columns.join(", "),
                crate::export::onnx::COLUMNS_METADATA,
            );
        }
    }
    Ok(())
}
