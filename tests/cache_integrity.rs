//! The issue's damaged cache, through the `graspx` binary: after a run, the stored
//! `metrics.parquet` is truncated to 100 bytes. `graspx status` reports the stage corrupt,
//! naming the file; the next run warns, naming it, recomputes the stage instead of publishing
//! the damaged file, and publishes the same bytes as before.

use std::path::{Path, PathBuf};

mod support;
use support::graspx_ok;

const MANIFEST: &str = r#"
[experiment]
name = "damaged"
seed = 13
output = "out"

[simulate]
shapes = ["box", "cylinder"]
sizes = ["medium"]
orientations = ["normal", "rotated"]
attempts_per_configuration = 3
"#;

/// The one stored `metrics.parquet` under `.cache/extract/<key>/`.
fn stored_metrics(out: &Path) -> PathBuf {
    let entries: Vec<PathBuf> = std::fs::read_dir(out.join(".cache/extract"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("metrics.parquet").is_file())
        .collect();
    assert_eq!(entries.len(), 1, "{entries:?}");
    entries[0].join("metrics.parquet")
}

#[test]
fn a_truncated_cached_file_is_reported_and_recomputed_never_published() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.toml"), MANIFEST).unwrap();
    let run = ["run", "m.toml", "--until", "extract", "--jobs", "2"];
    graspx_ok(dir.path(), &run);
    let out = dir.path().join("out");
    let original = std::fs::read(out.join("metrics.parquet")).unwrap();

    let stored = stored_metrics(&out);
    let mut permissions = std::fs::metadata(&stored).unwrap().permissions();
    #[allow(clippy::permissions_set_readonly_false)]
    permissions.set_readonly(false);
    std::fs::set_permissions(&stored, permissions).unwrap();
    std::fs::OpenOptions::new()
        .write(true)
        .open(&stored)
        .unwrap()
        .set_len(100)
        .unwrap();

    let status = String::from_utf8(graspx_ok(dir.path(), &["status", "m.toml"]).stdout).unwrap();
    let extract = status
        .lines()
        .find(|l| l.starts_with("extract"))
        .unwrap_or_else(|| panic!("no extract line in {status}"));
    let named = &stored;
    assert!(
        extract.contains("corrupt (")
            && extract.contains(&format!("{} is 100 bytes", named.display())),
        "{status}"
    );
    assert!(
        status
            .lines()
            .any(|l| l.starts_with("simulate") && l.ends_with("fresh"))
    );

    // Warnings go to stderr, the run's summary (one line per stage) to stdout.
    let output = graspx_ok(dir.path(), &run);
    let log =
        String::from_utf8(output.stderr).unwrap() + &String::from_utf8(output.stdout).unwrap();
    assert!(
        log.contains(&format!(
            "warning: extract: the stored run is damaged: {} is 100 bytes",
            named.display()
        )),
        "{log}"
    );
    assert!(
        log.lines()
            .any(|l| l.starts_with("extract") && l.contains("its stored run was damaged")),
        "{log}"
    );
    assert!(
        log.lines()
            .any(|l| l.starts_with("simulate") && l.contains("cached"))
    );
    assert_eq!(
        std::fs::read(out.join("metrics.parquet")).unwrap(),
        original
    );
    assert_eq!(std::fs::read(&stored).unwrap(), original);
}

#[test]
fn a_removed_or_rewritten_cached_file_is_reported_and_recomputed_to_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.toml"), MANIFEST).unwrap();
    let run = ["run", "m.toml", "--until", "extract", "--jobs", "2"];
    graspx_ok(dir.path(), &run);
    let out = dir.path().join("out");
    let original = std::fs::read(out.join("metrics.parquet")).unwrap();
    for damage in ["removed", "rewritten"] {
        let stored = stored_metrics(&out);
        let mut permissions = std::fs::metadata(&stored).unwrap().permissions();
        #[allow(clippy::permissions_set_readonly_false)]
        permissions.set_readonly(false);
        std::fs::set_permissions(&stored, permissions).unwrap();
        // The published hard link shares the stored bytes: unlink it first so the damage stays
        // in the cache.
        std::fs::remove_file(out.join("metrics.parquet")).unwrap();
        if damage == "removed" {
            std::fs::remove_file(&stored).unwrap();
        } else {
            // Same size, one byte changed: only the hash can tell.
            let mut bytes = std::fs::read(&stored).unwrap();
            let middle = bytes.len() / 2;
            bytes[middle] ^= 0xff;
            std::fs::remove_file(&stored).unwrap();
            std::fs::write(&stored, &bytes).unwrap();
        }
        let status =
            String::from_utf8(graspx_ok(dir.path(), &["status", "m.toml"]).stdout).unwrap();
        let extract = status
            .lines()
            .find(|l| l.starts_with("extract"))
            .unwrap_or_else(|| panic!("no extract line in {status}"));
        assert!(
            extract.contains("corrupt (") && extract.contains(&stored.display().to_string()),
            "{damage}: {status}"
        );
        let log = String::from_utf8(graspx_ok(dir.path(), &run).stderr).unwrap();
        assert!(
            log.contains("the stored run is damaged") && log.contains("metrics.parquet"),
            "{damage}: {log}"
        );
        assert_eq!(
            std::fs::read(out.join("metrics.parquet")).unwrap(),
            original,
            "{damage}"
        );
    }
}
