//! The pipeline runner: keys every stage, reuses fresh stages from the store, runs the rest
//! in order (a changed stage and everything after it, never anything before, but for a later
//! stage whose declared inputs came out byte-identical: see [`super::cutoff`]), stores each
//! result as soon as it is done and publishes them all once every stage has succeeded, all
//! under the output-directory lock. A run that fails publishes nothing: the output folder keeps
//! the previous run's files, consistent with each other, and `state.json` notes the failure
//! (see [`super::publish`]).
//!
//! A stored stage is only reused once its files match the digests in its record; a damaged
//! one is reported (naming the file) and recomputed, never used or published. The pipeline's
//! [`Verifier`] remembers every hash, so one command hashes each artifact at most once.
//!
//! `force` re-runs the earliest forced stage and every stage after it (their keys do not
//! change, so the new runs replace the stored ones). `until` stops after that stage; later
//! stages are neither run nor touched, and `status` reports them stale if they no longer fit.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::atomic::is_temp_name;
use super::clean::{CleanOptions, CleanReport, clean_output};
use super::cutoff::serve_unchanged;
use super::error::EngineError;
use super::key::Key;
use super::lock::{LOCK_FILE, OutputLock};
use super::plan::{PlannedStage, plan_keys};
use super::progress::ProgressFactory;
use super::publication::publication_note;
use super::publish::{
    FailedRun, PublishedState, STATE_FILE, artifact_files, is_published, publish_stage,
    sweep_output_temporaries,
};
use super::record::{RECORD_FILE, StageRecord};
use super::shard::{Shard, ShardMarker, markers_in, missing_chunks_advice};
use super::stage::{Chunking, Stage, StageContext, StageOutput};
use super::stage_id::StageId;
use super::status::{StatusLine, stage_statuses};
use super::store::{ArtifactStore, CACHE_DIR, Lookup, remove_dir_if_present};
use super::timestamp::now_rfc3339;
use super::verify::{Corruption, Verifier};

/// File names a stage may not write at the top of its output directory.
const RESERVED_NAMES: [&str; 4] = [RECORD_FILE, STATE_FILE, LOCK_FILE, CACHE_DIR];

/// How to run.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RunOptions {
    /// Stop after this stage.
    pub until: Option<StageId>,
    /// Re-run these stages (and everything after the earliest) even if fresh.
    pub force: Vec<StageId>,
    /// Worker threads for stages; 0 means one per core.
    pub jobs: usize,
}

impl RunOptions {
    /// Every stage on `jobs` threads (0: one per core), nothing forced.
    pub fn with_jobs(jobs: usize) -> Self {
        Self {
            jobs,
            ..Self::default()
        }
    }

    /// The same, stopping after `stage`.
    pub fn until(self, stage: StageId) -> Self {
        Self {
            until: Some(stage),
            ..self
        }
    }
}

/// Whether a stage was computed or taken from the store.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    Ran,
    Cached,
}

/// One stage of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct StageReport {
    pub stage: StageId,
    pub key: Key,
    pub outcome: Outcome,
    /// Time spent on the stage in this run (0 when cached).
    pub wall_time_s: f64,
    /// What the stored result cost computed from nothing (see
    /// [`StageRecord::from_scratch_s`]), whether it ran now or was cached.
    pub from_scratch_s: f64,
    pub rows: BTreeMap<String, u64>,
    /// The stored run was damaged (this file), so the stage ran again.
    pub repaired: Option<Corruption>,
}

/// What a run did, stage by stage, in pipeline order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunReport {
    pub stages: Vec<StageReport>,
}

impl RunReport {
    /// Stages computed in this run.
    pub fn ran(&self) -> Vec<StageId> {
        self.with_outcome(Outcome::Ran)
    }

    /// Stages reused from the store.
    pub fn cached(&self) -> Vec<StageId> {
        self.with_outcome(Outcome::Cached)
    }

    fn with_outcome(&self, outcome: Outcome) -> Vec<StageId> {
        self.stages
            .iter()
            .filter(|s| s.outcome == outcome)
            .map(|s| s.stage)
            .collect()
    }
}

/// What `run_shard` did.
#[derive(Debug, Clone, PartialEq)]
pub enum ShardOutcome {
    /// The shard's chunks are written; the marker says which and how long it took.
    Computed(ShardMarker),
    /// The stage is already complete in the store (a merge ran); nothing to do.
    AlreadyMerged { stage: StageId },
}

