//! The engine's error type: every failure names the file, directory or stage involved and,
//! where there is one, the fix. Messages are self-contained (they include the underlying
//! error's text), so no variant also exposes it as `source()`: printing the chain with
//! anyhow's `{:#}` then shows each cause once.

use std::path::PathBuf;

use super::key::Key;
use super::stage_id::StageId;

/// Everything that can go wrong while keying, running, storing or publishing stages.
#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    #[error("could not {action} {}: {error}", path.display())]
    Io {
        action: &'static str,
        path: PathBuf,
        error: std::io::Error,
    },

    #[error("could not {action} JSON file {}: {error}", path.display())]
    Json {
        action: &'static str,
        path: PathBuf,
        error: serde_json::Error,
    },

    #[error("Parquet error in {}: {error}", path.display())]
    Parquet {
        path: PathBuf,
        error: parquet::errors::ParquetError,
    },

    #[error("Arrow error in {}: {error}", path.display())]
    Arrow {
        path: PathBuf,
        error: arrow::error::ArrowError,
    },

    #[error(
        "schema mismatch writing {}: expected {expected}, found {found}; every batch of a file must share one schema",
        path.display()
    )]
    SchemaMismatch {
        path: PathBuf,
        expected: String,
        found: String,
    },

    #[error(
        "unknown stage '{name}'{}; stages are: {}",
        suggestion_text(suggestion),
        stage_list()
    )]
    UnknownStage {
        name: String,
        suggestion: Option<StageId>,
    },

    #[error("'{text}' is not a content key: expected 64 hexadecimal digits")]
    InvalidKey { text: String },

    #[error(
        "output directory {} is in use by another graspx run{}; wait for it to finish or stop it (lock file {})",
        dir.display(),
        pid.map(|p| format!(" (pid {p})")).unwrap_or_default(),
        dir.join(".lock").display()
    )]
    Locked { dir: PathBuf, pid: Option<u32> },

    #[error(
        "output directory {} is in use by shard runs (`graspx run MANIFEST --shard I/N`); wait \
         for them to finish, then run or merge (lock file {})",
        dir.display(),
        dir.join(".lock").display()
    )]
    LockedByShards { dir: PathBuf },

    #[error(
        "pipeline stages must be in the order {}; '{later}' was listed before '{earlier}'",
        stage_list()
    )]
    StageOrder { earlier: StageId, later: StageId },

    #[error("stage '{stage}' is listed twice in the pipeline")]
    DuplicateStage { stage: StageId },

    #[error("{option} names stage '{stage}', which this pipeline does not contain")]
    StageNotInPipeline {
        option: &'static str,
        stage: StageId,
    },

    #[error(
        "--force {forced} comes after --until {until}, so it would never run; drop one of them"
    )]
    ForceAfterUntil { forced: StageId, until: StageId },

    #[error(
        "stage '{stage}' asked for the artifacts of '{requested}', which is not one of its inputs (inputs are the stages before it)"
    )]
    NotAnInput { stage: StageId, requested: StageId },

    #[error(
        "stage '{stage}' read {file} of '{input}', which it does not declare in `Stage::reads`; \
         add it there, or the stage could be served from a run whose {file} differed"
    )]
    UndeclaredRead {
        stage: StageId,
        input: StageId,
        file: String,
    },

    #[error("stage '{stage}' failed: {error:#}")]
    StageFailed {
        stage: StageId,
        error: anyhow::Error,
    },

    #[error(
        "stage '{stage}' reported rows for '{file}', but it wrote no such file into {}",
        dir.display()
    )]
    MissingOutputFile {
        stage: StageId,
        file: String,
        dir: PathBuf,
    },

    #[error("stage '{stage}' wrote '{file}', a name the engine reserves; rename the output file")]
    ReservedFileName { stage: StageId, file: String },

    #[error(
        "stages '{first}' and '{second}' both publish '{file}'; give one of the files another name"
    )]
    PublishCollision {
        file: String,
        first: StageId,
        second: StageId,
    },

    #[error("chunk size must be at least 1 (chunk directory {})", dir.display())]
    InvalidChunkSize { dir: PathBuf },

    #[error("chunk {index} does not exist: there are {count} chunks in {}", dir.display())]
    ChunkOutOfRange {
        index: u64,
        count: u64,
        dir: PathBuf,
    },

    #[error(
        "shard {index} of {count} is impossible: need 1 <= count <= {} and index < count",
        super::shard::MAX_SHARD_COUNT
    )]
    InvalidShard { index: u64, count: u64 },

    #[error(
        "cannot merge {}: {} of {total} chunks are not done yet (first missing: {first})",
        dir.display(),
        missing,
    )]
    ChunksIncomplete {
        dir: PathBuf,
        missing: u64,
        total: u64,
        first: u64,
    },

    #[error(
        "cannot merge the {stage} stage yet: {} of its {total} chunks are missing (chunks {}); \
         {advice}, then merge again (the finished chunks are kept){}",
        missing.len(),
        super::shard::index_ranges(missing),
        other_manifest
            .as_ref()
            .map(|other| format!(
                "; shard {} was computed from a different manifest (stage key {})",
                other.0, other.1
            ))
            .unwrap_or_default()
    )]
    ChunksMissing {
        stage: StageId,
        total: u64,
        /// Ascending chunk indices.
        missing: Vec<u64>,
        /// What to run, from [`super::shard::missing_chunks_advice`].
        advice: String,
        /// A shard of this split that did run, but with another manifest's key (boxed: rare,
        /// and it would double the size of every error).
        other_manifest: Option<Box<(super::shard::Shard, Key)>>,
    },

    #[error(
        "shard {shard} of the {stage} stage was computed from a different manifest (stage key \
         {found}, this manifest's is {expected}); run the shards with this manifest"
    )]
    ShardFromOtherManifest {
        stage: StageId,
        shard: super::shard::Shard,
        found: Key,
        expected: Key,
    },

    #[error("no stage in this pipeline works in chunks, so it cannot run as shards")]
    NothingToShard,

    #[error(
        "nothing to merge: no finished shard of the {stage} stage in {}; run the shards first \
         (`graspx run MANIFEST --shard I/N` for every I, or `graspx submit`)",
        dir.display()
    )]
    NoShards { stage: StageId, dir: PathBuf },

    #[error(
        "shard runs need the stages before '{stage}' done; run `graspx run MANIFEST --until \
         {missing}` once first"
    )]
    ShardInputsMissing { stage: StageId, missing: StageId },

    #[error("could not build a thread pool with {jobs} threads: {error}")]
    ThreadPool {
        jobs: usize,
        error: rayon::ThreadPoolBuildError,
    },
}

impl EngineError {
    /// Whether the error is the caller's request (a stage name, an option, a shard), not a
    /// failure of the run: the CLI exits with 2 for these, 1 for the others.
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            EngineError::UnknownStage { .. }
                | EngineError::InvalidKey { .. }
                | EngineError::StageNotInPipeline { .. }
                | EngineError::ForceAfterUntil { .. }
                | EngineError::InvalidShard { .. }
                | EngineError::NothingToShard
                | EngineError::ShardInputsMissing { .. }
        )
    }

    /// Wraps an I/O error with the action that failed and the path it failed on.
    pub fn io(action: &'static str, path: impl Into<PathBuf>, error: std::io::Error) -> Self {
        EngineError::Io {
            action,
            path: path.into(),
            error,
        }
    }
}

fn suggestion_text(suggestion: &Option<StageId>) -> String {
    suggestion
        .map(|s| format!(" (did you mean '{s}'?)"))
        .unwrap_or_default()
}

fn stage_list() -> String {
    StageId::ALL.map(StageId::name).join(", ")
}
