//! The simulate stage as a real Slurm job array on a single-node Slurm (`.ci/slurm-up` starts
//! one): `graspx submit slurm M --shards 4 --submit --wait` merges to a single-machine run's
//! bytes; and the README's recovery path: a task killed while it runs cancels the merge,
//! `graspx merge` names what is missing and the command to compute it, the task re-submitted
//! alone (`sbatch --array=2 simulate.sbatch`) computes only its own unfinished chunks, and
//! `sbatch merge.sbatch` then gives the single-machine bytes too.
//!
//! Without Slurm the tests say so and skip, except in CI (`CI=true`, or `GRASPX_REQUIRE_SLURM=1`),
//! where that is a failure.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod support;

const MANIFEST: &str = r#"
[experiment]
name = "slurm-smoke"
seed = 3
output = "out"

[simulate]
shapes = ["box", "cylinder"]
sizes = ["large"]
orientations = ["normal", "rotated"]
attempts_per_configuration = 4
chunk_size = 2
"#;

/// Long enough per task (6 files of 40 attempts) to kill one while it runs.
const RECOVERY_MANIFEST: &str = r#"
[experiment]
name = "slurm-recovery"
seed = 4
output = "out"

[simulate]
orientations = ["normal"]
attempts_per_configuration = 40
chunk_size = 10
"#;

const GRASPX: &str = env!("CARGO_BIN_EXE_graspx");
const TIMEOUT: Duration = Duration::from_secs(600);

/// Whether a Slurm controller answers; otherwise why not.
fn slurm_available() -> Result<(), String> {
    let output = Command::new("sinfo").args(["-h", "-o", "%T"]).output();
    match output {
        Err(e) => Err(format!(
            "sinfo could not run ({e}); install slurm-wlm and run .ci/slurm-up"
        )),
        Ok(o) if !o.status.success() => Err(format!(
            "sinfo failed: {}; start Slurm with .ci/slurm-up",
            String::from_utf8_lossy(&o.stderr).trim()
        )),
        Ok(o) => {
            let states = String::from_utf8_lossy(&o.stdout).to_string();
            if states
                .lines()
                .any(|s| ["idle", "mixed", "allocated"].contains(&s.trim()))
            {
                Ok(())
            } else {
                Err(format!(
                    "no usable Slurm node (sinfo states: {:?})",
                    states.trim()
                ))
            }
        }
    }
}

/// Whether the test can run; if not, skips (outside CI) or fails (in CI).
fn slurm_or_skip() -> bool {
    match slurm_available() {
        Ok(()) => true,
        Err(why) => {
            assert!(
                std::env::var("GRASPX_REQUIRE_SLURM").as_deref() != Ok("1"),
                "GRASPX_REQUIRE_SLURM=1 but Slurm is not usable: {why}"
            );
            support::skip(&format!("Slurm is not available here: {why}"));
            false
        }
    }
}

/// Runs `program args` in `dir` with a time limit; returns its output, whatever its status.
fn run_in(dir: &Path, program: &str, args: &[&str]) -> Output {
    let started = Instant::now();
    let mut child = Command::new(program)
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("{program} does not start: {e}"));
    loop {
        if child.try_wait().expect("wait").is_some() {
            return child.wait_with_output().expect("output");
        }
        if started.elapsed() > TIMEOUT {
            let _ = child.kill();
            panic!(
                "{program} {args:?} did not finish within {TIMEOUT:?} (is the Slurm node idle? see `sinfo`, `squeue`)"
            );
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}

fn text(output: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    )
}

/// Runs `program args` in `dir`, which must succeed; returns its output.
fn succeed(dir: &Path, program: &str, args: &[&str]) -> Output {
    let output = run_in(dir, program, args);
    assert!(
        output.status.success(),
        "{program} {args:?} failed ({}):\n{}",
        output.status,
        text(&output)
    );
    output
}

fn published(dir: &Path, file: &str) -> Vec<u8> {
    std::fs::read(dir.join("out").join(file))
        .unwrap_or_else(|e| panic!("{file} in {}: {e}", dir.display()))
}

/// A working directory holding `manifest` as `m.toml`.
fn workdir(manifest: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.toml"), manifest).unwrap();
    dir
}

/// The single-machine reference: simulate and extract.
fn local_run(manifest: &str) -> tempfile::TempDir {
    let local = workdir(manifest);
    succeed(
        local.path(),
        GRASPX,
        &["run", "m.toml", "--until", "extract", "--jobs", "2"],
    );
    local
}

fn assert_same_results(local: &Path, cluster: &Path) {
    for file in ["episodes.parquet", "metrics.parquet"] {
        assert_eq!(
            published(local, file),
            published(cluster, file),
            "{file} differs"
        );
    }
}

#[test]
fn a_four_task_job_array_merges_to_the_single_machine_bytes() {
    if !slurm_or_skip() {
        return;
    }
    let started = Instant::now();
    let local = local_run(MANIFEST);
    let local_time = started.elapsed();
    let cluster = workdir(MANIFEST);
    let started = Instant::now();
    succeed(
        cluster.path(),
        GRASPX,
        &[
            "submit",
            "slurm",
            "m.toml",
            "--shards",
            "4",
            "--cpus-per-task",
            "1",
            "--until",
            "extract",
            "--submit",
            "--wait",
        ],
    );
    println!(
        "single machine: {:.1} s; Slurm (4-task array + merge, incl. scheduling): {:.1} s",
        local_time.as_secs_f64(),
        started.elapsed().as_secs_f64()
    );
    let logs = std::fs::read_dir(cluster.path().join("out/cluster/slurm/logs"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .starts_with("simulate-")
        })
        .count();
    assert_eq!(logs, 4, "expected one log per array task");
    assert_same_results(local.path(), cluster.path());
}

