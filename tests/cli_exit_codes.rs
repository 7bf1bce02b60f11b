//! Exit codes: 2 for bad input (options, stage names, shards, manifests), 1 for a run that
//! failed (here: an output directory another run holds).

use std::path::Path;
use std::process::{Command, Output};

use graspx::engine::OutputLock;

const MANIFEST: &str = "[experiment]\nname = \"codes\"\noutput = \"out\"\n";

fn graspx(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_graspx"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn assert_exit(dir: &Path, args: &[&str], code: i32, says: &str) {
    let output = graspx(dir, args);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(
        output.status.code(),
        Some(code),
        "graspx {args:?}: {stderr}"
    );
    assert!(stderr.contains(says), "graspx {args:?}: {stderr}");
}

#[test]
fn bad_input_exits_2_and_a_failed_run_1() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("m.toml"), MANIFEST).unwrap();
    assert_exit(
        d,
        &["run", "m.toml", "--until", "simlate"],
        2,
        "did you mean 'simulate'",
    );
    assert_exit(
        d,
        &["run", "m.toml", "--until", "extract", "--force", "evaluate"],
        2,
        "--force evaluate comes after --until extract",
    );
    assert_exit(d, &["run", "m.toml", "--bogus"], 2, "unexpected argument");
    assert_exit(d, &["run", "m.toml", "--shard", "4/4"], 2, "expected I/N");
    assert_exit(
        d,
        &["run", "m.toml", "--shard", "0/2", "--until", "simulate"],
        2,
        "drop --until/--force",
    );
    assert_exit(d, &["run", "missing.toml"], 2, "cannot read the manifest");
    assert_exit(d, &["merge", "m.toml"], 2, "nothing to merge");
    assert!(!d.join("out/episodes.parquet").exists());

    let held = OutputLock::acquire(&d.join("out")).unwrap();
    assert_exit(d, &["run", "m.toml"], 1, "is in use by another graspx run");
    drop(held);
}
