//! What a command does with the files a user names, and with numbers too large to be meant
//! (issue 23, items 4, 5, 9 and 11): outputs that are inputs, FIFOs or folders are refused
//! and symlinks written through; `--jobs` and shard counts are bounded; manifests, models and
//! tables are read only from regular files; messages name what they should; `--version`,
//! `run --help` and `completions` say what a user looks for. Every bad file is made here.

use std::path::{Path, PathBuf};
use std::process::Command;

mod support;
use support::{graspx, graspx_exits};

/// A table with columns a, b and label `ok`, and a model trained on it.
fn table_and_model(dir: &Path) -> (PathBuf, PathBuf) {
    let mut csv = String::from("a,b,ok\n");
    for i in 0..40 {
        csv.push_str(&format!("{}.5,{}.25,{}\n", i, 40 - i, i % 3 == 0));
    }
    let table = dir.join("t.csv");
    std::fs::write(&table, csv).unwrap();
    let model = dir.join("m.json");
    graspx_exits(
        dir,
        &[
            "train", "--input", "t.csv", "--label", "ok", "--trees", "3", "--output", "m.json",
        ],
        0,
        "trained 3 trees",
    );
    (table, model)
}

fn mkfifo(path: &Path) {
    let status = Command::new("mkfifo").arg(path).status().unwrap();
    assert!(status.success());
}

#[test]
fn an_output_that_is_an_input_or_not_a_regular_file_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (table, model) = table_and_model(d);
    let model_bytes = std::fs::read(&model).unwrap();
    let table_bytes = std::fs::read(&table).unwrap();

    graspx_exits(
        d,
        &["export", "--model", "m.json", "--output", "m.json"],
        2,
        "is the input --model m.json",
    );
    assert_eq!(
        std::fs::read(&model).unwrap(),
        model_bytes,
        "the model survives"
    );
    graspx_exits(
        d,
        &[
            "predict", "--model", "m.json", "--input", "t.csv", "--output", "t.csv",
        ],
        2,
        "is the input --input t.csv",
    );
    assert_eq!(
        std::fs::read(&table).unwrap(),
        table_bytes,
        "the table survives"
    );
    // A hard link is the same file under another name.
    std::fs::hard_link(&table, d.join("same.csv")).unwrap();
    graspx_exits(
        d,
        &[
            "predict", "--model", "m.json", "--input", "t.csv", "--output", "same.csv",
        ],
        2,
        "is the input --input t.csv",
    );
    graspx_exits(
        d,
        &[
            "train", "--input", "t.csv", "--label", "ok", "--output", "t.csv",
        ],
        2,
        "is the input --input t.csv",
    );

    mkfifo(&d.join("pipe.onnx"));
    graspx_exits(
        d,
        &["export", "--model", "m.json", "--output", "pipe.onnx"],
        2,
        "is a FIFO (named pipe); graspx replaces only regular files",
    );
    std::fs::create_dir(d.join("folder.csv")).unwrap();
    graspx_exits(
        d,
        &[
            "predict",
            "--model",
            "m.json",
            "--input",
            "t.csv",
            "--output",
            "folder.csv",
        ],
        2,
        "is a directory",
    );
}

#[cfg(unix)]
#[test]
fn a_symlink_is_written_through_and_a_new_folder_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    table_and_model(d);
    std::fs::write(d.join("target.csv"), "old\n").unwrap();
    std::os::unix::fs::symlink("target.csv", d.join("link.csv")).unwrap();
    graspx_exits(
        d,
        &[
            "predict", "--model", "m.json", "--input", "t.csv", "--output", "link.csv",
        ],
        0,
        "a link; wrote its target",
    );
    assert!(
        std::fs::symlink_metadata(d.join("link.csv"))
            .unwrap()
            .file_type()
            .is_symlink(),
        "the link stays"
    );
    let written = std::fs::read_to_string(d.join("target.csv")).unwrap();
    assert!(written.starts_with("probability\n"), "{written}");
    assert_eq!(written.lines().count(), 41);

    std::os::unix::fs::symlink("nowhere.csv", d.join("dangling.csv")).unwrap();
    graspx_exits(
        d,
        &[
            "predict",
            "--model",
            "m.json",
            "--input",
            "t.csv",
            "--output",
            "dangling.csv",
        ],
        2,
        "a symbolic link to nothing",
    );

    graspx_exits(
        d,
        &["export", "--model", "m.json", "--output", "new/sub/m.onnx"],
        0,
        "(created the folder new/sub)",
    );
    assert!(d.join("new/sub/m.onnx").is_file());
}

