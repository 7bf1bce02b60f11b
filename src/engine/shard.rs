//! Shards: one chunked stage (simulate) split across the tasks of a cluster job.
//!
//! Shard `i` of `n` owns the chunks whose index is `i (mod n)`, so which attempts a task
//! simulates depends on the indices alone and the merged table is byte-identical to a
//! single-machine run. Each finished shard leaves a marker
//! `<output>/.cache/<stage>/<key>.chunks/shard-0003-of-0004.json` naming the stage key it was
//! computed for; the merge checks that every shard of `n` is there and made from this
//! manifest's key, and names any shard that is missing or was made from another manifest.

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::atomic::write_json_atomic;
use super::error::EngineError;
use super::key::Key;
use super::stage_id::StageId;
use super::timestamp::now_rfc3339;

/// Slurm's job-array task variables, set in every array task.
pub const SLURM_TASK_ID: &str = "SLURM_ARRAY_TASK_ID";
pub const SLURM_TASK_COUNT: &str = "SLURM_ARRAY_TASK_COUNT";
pub const SLURM_TASK_MIN: &str = "SLURM_ARRAY_TASK_MIN";
/// Kubernetes sets this in every pod of an Indexed Job.
pub const K8S_COMPLETION_INDEX: &str = "JOB_COMPLETION_INDEX";
/// Kubernetes does not tell a pod the job's completion count, so the Job manifest declares it.
pub const SHARD_COUNT_VAR: &str = "GRASPX_SHARD_COUNT";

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
        "--shard auto: no shard in the environment; expected {SLURM_TASK_ID} and \
         {SLURM_TASK_COUNT} (a Slurm job array) or {K8S_COMPLETION_INDEX} and {SHARD_COUNT_VAR} \
         (a Kubernetes Indexed Job); pass --shard I/N outside a cluster job"
    )]
    NoEnvironment,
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
        if count == 0 || index >= count {
            return Err(EngineError::InvalidShard { index, count });
        }
        Ok(Shard { index, count })
    }

    /// The shard a cluster task runs, from Slurm's or Kubernetes' variables in `lookup`.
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
        let (index, count) = match (number(SLURM_TASK_ID)?, number(SLURM_TASK_COUNT)?) {
            (Some(id), Some(count)) => {
                // An array declared as --array=1-4 numbers its tasks from 1.
                let min = number(SLURM_TASK_MIN)?.unwrap_or(0);
                (id.saturating_sub(min), count)
            }
            _ => match (number(K8S_COMPLETION_INDEX)?, number(SHARD_COUNT_VAR)?) {
                (Some(index), Some(count)) => (index, count),
                _ => return Err(ShardSpecError::NoEnvironment),
            },
        };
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

/// Checks that the shards in `markers` (this key's) form one complete set `0..n`; for a missing
/// shard, `elsewhere` lists markers of the same stage made from other keys (other manifests).
pub fn check_complete(
    stage: StageId,
    key: Key,
    markers: &[ShardMarker],
    elsewhere: &[ShardMarker],
) -> Result<Option<u64>, EngineError> {
    let Some(count) = markers.first().map(|m| m.shard.count) else {
        return Ok(None);
    };
    if let Some(other) = markers.iter().find(|m| m.shard.count != count) {
        return Err(EngineError::ShardCountsDiffer {
            stage,
            first: count,
            second: other.shard.count,
        });
    }
    if let Some(bad) = markers.iter().find(|m| m.key != key || m.stage != stage) {
        return Err(EngineError::ShardFromOtherManifest {
            stage,
            shard: bad.shard,
            found: bad.key,
            expected: key,
        });
    }
    let missing: Vec<u64> = (0..count)
        .filter(|index| !markers.iter().any(|m| m.shard.index == *index))
        .collect();
    if let Some(&first) = missing.first() {
        let shard = Shard {
            index: first,
            count,
        };
        if let Some(other) = elsewhere.iter().find(|m| m.shard == shard) {
            return Err(EngineError::ShardFromOtherManifest {
                stage,
                shard,
                found: other.key,
                expected: key,
            });
        }
        return Err(EngineError::ShardsMissing {
            stage,
            count,
            missing: missing
                .iter()
                .map(|i| i.to_string())
                .collect::<Vec<_>>()
                .join(", "),
            first: shard,
        });
    }
    Ok(Some(count))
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
    fn reads_slurm_then_kubernetes_variables() {
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |name: &str| {
                pairs
                    .iter()
                    .find(|(k, _)| *k == name)
                    .map(|(_, v)| v.to_string())
            }
        };
        let slurm = env(&[
            (SLURM_TASK_ID, "3"),
            (SLURM_TASK_COUNT, "4"),
            (SLURM_TASK_MIN, "1"),
        ]);
        assert_eq!(
            Shard::from_environment(slurm),
            Ok(Shard { index: 2, count: 4 })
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
    fn marker_names_round_trip() {
        let shard = Shard {
            index: 7,
            count: 12,
        };
        assert_eq!(Shard::from_marker_name(&shard.marker_name()), Some(shard));
        assert_eq!(Shard::from_marker_name("chunk-000001.parquet"), None);
    }
}
