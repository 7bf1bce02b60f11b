//! The contract between the engine and a pipeline stage: a stage is a pure function of its
//! parameters, its code version and the artifacts of the stages before it. It writes files
//! into a fresh directory the engine gives it, and the engine keys, stores and publishes them.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use super::chunks::ChunkSet;
use super::error::EngineError;
use super::key::Key;
use super::progress::{ProgressFactory, StageProgress};
use super::record::StageRecord;
use super::stage_id::StageId;

/// One stage of the pipeline. Its inputs are all stages listed before it in the pipeline.
pub trait Stage: Sync {
    fn id(&self) -> StageId;

    /// Bump whenever a code change alters this stage's output, to invalidate cached runs.
    fn code_version(&self) -> u32;

    /// This stage's manifest section; hashed canonically into the stage's key.
    fn parameters(&self) -> serde_json::Value;

    /// The files of earlier stages this stage reads, if it says: then it may read only those
    /// (anything else is an error), and a run whose key is new but whose declared files are
    /// byte-identical to a stored run's, with the same code version and parameters, is served
    /// from that run (early cut-off, [`super::cutoff`]). `None`, the default: it may read every
    /// file and record of every earlier stage, and it runs whenever its key is new.
    fn reads(&self) -> Option<Vec<InputFile>> {
        None
    }

    /// Computes the stage: read `ctx.input_file(..)`, write files into `ctx.output_dir()`.
    /// Runs inside a rayon pool of `ctx.jobs()` threads.
    fn run(&self, ctx: &StageContext) -> anyhow::Result<StageOutput>;

    /// For a stage that works in chunks: how many items in chunks of what size (see
    /// [`ChunkSet`]). Such a stage can also run as shards of a cluster job
    /// ([`Self::run_chunks`]). `None`, the default: the stage only runs whole.
    fn chunking(&self) -> Option<Chunking> {
        None
    }

    /// Computes the chunks `indices` of a chunked stage into `ctx.chunks_dir()`, each written
    /// as it finishes. Only called for a stage whose [`Self::chunk_set`] is `Some`.
    fn run_chunks(&self, _ctx: &StageContext, _indices: &[u64]) -> anyhow::Result<()> {
        anyhow::bail!("stage '{}' does not work in chunks", self.id())
    }
}

/// A file of an earlier stage's artifacts, as a stage declares it reads it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct InputFile {
    pub stage: StageId,
    /// Relative to that stage's artifact directory.
    pub file: &'static str,
}

impl InputFile {
    pub const fn new(stage: StageId, file: &'static str) -> InputFile {
        InputFile { stage, file }
    }
}

/// The chunk layout of a chunked stage: `items` work items in chunks of `chunk_size`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Chunking {
    pub items: u64,
    pub chunk_size: u64,
}

impl Chunking {
    /// The chunks of this layout stored in `dir` (normally `StageContext::chunks_dir()`).
    pub fn chunk_set(self, dir: &Path) -> Result<ChunkSet, EngineError> {
        ChunkSet::new(dir, self.items, self.chunk_size)
    }
}

/// What a stage run sees: where to read, where to write, and how to report progress.
#[derive(Debug)]
pub struct StageContext {
    pub(crate) stage: StageId,
    pub(crate) key: Key,
    pub(crate) inputs: BTreeMap<StageId, PathBuf>,
    pub(crate) output_dir: PathBuf,
    pub(crate) chunks_dir: PathBuf,
    pub(crate) reuse_dir: PathBuf,
    pub(crate) jobs: usize,
    pub(crate) progress: ProgressFactory,
    /// Input stages this run took from the store rather than computed.
    pub(crate) cached_inputs: BTreeSet<StageId>,
    /// What the stage declared it reads ([`Stage::reads`]); `None`: everything.
    pub(crate) reads: Option<Vec<InputFile>>,
}

impl StageContext {
    pub fn stage(&self) -> StageId {
        self.stage
    }

    /// This run's content key.
    pub fn key(&self) -> Key {
        self.key
    }