/// A chunked stage whose every chunk is computed, ready to merge.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChunksReady {
    pub chunks: u64,
    /// The shards that left a marker (none if the chunks came from a resumed local run).
    pub shards: Vec<Shard>,
}

/// An ordered list of stages bound to an output directory.
pub struct Pipeline {
    stages: Vec<Box<dyn Stage>>,
    output_dir: PathBuf,
    progress: ProgressFactory,
    verifier: Verifier,
}

impl Pipeline {
    /// `stages` must be in pipeline order without repeats (a prefix or subset is fine).
    /// Progress defaults to [`ProgressFactory::from_env`].
    pub fn new(
        stages: Vec<Box<dyn Stage>>,
        output_dir: impl Into<PathBuf>,
    ) -> Result<Pipeline, EngineError> {
        for pair in stages.windows(2) {
            let (earlier, later) = (pair[0].id(), pair[1].id());
            if earlier == later {
                return Err(EngineError::DuplicateStage { stage: earlier });
            }
            if earlier > later {
                return Err(EngineError::StageOrder {
                    earlier: later,
                    later: earlier,
                });
            }
        }
        Ok(Pipeline {
            stages,
            output_dir: output_dir.into(),
            progress: ProgressFactory::from_env(),
            verifier: Verifier::new(),
        })
    }

    pub fn with_progress(mut self, progress: ProgressFactory) -> Pipeline {
        self.progress = progress;
        self
    }

    pub fn output_dir(&self) -> &Path {
        &self.output_dir
    }

    /// Files this pipeline has read and hashed so far (each stored file once at most).
    pub fn files_hashed(&self) -> u64 {
        self.verifier.files_hashed()
    }

    pub fn stage_ids(&self) -> Vec<StageId> {
        self.stages.iter().map(|s| s.id()).collect()
    }

    /// Every stage's current key, in order, without running anything.
    pub fn keys(&self) -> Vec<(StageId, Key)> {
        plan_keys(&self.stages)
            .into_iter()
            .map(|p| (p.stage, p.key))
            .collect()
    }

    /// Runs the pipeline; see the module docs for what runs.
    pub fn run(&self, options: &RunOptions) -> Result<RunReport, EngineError> {
        let last = match options.until {
            Some(until) => self.position("--until", until)?,
            None => self.stages.len().saturating_sub(1),
        };
        let mut force_from: Option<usize> = None;
        for &forced in &options.force {
            let at = self.position("--force", forced)?;
            if at > last
                && let Some(until) = options.until
            {
                return Err(EngineError::ForceAfterUntil { forced, until });
            }
            force_from = Some(force_from.map_or(at, |f| f.min(at)));
        }

        let _lock = OutputLock::acquire(&self.output_dir)?;
        let store = ArtifactStore::new(&self.output_dir);
        let mut state = PublishedState::load(&self.output_dir)?;
        store.sweep_temporaries()?;
        sweep_output_temporaries(&self.output_dir, &state)?;

        let plan = plan_keys(&self.stages);
        let mut pool: Option<rayon::ThreadPool> = None;
        let mut report = RunReport::default();
        let mut cached_stages = BTreeSet::new();
        // The record of every stage so far, for the early cut-off of the next.
        let mut records: BTreeMap<StageId, StageRecord> = BTreeMap::new();
        // Stages whose stored run is to be published once every stage has succeeded.
        let mut to_publish: Vec<(StageId, Key)> = Vec::new();
        for (index, (stage, planned)) in self.stages.iter().zip(&plan).enumerate().take(last + 1) {
            let forced = force_from.is_some_and(|from| index >= from);
            let mut repaired = None;
            let cached = if forced {
                None
            } else {
                match store.lookup(planned.stage, planned.key, &self.verifier) {
                    Lookup::Fresh(record) => Some(*record),
                    Lookup::Corrupt(corruption) => {
                        self.progress.note(&format!(
                            "warning: {}: the stored run is damaged: {corruption}; recomputing it",
                            planned.stage
                        ));
                        repaired = Some(corruption);
                        None
                    }
                    Lookup::Absent => None,
                }
            };
            let served = match (&cached, forced) {
                (None, false) => {
                    serve_unchanged(stage.as_ref(), planned, &records, &store, &self.verifier)?
                }
                _ => None,
            };
            let (record, outcome, wall_time_s) = match cached.or(served) {
                Some(record) => {
                    self.progress.note(&match record.served_from {
                        Some(from) => format!(
                            "{}: cached ({}): the files it reads are those of run {}",
                            planned.stage,
                            planned.key.short(),
                            from.short()
                        ),
                        None => format!("{}: cached ({})", planned.stage, planned.key.short()),
                    });
                    (record, Outcome::Cached, 0.0)
                }
                None => {
                    self.progress.note(&format!(
                        "{}: running ({})",
                        planned.stage,
                        planned.key.short()
                    ));
                    let pool = match &mut pool {
                        Some(pool) => pool,
                        None => pool.insert(build_pool(options.jobs)?),
                    };
                    let record =
                        match self.execute(stage.as_ref(), planned, &store, pool, &cached_stages) {
                            Ok(record) => record,
                            Err(error) => {
                                record_failure(&self.output_dir, &mut state, planned.stage);
                                return Err(error);
                            }
                        };
                    let reused = record.from_scratch_s() - record.wall_time_s;
                    self.progress.note(&if reused > 0.0 {
                        format!(
                            "{}: done in {:.2} s ({:.2} s from scratch: it reused earlier work)",
                            planned.stage,
                            record.wall_time_s,
                            record.from_scratch_s()
                        )
                    } else {
                        format!("{}: done in {:.2} s", planned.stage, record.wall_time_s)
                    });
                    let wall = record.wall_time_s;
                    (record, Outcome::Ran, wall)
                }
            };
            if outcome == Outcome::Ran || !self.published_intact(&state, planned, &record) {
                to_publish.push((planned.stage, planned.key));
            }
            if outcome == Outcome::Cached {
                cached_stages.insert(planned.stage);
            }
            records.insert(planned.stage, record.clone());
            report.stages.push(StageReport {
                stage: planned.stage,
                key: planned.key,
                outcome,
                wall_time_s,
                from_scratch_s: record.from_scratch_s(),
                rows: record.rows,
                repaired,
            });
        }
        if !to_publish.is_empty() || state.failed.is_some() || state.publishing {
            // Marked first, so a publish cut short (killed) is known as one.
            state.publishing = true;
            state.save(&self.output_dir)?;
            for (stage, key) in to_publish {
                let artifact_dir = store.artifact_dir(stage, key);
                publish_stage(&self.output_dir, &mut state, stage, key, &artifact_dir)?;
            }
            state.publishing = false;
            state.failed = None;
            state.save(&self.output_dir)?;
        }
        Ok(report)
    }