#[test]
fn jobs_shards_and_unbounded_inputs_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("m.toml"),
        "[experiment]\nname = \"bounds\"\noutput = \"out\"\n",
    )
    .unwrap();
    let cores = std::thread::available_parallelism().unwrap().get();
    let limit = (4 * cores).to_string();
    let above = (4 * cores + 1).to_string();
    graspx_exits(
        d,
        &["run", "m.toml", "--jobs", "100000"],
        2,
        &format!("give at most {limit}"),
    );
    graspx_exits(d, &["merge", "m.toml", "--jobs", &above], 2, "4 per core");
    graspx_exits(
        d,
        &[
            "train",
            "--input",
            "t.csv",
            "--label",
            "ok",
            "--threads",
            &above,
            "--output",
            "x",
        ],
        2,
        "4 per core",
    );
    graspx_exits(
        d,
        &["run", "m.toml", "--shard", "0/1000000000000"],
        2,
        "more than the 9999",
    );
    graspx_exits(
        d,
        &["submit", "slurm", "m.toml", "--shards", "1000000"],
        2,
        "give 1 to 9999",
    );
    assert!(!d.join("out").exists(), "nothing ran");

    graspx_exits(d, &["validate", "/dev/zero"], 2, "a character device");
    mkfifo(&d.join("fifo.toml"));
    graspx_exits(d, &["validate", "fifo.toml"], 2, "a FIFO (named pipe)");
    graspx_exits(d, &["status", "."], 2, "a directory");
    let big = format!("# {}\n", "x".repeat(1 << 20));
    std::fs::write(d.join("big.toml"), big).unwrap();
    graspx_exits(
        d,
        &["validate", "big.toml"],
        2,
        "more than the 1048576 bytes",
    );

    table_and_model(d);
    mkfifo(&d.join("fifo.csv"));
    graspx_exits(
        d,
        &["predict", "--model", "m.json", "--input", "fifo.csv"],
        2,
        "a FIFO",
    );
    mkfifo(&d.join("fifo.json"));
    graspx_exits(
        d,
        &["predict", "--model", "fifo.json", "--input", "t.csv"],
        2,
        "a FIFO",
    );
}

#[test]
fn model_and_table_messages_say_what_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    table_and_model(d);
    graspx_exits(
        d,
        &["export", "--model", "m.json", "--output", "m.onnx"],
        0,
        "wrote m.onnx",
    );
    // An ONNX file given as the model: not "cannot read the table".
    let stderr = graspx_exits(
        d,
        &["export", "--model", "m.onnx", "--output", "again.onnx"],
        2,
        "not JSON",
    );
    assert!(!stderr.contains("table"), "{stderr}");
    assert!(stderr.contains("an .onnx file is an export"), "{stderr}");
    // A model of the wrong shape: the message names the field, not the end of the file.
    let model: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("m.json")).unwrap()).unwrap();
    let mut broken = model.clone();
    broken["columns"] = serde_json::json!(5);
    std::fs::write(d.join("broken.json"), serde_json::to_vec(&broken).unwrap()).unwrap();
    let stderr = graspx_exits(
        d,
        &["predict", "--model", "broken.json", "--input", "t.csv"],
        2,
        "invalid type: integer `5`",
    );
    assert!(!stderr.contains(" line "), "{stderr}");

    // A table without the model's column, and 30 others: a few names and a count.
    let mut header: Vec<String> = (0..30).map(|i| format!("x{i:02}")).collect();
    header.push("a".into());
    let mut csv = header.join(",");
    csv.push('\n');
    csv.push_str(&vec!["1.0"; 31].join(","));
    csv.push('\n');
    std::fs::write(d.join("wide.csv"), csv).unwrap();
    let stderr = graspx_exits(
        d,
        &["predict", "--model", "m.json", "--input", "wide.csv"],
        2,
        "column `b` is missing",
    );
    assert!(stderr.contains("… and 19 more"), "{stderr}");
    assert!(!stderr.contains("x29"), "{stderr}");
}

#[test]
fn version_help_and_completions_say_what_a_user_looks_for() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let version = String::from_utf8(graspx(d, &["--version"]).stdout).unwrap();
    assert!(version.contains("(commit "), "{version}");
    assert!(version.contains("MuJoCo 3.17.0"), "{version}");
    let help = String::from_utf8(graspx(d, &["run", "--help"]).stdout).unwrap();
    for stage in graspx::engine::StageId::ALL {
        assert!(
            help.contains(&format!("\n  {} ", stage.name())),
            "run --help lists {stage}: {help}"
        );
    }
    let output = graspx(d, &["completions", "bash"]);
    assert!(output.status.success());
    let script = String::from_utf8(output.stdout).unwrap();
    assert!(script.contains("_graspx()"), "a bash completion function");
    assert!(
        script.contains("--until"),
        "{}",
        &script[..200.min(script.len())]
    );
    graspx_exits(d, &["completions", "tcsh"], 2, "invalid value");
}
