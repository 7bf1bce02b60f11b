//! `graspx merge` and `graspx submit slurm|k8s`: assembling shards of the simulate stage, and
//! writing (optionally submitting) the cluster jobs that compute them.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, anyhow};

use crate::cli::Failure;
use crate::cli::experiment::{current_dir, load, load_checked, run_pipeline};
use crate::cluster::kubernetes::{self, KubernetesOptions};
use crate::cluster::slurm::{self, SlurmOptions};
use crate::cluster::{ClusterJob, absolute, job_name};
use crate::engine::atomic::write_file_atomic;
use crate::engine::{ProgressFactory, RunOptions, StageId};
use crate::manifest::Manifest;
use crate::pipeline;

#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// The experiment manifest (TOML) the shards were computed from.
    pub manifest: PathBuf,
    /// Stop after this stage.
    #[arg(long)]
    pub until: Option<StageId>,
    /// Worker threads (0: one per core; at most 4 per core).
    #[arg(long, short = 'j', default_value_t = 0, value_parser = super::jobs::parse_jobs)]
    pub jobs: usize,
}

#[derive(Debug, clap::Subcommand)]
pub enum SubmitCommand {
    /// A Slurm job array (one task per shard) and a merge job that waits for it.
    Slurm(SlurmArgs),
    /// A Kubernetes Indexed Job (one pod per shard) and a merge Job to apply after it.
    K8s(KubernetesArgs),
}

#[derive(Debug, clap::Args)]
pub struct CommonSubmitArgs {
    /// The experiment manifest (TOML).
    pub manifest: PathBuf,
    /// Number of shards (array tasks / pods).
    #[arg(long)]
    pub shards: u64,
    /// CPUs per task (also each task's --jobs).
    #[arg(long, default_value_t = 2)]
    pub cpus_per_task: u32,
    /// Where to write the job files (default: <output>/cluster/<scheduler>/).
    #[arg(long, value_name = "DIR")]
    pub dir: Option<PathBuf>,
    /// The merge job stops after this stage.
    #[arg(long)]
    pub until: Option<StageId>,
}

#[derive(Debug, clap::Args)]
pub struct SlurmArgs {
    #[command(flatten)]
    pub common: CommonSubmitArgs,
    /// Slurm partition.
    #[arg(long)]
    pub partition: Option<String>,
    /// Wall-time limit per task (Slurm syntax, e.g. 02:00:00).
    #[arg(long)]
    pub time: Option<String>,
    /// Also submit both jobs with sbatch (the merge depends on the array: afterok).
    #[arg(long)]
    pub submit: bool,
    /// With --submit: wait until the merge job has finished (sbatch --wait).
    #[arg(long, requires = "submit")]
    pub wait: bool,
}

#[derive(Debug, clap::Args)]
pub struct KubernetesArgs {
    #[command(flatten)]
    pub common: CommonSubmitArgs,
    /// Container image with graspx installed.
    #[arg(long, default_value = "graspx:latest")]
    pub image: String,
    /// ReadWriteMany PersistentVolumeClaim holding the repository and the results.
    #[arg(long, default_value = "graspx-work")]
    pub claim: String,
    /// Where the claim is mounted in the pods.
    #[arg(long, default_value = "/work")]
    pub mount: String,
    /// The repository's directory inside the pods (default: the mount point).
    #[arg(long)]
    pub workdir: Option<PathBuf>,
    /// Pods running at once (default: all shards).
    #[arg(long)]
    pub parallelism: Option<u64>,
}

/// `graspx merge M`: checks that every chunk is in, computed from this manifest, then runs the
/// pipeline, which merges the chunks and carries on through the later stages.
pub fn merge(args: &MergeArgs) -> Result<(), Failure> {
    let manifest = load_checked(&args.manifest)?;
    // One pipeline for the check and the run, so each stored file is hashed once.
    let pipeline = pipeline::pipeline(&manifest, &current_dir()?, ProgressFactory::from_env())?;
    match pipeline.check_shards().map_err(Failure::input)? {
        Some(ready) => {
            let from = match ready.shards.len() {
                0 => String::new(),
                n => format!(" (from {n} shard runs)"),
            };
            eprintln!(
                "{}: all {} chunks present{from}; merging",
                manifest.experiment.name, ready.chunks
            );
        }
        None => eprintln!("{}: shards already merged", manifest.experiment.name),
    }
    run_pipeline(
        &manifest,
        &pipeline,
        &RunOptions {
            until: args.until,
            force: Vec::new(),
            jobs: args.jobs,
        },
    )
}

pub fn submit(command: &SubmitCommand) -> Result<(), Failure> {
    match command {
        SubmitCommand::Slurm(args) => submit_slurm(args),
        SubmitCommand::K8s(args) => submit_kubernetes(args),
    }
}

fn job_of(
    common: &CommonSubmitArgs,
    manifest: &Manifest,
    workdir: PathBuf,
    program: PathBuf,
) -> Result<ClusterJob, Failure> {
    if common.shards == 0 || common.shards > crate::engine::shard::MAX_SHARD_COUNT {
        return Err(Failure::input(anyhow!(
            "--shards {}: give 1 to {}",
            common.shards,
            crate::engine::shard::MAX_SHARD_COUNT
        )));
    }
    Ok(ClusterJob {
        experiment: manifest.experiment.name.clone(),
        manifest: common.manifest.clone(),
        workdir,
        program,
        shards: common.shards,
        cpus_per_task: common.cpus_per_task.max(1),
        merge_until: common.until.map(|s| s.name().to_owned()),
    })
}