    /// The artifact directory of input stage `stage` (a stage before this one), for a stage
    /// that declares no reads (one that does reads only its files, see [`Self::input_file`]).
    pub fn input_dir(&self, stage: StageId) -> Result<&Path, EngineError> {
        if self.reads.is_some() {
            return Err(EngineError::UndeclaredRead {
                stage: self.stage,
                input: stage,
                file: "(its whole directory or record)".to_owned(),
            });
        }
        self.input_dir_unchecked(stage)
    }

    fn input_dir_unchecked(&self, stage: StageId) -> Result<&Path, EngineError> {
        self.inputs
            .get(&stage)
            .map(PathBuf::as_path)
            .ok_or(EngineError::NotAnInput {
                stage: self.stage,
                requested: stage,
            })
    }

    /// The engine's record of input stage `stage`'s run (wall time, rows, finish time), or
    /// `None` for an artifact stored without one; stages read it here rather than through the
    /// store's layout.
    pub fn input_record(&self, stage: StageId) -> Result<Option<StageRecord>, EngineError> {
        StageRecord::read_from(self.input_dir(stage)?)
    }

    /// Whether this run took input stage `stage` from the store (its record then describes an
    /// earlier run) rather than computing it just before this stage.
    pub fn input_cached(&self, stage: StageId) -> bool {
        self.cached_inputs.contains(&stage)
    }

    /// `file` of input stage `stage`'s artifacts; for a stage that declares its reads, only a
    /// declared file.
    pub fn input_file(&self, stage: StageId, file: &str) -> Result<PathBuf, EngineError> {
        if let Some(reads) = &self.reads
            && !reads.iter().any(|r| r.stage == stage && r.file == file)
        {
            return Err(EngineError::UndeclaredRead {
                stage: self.stage,
                input: stage,
                file: file.to_owned(),
            });
        }
        Ok(self.input_dir_unchecked(stage)?.join(file))
    }

    /// The fresh, empty directory this run writes its files into; published on success.
    pub fn output_dir(&self) -> &Path {
        &self.output_dir
    }

    /// `output_dir()/file`.
    pub fn output_file(&self, file: &str) -> PathBuf {
        self.output_dir.join(file)
    }

    /// A directory for this key that survives an interrupted run; see `ChunkSet`, which
    /// creates it on first use. Removed once the run succeeds.
    pub fn chunks_dir(&self) -> &Path {
        &self.chunks_dir
    }

    /// A directory of this stage shared by all its keys, kept across runs: for work that
    /// depends on less than the whole key (one configuration's attempts, say), stored under a
    /// content key of exactly what it depends on, so a changed manifest reuses what still holds.
    pub fn reuse_dir(&self) -> &Path {
        &self.reuse_dir
    }

    /// Threads in the pool this stage runs in.
    pub fn jobs(&self) -> usize {
        self.jobs
    }

    /// A line for the user (above any progress bar; a log line when not on a terminal).
    pub fn note(&self, text: &str) {
        self.progress.note(text);
    }

    /// A progress bar labelled with this stage's name.
    pub fn progress(&self, unit: &str, total: u64) -> StageProgress {
        self.progress.bar(self.stage.name(), unit, total)
    }
}

/// What a finished stage reports: rows per output file (relative to its output directory),
/// an optional summary stored in the record, and what reused earlier work cost.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StageOutput {
    pub rows: BTreeMap<String, u64>,
    pub extra: Option<serde_json::Value>,
    /// Wall time (s) that the earlier work this run reused instead of computing (from
    /// [`StageContext::reuse_dir`] or chunks of an earlier run) cost when it was computed; the
    /// record's from-scratch time is this run's wall time plus this.
    pub reused_s: f64,
}

impl StageOutput {
    pub fn new() -> StageOutput {
        StageOutput::default()
    }

    pub fn with_file(mut self, file: &str, rows: u64) -> StageOutput {
        self.rows.insert(file.to_owned(), rows);
        self
    }

    pub fn with_extra(mut self, extra: serde_json::Value) -> StageOutput {
        self.extra = Some(extra);
        self
    }

    /// See [`Self::reused_s`].
    pub fn with_reused_s(mut self, seconds: f64) -> StageOutput {
        self.reused_s = seconds;
        self
    }
}
