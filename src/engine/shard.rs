//! Shards: one chunked stage (simulate) split across the tasks of a cluster job.
//!
//! Shard `i` of `n` owns the chunks whose index is `i (mod n)`, so which attempts a task
//! simulates depends on the indices alone and the merged table is byte-identical to a
//! single-machine run. Each finished shard leaves a marker
//! `<output>/.cache/<stage>/<key>.chunks/shard-0003-of-0004.json` naming the stage key it was
//! computed for and the chunks it owns. The merge counts chunks, not shards: it goes ahead
//! when every chunk of this manifest's key is there, however the work was split (shards of
//! two splits, a resumed local run), and otherwise names the missing chunks and the shard
//! commands that compute them ([`missing_chunks_advice`]). Nothing it says deletes finished
//! work.
//!
//! A task's shard count comes from the job it belongs to (the generated scripts write
//! `--shard <index>/<count>`), never from the size of the array it was submitted in: a task
//! re-submitted alone (`sbatch --array=7 simulate.sbatch`) is still shard 7 of the original
//! count, and computes only its own chunks.

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::atomic::write_json_atomic;
use super::error::EngineError;
use super::key::Key;
use super::stage_id::StageId;
use super::timestamp::now_rfc3339;

/// Slurm's job-array task index, set in every array task.
pub const SLURM_TASK_ID: &str = "SLURM_ARRAY_TASK_ID";
/// Kubernetes sets this in every pod of an Indexed Job.
pub const K8S_COMPLETION_INDEX: &str = "JOB_COMPLETION_INDEX";
/// The shard count for `--shard auto`, declared by the job. Slurm's own
/// `SLURM_ARRAY_TASK_COUNT` is deliberately not used: it is the size of the array a task was
/// submitted in, 1 for a task re-submitted alone.
pub const SHARD_COUNT_VAR: &str = "GRASPX_SHARD_COUNT";

/// The most shards a stage is split into: far more than any array a cluster runs at once, and
/// few enough that every marker name keeps its four-digit width.
pub const MAX_SHARD_COUNT: u64 = 9_999;

/// Shard `index` of `count` (0-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

/// Why a `--shard` value could not be understood.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ShardSpecError {
    #[error("--shard {0:?}: expected I/N with 0 <= I < N (e.g. 0/4), or \"auto\"")]
    Syntax(String),
    #[error(
        "--shard {text:?}: {count} shards is more than the {MAX_SHARD_COUNT} a stage is split \
         into; give N of at most {MAX_SHARD_COUNT}"
    )]
    TooMany { text: String, count: u64 },
    #[error(
        "--shard auto: no shard in the environment; expected {SLURM_TASK_ID} (a Slurm job \
         array) or {K8S_COMPLETION_INDEX} (a Kubernetes Indexed Job) for the index, and \
         {SHARD_COUNT_VAR} for the count, declared by the job; or pass --shard I/N (the scripts \
         of `graspx submit` write --shard \"${SLURM_TASK_ID}/N\")"
    )]
    NoEnvironment,
    #[error(
        "--shard auto: {variable} gives the shard index, but {SHARD_COUNT_VAR} (the shard count) \
         is not set; declare it in the job (`export {SHARD_COUNT_VAR}=N`), or pass \
         --shard \"${variable}/N\""
    )]
    NoCount { variable: &'static str },
    #[error("--shard auto: {variable}={value:?} is not a non-negative integer")]
    BadVariable {
        variable: &'static str,
        value: String,
    },
    #[error("--shard auto: index {index} from the environment is outside 0..{count}")]
    OutOfRange { index: u64, count: u64 },
}

impl Shard {
    pub fn new(index: u64, count: u64) -> Result<Shard, EngineError> {
        if count == 0 || index >= count || count > MAX_SHARD_COUNT {
            return Err(EngineError::InvalidShard { index, count });
        }
        Ok(Shard { index, count })
    }

