//! Shards of the simulate stage (`graspx run M --shard I/N`, then `graspx merge M`): the merged
//! table is byte-identical to a single-machine run, a missing shard is named, and a shard made
//! from a different manifest is rejected.

use std::path::Path;

use graspx::engine::{
    EngineError, Pipeline, ProgressFactory, RunOptions, Shard, ShardOutcome, StageId,
};
use graspx::manifest::Manifest;
use graspx::pipeline;

const MANIFEST: &str = r#"
[experiment]
name = "sharded"
seed = 5
output = "out"

[simulate]
shapes = ["box", "hourglass"]
sizes = ["small"]
orientations = ["normal", "top_down"]
attempts_per_configuration = 3
chunk_size = 2
"#;

fn pipeline_in(dir: &Path, text: &str) -> Pipeline {
    let manifest = Manifest::from_str(text, "sharded.toml").unwrap();
    pipeline::pipeline(&manifest, dir, ProgressFactory::silent()).unwrap()
}

fn until_simulate(jobs: usize) -> RunOptions {
    RunOptions {
        until: Some(StageId::Simulate),
        force: vec![],
        jobs,
    }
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
    assert_eq!(p.check_shards().unwrap(), Some(3));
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
fn a_missing_shard_is_named() {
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
    assert!(
        matches!(error, EngineError::ShardsMissing { first, .. } if first == Shard::new(1, 3).unwrap())
    );
    assert!(
        message.contains("shard 1/3") && message.contains("--shard 1/3"),
        "{message}"
    );
}

#[test]
fn a_shard_from_another_manifest_is_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let ours = pipeline_in(dir.path(), MANIFEST);
    let theirs = pipeline_in(dir.path(), &MANIFEST.replace("seed = 5", "seed = 6"));
    run_shard(&ours, 0, 2);
    run_shard(&theirs, 1, 2);
    let error = ours.check_shards().unwrap_err();
    assert!(
        matches!(error, EngineError::ShardFromOtherManifest { shard, .. } if shard == Shard::new(1, 2).unwrap()),
        "{error}"
    );
    assert!(error.to_string().contains("different manifest"), "{error}");
}
