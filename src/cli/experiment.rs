//! `graspx run | status | clean | validate`: the commands that take a manifest.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::cli::Failure;
use std::collections::BTreeSet;

use crate::cli::data_files::check_data_files;
use crate::engine::{
    CleanOptions, CleanReport, Key, Outcome, Pipeline, ProgressFactory, RunOptions, Shard,
    ShardOutcome, StageId, collect_garbage,
};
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
    /// Worker threads (0: one per core; at most 4 per core).
    #[arg(long, short = 'j', default_value_t = 0, value_parser = super::jobs::parse_jobs)]
    pub jobs: usize,
    /// Compute only shard I of N of the simulate stage (`I/N`, 0-based: the chunks whose index
    /// is I mod N), then stop; `graspx merge` assembles the shards. `auto` takes I from
    /// SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX and N from GRASPX_SHARD_COUNT.
    #[arg(long, value_name = "I/N|auto")]
    pub shard: Option<String>,
}

pub(crate) fn load(path: &Path) -> Result<Manifest, Failure> {
    Manifest::load(path).map_err(Failure::input)
}

/// [`load`], then every data file the manifest names opened and checked
/// ([`check_data_files`]): what `run`, `merge` and `validate` start with.
pub(crate) fn load_checked(path: &Path) -> Result<Manifest, Failure> {
    let manifest = load(path)?;
    check_data_files(&manifest).map_err(Failure::input)?;
    Ok(manifest)
}

pub(crate) fn current_dir() -> Result<PathBuf, Failure> {
    Ok(std::env::current_dir()?)
}

pub fn run(args: &RunArgs) -> Result<(), Failure> {
    let manifest = load_checked(&args.manifest)?;
    if let Some(spec) = &args.shard {
        if args.until.is_some() || !args.force.is_empty() {
            return Err(Failure::input(anyhow::anyhow!(
                "--shard runs only its part of the simulate stage; drop --until/--force"
            )));
        }
        return run_shard(&manifest, spec, args.jobs);
    }
    run_all(
        &manifest,
        &RunOptions {
            until: args.until,
            force: args.force.clone(),
            jobs: args.jobs,
        },
    )
}

/// Runs the pipeline (what is stale) and prints what each stage did.
pub fn run_all(manifest: &Manifest, options: &RunOptions) -> Result<(), Failure> {
    let progress = ProgressFactory::from_env();
    let pipeline = pipeline::pipeline(manifest, &current_dir()?, progress)?;
    run_pipeline(manifest, &pipeline, options)
}

/// Runs `pipeline` (what is stale) and prints what each stage did.
pub fn run_pipeline(
    manifest: &Manifest,
    pipeline: &Pipeline,
    options: &RunOptions,
) -> Result<(), Failure> {
    let started = Instant::now();
    let report = pipeline.run(options).map_err(Failure::engine)?;
    for stage in &report.stages {
        let mut outcome = match (stage.outcome, &stage.repaired) {
            (Outcome::Ran, None) => format!("ran in {:.1} s", stage.wall_time_s),
            (Outcome::Ran, Some(_)) => format!(
                "ran in {:.1} s (its stored run was damaged)",
                stage.wall_time_s
            ),
            (Outcome::Cached, _) => "cached".to_owned(),
        };
        // Shown where it differs from this run's time: a cached stage, or reused attempts.
        if stage.from_scratch_s > stage.wall_time_s {
            outcome += &format!(" ({:.1} s from scratch)", stage.from_scratch_s);
        }
        // Rows only for tables: a report or a figure has none to count.
        let rows: Vec<String> = stage
            .rows
            .iter()
            .filter(|(file, _)| file.ends_with(".parquet") || file.ends_with(".csv"))
            .map(|(file, n)| format!("{file}: {n} row{}", if *n == 1 { "" } else { "s" }))
            .collect();
        // The summary is the command's result, so stdout (progress and warnings: stderr).
        println!(
            "{:9} {}  {}  {}",
            stage.stage.name(),
            stage.key.short(),
            outcome,
            rows.join(", ")
        );
    }
    println!(
        "{}: done in {:.1} s; results in {}",
        manifest.experiment.name,
        started.elapsed().as_secs_f64(),
        pipeline.output_dir().display()
    );
    Ok(())
}