    /// The shard a cluster task runs: the index from Slurm's or Kubernetes' variable in
    /// `lookup`, the count from [`SHARD_COUNT_VAR`].
    pub fn from_environment(
        lookup: impl Fn(&str) -> Option<String>,
    ) -> Result<Shard, ShardSpecError> {
        let number = |variable: &'static str| -> Result<Option<u64>, ShardSpecError> {
            lookup(variable)
                .map(|value| {
                    value
                        .trim()
                        .parse::<u64>()
                        .map_err(|_| ShardSpecError::BadVariable {
                            variable,
                            value: value.clone(),
                        })
                })
                .transpose()
        };
        // The array index is the shard index as it is: an offset such as SLURM_ARRAY_TASK_MIN
        // would change with the array a task is re-submitted in.
        let (variable, index) = match number(SLURM_TASK_ID)? {
            Some(index) => (SLURM_TASK_ID, index),
            None => match number(K8S_COMPLETION_INDEX)? {
                Some(index) => (K8S_COMPLETION_INDEX, index),
                None => return Err(ShardSpecError::NoEnvironment),
            },
        };
        let count = number(SHARD_COUNT_VAR)?.ok_or(ShardSpecError::NoCount { variable })?;
        if count > MAX_SHARD_COUNT {
            return Err(ShardSpecError::TooMany {
                text: format!("auto ({SHARD_COUNT_VAR}={count})"),
                count,
            });
        }
        Shard::new(index, count).map_err(|_| ShardSpecError::OutOfRange { index, count })
    }

    /// The marker file name of this shard.
    pub fn marker_name(self) -> String {
        format!("shard-{:04}-of-{:04}.json", self.index, self.count)
    }

    fn from_marker_name(name: &str) -> Option<Shard> {
        let rest = name.strip_prefix("shard-")?.strip_suffix(".json")?;
        let (index, count) = rest.split_once("-of-")?;
        Shard::new(index.parse().ok()?, count.parse().ok()?).ok()
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = ShardSpecError;

    fn from_str(text: &str) -> Result<Shard, ShardSpecError> {
        let syntax = || ShardSpecError::Syntax(text.to_owned());
        let (index, count) = text.split_once('/').ok_or_else(syntax)?;
        let index: u64 = index.trim().parse().map_err(|_| syntax())?;
        let count: u64 = count.trim().parse().map_err(|_| syntax())?;
        if count > MAX_SHARD_COUNT {
            return Err(ShardSpecError::TooMany {
                text: text.to_owned(),
                count,
            });
        }
        Shard::new(index, count).map_err(|_| syntax())
    }
}

/// What a finished shard leaves behind.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardMarker {
    pub stage: StageId,
    /// The stage key (from the manifest) the shard was computed for.
    pub key: Key,
    pub shard: Shard,
    /// Chunks this shard owns.
    pub chunks: Vec<u64>,
    /// Chunks it computed in this run (the others were already done).
    pub computed: u64,
    pub wall_time_s: f64,
    pub host: String,
    /// RFC 3339 UTC.
    pub finished_at: String,
}

impl ShardMarker {
    pub fn new(
        stage: StageId,
        key: Key,
        shard: Shard,
        chunks: Vec<u64>,
        computed: u64,
        wall_time_s: f64,
    ) -> Self {
        ShardMarker {
            stage,
            key,
            shard,
            chunks,
            computed,
            wall_time_s,
            host: hostname(),
            finished_at: now_rfc3339(),
        }
    }

    /// Writes the marker into the chunks directory, atomically.
    pub fn write_into(&self, chunks_dir: &Path) -> Result<PathBuf, EngineError> {
        let path = chunks_dir.join(self.shard.marker_name());
        write_json_atomic(&path, self)?;
        Ok(path)
    }

    fn read(path: &Path) -> Result<ShardMarker, EngineError> {
        let text = std::fs::read_to_string(path).map_err(|e| EngineError::io("read", path, e))?;
        serde_json::from_str(&text).map_err(|error| EngineError::Json {
            action: "parse",
            path: path.to_path_buf(),
            error,
        })
    }
}

/// The shard markers found in one chunks directory, by shard.
pub fn markers_in(chunks_dir: &Path) -> Result<Vec<ShardMarker>, EngineError> {
    let entries = match std::fs::read_dir(chunks_dir) {
        Ok(entries) => entries,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(EngineError::io("list", chunks_dir, e)),
    };
    let mut markers = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| EngineError::io("list", chunks_dir, e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if Shard::from_marker_name(&name).is_some() {
            markers.push(ShardMarker::read(&entry.path())?);
        }
    }
    markers.sort_by_key(|m| (m.shard.count, m.shard.index));
    Ok(markers)
}

/// What to run to compute the `missing` chunks (ascending) of a stage, given the markers of
/// the shards that already ran with this key (whose split is reused, so the commands name the
/// same shards as the job's scripts).
pub fn missing_chunks_advice(missing: &[u64], markers: &[ShardMarker]) -> String {
    let mut counts: Vec<u64> = markers.iter().map(|m| m.shard.count).collect();
    counts.sort_unstable();
    counts.dedup();
    let Some(&count) = counts.last() else {
        return "run `graspx run MANIFEST` (it computes only the missing chunks), or \
                `graspx run MANIFEST --shard I/N` for every I"
            .to_owned();
    };
    let mut shards: Vec<u64> = missing.iter().map(|chunk| chunk % count).collect();
    shards.dedup();
    shards.sort_unstable();
    shards.dedup();
    let commands: Vec<String> = shards
        .iter()
        .take(4)
        .map(|index| format!("`graspx run MANIFEST --shard {index}/{count}`"))
        .collect();
    let more = shards.len().saturating_sub(commands.len());
    let more = if more > 0 {
        format!(" and {more} more")
    } else {
        String::new()
    };
    let indices: Vec<String> = shards.iter().map(u64::to_string).collect();
    format!(
        "run {}{more} (or re-submit those tasks of the job array: `sbatch --array={} \
         simulate.sbatch`)",
        commands.join(", "),
        indices.join(",")
    )
}

