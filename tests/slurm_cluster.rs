//! The simulate stage as a real Slurm job array: `graspx submit slurm M --shards 4 --submit
//! --wait` on a single-node Slurm (`.ci/slurm-up` starts one), then the merge job; the merged
//! artifacts must equal a single-machine run's bytes. Without Slurm the test says so and skips,
//! unless `GRASPX_REQUIRE_SLURM=1` (set by `.ci/run` once Slurm is up), where that is a failure.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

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

/// Runs graspx in `dir` with a time limit, returning its wall time.
fn graspx(dir: &Path, args: &[&str]) -> Duration {
    let started = Instant::now();
    let mut child = Command::new(GRASPX)
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("graspx starts");
    loop {
        if let Some(status) = child.try_wait().expect("wait for graspx") {
            let output = child.wait_with_output().expect("graspx output");
            assert!(
                status.success(),
                "graspx {args:?} failed ({status}):\n{}{}",
                String::from_utf8_lossy(&output.stdout),
                String::from_utf8_lossy(&output.stderr)
            );
            return started.elapsed();
        }
        if started.elapsed() > TIMEOUT {
            let _ = child.kill();
            panic!(
                "graspx {args:?} did not finish within {TIMEOUT:?} (is the Slurm node idle? see `sinfo`, `squeue`)"
            );
        }
        std::thread::sleep(Duration::from_millis(200));
    }
}

fn published(dir: &Path, file: &str) -> Vec<u8> {
    std::fs::read(dir.join("out").join(file))
        .unwrap_or_else(|e| panic!("{file} in {}: {e}", dir.display()))
}

#[test]
fn a_four_task_job_array_merges_to_the_single_machine_bytes() {
    if let Err(why) = slurm_available() {
        assert!(
            std::env::var("GRASPX_REQUIRE_SLURM").as_deref() != Ok("1"),
            "GRASPX_REQUIRE_SLURM=1 but Slurm is not usable: {why}"
        );
        println!("SKIPPED: Slurm is not available here: {why}");
        return;
    }
    let local = tempfile::tempdir().unwrap();
    let cluster = tempfile::tempdir().unwrap();
    for dir in [local.path(), cluster.path()] {
        std::fs::write(dir.join("m.toml"), MANIFEST).unwrap();
    }
    let local_time = graspx(
        local.path(),
        &["run", "m.toml", "--until", "extract", "--jobs", "2"],
    );
    let cluster_time = graspx(
        cluster.path(),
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
        cluster_time.as_secs_f64()
    );
    let markers = std::fs::read_dir(cluster.path().join("out/cluster/slurm/logs"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .starts_with("simulate-")
        })
        .count();
    assert_eq!(markers, 4, "expected one log per array task");
    for file in ["episodes.parquet", "metrics.parquet"] {
        assert_eq!(
            published(local.path(), file),
            published(cluster.path(), file),
            "{file} differs"
        );
    }
}
