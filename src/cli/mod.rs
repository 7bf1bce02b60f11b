//! The `graspx` command line: parses arguments and hands each command to the library.
//!
//! Exit codes: 0 success, 1 a run failed, 2 bad input (manifest, arguments, tables).

mod cluster;
mod data_files;
mod experiment;
mod export;
mod predict;
mod render;
mod scene;
mod train;

use clap::{Parser, Subcommand};

/// Reproducible near-contact grasp-quality research: simulate, extract metrics, select
/// feature groups, test noise robustness, evaluate — from one TOML manifest.
#[derive(Debug, Parser)]
#[command(name = "graspx", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run an experiment's stages (cached: only what changed is recomputed).
    Run(experiment::RunArgs),
    /// Assemble the shards of a cluster run and carry on through the later stages.
    Merge(cluster::MergeArgs),
    /// Write (and optionally submit) cluster jobs that run the simulate stage as shards.
    #[command(subcommand)]
    Submit(cluster::SubmitCommand),
    /// Show each stage as fresh, stale (and why) or missing.
    Status(experiment::ManifestArg),
    /// Remove an experiment's cached and published artifacts.
    Clean(experiment::ManifestArg),
    /// Check a manifest and print its full configuration with defaults filled in.
    Validate(experiment::ManifestArg),
    /// Print the manifest's JSON Schema, or write the intermediates' Arrow schemas.
    Schema(SchemaArgs),
    /// Write a MuJoCo scene (MJCF) to stdout: an experiment's, or graspx's defaults.
    Scene(scene::SceneArgs),
    /// Train a random forest on a CSV/Parquet table and save it as a model JSON.
    Train(train::TrainArgs),
    /// Score a CSV/Parquet table with a saved model: one probability per row.
    Predict(predict::PredictArgs),
    /// Write a model JSON as ONNX (for ONNX Runtime on a robot).
    Export(export::ExportArgs),
    /// Draw one attempt offscreen with MuJoCo's renderer (PNG).
    Render(render::RenderArgs),
}

#[derive(Debug, clap::Args)]
pub struct SchemaArgs {
    /// Instead of printing the manifest's schema, write each intermediate artifact's Arrow
    /// schema to DIR/<artifact>.arrow.json (the repository keeps them in `schemas/`).
    #[arg(long, value_name = "DIR")]
    pub artifacts: Option<std::path::PathBuf>,
}

/// A failure with its exit code.
#[derive(Debug)]
pub struct Failure {
    pub code: i32,
    pub error: anyhow::Error,
}

impl Failure {
    pub fn input(error: impl Into<anyhow::Error>) -> Failure {
        Failure {
            code: 2,
            error: error.into(),
        }
    }
}

impl Failure {
    /// An engine error: bad input (2) when it is about the request, else a failed run (1).
    pub fn engine(error: crate::engine::EngineError) -> Failure {
        Failure {
            code: if error.is_bad_input() { 2 } else { 1 },
            error: error.into(),
        }
    }
}

impl<E: Into<anyhow::Error>> From<E> for Failure {
    fn from(error: E) -> Failure {
        Failure {
            code: 1,
            error: error.into(),
        }
    }
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Run(args) => experiment::run(&args),
        Command::Merge(args) => cluster::merge(&args),
        Command::Submit(command) => cluster::submit(&command),
        Command::Status(args) => experiment::status(&args),
        Command::Clean(args) => experiment::clean(&args),
        Command::Validate(args) => experiment::validate(&args),
        Command::Schema(args) => match args.artifacts {
            None => {
                print!("{}", crate::manifest::json_schema());
                Ok(())
            }
            Some(dir) => {
                for path in crate::pipeline::write_artifact_schemas(&dir)? {
                    eprintln!("wrote {}", path.display());
                }
                Ok(())
            }
        },
        Command::Scene(args) => scene::run(&args),
        Command::Train(args) => train::run(&args),
        Command::Predict(args) => predict::run(&args),
        Command::Export(args) => export::run(&args),
        Command::Render(args) => render::run(&args),
    }
}
