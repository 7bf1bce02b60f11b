//! Issue 23, items 2, 3, 6, 7 and 8, each reproduced on generated tables and manifests:
//!
//! - 2: every data file a manifest names is opened and checked by `graspx validate` and before
//!   `graspx run` starts a stage; each fault exits 2 naming the manifest's line and key and the
//!   data file's line (as an editor counts it, quoted newlines included);
//! - 3: a table naming a column twice is refused (CSV and Parquet; replay, external, predict);
//! - 6: replay rows need a whole-number trial and an object within the hand's reach, and may
//!   all have one outcome;
//! - 7: a manifest's paths resolve from its project root, whatever the working directory;
//! - 8: `train` takes Float64 columns by default and says which, leaving out integer ids.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow::array::{ArrayRef, Float64Array, RecordBatch};
use arrow::datatypes::{DataType, Field, Schema};
use graspx::classifier::FeatureTable;
use graspx::engine::parquet_io::write_parquet_atomic;
use graspx::evaluate::replays::replay_table;
use graspx::manifest::{Manifest, PROJECT_MARKER};
use graspx::simulate::replay::{ReplayOutcome, read_start_poses};
use graspx::vocabulary::{Shape, Size};

mod support;
use support::{graspx, graspx_exits};

/// A project folder (marked as the root) with `data/` and `experiments/`.
fn project() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let root = std::fs::canonicalize(dir.path()).unwrap();
    std::fs::create_dir_all(root.join("data")).unwrap();
    std::fs::create_dir_all(root.join("experiments")).unwrap();
    std::fs::write(root.join(PROJECT_MARKER), "").unwrap();
    (dir, root)
}

/// Writes `experiments/m.toml` naming `external` (line 5) and returns its path.
fn external_manifest(root: &Path, external: &str) -> PathBuf {
    let path = root.join("experiments/m.toml");
    let text = format!(
        "[experiment]\nname = \"checks\"\n\n[evaluate]\nexternal_dataset = \"{external}\"\n"
    );
    std::fs::write(&path, text).unwrap();
    path
}

/// Writes `experiments/r.toml` replaying `data/poses.csv` (the key on line 5).
fn replay_manifest(root: &Path) -> PathBuf {
    let path = root.join("experiments/r.toml");
    let text = "[experiment]\nname = \"replays\"\n\n[simulate.replay]\ndataset = \"data/poses.csv\"\nfilter = { moment = \"pre\" }\n";
    std::fs::write(&path, text).unwrap();
    path
}

const EXTERNAL: &str = "shape,size,success,obj_pos.x,obj_pos.y\n\
    box,large,true,0.01,0.08\n\
    box,large,false,0.02,0.09\n";

const POSES: &str = "moment,shape,size,orientation,trial,success,obj_pos.x,obj_pos.y\n\
    pre,box,large,normal,0,true,0.0,0.08\n\
    pre,box,large,normal,1,false,0.01,0.06\n";

#[test]
fn every_data_file_fault_exits_2_before_any_stage_naming_both_files_lines() {
    let (_dir, root) = project();
    let manifest = external_manifest(&root, "data/ext.csv");
    let m = manifest.to_str().unwrap();
    let data = root.join("data/ext.csv");

    // The committed code accepted this manifest: the file is missing.
    let error = graspx_exits(&root, &["validate", m], 2, "");
    assert!(
        error.contains("m.toml:5:") && error.contains("(key evaluate.external_dataset)"),
        "{error}"
    );
    assert!(error.contains("project root"), "{error}");
    // `run` stops before the first stage: nothing is written.
    graspx_exits(&root, &["run", m], 2, "");
    assert!(!root.join("results/checks").exists());

    std::fs::write(&data, EXTERNAL).unwrap();
    graspx_exits(&root, &["validate", m], 0, "");

    // (file content, what the message says, the data file's line)
    let cases: [(&str, &str, Option<usize>); 8] = [
        ("", "", None),
        ("shape,size,success,obj_pos.x\n", "", None),
        (
            "shape,size,succes,obj_pos.x\nbox,large,true,0.1\nbox,large,false,0.2\n",
            "`success` is missing",
            Some(1),
        ),
        (
            "shape,size,success,obj_pos.x\nbox,large,true,0.1\nbox,large,false,abc\n",
            "`abc` is not a number",
            Some(3),
        ),
        (
            "shape,size,success,obj_pos.x\nbox,large,true,0.1\nbox,large,false,NaN\n",
            "not a finite number",
            Some(3),
        ),
        (
            "shape,size,success,obj_pos.x\nbox,large,true,inf\nbox,large,false,0.2\n",
            "not a finite number",
            Some(2),
        ),
        (
            "shape,size,success,obj_pos.x,obj_pos.y\nbox,large,true,0.1,\nbox,large,false,0.2,0.3\n",
            "`obj_pos.y` is empty in 1 of the 2",
            Some(2),
        ),
        (
            "shape,size,success,obj_pos.x\nbox,large,true,0.1\n",
            "both outcomes",
            None,
        ),
    ];
    for (text, says, line) in cases {
        std::fs::write(&data, text).unwrap();
        let error = graspx_exits(&root, &["validate", m], 2, "");
        assert!(error.contains("(key evaluate.external_dataset)"), "{error}");
        assert!(error.contains(says), "{text:?}: {error}");
        if let Some(line) = line {
            assert!(error.contains(&format!("found: line {line}: ")), "{error}");
        }
    }
    // Lines as an editor counts them: a quoted cell spanning two lines moves the next row down.
    std::fs::write(
        &data,
        "note,shape,size,success,obj_pos.x\n\"two\nlines\",box,large,true,0.1\n,box,large,false,x\n",
    )
    .unwrap();
    let error = graspx_exits(&root, &["run", m], 2, "");
    assert!(error.contains("found: line 4: "), "{error}");
    assert!(error.contains("row 2"), "{error}");

    // A CSV named .parquet.
    std::fs::write(root.join("data/ext.parquet"), EXTERNAL).unwrap();
    let manifest = external_manifest(&root, "data/ext.parquet");
    let error = graspx_exits(&root, &["validate", manifest.to_str().unwrap()], 2, "");
    assert!(error.contains("ext.parquet"), "{error}");

    // The replay dataset is checked the same way, before the simulation that used to come first.
    let replay = replay_manifest(&root);
    let error = graspx_exits(&root, &["run", replay.to_str().unwrap()], 2, "");
    assert!(
        error.contains("r.toml:5:") && error.contains("(key simulate.replay.dataset)"),
        "{error}"
    );
    assert!(!root.join("results/replays").exists());
}