fn run_shard(manifest: &Manifest, spec: &str, jobs: usize) -> Result<(), Failure> {
    let shard = if spec == "auto" {
        Shard::from_environment(|name| std::env::var(name).ok()).map_err(Failure::input)?
    } else {
        spec.parse::<Shard>().map_err(Failure::input)?
    };
    let pipeline = pipeline::pipeline(manifest, &current_dir()?, ProgressFactory::from_env())?;
    match pipeline.run_shard(shard, jobs).map_err(Failure::engine)? {
        ShardOutcome::Computed(marker) => eprintln!(
            "{}: shard {shard} done: {} chunks computed of its {} in {:.1} s on {}",
            manifest.experiment.name,
            marker.computed,
            marker.chunks.len(),
            marker.wall_time_s,
            marker.host
        ),
        ShardOutcome::AlreadyMerged { stage } => eprintln!(
            "{}: shard {shard}: nothing to do, the {stage} stage is already complete",
            manifest.experiment.name
        ),
    }
    Ok(())
}

pub fn status(args: &ManifestArg) -> Result<(), Failure> {
    let manifest = load(&args.manifest)?;
    let pipeline = pipeline::pipeline(&manifest, &current_dir()?, ProgressFactory::silent())?;
    for line in pipeline.status()? {
        println!(
            "{:9} {}  {}",
            line.stage.name(),
            line.key.short(),
            line.status
        );
    }
    if let Some(note) = pipeline.publication_note()? {
        println!("note: {note}");
    }
    Ok(())
}

#[derive(Debug, clap::Args)]
pub struct CleanArgs {
    /// The experiment manifest (TOML).
    pub manifest: PathBuf,
    /// Also remove the attempt cache (`.cache/simulate/reuse`: every simulated attempt, shared
    /// by manifests with the same physics; the paper's hour of simulation).
    #[arg(long)]
    pub all: bool,
    /// List what would be removed, and remove nothing.
    #[arg(long)]
    pub dry_run: bool,
}

pub fn clean(args: &CleanArgs) -> Result<(), Failure> {
    let manifest = load(&args.manifest)?;
    let pipeline = pipeline::pipeline(&manifest, &current_dir()?, ProgressFactory::silent())?;
    let report = pipeline.clean(CleanOptions {
        all: args.all,
        dry_run: args.dry_run,
    })?;
    print_removal(&report, args.dry_run, pipeline.output_dir());
    for kept in &report.kept {
        println!(
            "kept {} (the attempt cache; `graspx clean --all` removes it too)",
            kept.display()
        );
    }
    Ok(())
}

/// One line per path removed (or to be removed), then the total.
fn print_removal(report: &CleanReport, dry_run: bool, dir: &Path) {
    let verb = if dry_run { "would remove" } else { "removed" };
    for path in &report.removed {
        println!("{verb} {}", path.display());
    }
    println!(
        "{verb} {} paths ({:.1} MB) under {}",
        report.removed.len(),
        report.bytes as f64 / 1e6,
        dir.display()
    );
}

#[derive(Debug, clap::Args)]
pub struct GcArgs {
    /// The manifests whose current stage keys to keep (all that share output folders).
    #[arg(required = true)]
    pub manifests: Vec<PathBuf>,
    /// List what would be removed, and remove nothing.
    #[arg(long)]
    pub dry_run: bool,
}

/// `graspx gc M…`: in each output folder of the manifests, removes the stored runs that none
/// of their current keys uses and that are not published (the attempt cache stays).
pub fn gc(args: &GcArgs) -> Result<(), Failure> {
    let cwd = current_dir()?;
    let mut keep: std::collections::BTreeMap<PathBuf, BTreeSet<(StageId, Key)>> =
        Default::default();
    for path in &args.manifests {
        let manifest = load(path)?;
        let pipeline = pipeline::pipeline(&manifest, &cwd, ProgressFactory::silent())?;
        keep.entry(pipeline.output_dir().to_path_buf())
            .or_default()
            .extend(pipeline.keys());
    }
    for (dir, keys) in &keep {
        let report = collect_garbage(dir, keys, args.dry_run).map_err(Failure::engine)?;
        print_removal(&report, args.dry_run, dir);
    }
    Ok(())
}

pub fn validate(args: &ManifestArg) -> Result<(), Failure> {
    let manifest = load_checked(&args.manifest)?;
    print!("{}", manifest.to_toml()?);
    eprintln!(
        "{}: valid; {} configurations, {} attempts",
        args.manifest.display(),
        manifest.configurations().count(),
        manifest.total_attempts()
    );
    Ok(())
}
