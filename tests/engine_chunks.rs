//! Chunked, resumable stages: chunk ranges, sharding, resuming after an interruption, and
//! byte-identical merges.

use std::collections::BTreeSet;
use std::path::Path;
use std::sync::atomic::{AtomicI64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use arrow::array::{Float64Array, Int64Array};
use arrow::datatypes::{DataType, Field, Schema, SchemaRef};
use arrow::record_batch::RecordBatch;
use graspx::engine::parquet_io::read_parquet;
use graspx::engine::{
    ChunkSet, EngineError, Pipeline, ProgressFactory, RunOptions, Shard, Stage, StageContext,
    StageId, StageOutput,
};
use rayon::prelude::*;
use serde_json::{Value, json};

fn schema() -> SchemaRef {
    Arc::new(Schema::new(vec![
        Field::new("attempt", DataType::Int64, false),
        Field::new("score", DataType::Float64, false),
    ]))
}

fn chunk_batch(range: std::ops::Range<u64>) -> RecordBatch {
    let attempts: Vec<i64> = range.clone().map(|i| i as i64).collect();
    let scores: Vec<f64> = range.map(|i| ((i * 7919) % 1000) as f64 / 7.0).collect();
    RecordBatch::try_new(
        schema(),
        vec![
            Arc::new(Int64Array::from(attempts)),
            Arc::new(Float64Array::from(scores)),
        ],
    )
    .unwrap()
}

#[test]
fn chunks_cover_items_exactly_with_a_short_last_chunk() {
    let dir = tempfile::tempdir().unwrap();
    let set = ChunkSet::new(dir.path(), 10, 3).unwrap();
    assert_eq!(set.chunk_count(), 4);
    let ranges: Vec<_> = (0..4).map(|i| set.range(i).unwrap()).collect();
    assert_eq!(ranges, vec![0..3, 3..6, 6..9, 9..10]);
    assert!(matches!(
        set.range(4),
        Err(EngineError::ChunkOutOfRange {
            index: 4,
            count: 4,
            ..
        })
    ));
    assert_eq!(ChunkSet::new(dir.path(), 0, 5).unwrap().chunk_count(), 0);
    assert!(matches!(
        ChunkSet::new(dir.path(), 10, 0),
        Err(EngineError::InvalidChunkSize { .. })
    ));
    assert!(
        set.path(42)
            .to_string_lossy()
            .ends_with("chunk-000042.parquet")
    );
}

#[test]
fn shards_partition_all_chunks_exactly_once() {
    let dir = tempfile::tempdir().unwrap();
    for chunks in [0u64, 1, 5, 17, 40] {
        let set = ChunkSet::new(dir.path(), chunks * 4, 4).unwrap();
        for shards in 1..=7u64 {
            let mut seen = Vec::new();
            for shard in 0..shards {
                let mine = set.shard(Shard::new(shard, shards).unwrap());
                assert!(mine.iter().all(|i| i % shards == shard));
                seen.extend(mine);
            }
            seen.sort();
            assert_eq!(
                seen,
                (0..chunks).collect::<Vec<_>>(),
                "{chunks} chunks, {shards} shards"
            );
        }
    }
    // A shard that cannot exist cannot be asked for.
    assert!(Shard::new(3, 3).is_err());
    assert!(Shard::new(0, 0).is_err());
}

#[test]
fn pending_chunks_shrink_as_chunks_are_written() {
    let dir = tempfile::tempdir().unwrap();
    let set = ChunkSet::new(&dir.path().join("chunks"), 25, 10).unwrap();
    assert_eq!(set.pending_chunks(), vec![0, 1, 2]);
    set.write_chunk(1, &schema(), &[chunk_batch(set.range(1).unwrap())])
        .unwrap();
    assert_eq!(set.pending_chunks(), vec![0, 2]);
    let err = set
        .merge(&dir.path().join("all.parquet"), &schema())
        .unwrap_err();
    assert!(
        err.to_string().contains("2 of 3 chunks are not done"),
        "{err}"
    );
    assert!(!dir.path().join("all.parquet").exists());
}

/// Scores `items` attempts chunk by chunk in parallel; `budget` chunks may be computed
/// before it fails, mimicking a run killed part-way.
struct ChunkedStage {
    items: u64,
    chunk_size: u64,
    budget: Arc<AtomicI64>,
    computed: Arc<Mutex<Vec<u64>>>,
    calls: Arc<AtomicUsize>,
}

impl Stage for ChunkedStage {
    fn id(&self) -> StageId {
        StageId::Simulate
    }

    fn code_version(&self) -> u32 {
        1
    }

    fn parameters(&self) -> Value {
        json!({"attempts": self.items, "chunk": self.chunk_size})
    }

    fn run(&self, ctx: &StageContext) -> anyhow::Result<StageOutput> {
        self.calls.fetch_add(1, Ordering::SeqCst);
        let set = ChunkSet::new(ctx.chunks_dir(), self.items, self.chunk_size)?;
        let progress = ctx.progress("chunks", set.chunk_count());
        progress.inc(set.chunk_count() - set.pending_chunks().len() as u64);
        set.pending_chunks().par_iter().try_for_each(|&index| {
            if self.budget.fetch_sub(1, Ordering::SeqCst) <= 0 {
                anyhow::bail!("interrupted before chunk {index}");
            }
            let batch = chunk_batch(set.range(index)?);
            set.write_chunk(index, &schema(), &[batch])?;
            self.computed.lock().unwrap().push(index);
            progress.inc(1);
            Ok(())
        })?;
        progress.finish();
        let rows = set.merge(&ctx.output_file("episodes.parquet"), &schema())?;
        Ok(StageOutput::new().with_file("episodes.parquet", rows))
    }
}

fn chunked_pipeline(
    dir: &Path,
    budget: &Arc<AtomicI64>,
    computed: &Arc<Mutex<Vec<u64>>>,
) -> Pipeline {
    let stage = ChunkedStage {
        items: 47,
        chunk_size: 10,
        budget: Arc::clone(budget),
        computed: Arc::clone(computed),
        calls: Arc::new(AtomicUsize::new(0)),
    };
    Pipeline::new(vec![Box::new(stage)], dir)
        .unwrap()
        .with_progress(ProgressFactory::silent())
}

fn two_jobs() -> RunOptions {
    RunOptions::with_jobs(2)
}

#[test]
fn interrupted_chunked_stage_resumes_with_only_the_missing_chunks() {
    let dir = tempfile::tempdir().unwrap();
    let interrupted = dir.path().join("interrupted");
    let computed = Arc::new(Mutex::new(Vec::new()));
    let budget = Arc::new(AtomicI64::new(3));

    let err = chunked_pipeline(&interrupted, &budget, &computed)
        .run(&two_jobs())
        .unwrap_err();
    assert!(
        err.to_string().contains("interrupted before chunk"),
        "{err}"
    );
    let first_run: BTreeSet<u64> = computed.lock().unwrap().drain(..).collect();
    assert_eq!(first_run.len(), 3);
    let key = chunked_pipeline(&interrupted, &budget, &computed).keys()[0].1;
    let chunks_dir = interrupted
        .join(".cache/simulate")
        .join(format!("{key}.chunks"));
    let on_disk: Vec<String> = std::fs::read_dir(&chunks_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(on_disk.len(), 3, "{on_disk:?}");
    assert!(!interrupted.join("episodes.parquet").exists());

    budget.store(i64::MAX, Ordering::SeqCst);
    let report = chunked_pipeline(&interrupted, &budget, &computed)
        .run(&two_jobs())
        .unwrap();
    assert_eq!(report.ran(), vec![StageId::Simulate]);
    let second_run: BTreeSet<u64> = computed.lock().unwrap().drain(..).collect();
    let all: BTreeSet<u64> = (0..5).collect();
    assert_eq!(second_run, all.difference(&first_run).copied().collect());
    assert!(!chunks_dir.exists(), "chunks are dropped once merged");

    let uninterrupted = dir.path().join("uninterrupted");
    chunked_pipeline(&uninterrupted, &budget, &computed)
        .run(&RunOptions::with_jobs(1))
        .unwrap();
    let resumed_bytes = std::fs::read(interrupted.join("episodes.parquet")).unwrap();
    let clean_bytes = std::fs::read(uninterrupted.join("episodes.parquet")).unwrap();
    assert_eq!(resumed_bytes, clean_bytes);
    let merged = read_parquet(&interrupted.join("episodes.parquet")).unwrap();
    assert_eq!(merged.num_rows(), 47);
    assert_eq!(merged, chunk_batch(0..47));
}

#[test]
fn partial_chunk_files_of_a_killed_run_are_swept_and_recomputed() {
    let dir = tempfile::tempdir().unwrap();
    let computed = Arc::new(Mutex::new(Vec::new()));
    let budget = Arc::new(AtomicI64::new(2));
    let pipeline = chunked_pipeline(dir.path(), &budget, &computed);
    assert!(pipeline.run(&two_jobs()).is_err());
    let key = pipeline.keys()[0].1;
    let chunks_dir = dir
        .path()
        .join(".cache/simulate")
        .join(format!("{key}.chunks"));
    let partial = chunks_dir.join(".chunk-000004.parquet.tmp-999999-3");
    std::fs::write(&partial, b"half a chunk").unwrap();

    budget.store(i64::MAX, Ordering::SeqCst);
    computed.lock().unwrap().clear();
    pipeline.run(&two_jobs()).unwrap();
    assert_eq!(computed.lock().unwrap().len(), 3);
    assert!(!partial.exists());
    assert_eq!(
        read_parquet(&dir.path().join("episodes.parquet")).unwrap(),
        chunk_batch(0..47)
    );
}
