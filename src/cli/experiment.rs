//! `graspx run | status | clean | validate`: the commands that take a manifest.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::cli::Failure;
use crate::engine::{Outcome, ProgressFactory, RunOptions, StageId};
use crate::manifest::Manifest;
use crate::pipeline;

#[derive(Debug, clap::Args)]
pub struct ManifestArg {
    /// The experiment manifest (TOML).
    pub manifest: PathBuf,
}

#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The experiment manifest (TOML).
    pub manifest: PathBuf,
    /// Stop after this stage.
    #[arg(long)]
    pub until: Option<StageId>,
    /// Recompute this stage (and everything after it) even if cached. Repeatable.
    #[arg(long)]
    pub force: Vec<StageId>,
    /// Worker threads (default: one per core).
    #[arg(long, short = 'j', default_value_t = 0)]
    pub jobs: usize,
}

fn load(path: &Path) -> Result<Manifest, Failure> {
    Manifest::load(path).map_err(Failure::input)
}

fn current_dir() -> Result<PathBuf, Failure> {
    Ok(std::env::current_dir()?)
}

pub fn run(args: &RunArgs) -> Result<(), Failure> {
    let manifest = load(&args.manifest)?;
    let started = Instant::now();
    let progress = ProgressFactory::from_env();
    let pipeline = pipeline::pipeline(&manifest, &current_dir()?, progress)?;
    let options = RunOptions { until: args.until, force: args.force.clone(), jobs: args.jobs };
    let report = pipeline.run(&options)?;
    for stage in &report.stages {
        let outcome = match stage.outcome {
            Outcome::Ran => format!("ran in {:.1} s", stage.wall_time_s),
            Outcome::Cached => "cached".to_owned(),
        };
        let rows: Vec<String> = stage.rows.iter().map(|(file, n)| format!("{file}: {n} rows")).collect();
        eprintln!("{:9} {}  {}  {}", stage.stage.name(), stage.key.short(), outcome, rows.join(", "));
    }
    eprintln!(
        "{}: done in {:.1} s; results in {}",
        manifest.experiment.name,
        started.elapsed().as_secs_f64(),
        pipeline.output_dir().display()
    );
    Ok(())
}

pub fn status(args: &ManifestArg) -> Result<(), Failure> {
    let manifest = load(&args.manifest)?;
    let pipeline = pipeline::pipeline(&manifest, &current_dir()?, ProgressFactory::silent())?;
    for line in pipeline.status()? {
        println!("{:9} {}  {}", line.stage.name(), line.key.short(), line.status);
    }
    Ok(())
}

pub fn clean(args: &ManifestArg) -> Result<(), Failure> {
    let manifest = load(&args.manifest)?;
    let pipeline = pipeline::pipeline(&manifest, &current_dir()?, ProgressFactory::silent())?;
    let report = pipeline.clean()?;
    eprintln!("removed {} paths under {}", report.removed.len(), pipeline.output_dir().display());
    Ok(())
}

pub fn validate(args: &ManifestArg) -> Result<(), Failure> {
    let manifest = load(&args.manifest)?;
    print!("{}", manifest.to_toml()?);
    eprintln!(
        "{}: valid; {} configurations, {} attempts",
        args.manifest.display(),
        manifest.configurations().count(),
        manifest.total_attempts()
    );
    Ok(())
}