#[test]
fn a_column_named_twice_is_refused_in_csv_and_parquet_tables() {
    let (_dir, root) = project();
    let manifest = external_manifest(&root, "data/ext.csv");
    let m = manifest.to_str().unwrap();
    std::fs::write(
        root.join("data/ext.csv"),
        "shape,size,success,obj_pos.x,obj_pos.y,obj_pos.x\nbox,large,true,0.9,0.08,0.01\nbox,large,false,0.8,0.09,0.02\n",
    )
    .unwrap();
    let error = graspx_exits(&root, &["validate", m], 2, "");
    assert!(
        error.contains("names column `obj_pos.x` twice (columns 4 and 6)"),
        "{error}"
    );
    assert!(error.contains("found: line 1: "), "{error}");

    let replay = replay_manifest(&root);
    std::fs::write(
        root.join("data/poses.csv"),
        POSES.replace("obj_pos.y\n", "trial\n"),
    )
    .unwrap();
    let error = graspx_exits(&root, &["validate", replay.to_str().unwrap()], 2, "");
    assert!(error.contains("names column `trial` twice"), "{error}");

    // predict: the first copy of `a` used to be read, whatever the second held.
    let train = root.join("data/train.csv");
    let mut text = String::from("a,b,ok\n");
    for i in 0..40 {
        let a = (i % 10) as f64 / 10.0;
        let b = (i / 10) as f64 / 4.0;
        text.push_str(&format!("{a},{b},{}\n", a + b > 0.8));
    }
    std::fs::write(&train, text).unwrap();
    let model = root.join("model.json");
    let (train, model) = (train.to_str().unwrap(), model.to_str().unwrap());
    graspx_exits(
        &root,
        &[
            "train", "--input", train, "--label", "ok", "--output", model,
        ],
        0,
        "",
    );
    let twice = root.join("data/twice.csv");
    std::fs::write(&twice, "a,b,a\n0.1,0.2,0.9\n").unwrap();
    let error = graspx_exits(
        &root,
        &[
            "predict",
            "--model",
            model,
            "--input",
            twice.to_str().unwrap(),
        ],
        2,
        "",
    );
    assert!(error.contains("names column `a` twice"), "{error}");

    let column = |values: Vec<f64>| Arc::new(Float64Array::from(values)) as ArrayRef;
    let field = |name: &str| Field::new(name, DataType::Float64, false);
    let schema = Arc::new(Schema::new(vec![field("a"), field("b"), field("a")]));
    let batch = RecordBatch::try_new(
        Arc::clone(&schema),
        vec![column(vec![0.1]), column(vec![0.2]), column(vec![0.9])],
    )
    .unwrap();
    let parquet = root.join("data/twice.parquet");
    write_parquet_atomic(&parquet, &schema, &[batch]).unwrap();
    let error = graspx_exits(
        &root,
        &[
            "predict",
            "--model",
            model,
            "--input",
            parquet.to_str().unwrap(),
        ],
        2,
        "",
    );
    assert!(error.contains("names column `a` twice"), "{error}");
}

