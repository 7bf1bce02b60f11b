//! The simulate stage on the engine: byte-identical across `--jobs`, cached, invalidated by its
//! own section only, and resumable after a kill.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use graspx::engine::{Outcome, ProgressFactory, RunOptions, StageId, StageRecord, StageStatus};
use graspx::manifest::Manifest;
use graspx::pipeline;
use graspx::simulate::tally::Cost;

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
    p.run(&RunOptions::with_jobs(jobs).until(StageId::Simulate))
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
    let second = run(dir.path(), MANIFEST, 2);
    assert!(second.stages.iter().all(|s| s.outcome == Outcome::Cached));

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

/// The attempt files of the simulate stage's cache, sorted.
fn stored_attempts(out: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = walk(&out.join(".cache/simulate/reuse/attempts"))
        .into_iter()
        .filter(|p| {
            p.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with("attempts-"))
        })
        .collect();
    files.sort();
    files
}

fn walk(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return vec![];
    };
    entries
        .flatten()
        .flat_map(|e| {
            let path = e.path();
            if path.is_dir() {
                walk(&path)
            } else {
                vec![path]
            }
        })
        .collect()
}

fn modified(path: &Path) -> std::time::SystemTime {
    std::fs::metadata(path).unwrap().modified().unwrap()
}

#[test]
fn a_killed_run_resumes_from_its_stored_attempts_to_the_same_bytes() {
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
    while stored_attempts(&out).len() < 2 && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let survivors = stored_attempts(&out);
    assert!(
        survivors.len() >= 2,
        "no attempts were stored before the kill"
    );
    assert!(
        survivors.len() < 16,
        "the run finished before it could be killed"
    );
    assert!(
        !out.join("episodes.parquet").exists(),
        "a killed run published a partial result"
    );
    let before: Vec<_> = survivors
        .iter()
        .map(|p| (std::fs::read(p).unwrap(), modified(p)))
        .collect();

    let status = Command::new(env!("CARGO_BIN_EXE_graspx"))
        .args(["run", "tiny.toml", "--until", "simulate", "--jobs", "2"])
        .current_dir(killed.path())
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    // The stored attempts were kept, not recomputed, and the result equals an uninterrupted run.
    for (path, (bytes, time)) in survivors.iter().zip(before) {
        assert_eq!(std::fs::read(path).unwrap(), bytes, "{}", path.display());
        assert_eq!(modified(path), time, "{} was rewritten", path.display());
    }
    assert_eq!(stored_attempts(&out).len(), 16);
    let fresh = tempfile::tempdir().unwrap();
    run(fresh.path(), &text, 2);
    assert_eq!(episodes(killed.path()), episodes(fresh.path()));
}

#[test]
fn a_grown_design_simulates_only_its_new_attempts_and_equals_a_fresh_run() {
    let dir = tempfile::tempdir().unwrap();
    run(dir.path(), MANIFEST, 2);
    let out = dir.path().join("out");
    let first: Vec<_> = stored_attempts(&out)
        .into_iter()
        .map(|p| (modified(&p), p))
        .collect();
    assert_eq!(first.len(), 4, "2 shapes × 2 orientations, 3 attempts each");

    // A third shape and more attempts per configuration.
    let grown = MANIFEST
        .replace(
            r#"shapes = ["box", "cylinder"]"#,
            r#"shapes = ["box", "cylinder", "vase"]"#,
        )
        .replace(
            "attempts_per_configuration = 3",
            "attempts_per_configuration = 5",
        );
    run(dir.path(), &grown, 2);
    for (time, path) in &first {
        assert_eq!(
            modified(path),
            *time,
            "{} was simulated again",
            path.display()
        );
    }
    let names: Vec<String> = stored_attempts(&out)
        .iter()
        .map(|p| {
            let config = p.parent().unwrap().file_name().unwrap().to_string_lossy();
            format!("{config}/{}", p.file_name().unwrap().to_string_lossy())
        })
        .collect();
    // The old configurations gained attempts 3 and 4 only; the vase was simulated from 0.
    for config in ["box_medium_normal", "cylinder_medium_rotated"] {
        assert!(names.contains(&format!("{config}/attempts-0000000-0000003.parquet")));
        assert!(names.contains(&format!("{config}/attempts-0000003-0000005.parquet")));
    }
    assert!(names.contains(&"vase_medium_normal/attempts-0000000-0000004.parquet".to_owned()));
    assert!(names.contains(&"vase_medium_normal/attempts-0000004-0000005.parquet".to_owned()));

    let fresh = tempfile::tempdir().unwrap();
    run(fresh.path(), &grown, 1);
    assert_eq!(episodes(dir.path()), episodes(fresh.path()));
}