    /// Whether the output directory shows exactly this stored run's files, unaltered.
    fn published_intact(
        &self,
        state: &PublishedState,
        planned: &PlannedStage,
        record: &StageRecord,
    ) -> bool {
        is_published(&self.output_dir, state, planned.stage, planned.key)
            && record.artifacts.iter().all(|(file, digest)| {
                self.verifier
                    .check_file(&self.output_dir.join(file), digest)
                    .is_ok()
            })
    }

    /// Runs shard `shard` of the pipeline's chunked stage: only the chunks the shard owns, into
    /// the store's chunks directory for the stage's key, then the shard's marker. Nothing is
    /// merged or published: `graspx merge` (or the next full run) does that once all shards
    /// are in. Shards share the output directory, so they take the lock shared.
    pub fn run_shard(&self, shard: Shard, jobs: usize) -> Result<ShardOutcome, EngineError> {
        let plan = plan_keys(&self.stages);
        let (position, chunked, chunking) = self.chunked_stage()?;
        let planned = &plan[position];
        let _lock = OutputLock::acquire_shared(&self.output_dir)?;
        let store = ArtifactStore::new(&self.output_dir);
        // A damaged merged result counts as not merged: the shard's chunks are computed again.
        if self.is_stored(&store, planned) {
            return Ok(ShardOutcome::AlreadyMerged {
                stage: planned.stage,
            });
        }
        if let Some(missing) = plan[..position]
            .iter()
            .find(|earlier| !self.is_stored(&store, earlier))
        {
            return Err(EngineError::ShardInputsMissing {
                stage: planned.stage,
                missing: missing.stage,
            });
        }
        let chunks_dir = store.chunks_dir(planned.stage, planned.key);
        let chunks = chunking.chunk_set(&chunks_dir)?;
        let owned = chunks.shard(shard);
        let pending: Vec<u64> = owned
            .iter()
            .copied()
            .filter(|&i| !chunks.is_done(i))
            .collect();
        self.progress.note(&format!(
            "{}: shard {shard}: {} of its {} chunks to compute ({})",
            planned.stage,
            pending.len(),
            owned.len(),
            planned.key.short()
        ));
        let pool = build_pool(jobs)?;
        // A shard writes only chunks; it has no output directory of its own.
        let ctx = self.context(
            chunked,
            planned,
            &store,
            chunks_dir.clone(),
            &pool,
            BTreeSet::new(),
        );
        let started = Instant::now();
        pool.install(|| chunked.run_chunks(&ctx, &pending))
            .map_err(|error| EngineError::StageFailed {
                stage: planned.stage,
                error,
            })?;
        let marker = ShardMarker::new(
            planned.stage,
            planned.key,
            shard,
            owned,
            pending.len() as u64,
            started.elapsed().as_secs_f64(),
        );
        marker.write_into(&chunks_dir)?;
        Ok(ShardOutcome::Computed(marker))
    }