#[test]
fn replay_rows_need_whole_trials_and_reachable_objects_and_may_share_one_outcome() {
    let (_dir, root) = project();
    let replay = replay_manifest(&root);
    let r = replay.to_str().unwrap();
    let poses = root.join("data/poses.csv");

    std::fs::write(&poses, POSES.replace(",1,false,", ",two,false,")).unwrap();
    let error = graspx_exits(&root, &["validate", r], 2, "");
    assert!(
        error.contains("found: line 3: ") && error.contains("`two` is not a trial number"),
        "{error}"
    );

    // 5 m ahead: millimetres written as metres would put it there.
    std::fs::write(&poses, POSES.replace("0.01,0.06", "0.01,5.0")).unwrap();
    let error = graspx_exits(&root, &["validate", r], 2, "");
    assert!(
        error.contains("found: line 3: ") && error.contains("out of the hand's reach"),
        "{error}"
    );

    // Only successes, and one row: a fair question for a replay (refused before).
    let successes = POSES.replace(",1,false,", ",1,true,");
    std::fs::write(&poses, &successes).unwrap();
    graspx_exits(&root, &["validate", r], 0, "");
    let one_row: String = POSES.lines().take(2).map(|l| format!("{l}\n")).collect();
    std::fs::write(&poses, &one_row).unwrap();
    let manifest = Manifest::load(&replay).unwrap();
    let read = read_start_poses(&poses, &manifest.simulate.replay).unwrap();
    assert_eq!(read.len(), 1);
    assert_eq!(read[0].trial, 0);

    let outcome = |real: bool, ours: bool| ReplayOutcome {
        shape: Shape::Box,
        size: Size::Large,
        real_success: real,
        reference_success: None,
        success: ours,
        back_off: 0.0,
    };
    let (_, all) = replay_table(&[outcome(true, true), outcome(true, false)], 0.3);
    assert_eq!((all.replayed, all.agree_with_real), (2, 1));
}

#[test]
fn paths_resolve_from_the_project_root_in_any_working_directory() {
    let (_dir, root) = project();
    std::fs::write(root.join("data/ext.csv"), EXTERNAL).unwrap();
    let manifest = external_manifest(&root, "data/ext.csv");
    let m = manifest.to_str().unwrap();
    // A published run whose store is gone: `status` finds it only in the right folder.
    let results = root.join("results/checks");
    std::fs::create_dir_all(&results).unwrap();
    let key = "ab".repeat(32);
    std::fs::write(
        results.join("state.json"),
        format!("{{\"stages\": {{\"simulate\": {{\"key\": \"{key}\", \"files\": []}}}}}}"),
    )
    .unwrap();
    // The committed code looked for data/ext.csv and results/ under the current directory.
    let experiments = root.join("experiments");
    for cwd in [Path::new("/"), experiments.as_path(), root.as_path()] {
        graspx_exits(cwd, &["validate", m], 0, "");
        let output = graspx(cwd, &["status", m]);
        let status = String::from_utf8_lossy(&output.stdout);
        let simulate = status.lines().find(|l| l.starts_with("simulate")).unwrap();
        assert!(!simulate.ends_with("missing"), "from {cwd:?}: {status}");
    }
    assert_eq!(
        Manifest::load(&manifest).unwrap().output_dir(),
        root.join("results/checks")
    );

    // Without a marker the manifest's own folder is the root.
    std::fs::remove_file(root.join(PROJECT_MARKER)).unwrap();
    let error = graspx_exits(Path::new("/"), &["validate", m], 2, "");
    assert!(
        error.contains(&format!(
            "project root, {}",
            root.join("experiments").display()
        )),
        "{error}"
    );

    // The repository's own manifests, real data included, pass from anywhere.
    let repository = Path::new(env!("CARGO_MANIFEST_DIR"));
    let paper = repository.join("experiments/paper.toml");
    graspx_exits(
        Path::new("/"),
        &["validate", paper.to_str().unwrap()],
        0,
        "",
    );
}

#[test]
fn train_takes_float64_columns_by_default_and_names_the_integers_it_left_out() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("t.csv");
    let mut text = String::from("trial,a,b,ok\n");
    for i in 0..30 {
        let a = (i % 7) as f64 / 7.0 + 0.01;
        text.push_str(&format!("{i},{a},{},{}\n", 1.0 - a, a > 0.5));
    }
    std::fs::write(&input, text).unwrap();
    let table = FeatureTable::read(&input, None, Some("ok")).unwrap();
    assert_eq!(table.columns, ["a", "b"], "the id `trial` is no feature");
    assert_eq!(table.integers_left_out, ["trial"]);
    let named = ["trial".to_owned(), "a".to_owned()];
    let table = FeatureTable::read(&input, Some(&named), Some("ok")).unwrap();
    assert_eq!(table.columns, named, "named, an integer column is used");

    let model = dir.path().join("m.json");
    let error = graspx_exits(
        dir.path(),
        &[
            "train",
            "--input",
            input.to_str().unwrap(),
            "--label",
            "ok",
            "--output",
            model.to_str().unwrap(),
        ],
        0,
        "",
    );
    assert!(
        error.contains("features (every Float64 column): a, b"),
        "{error}"
    );
    assert!(
        error.contains("with --features to use them): trial"),
        "{error}"
    );
}
