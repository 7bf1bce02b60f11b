//! Slurm: a job-array script (one array task per shard of the simulate stage) and a merge
//! script that `sbatch --dependency=afterok:<array>` starts once every task has succeeded.
//! Array task `i` runs `--shard "${SLURM_ARRAY_TASK_ID}/n"`, so `sbatch --array=7
//! simulate.sbatch` re-runs shard 7 of `n` alone.

use std::fmt::Write as _;

use super::{ClusterJob, Word, job_name, shell_line, shell_word};
use crate::engine::shard::SLURM_TASK_ID;

/// Scheduler settings of the generated scripts.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SlurmOptions {
    pub partition: Option<String>,
    /// Wall-time limit per task, in Slurm's syntax (e.g. `02:00:00`).
    pub time: Option<String>,
    /// Where task logs go (`%a` is the array index).
    pub log_dir: std::path::PathBuf,
}

/// The array script: task `i` of `--array=0-(n-1)` runs shard `i/n`.
pub fn array_script(job: &ClusterJob, options: &SlurmOptions) -> String {
    let mut script = header(job, options, "simulate");
    let _ = writeln!(script, "#SBATCH --array=0-{}", job.shards.saturating_sub(1));
    let _ = writeln!(
        script,
        "#SBATCH --output={}",
        shell_word(
            &options
                .log_dir
                .join("simulate-%a.out")
                .display()
                .to_string()
        )
    );
    body(&mut script, job, &job.shard_command(SLURM_TASK_ID));
    script
}

/// The merge script: assembles the shards and runs the remaining stages.
pub fn merge_script(job: &ClusterJob, options: &SlurmOptions) -> String {
    let mut script = header(job, options, "merge");
    let _ = writeln!(
        script,
        "#SBATCH --output={}",
        shell_word(&options.log_dir.join("merge.out").display().to_string())
    );
    body(&mut script, job, &job.merge_command());
    script
}

fn header(job: &ClusterJob, options: &SlurmOptions, part: &str) -> String {
    let mut script = String::from("#!/bin/bash\n");
    let _ = writeln!(
        script,
        "# Written by `graspx submit slurm` for experiment '{}' ({} shards).",
        job.experiment, job.shards
    );
    let _ = writeln!(
        script,
        "#SBATCH --job-name={}",
        job_name(&job.experiment, part)
    );
    let _ = writeln!(script, "#SBATCH --cpus-per-task={}", job.cpus_per_task);
    let _ = writeln!(script, "#SBATCH --ntasks=1");
    if let Some(partition) = &options.partition {
        let _ = writeln!(script, "#SBATCH --partition={partition}");
    }
    if let Some(time) = &options.time {
        let _ = writeln!(script, "#SBATCH --time={time}");
    }
    script
}

fn body(script: &mut String, job: &ClusterJob, command: &[Word]) {
    script.push_str("set -euo pipefail\n");
    let _ = writeln!(
        script,
        "cd {}",
        shell_word(&job.workdir.display().to_string())
    );
    let _ = writeln!(script, "exec {}", shell_line(command));
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn job() -> ClusterJob {
        ClusterJob {
            experiment: "smoke".into(),
            manifest: PathBuf::from("/lab/graspx/experiments/smoke.toml"),
            workdir: PathBuf::from("/lab/graspx"),
            program: PathBuf::from("/opt/graspx/bin/graspx"),
            shards: 4,
            cpus_per_task: 2,
            merge_until: None,
        }
    }

    #[test]
    fn array_script_runs_one_shard_per_task() {
        let options = SlurmOptions {
            partition: Some("short".into()),
            time: Some("01:00:00".into()),
            log_dir: PathBuf::from("/lab/logs"),
        };
        let script = array_script(&job(), &options);
        assert!(script.starts_with("#!/bin/bash\n"));
        for line in [
            "#SBATCH --array=0-3",
            "#SBATCH --cpus-per-task=2",
            "#SBATCH --partition=short",
            "#SBATCH --time=01:00:00",
            "#SBATCH --output=/lab/logs/simulate-%a.out",
            "cd /lab/graspx",
            "exec /opt/graspx/bin/graspx run /lab/graspx/experiments/smoke.toml --shard \"${SLURM_ARRAY_TASK_ID}/4\" --jobs 2",
        ] {
            assert!(
                script.lines().any(|l| l == line),
                "missing {line:?} in\n{script}"
            );
        }
    }

    #[test]
    fn merge_script_merges_and_carries_on() {
        let mut job = job();
        job.merge_until = Some("extract".into());
        let script = merge_script(&job, &SlurmOptions::default());
        assert!(!script.contains("--array"));
        assert!(script.lines().any(|l| l
            == "exec /opt/graspx/bin/graspx merge /lab/graspx/experiments/smoke.toml --jobs 2 --until extract"));
    }
}