    /// Checks that every chunk of the chunked stage is computed for this manifest's key,
    /// however the work was split: returns what is ready, or `None` when the stage is already
    /// merged. Errors name the missing chunks and the shard commands that compute them.
    pub fn check_shards(&self) -> Result<Option<ChunksReady>, EngineError> {
        let plan = plan_keys(&self.stages);
        let (position, _, chunking) = self.chunked_stage()?;
        let planned = &plan[position];
        let store = ArtifactStore::new(&self.output_dir);
        if self.is_stored(&store, planned) {
            return Ok(None);
        }
        let own_dir = store.chunks_dir(planned.stage, planned.key);
        let markers = markers_in(&own_dir)?;
        let mut elsewhere = Vec::new();
        for dir in store.all_chunks_dirs(planned.stage)? {
            if dir != own_dir {
                elsewhere.extend(markers_in(&dir)?);
            }
        }
        if !own_dir.is_dir() {
            return Err(match elsewhere.first() {
                Some(other) => EngineError::ShardFromOtherManifest {
                    stage: planned.stage,
                    shard: other.shard,
                    found: other.key,
                    expected: planned.key,
                },
                None => EngineError::NoShards {
                    stage: planned.stage,
                    dir: own_dir,
                },
            });
        }
        let chunks = chunking.chunk_set(&own_dir)?;
        let missing = chunks.pending_chunks();
        if missing.is_empty() {
            return Ok(Some(ChunksReady {
                chunks: chunks.chunk_count(),
                shards: markers.iter().map(|m| m.shard).collect(),
            }));
        }
        // A shard of this split that ran with another manifest explains a gap.
        let other_manifest = elsewhere
            .iter()
            .find(|other| {
                markers.iter().all(|m| m.shard != other.shard)
                    && missing
                        .iter()
                        .any(|c| c % other.shard.count == other.shard.index)
            })
            .map(|other| Box::new((other.shard, other.key)));
        Err(EngineError::ChunksMissing {
            stage: planned.stage,
            total: chunks.chunk_count(),
            advice: missing_chunks_advice(&missing, &markers),
            missing,
            other_manifest,
        })
    }

    /// Whether `planned`'s stored run exists and matches its record.
    fn is_stored(&self, store: &ArtifactStore, planned: &PlannedStage) -> bool {
        store
            .lookup(planned.stage, planned.key, &self.verifier)
            .fresh()
            .is_some()
    }

    fn chunked_stage(&self) -> Result<(usize, &dyn Stage, Chunking), EngineError> {
        self.stages
            .iter()
            .enumerate()
            .find_map(|(at, stage)| stage.chunking().map(|c| (at, stage.as_ref(), c)))
            .ok_or(EngineError::NothingToShard)
    }

    /// Fresh / stale (why) / missing for every stage, without running or locking.
    pub fn status(&self) -> Result<Vec<StatusLine>, EngineError> {
        let store = ArtifactStore::new(&self.output_dir);
        let state = PublishedState::load(&self.output_dir)?;
        Ok(stage_statuses(
            &store,
            &state,
            &plan_keys(&self.stages),
            &self.verifier,
        ))
    }

    /// Whether the output directory shows the current run of every stage that has one stored:
    /// `None` if so, else a note saying why not (a failed or interrupted run) and what to do.
    pub fn publication_note(&self) -> Result<Option<String>, EngineError> {
        let store = ArtifactStore::new(&self.output_dir);
        let state = PublishedState::load(&self.output_dir)?;
        Ok(publication_note(
            &self.output_dir,
            &store,
            &state,
            &plan_keys(&self.stages),
            &self.verifier,
        ))
    }

    /// Removes everything the engine wrote into the output directory.
    pub fn clean(&self, options: CleanOptions) -> Result<CleanReport, EngineError> {
        clean_output(&self.output_dir, options)
    }