/// The stored record of the simulate stage of `report`'s run in `dir`.
fn simulate_record(dir: &Path, report: &graspx::engine::RunReport) -> StageRecord {
    let key = report.stages[0].key;
    let stored = dir.join("out/.cache/simulate").join(key.to_string());
    StageRecord::read_from(&stored).unwrap().unwrap()
}

/// Part `part` ("simulated" or "reused") of the attempts' cost in `record`.
fn cost(record: &StageRecord, part: &str) -> Cost {
    serde_json::from_value(record.extra.as_ref().unwrap()["cost"][part].clone()).unwrap()
}

#[test]
fn a_rerun_from_cached_attempts_keeps_what_they_cost_from_scratch() {
    let text = format!(
        "{MANIFEST}\n[simulate.balance]\nenabled = true\nfailure_fraction = 0.75\nattempt_limit = 2.0\n"
    );
    let dir = tempfile::tempdir().unwrap();
    let run_logged = |force: Vec<StageId>| {
        let (factory, lines) = ProgressFactory::capture();
        let p = pipeline::pipeline(&manifest(&text), dir.path(), factory).unwrap();
        let options = RunOptions {
            force,
            ..RunOptions::with_jobs(2).until(StageId::Simulate)
        };
        (p.run(&options).unwrap(), lines.text())
    };

    let (first, log) = run_logged(vec![]);
    let one = simulate_record(dir.path(), &first);
    let simulated = cost(&one, "simulated");
    assert_eq!(cost(&one, "reused"), Cost::default());
    // 2 files of 6 recorded attempts each, within the balance's limit of twice that.
    assert!((12..=24).contains(&simulated.attempts), "{simulated:?}");
    assert_eq!(simulated.untimed, 0);
    assert!(simulated.steps > simulated.attempts);
    // The wall clock's shares never exceed the threads' time nor the stage's wall time.
    assert!(simulated.wall_s > 0.0 && simulated.wall_s <= simulated.thread_s);
    assert!(simulated.wall_s <= one.wall_time_s);
    assert_eq!(one.from_scratch_s(), one.wall_time_s, "nothing was reused");
    // The bar's total converged on what the files took.
    let n = simulated.attempts;
    assert!(
        log.contains(&format!("simulate: {n}/{n} attempts done in")),
        "{log}"
    );
    let bytes = episodes(dir.path());

    // The same key forced: every attempt comes from the cache and keeps what it cost.
    let (second, log) = run_logged(vec![StageId::Simulate]);
    assert_eq!(second.ran(), vec![StageId::Simulate]);
    let two = simulate_record(dir.path(), &second);
    assert_eq!(cost(&two, "simulated"), Cost::default());
    assert_eq!(cost(&two, "reused"), simulated);
    assert_eq!(two.from_scratch_s(), two.wall_time_s + simulated.wall_s);
    assert_eq!(second.stages[0].from_scratch_s, two.from_scratch_s());
    assert!(
        log.contains(&format!("simulate: {n} attempts from the cache")),
        "{log}"
    );
    assert_eq!(episodes(dir.path()), bytes);
    let published = dir.path().join("out/episodes.parquet");
    let (_, metadata) = graspx::engine::parquet_io::read_parquet_with_metadata(&published).unwrap();
    assert!(
        metadata.is_empty(),
        "the cost stays out of the episodes: {metadata:?}"
    );
    // The cache keeps it beside every stored attempt.
    for file in stored_attempts(&dir.path().join("out")) {
        let (_, metadata) = graspx::engine::parquet_io::read_parquet_with_metadata(&file).unwrap();
        assert!(
            metadata.contains_key(graspx::simulate::store::COST_KEY),
            "{}",
            file.display()
        );
    }
}
