//! Scale-out on the schedulers labs already run: job scripts for a Slurm job array and a
//! Kubernetes Indexed Job, each task running one shard of the simulate stage, and a merge job
//! that assembles the shards and carries on through the later stages (`graspx merge M`). This
//! module only writes text; submitting is `sbatch` / `kubectl`'s job.
//!
//! A task's command line is `graspx run M --shard <index>/<count>`: the index comes from the
//! scheduler's variable when the task starts, the count is written into the script, so a task
//! re-submitted on its own is still the same shard of the same split.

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

/// A word of a generated command line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Word {
    /// Literal text.
    Text(String),
    /// `<index>/<count>`: the index is the task's environment variable `index_variable`,
    /// expanded when the task starts; the count is fixed when the job is written.
    Shard {
        index_variable: &'static str,
        count: u64,
    },
}

impl Word {
    fn text(text: impl Into<String>) -> Word {
        Word::Text(text.into())
    }
}

impl ClusterJob {
    /// The merge job's command line.
    fn merge_command(&self) -> Vec<Word> {
        let mut command = vec![
            Word::text(self.program.display().to_string()),
            Word::text("merge"),
            Word::text(self.manifest.display().to_string()),
            Word::text("--jobs"),
            Word::text(self.cpus_per_task.to_string()),
        ];
        if let Some(until) = &self.merge_until {
            command.extend([Word::text("--until"), Word::text(until.clone())]);
        }
        command
    }

    /// One shard task's command line: shard `$index_variable` of this job's shard count.
    fn shard_command(&self, index_variable: &'static str) -> Vec<Word> {
        vec![
            Word::text(self.program.display().to_string()),
            Word::text("run"),
            Word::text(self.manifest.display().to_string()),
            Word::text("--shard"),
            Word::Shard {
                index_variable,
                count: self.shards,
            },
            Word::text("--jobs"),
            Word::text(self.cpus_per_task.to_string()),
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

/// A POSIX shell command line; a shard word expands its variable: `"${VAR}/N"`.
fn shell_line(words: &[Word]) -> String {
    words
        .iter()
        .map(|word| match word {
            Word::Text(text) => shell_word(text),
            Word::Shard {
                index_variable,
                count,
            } => format!("\"${{{index_variable}}}/{count}\""),
        })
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
