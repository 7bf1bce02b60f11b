//! Exit codes: 2 for bad input (options, stage names, shards, manifests), 1 for a run that
//! failed (here: an output directory another run holds).

use graspx::engine::OutputLock;

mod support;
use support::graspx_exits;

const MANIFEST: &str = "[experiment]\nname = \"codes\"\noutput = \"out\"\n";

#[test]
fn bad_input_exits_2_and_a_failed_run_1() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("m.toml"), MANIFEST).unwrap();
    graspx_exits(
        d,
        &["run", "m.toml", "--until", "simlate"],
        2,
        "did you mean 'simulate'",
    );
    graspx_exits(
        d,
        &["run", "m.toml", "--until", "extract", "--force", "evaluate"],
        2,
        "--force evaluate comes after --until extract",
    );
    graspx_exits(d, &["run", "m.toml", "--bogus"], 2, "unexpected argument");
    graspx_exits(d, &["run", "m.toml", "--shard", "4/4"], 2, "expected I/N");
    graspx_exits(
        d,
        &["run", "m.toml", "--shard", "0/2", "--until", "simulate"],
        2,
        "drop --until/--force",
    );
    graspx_exits(d, &["run", "missing.toml"], 2, "cannot read the manifest");
    graspx_exits(d, &["merge", "m.toml"], 2, "nothing to merge");
    assert!(!d.join("out/episodes.parquet").exists());

    let held = OutputLock::acquire(&d.join("out")).unwrap();
    graspx_exits(d, &["run", "m.toml"], 1, "is in use by another graspx run");
    drop(held);
}

/// The README's exit-code table: every command exits 2 on a bad input. Each subcommand clap
/// knows must have a case here, so a new command cannot go unchecked.
#[test]
fn every_command_exits_2_on_a_bad_input() {
    use clap::CommandFactory;
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("m.toml"), MANIFEST).unwrap();
    std::fs::write(d.join("bad.toml"), "[experiment]\nname = 3\n").unwrap();
    std::fs::write(d.join("t.csv"), "a,ok\n1.0,true\n").unwrap();
    std::fs::write(d.join("model.json"), "{\"columns\": []}").unwrap();
    let cases: &[(&str, &[&str], &str)] = &[
        ("run", &["run", "bad.toml"], "bad.toml"),
        ("merge", &["merge", "bad.toml"], "bad.toml"),
        (
            "submit",
            &["submit", "slurm", "m.toml", "--shards", "0"],
            "--shards 0",
        ),
        (
            "status",
            &["status", "missing.toml"],
            "cannot read the manifest",
        ),
        ("clean", &["clean", "bad.toml"], "bad.toml"),
        ("gc", &["gc", "missing.toml"], "cannot read the manifest"),
        ("validate", &["validate", "bad.toml"], "bad.toml"),
        ("schema", &["schema", "--bogus"], "unexpected argument"),
        ("scene", &["scene", "--shape", "cube"], "invalid value"),
        (
            "train",
            &[
                "train", "--input", "t.csv", "--label", "nope", "--output", "o.json",
            ],
            "nope",
        ),
        (
            "predict",
            &["predict", "--model", "model.json", "--input", "t.csv"],
            "model.json",
        ),
        (
            "export",
            &["export", "--model", "missing.json", "--output", "o.onnx"],
            "missing.json",
        ),
        (
            "render",
            &[
                "render",
                "bad.toml",
                "--shape",
                "box",
                "--size",
                "large",
                "--orientation",
                "normal",
                "--attempt",
                "0",
                "--output",
                "a.png",
            ],
            "bad.toml",
        ),
        ("completions", &["completions", "nosh"], "invalid value"),
    ];
    let names: Vec<String> = graspx::cli::Cli::command()
        .get_subcommands()
        .map(|c| c.get_name().to_owned())
        .filter(|name| name != "help")
        .collect();
    for name in &names {
        assert!(
            cases.iter().any(|(case, _, _)| case == name),
            "no bad-input case for `graspx {name}`"
        );
    }
    for (_, args, says) in cases {
        graspx_exits(d, args, 2, says);
    }
    assert!(!d.join("o.json").exists() && !d.join("o.onnx").exists());
}
