//! The simulate stage on the engine: byte-identical across `--jobs`, cached, invalidated by its
//! own section only, and resumable after a kill.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use graspx::engine::{Outcome, ProgressFactory, RunOptions, StageId, StageStatus};
use graspx::manifest::Manifest;
use graspx::pipeline;

const MANIFEST: &str = r#"
[experiment]
name = "tiny"
seed = 11
output = "out"

[simulate]
shapes = ["box", "cylinder"]
sizes = ["medium"]
orientations = ["normal", "rotated"]
attempts_per_configuration = 3
chunk_size = 4
"#;

fn manifest(text: &str) -> Manifest {
    Manifest::from_str(text, "tiny.toml").unwrap()
}

fn run(dir: &Path, text: &str, jobs: usize) -> graspx::engine::RunReport {
    let p = pipeline::pipeline(&manifest(text), dir, ProgressFactory::silent()).unwrap();
    // Only simulate: these tests are about it, and the later stages need more attempts.
    p.run(&RunOptions {
        until: Some(StageId::Simulate),
        force: vec![],
        jobs,
    })
    .unwrap()
}

fn episodes(dir: &Path) -> Vec<u8> {
    std::fs::read(dir.join("out/episodes.parquet")).unwrap()
}

#[test]
fn episodes_are_byte_identical_across_thread_counts() {
    let one = tempfile::tempdir().unwrap();
    let two = tempfile::tempdir().unwrap();
    run(one.path(), MANIFEST, 1);
    run(two.path(), MANIFEST, 2);
    assert_eq!(episodes(one.path()), episodes(two.path()));
}

#[test]
fn an_unchanged_manifest_is_served_from_cache_and_its_own_section_invalidates_it() {
    let dir = tempfile::tempdir().unwrap();
    let first = run(dir.path(), MANIFEST, 2);
    assert_eq!(first.ran(), vec![StageId::Simulate]);
    let started = Instant::now();
    let second = run(dir.path(), MANIFEST, 2);
    assert!(second.stages.iter().all(|s| s.outcome == Outcome::Cached));
    assert!(
        started.elapsed() < Duration::from_secs(1),
        "cache hit took {:?}",
        started.elapsed()
    );

    // A later section leaves simulate fresh.
    let later = MANIFEST.replace("[simulate]", "[classifier]\ntrees = 5\n\n[simulate]");
    let p = pipeline::pipeline(&manifest(&later), dir.path(), ProgressFactory::silent()).unwrap();
    let status = p.status().unwrap();
    assert_eq!(status[0].status, StageStatus::Fresh);

    // Its own section does not.
    let changed = MANIFEST.replace(
        "attempts_per_configuration = 3",
        "attempts_per_configuration = 4",
    );
    let p = pipeline::pipeline(&manifest(&changed), dir.path(), ProgressFactory::silent()).unwrap();
    assert!(matches!(
        p.status().unwrap()[0].status,
        StageStatus::Stale { .. } | StageStatus::Missing
    ));
    let third = run(dir.path(), &changed, 2);
    assert_eq!(third.ran(), vec![StageId::Simulate]);
    assert_eq!(third.stages[0].rows.get("episodes.parquet"), Some(&16));
}

fn chunk_files(out: &Path) -> Vec<PathBuf> {
    let Ok(stages) = std::fs::read_dir(out.join(".cache/simulate")) else {
        return vec![];
    };
    stages
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().ends_with(".chunks"))
        .flat_map(|e| std::fs::read_dir(e.path()).into_iter().flatten().flatten())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "parquet"))
        .collect()
}

#[test]
fn a_killed_run_resumes_from_its_completed_chunks_to_the_same_bytes() {
    let text = MANIFEST
        .replace(
            "attempts_per_configuration = 3",
            "attempts_per_configuration = 12",
        )
        .replace("chunk_size = 4", "chunk_size = 3");
    let killed = tempfile::tempdir().unwrap();
    let manifest_path = killed.path().join("tiny.toml");
    std::fs::write(&manifest_path, &text).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_graspx"))
        .args(["run", "tiny.toml", "--until", "simulate", "--jobs", "1"])
        .current_dir(killed.path())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let out = killed.path().join("out");
    let deadline = Instant::now() + Duration::from_secs(60);
    while chunk_files(&out).len() < 2 && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let survivors = chunk_files(&out);
    assert!(survivors.len() >= 2, "no chunk was written before the kill");
    assert!(
        survivors.len() < 16,
        "the run finished before it could be killed"
    );
    assert!(
        !out.join("episodes.parquet").exists(),
        "a killed run published a partial result"
    );
    // A copy of the killed run whose first surviving chunk holds the second one's rows: if the
    // resumed run reuses the surviving chunks (rather than computing them again), the copy's
    // result carries the swap.
    let swapped = tempfile::tempdir().unwrap();
    copy_dir(killed.path(), swapped.path());
    let in_copy = |path: &Path| {
        swapped
            .path()
            .join(path.strip_prefix(killed.path()).unwrap())
    };
    std::fs::copy(in_copy(&survivors[1]), in_copy(&survivors[0])).unwrap();

    let resume = |dir: &Path| {
        let status = Command::new(env!("CARGO_BIN_EXE_graspx"))
            .args(["run", "tiny.toml", "--until", "simulate", "--jobs", "2"])
            .current_dir(dir)
            .output()
            .unwrap();
        let log = String::from_utf8_lossy(&status.stderr).into_owned();
        assert!(status.status.success(), "{log}");
        log
    };
    let log = resume(killed.path());
    let resumed = format!(
        "resuming: {} of 16 chunks ({} attempts) already done",
        survivors.len(),
        3 * survivors.len()
    );
    assert!(log.contains(&resumed), "expected {resumed:?} in:\n{log}");
    resume(swapped.path());

    // The resumed run equals an uninterrupted one, and the swapped copy does not: the
    // surviving chunks went into the result as they were, not recomputed.
    let fresh = tempfile::tempdir().unwrap();
    run(fresh.path(), &text, 2);
    assert_eq!(episodes(killed.path()), episodes(fresh.path()));
    assert_ne!(episodes(swapped.path()), episodes(fresh.path()));
}

/// Copies the directory tree `from` into `to` (which exists).
fn copy_dir(from: &Path, to: &Path) {
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            std::fs::create_dir_all(&target).unwrap();
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).unwrap();
        }
    }
}