fn output_folder(
    common: &CommonSubmitArgs,
    manifest: &Manifest,
    cwd: &Path,
    scheduler: &str,
) -> PathBuf {
    common.dir.clone().unwrap_or_else(|| {
        cwd.join(manifest.output_dir())
            .join("cluster")
            .join(scheduler)
    })
}

fn submit_slurm(args: &SlurmArgs) -> Result<(), Failure> {
    let common = &args.common;
    let manifest = load(&common.manifest)?;
    let cwd = current_dir()?;
    let program = std::env::current_exe().context("locating the graspx program")?;
    let mut job = job_of(common, &manifest, cwd.clone(), program)?;
    job.manifest = absolute(&cwd, &common.manifest);
    let folder = output_folder(common, &manifest, &cwd, "slurm");
    let options = SlurmOptions {
        partition: args.partition.clone(),
        time: args.time.clone(),
        log_dir: folder.join("logs"),
    };
    std::fs::create_dir_all(&options.log_dir)
        .with_context(|| format!("creating {}", options.log_dir.display()))?;
    let array = folder.join("simulate.sbatch");
    let merge = folder.join("merge.sbatch");
    write_file_atomic(&array, slurm::array_script(&job, &options).as_bytes())?;
    write_file_atomic(&merge, slurm::merge_script(&job, &options).as_bytes())?;
    eprintln!("wrote {} and {}", array.display(), merge.display());
    if !args.submit {
        eprintln!(
            "submit with: merge_dep=$(sbatch --parsable {}) && sbatch --dependency=afterok:${{merge_dep%%;*}} {}",
            array.display(),
            merge.display()
        );
        return Ok(());
    }
    let array_id = sbatch(&[array.as_os_str().to_owned()])?;
    eprintln!("submitted the simulate array as job {array_id}");
    // If a task fails, the merge can never start: let Slurm cancel it rather than keep it
    // pending forever (and a `--wait` with it).
    let mut merge_args = vec![
        format!("--dependency=afterok:{array_id}").into(),
        "--kill-on-invalid-dep=yes".into(),
    ];
    if args.wait {
        merge_args.push("--wait".into());
    }
    merge_args.push(merge.as_os_str().to_owned());
    let merge_id = sbatch(&merge_args)?;
    if args.wait {
        eprintln!("merge job {merge_id} finished");
    } else {
        eprintln!("submitted the merge as job {merge_id} (runs after {array_id} succeeds)");
    }
    Ok(())
}

/// Runs `sbatch --parsable ARGS` and returns the job id it prints.
fn sbatch(args: &[std::ffi::OsString]) -> Result<String, Failure> {
    let output = Command::new("sbatch")
        .arg("--parsable")
        .args(args)
        .output()
        .context("running sbatch (is Slurm installed and on PATH?)")?;
    let stdout = String::from_utf8_lossy(&output.stdout);
    if !output.status.success() {
        return Err(anyhow!(
            "sbatch failed ({}): {}{}",
            output.status,
            stdout.trim(),
            String::from_utf8_lossy(&output.stderr).trim()
        )
        .into());
    }
    // --parsable prints "id" or "id;cluster"; with --wait the id still comes first.
    let id = stdout
        .lines()
        .next()
        .unwrap_or_default()
        .split(';')
        .next()
        .unwrap_or_default()
        .trim();
    if id.is_empty() {
        return Err(anyhow!("sbatch printed no job id").into());
    }
    Ok(id.to_owned())
}

fn submit_kubernetes(args: &KubernetesArgs) -> Result<(), Failure> {
    let common = &args.common;
    let manifest = load(&common.manifest)?;
    let cwd = current_dir()?;
    if common.manifest.is_absolute() {
        return Err(Failure::input(anyhow!(
            "give the manifest relative to the repository ({}), as the pods see the repository \
             at --workdir, not at this machine's path",
            common.manifest.display()
        )));
    }
    let workdir = args
        .workdir
        .clone()
        .unwrap_or_else(|| PathBuf::from(&args.mount));
    let job = job_of(common, &manifest, workdir, PathBuf::from("graspx"))?;
    let options = KubernetesOptions {
        image: args.image.clone(),
        claim: args.claim.clone(),
        mount: args.mount.clone(),
        parallelism: args.parallelism,
    };
    let folder = output_folder(common, &manifest, &cwd, "k8s");
    std::fs::create_dir_all(&folder).with_context(|| format!("creating {}", folder.display()))?;
    let shards = folder.join("simulate-job.yaml");
    let merge = folder.join("merge-job.yaml");
    write_file_atomic(&shards, kubernetes::shards_job(&job, &options).as_bytes())?;
    write_file_atomic(&merge, kubernetes::merge_job(&job, &options).as_bytes())?;
    eprintln!("wrote {} and {}", shards.display(), merge.display());
    eprintln!(
        "run with: kubectl apply -f {} && kubectl wait --for=condition=complete --timeout=24h \
         job/{} && kubectl apply -f {}",
        shards.display(),
        job_name(&manifest.experiment.name, "simulate"),
        merge.display()
    );
    Ok(())
}
