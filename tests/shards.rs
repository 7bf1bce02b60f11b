//! Shards of the simulate stage (`graspx run M --shard I/N`, then `graspx merge M`): the merged
//! table is byte-identical to a single-machine run, completeness is counted in chunks (shards of
//! two splits merge), missing chunks are named with the shard commands that compute them, and
//! a shard made from a different manifest is named.

use std::path::Path;

use graspx::engine::{
    ChunksReady, EngineError, Pipeline, ProgressFactory, RunOptions, Shard, ShardOutcome, StageId,
};
use graspx::manifest::Manifest;
use graspx::pipeline;

const MANIFEST: &str = r#"
[experiment]
name = "sharded"
seed = 5
output = "out"

[simulate]
shapes = ["box", "hourglass", "vase"]
sizes = ["small", "large"]
orientations = ["normal"]
attempts_per_configuration = 2
chunk_size = 2
"#;

fn pipeline_in(dir: &Path, text: &str) -> Pipeline {
    let manifest = Manifest::from_str(text, "sharded.toml").unwrap();
    pipeline::pipeline(&manifest, dir, ProgressFactory::silent()).unwrap()
}

fn until_simulate(jobs: usize) -> RunOptions {
    RunOptions::with_jobs(jobs).until(StageId::Simulate)
}

fn run_shard(pipeline: &Pipeline, index: u64, count: u64) {
    let outcome = pipeline
        .run_shard(Shard::new(index, count).unwrap(), 1)
        .unwrap();
    assert!(
        matches!(outcome, ShardOutcome::Computed(ref m) if m.shard.index == index),
        "{outcome:?}"
    );
}

#[test]
fn merged_shards_equal_a_single_machine_run_byte_for_byte() {
    let single = tempfile::tempdir().unwrap();
    pipeline_in(single.path(), MANIFEST)
        .run(&until_simulate(2))
        .unwrap();

    let sharded = tempfile::tempdir().unwrap();
    let p = pipeline_in(sharded.path(), MANIFEST);
    // Out of order, as a scheduler may run them.
    for index in [2, 0, 1] {
        run_shard(&p, index, 3);
    }
    let ready = p.check_shards().unwrap();
    let shards: Vec<Shard> = [0, 1, 2].map(|i| Shard::new(i, 3).unwrap()).to_vec();
    // A chunk is a (shape, size) file: 3 shapes × 2 sizes.
    assert_eq!(ready, Some(ChunksReady { chunks: 6, shards }));
    p.run(&until_simulate(1)).unwrap();

    let bytes = |dir: &Path| std::fs::read(dir.join("out/episodes.parquet")).unwrap();
    assert_eq!(bytes(single.path()), bytes(sharded.path()));
    // Merged: the shards' chunks are gone and a late shard task has nothing to do.
    assert_eq!(p.check_shards().unwrap(), None);
    let late = p.run_shard(Shard::new(1, 3).unwrap(), 1).unwrap();
    assert_eq!(
        late,
        ShardOutcome::AlreadyMerged {
            stage: StageId::Simulate
        }
    );
}

#[test]
fn missing_chunks_are_named_with_the_shard_that_computes_them() {
    let dir = tempfile::tempdir().unwrap();
    let p = pipeline_in(dir.path(), MANIFEST);
    assert!(matches!(
        p.check_shards(),
        Err(EngineError::NoShards { .. })
    ));
    run_shard(&p, 0, 3);
    run_shard(&p, 2, 3);
    let error = p.check_shards().unwrap_err();
    let message = error.to_string();
    // Shard 1 of 3 owns chunks 1 and 4.
    assert!(
        matches!(&error, EngineError::ChunksMissing { missing, total: 6, .. } if *missing == [1, 4]),
        "{error:?}"
    );
    assert!(
        message.contains("2 of its 6 chunks are missing (chunks 1, 4)")
            && message.contains("`graspx run MANIFEST --shard 1/3`")
            && message.contains("`sbatch --array=1 simulate.sbatch`")
            && message.contains("the finished chunks are kept"),
        "{message}"
    );
    // Running the named shard completes the set.
    run_shard(&p, 1, 3);
    assert!(p.check_shards().unwrap().is_some());
}

#[test]
fn shards_of_two_splits_merge_once_every_chunk_is_in() {
    let single = tempfile::tempdir().unwrap();
    pipeline_in(single.path(), MANIFEST)
        .run(&until_simulate(1))
        .unwrap();

    let dir = tempfile::tempdir().unwrap();
    let p = pipeline_in(dir.path(), MANIFEST);
    // Half the work as 2 shards, then the job re-split into 3: chunks 0, 2, 4, then 1, 4 and 2, 5.
    run_shard(&p, 0, 2);
    run_shard(&p, 1, 3);
    run_shard(&p, 2, 3);
    let error = p.check_shards().unwrap_err();
    assert!(
        matches!(&error, EngineError::ChunksMissing { missing, .. } if *missing == [3]),
        "{error:?}"
    );
    assert!(error.to_string().contains("--shard 0/3"), "{error}");
    run_shard(&p, 0, 3);
    let ready = p.check_shards().unwrap().expect("every chunk is in");
    assert_eq!(ready.chunks, 6);
    assert_eq!(ready.shards.len(), 4);
    p.run(&until_simulate(1)).unwrap();
    let bytes = |dir: &Path| std::fs::read(dir.join("out/episodes.parquet")).unwrap();
    assert_eq!(bytes(single.path()), bytes(dir.path()));
}

#[test]
fn a_shard_from_another_manifest_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let ours = pipeline_in(dir.path(), MANIFEST);
    let theirs = pipeline_in(dir.path(), &MANIFEST.replace("seed = 5", "seed = 6"));
    run_shard(&theirs, 1, 2);
    // Only the other manifest's shard exists.
    let error = ours.check_shards().unwrap_err();
    assert!(
        matches!(error, EngineError::ShardFromOtherManifest { shard, .. } if shard == Shard::new(1, 2).unwrap()),
        "{error}"
    );
    // Ours is half done; the gap is the shard that ran with the other manifest.
    run_shard(&ours, 0, 2);
    let error = ours.check_shards().unwrap_err();
    assert!(
        matches!(&error, EngineError::ChunksMissing { other_manifest: Some(other), .. } if other.0 == Shard::new(1, 2).unwrap()),
        "{error}"
    );
    let message = error.to_string();
    assert!(
        message.contains("shard 1/2 was computed from a different manifest")
            && message.contains("--shard 1/2"),
        "{message}"
    );
}