/// The job id in a `graspx submit` line such as "submitted the simulate array as job 4711".
fn job_id(log: &str, prefix: &str) -> String {
    let line = log
        .lines()
        .find(|l| l.starts_with(prefix))
        .unwrap_or_else(|| panic!("no line starting {prefix:?} in:\n{log}"));
    line[prefix.len()..]
        .split_whitespace()
        .next()
        .unwrap()
        .to_owned()
}

/// Slurm's state of job (or array task) `id`, while it is known to squeue.
fn state(id: &str) -> Option<String> {
    let output = Command::new("squeue")
        .args(["-h", "-j", id, "-o", "%T"])
        .output()
        .ok()?;
    let state = String::from_utf8_lossy(&output.stdout).trim().to_owned();
    (!state.is_empty()).then_some(state)
}

fn wait_until(what: &str, mut done: impl FnMut() -> bool) {
    let started = Instant::now();
    while !done() {
        assert!(
            started.elapsed() < TIMEOUT,
            "timed out waiting until {what}"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The chunks directory of the simulate stage (one key: one directory).
fn chunks_dir(out: &Path) -> Option<PathBuf> {
    std::fs::read_dir(out.join(".cache/simulate"))
        .ok()?
        .flatten()
        .map(|e| e.path())
        .find(|p| p.to_string_lossy().ends_with(".chunks"))
}

#[test]
fn a_killed_task_resubmitted_alone_completes_the_merge_to_the_single_machine_bytes() {
    if !slurm_or_skip() {
        return;
    }
    let local = local_run(RECOVERY_MANIFEST);
    let cluster = workdir(RECOVERY_MANIFEST);
    let dir = cluster.path();
    let submitted = succeed(
        dir,
        GRASPX,
        &[
            "submit",
            "slurm",
            "m.toml",
            "--shards",
            "4",
            "--cpus-per-task",
            "1",
            "--until",
            "extract",
            "--submit",
        ],
    );
    let log = text(&submitted);
    let array = job_id(&log, "submitted the simulate array as job ");
    let merge = job_id(&log, "submitted the merge as job ");

    // A chunk is a (shape, size) file: 8 shapes × 3 sizes = 24. Shard 2 of 4 owns chunks 2, 6,
    // 10, 14, 18, 22: kill its task once it has finished one.
    let task = format!("{array}_2");
    let out = dir.join("out");
    wait_until("shard 2 has written its first chunk", || {
        chunks_dir(&out).is_some_and(|d| d.join("chunk-000002.parquet").is_file())
    });
    succeed(dir, "scancel", &[&task]);
    wait_until("the array and the merge have left the queue", || {
        state(&array).is_none() && state(&merge).is_none()
    });
    let chunks = chunks_dir(&out).expect("the chunks stay");
    let kept: Vec<u64> = (2..24)
        .step_by(4)
        .filter(|i| chunks.join(format!("chunk-{i:06}.parquet")).is_file())
        .collect();
    assert!(
        !kept.is_empty() && kept.len() < 6,
        "shard 2 finished {} of its 6 chunks before it was killed; the kill came too late",
        kept.len()
    );
    assert!(
        !out.join("episodes.parquet").exists(),
        "the merge ran without shard 2"
    );

    // The merge names what is missing and how to compute it, and deletes nothing.
    let refused = run_in(dir, GRASPX, &["merge", "m.toml", "--until", "extract"]);
    assert_eq!(refused.status.code(), Some(2), "{}", text(&refused));
    let message = text(&refused);
    assert!(
        message.contains("`graspx run m.toml --shard 2/4`")
            && message.contains("`sbatch --array=2 simulate.sbatch`")
            && message.contains(&format!("{} of its 24 chunks are missing", 6 - kept.len())),
        "{message}"
    );
    for i in &kept {
        assert!(chunks.join(format!("chunk-{i:06}.parquet")).is_file());
    }

    // The README's recovery: re-submit the task alone, then the merge.
    let scripts = dir.join("out/cluster/slurm");
    let simulate = scripts.join("simulate.sbatch");
    let merge_script = scripts.join("merge.sbatch");
    succeed(
        dir,
        "sbatch",
        &["--wait", "--array=2", simulate.to_str().unwrap()],
    );
    let task_log = std::fs::read_to_string(scripts.join("logs/simulate-2.out")).unwrap();
    let done = format!(
        "shard 2/4 done: {} chunks computed of its 6",
        6 - kept.len()
    );
    assert!(
        task_log.contains(&done),
        "expected {done:?} in:\n{task_log}"
    );
    succeed(dir, "sbatch", &["--wait", merge_script.to_str().unwrap()]);
    let merge_log = std::fs::read_to_string(scripts.join("logs/merge.out")).unwrap();
    assert!(merge_log.contains("all 24 chunks present"), "{merge_log}");
    assert_same_results(local.path(), dir);
}
