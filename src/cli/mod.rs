//! The `graspx` command line: parses arguments and hands each command to the library.
//!
//! Exit codes: 0 success, 1 a run failed, 2 bad input (manifest, arguments, tables).

mod cluster;
mod data_files;
mod experiment;
mod export;
mod jobs;
mod output;
mod predict;
mod render;
mod scene;
mod train;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

/// Reproducible near-contact grasp-quality research: simulate, extract metrics, select
/// feature groups, test noise robustness, evaluate — from one TOML manifest.
#[derive(Debug, Parser)]
#[command(name = "graspx", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

impl Cli {
    /// Parses the process's arguments, with `--version` naming the commit built and the MuJoCo
    /// library loaded (asked of the library itself: `MUJOCO_DYNAMIC_LINK_DIR` may point at
    /// another build than the pinned one).
    pub fn parse_with_versions() -> Cli {
        // Once per process; clap takes a `&'static str` without its `string` feature.
        let version: &'static str = Box::leak(version_text().into_boxed_str());
        let command = Cli::command().version(version).long_version(version);
        let matches = command.get_matches();
        Cli::from_arg_matches(&matches).unwrap_or_else(|error| error.exit())
    }
}

/// `0.1.0 (commit 1a2b3c4d5e6f, MuJoCo 3.17.0)`.
pub fn version_text() -> String {
    format!(
        "{} (commit {}, MuJoCo {})",
        env!("CARGO_PKG_VERSION"),
        env!("GRASPX_COMMIT"),
        mujoco_rs::mujoco_version()
    )
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run an experiment's stages (cached: only what changed is recomputed).
    #[command(after_help = STAGES_HELP)]
    Run(experiment::RunArgs),
    /// Assemble the shards of a cluster run and carry on through the later stages.
    Merge(cluster::MergeArgs),
    /// Write (and optionally submit) cluster jobs that run the simulate stage as shards.
    #[command(subcommand)]
    Submit(cluster::SubmitCommand),
    /// Show each stage as fresh, stale (and why) or missing.
    Status(experiment::ManifestArg),
    /// Remove an experiment's cached and published artifacts (the attempt cache only with
    /// --all); --dry-run lists them.
    Clean(experiment::CleanArgs),
    /// Remove the cached stage runs that none of the given manifests' current keys uses (and
    /// that are not published); the attempt cache stays.
    Gc(experiment::GcArgs),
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
    /// Print a shell completion script, e.g. `graspx completions bash >
    /// ~/.local/share/bash-completion/completions/graspx`.
    Completions {
        /// The shell to complete in.
        #[arg(value_enum)]
        shell: clap_complete::Shell,
    },
}

/// The stages, for `run --help` (the names `--until` and `--force` take).
const STAGES_HELP: &str = "Stages, in order (names for --until and --force):
  simulate  grasp attempts in MuJoCo                 → episodes.parquet
  extract   the spatial metrics of each attempt      → metrics.parquet
  select    feature groups searched, forests trained → repeats.parquet, model_<run>.json
  noise     the selected models under sensor noise   → noise.parquet
  evaluate  figures, tables and the report           → report.md, summary.json
Forcing a stage recomputes it and every stage after it.";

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

impl Failure {
    /// The engine's advice says `graspx run MANIFEST …` (it does not know the path); a command
    /// that has the manifest's path puts it in, so the advice can be pasted as it is.
    pub fn naming_manifest(self, manifest: &std::path::Path) -> Failure {
        let text = format!("{:#}", self.error);
        if !text.contains("graspx run MANIFEST") {
            return self;
        }
        let shown = manifest.display().to_string();
        let shown = if shown.contains(char::is_whitespace) {
            format!("'{shown}'")
        } else {
            shown
        };
        Failure {
            code: self.code,
            error: anyhow::anyhow!(
                text.replace("graspx run MANIFEST", &format!("graspx run {shown}"))
            ),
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
        Command::Run(args) => experiment::run(&args).map_err(|f| f.naming_manifest(&args.manifest)),
        Command::Merge(args) => {
            cluster::merge(&args).map_err(|f| f.naming_manifest(&args.manifest))
        }
        Command::Submit(command) => cluster::submit(&command),
        Command::Status(args) => experiment::status(&args),
        Command::Clean(args) => experiment::clean(&args),
        Command::Gc(args) => experiment::gc(&args),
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
        Command::Completions { shell } => {
            clap_complete::generate(shell, &mut Cli::command(), "graspx", &mut std::io::stdout());
            Ok(())
        }
    }
}
