//! Scale-out on the schedulers labs already run: job scripts for a Slurm job array and a
//! Kubernetes Indexed Job, each task running one shard of the simulate stage
//! (`graspx run M --shard auto`), and a merge job that assembles the shards and carries on
//! through the later stages (`graspx merge M`). This module only writes text; submitting is
//! `sbatch` / `kubectl`'s job.

pub mod kubernetes;
pub mod slurm;

use std::path::{Path, PathBuf};

/// What every generated job needs to know, whatever the scheduler.
#[derive(Debug, Clone, PartialEq)]
pub struct ClusterJob {
    /// Experiment name (from the manifest), used in job names.
    pub experiment: String,
    /// The manifest as the tasks see it.
    pub manifest: PathBuf,
    /// Directory the tasks run in (relative output paths resolve against it).
    pub workdir: PathBuf,
    /// The graspx program the tasks run.
    pub program: PathBuf,
    /// Number of shards (array tasks / completions).
    pub shards: u64,
    /// CPUs per task; also the task's `--jobs`.
    pub cpus_per_task: u32,
    /// `--until STAGE` for the merge job, if any.
    pub merge_until: Option<String>,
}

impl ClusterJob {
    /// The merge job's command line.
    fn merge_command(&self) -> Vec<String> {
        let mut command = vec![
            self.program.display().to_string(),
            "merge".to_owned(),
            self.manifest.display().to_string(),
            "--jobs".to_owned(),
            self.cpus_per_task.to_string(),
        ];
        if let Some(until) = &self.merge_until {
            command.extend(["--until".to_owned(), until.clone()]);
        }
        command
    }

    /// One shard task's command line (its shard comes from the scheduler's environment).
    fn shard_command(&self) -> Vec<String> {
        vec![
            self.program.display().to_string(),
            "run".to_owned(),
            self.manifest.display().to_string(),
            "--shard".to_owned(),
            "auto".to_owned(),
            "--jobs".to_owned(),
            self.cpus_per_task.to_string(),
        ]
    }
}

/// A name a scheduler accepts: lowercase letters, digits and `-`.
pub fn job_name(experiment: &str, part: &str) -> String {
    let clean: String = experiment
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect();
    format!("graspx-{}-{part}", clean.trim_matches('-'))
}

/// Quotes `word` for a POSIX shell when it needs it.
fn shell_word(word: &str) -> String {
    let plain = !word.is_empty()
        && word
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c));
    if plain {
        word.to_owned()
    } else {
        format!("'{}'", word.replace('\'', r"'\''"))
    }
}

fn shell_line(words: &[String]) -> String {
    words
        .iter()
        .map(|w| shell_word(w))
        .collect::<Vec<_>>()
        .join(" ")
}

/// `path` made absolute against `base` (scripts run elsewhere than the command that wrote them).
pub fn absolute(base: &Path, path: &Path) -> PathBuf {
    if path.is_absolute() {
        path.to_path_buf()
    } else {
        base.join(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shell_words_are_quoted_only_when_needed() {
        assert_eq!(shell_word("results/paper.toml"), "results/paper.toml");
        assert_eq!(shell_word("my exp.toml"), "'my exp.toml'");
        assert_eq!(shell_word("it's"), r"'it'\''s'");
    }

    #[test]
    fn job_names_are_scheduler_safe() {
        assert_eq!(
            job_name("Paper_Run 2", "simulate"),
            "graspx-paper-run-2-simulate"
        );
    }
}