    fn position(&self, option: &'static str, stage: StageId) -> Result<usize, EngineError> {
        self.stages
            .iter()
            .position(|s| s.id() == stage)
            .ok_or(EngineError::StageNotInPipeline { option, stage })
    }

    /// What `planned` sees when it runs in `pool`, writing into `output_dir`.
    fn context(
        &self,
        stage: &dyn Stage,
        planned: &PlannedStage,
        store: &ArtifactStore,
        output_dir: PathBuf,
        pool: &rayon::ThreadPool,
        cached_inputs: BTreeSet<StageId>,
    ) -> StageContext {
        StageContext {
            stage: planned.stage,
            key: planned.key,
            inputs: planned
                .inputs
                .iter()
                .map(|(s, k)| (*s, store.artifact_dir(*s, *k)))
                .collect(),
            output_dir,
            // Created on first use by `ChunkSet::new`, so unchunked stages leave no trace.
            chunks_dir: store.chunks_dir(planned.stage, planned.key),
            reuse_dir: store.reuse_dir(planned.stage),
            jobs: pool.current_num_threads(),
            progress: self.progress.clone(),
            cached_inputs,
            reads: stage.reads(),
        }
    }

    fn execute(
        &self,
        stage: &dyn Stage,
        planned: &PlannedStage,
        store: &ArtifactStore,
        pool: &rayon::ThreadPool,
        cached: &BTreeSet<StageId>,
    ) -> Result<StageRecord, EngineError> {
        let temp = store.begin(planned.stage, planned.key)?;
        let ctx = self.context(stage, planned, store, temp.clone(), pool, cached.clone());
        let started = Instant::now();
        let outcome = pool
            .install(|| stage.run(&ctx))
            .map_err(|error| EngineError::StageFailed {
                stage: planned.stage,
                error,
            })
            .and_then(|output| check_output(planned.stage, &temp, &output).map(|()| output))
            .and_then(|output| Ok((self.verifier.digest_dir(&temp)?, output)));
        let (artifacts, output) = match outcome {
            Ok(done) => done,
            Err(error) => {
                // Completed chunks stay for the next run; the partial output does not.
                let _ = remove_dir_if_present(&temp);
                return Err(error);
            }
        };
        let wall_time_s = started.elapsed().as_secs_f64();
        let record = StageRecord {
            stage: planned.stage,
            key: planned.key,
            code_version: planned.code_version,
            inputs: planned.inputs.clone(),
            parameters: planned.parameters.clone(),
            rows: output.rows,
            artifacts,
            extra: output.extra,
            wall_time_s,
            from_scratch: Some(wall_time_s + output.reused_s),
            graspx_version: env!("CARGO_PKG_VERSION").to_owned(),
            finished_at: now_rfc3339(),
            served_from: None,
        };
        store.commit(&temp, &record)?;
        Ok(record)
    }
}

/// Notes in `state.json` that a run failed at `stage`, so what is published is older than the
/// manifest (nothing to note when nothing was published). Best effort: the stage's own error is
/// what the caller reports.
fn record_failure(output_dir: &Path, state: &mut PublishedState, stage: StageId) {
    if state.stages.is_empty() {
        return;
    }
    state.failed = Some(FailedRun {
        stage,
        at: now_rfc3339(),
    });
    let _ = state.save(output_dir);
}

fn build_pool(jobs: usize) -> Result<rayon::ThreadPool, EngineError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .thread_name(|i| format!("graspx-worker-{i}"))
        .build()
        .map_err(|error| EngineError::ThreadPool { jobs, error })
}

/// Rejects reserved or temporary names, and rows reported for files that were not written.
fn check_output(stage: StageId, dir: &Path, output: &StageOutput) -> Result<(), EngineError> {
    for file in artifact_files(dir)? {
        let top = file.split('/').next().unwrap_or_default();
        if RESERVED_NAMES.contains(&top) || is_temp_name(&file) {
            return Err(EngineError::ReservedFileName { stage, file });
        }
    }
    if dir.join(RECORD_FILE).exists() {
        return Err(EngineError::ReservedFileName {
            stage,
            file: RECORD_FILE.to_owned(),
        });
    }
    for file in output.rows.keys() {
        if !dir.join(file).is_file() {
            return Err(EngineError::MissingOutputFile {
                stage,
                file: file.clone(),
                dir: dir.to_path_buf(),
            });
        }
    }
    Ok(())
}