/// `0-3, 7, 9-10`: ascending indices as ranges (the first dozen, then how many more).
pub fn index_ranges(indices: &[u64]) -> String {
    const SHOWN: usize = 12;
    let mut parts: Vec<String> = Vec::new();
    let mut iter = indices.iter().copied().peekable();
    while let Some(start) = iter.next() {
        let mut end = start;
        while iter.peek() == Some(&(end + 1)) {
            end += 1;
            iter.next();
        }
        parts.push(if end == start {
            start.to_string()
        } else {
            format!("{start}-{end}")
        });
    }
    let more = parts.len().saturating_sub(SHOWN);
    parts.truncate(SHOWN);
    if more > 0 {
        parts.push(format!("… and {more} more ranges"));
    }
    parts.join(", ")
}

fn hostname() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|h| h.trim().to_owned())
        .or_else(|_| std::env::var("HOSTNAME"))
        .unwrap_or_else(|_| "unknown".to_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_index_over_count() {
        assert_eq!("2/4".parse::<Shard>(), Ok(Shard { index: 2, count: 4 }));
        for bad in ["4/4", "1/0", "a/2", "3", "-1/2"] {
            assert!(
                matches!(bad.parse::<Shard>(), Err(ShardSpecError::Syntax(_))),
                "{bad}"
            );
        }
    }

    #[test]
    fn reads_the_index_from_slurm_or_kubernetes_and_the_count_from_the_job() {
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |name: &str| {
                pairs
                    .iter()
                    .find(|(k, _)| *k == name)
                    .map(|(_, v)| v.to_string())
            }
        };
        // A task re-submitted alone: Slurm says the array has one task starting at 7.
        let resubmitted = env(&[
            (SLURM_TASK_ID, "7"),
            ("SLURM_ARRAY_TASK_COUNT", "1"),
            ("SLURM_ARRAY_TASK_MIN", "7"),
            (SHARD_COUNT_VAR, "32"),
        ]);
        assert_eq!(
            Shard::from_environment(resubmitted),
            Ok(Shard {
                index: 7,
                count: 32
            })
        );
        let without_count = env(&[(SLURM_TASK_ID, "3"), ("SLURM_ARRAY_TASK_COUNT", "4")]);
        assert_eq!(
            Shard::from_environment(without_count),
            Err(ShardSpecError::NoCount {
                variable: SLURM_TASK_ID
            })
        );
        let k8s = env(&[(K8S_COMPLETION_INDEX, "1"), (SHARD_COUNT_VAR, "3")]);
        assert_eq!(
            Shard::from_environment(k8s),
            Ok(Shard { index: 1, count: 3 })
        );
        assert_eq!(
            Shard::from_environment(env(&[])),
            Err(ShardSpecError::NoEnvironment)
        );
        let beyond = env(&[(K8S_COMPLETION_INDEX, "3"), (SHARD_COUNT_VAR, "3")]);
        assert_eq!(
            Shard::from_environment(beyond),
            Err(ShardSpecError::OutOfRange { index: 3, count: 3 })
        );
    }

    #[test]
    fn advice_names_the_shards_of_the_missing_chunks() {
        let marker = |index, count| {
            ShardMarker::new(
                StageId::Simulate,
                Key::from_bytes([0; 32]),
                Shard { index, count },
                vec![],
                0,
                0.0,
            )
        };
        let advice = missing_chunks_advice(&[2, 6, 7], &[marker(0, 4), marker(1, 4)]);
        assert_eq!(
            advice,
            "run `graspx run MANIFEST --shard 2/4`, `graspx run MANIFEST --shard 3/4` (or \
             re-submit those tasks of the job array: `sbatch --array=2,3 simulate.sbatch`)"
        );
        assert!(missing_chunks_advice(&[0], &[]).starts_with("run `graspx run MANIFEST`"));
        assert_eq!(index_ranges(&[0, 1, 2, 3, 7, 9, 10]), "0-3, 7, 9-10");
    }

    #[test]
    fn marker_names_round_trip() {
        let shard = Shard {
            index: 7,
            count: 12,
        };
        assert_eq!(Shard::from_marker_name(&shard.marker_name()), Some(shard));
        assert_eq!(Shard::from_marker_name("chunk-000001.parquet"), None);
    }
}
