//! Figure 7 end to end on the smoke experiment with an `[evaluate] external_dataset`.
//!
//! - A CSV of the smoke experiment's own attempts (every column present): the stage trains
//!   classifiers at every noise level and scores them on it; every accuracy and AUC in
//!   summary.json is recomputed here from external_predictions.parquet; the file's blake3 is in
//!   the key, so editing it re-runs evaluate alone; a bad cell fails with its column and row.
//! - The authors' real-robot grasps (experiments/real-robot/): a column-level feature set is
//!   trained on exactly the columns the 80 real grasps hold, the others are named as dropped,
//!   `obj_size` is filled from the simulated objects or dropped, a set with no measured column
//!   is an error, and a fallback feature set is labelled with the set actually used.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use arrow::array::{Array, BooleanArray, Float64Array, StringArray, UInt32Array, UInt64Array};
use graspx::dataset::MetricsTable;
use graspx::engine::parquet_io::read_parquet;
use graspx::engine::{ProgressFactory, RunOptions, StageId};
use graspx::manifest::Manifest;
use graspx::pipeline;
use graspx::vocabulary::registry::MetricGroup;
use serde_json::Value;

fn smoke() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/smoke.toml"))
        .unwrap()
}

fn manifest(dataset: &Path) -> Manifest {
    let text = format!(
        "{}\n[evaluate]\nexternal_dataset = {:?}\n",
        smoke(),
        dataset.display().to_string()
    );
    Manifest::from_str(&text, "smoke+external.toml").unwrap()
}

fn run(
    manifest: &Manifest,
    base: &Path,
    until: Option<StageId>,
) -> anyhow::Result<graspx::engine::RunReport> {
    let pipeline = pipeline::pipeline(manifest, base, ProgressFactory::silent())?;
    Ok(pipeline.run(&RunOptions {
        until,
        force: vec![],
        jobs: 2,
    })?)
}

fn summary(output: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(output.join("summary.json")).unwrap()).unwrap()
}

/// Every `step`-th attempt of the metrics table as CSV: all metric columns and `success`.
fn sample_csv(table: &MetricsTable, step: usize) -> String {
    let mut csv: Vec<&str> = table.columns.iter().map(|c| c.name).collect();
    csv.push("success");
    let mut text = csv.join(",") + "\n";
    for row in (0..table.labels.len()).step_by(step) {
        let values: Vec<String> = table
            .features
            .row(row)
            .iter()
            .map(|v| format!("{v}"))
            .collect();
        let _ = writeln!(text, "{},{}", values.join(","), table.labels[row]);
    }
    text
}

/// Rank-sum AUC with ties counted half: the definition, computed independently of graspx.
fn auc(scores: &[(f64, bool)]) -> f64 {
    let positives: Vec<f64> = scores.iter().filter(|s| s.1).map(|s| s.0).collect();
    let negatives: Vec<f64> = scores.iter().filter(|s| !s.1).map(|s| s.0).collect();
    let mut wins = 0.0;
    for p in &positives {
        for n in &negatives {
            wins += if p > n {
                1.0
            } else if p == n {
                0.5
            } else {
                0.0
            };
        }
    }
    wins / (positives.len() * negatives.len()) as f64
}

/// (feature set, level) → per repeat: (row, success, p, predicted) of external_predictions.parquet.
type Predictions = BTreeMap<(String, u64), BTreeMap<u32, Vec<(u64, bool, f64, bool)>>>;

fn predictions(output: &Path) -> Predictions {
    let batch = read_parquet(&output.join("external_predictions.parquet")).unwrap();
    let column = |name: &str| batch.column_by_name(name).unwrap().clone();
    let (set, level, repeat, row, success, p, predicted) = (
        column("feature_set"),
        column("level"),
        column("repeat"),
        column("row"),
        column("success"),
        column("p_success"),
        column("predicted"),
    );
    let set = set.as_any().downcast_ref::<StringArray>().unwrap();
    let level = level.as_any().downcast_ref::<Float64Array>().unwrap();
    let repeat = repeat.as_any().downcast_ref::<UInt32Array>().unwrap();
    let row = row.as_any().downcast_ref::<UInt64Array>().unwrap();
    let success = success.as_any().downcast_ref::<BooleanArray>().unwrap();
    let p = p.as_any().downcast_ref::<Float64Array>().unwrap();
    let predicted = predicted.as_any().downcast_ref::<BooleanArray>().unwrap();
    let mut out = Predictions::new();
    for i in 0..batch.num_rows() {
        out.entry((
            set.value(i).to_owned(),
            (level.value(i) * 1e6).round() as u64,
        ))
        .or_default()
        .entry(repeat.value(i))
        .or_default()
        .push((
            row.value(i),
            success.value(i),
            p.value(i),
            predicted.value(i),
        ));
    }
    out
}

fn strings(value: &Value) -> Vec<String> {
    value
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_owned())
        .collect()
}

/// Every set's accuracy and AUC at every level equals the mean over repeats recomputed from
/// the predictions; every forest predicted every scored row once.
fn check_against_predictions(external: &Value, output: &Path, levels: usize, repeats: usize) {
    let predictions = predictions(output);
    let rows = external["rows"].as_u64().unwrap() as usize;
    let sets = external["sets"].as_array().unwrap();
    assert_eq!(predictions.len(), sets.len() * levels);
    for set in sets {
        let name = set["name"].as_str().unwrap();
        for (by_level, auc_by_level) in set["accuracy_by_level"]
            .as_array()
            .unwrap()
            .iter()
            .zip(set["auc_by_level"].as_array().unwrap())
        {
            let level = by_level[0].as_f64().unwrap();
            let per_repeat = &predictions[&(name.to_owned(), (level * 1e6).round() as u64)];
            assert_eq!(per_repeat.len(), repeats, "{name} at {level}");
            let mut accuracies = Vec::new();
            let mut areas = Vec::new();
            for scored in per_repeat.values() {
                assert_eq!(scored.len(), rows);
                let mut seen: Vec<u64> = scored.iter().map(|s| s.0).collect();
                seen.dedup();
                assert_eq!(seen.len(), rows, "each row once");
                for &(_, _, p, predicted) in scored {
                    assert_eq!(predicted, p > 0.5);
                }
                let right = scored.iter().filter(|s| s.1 == s.3).count();
                accuracies.push(right as f64 / rows as f64);
                areas.push(auc(&scored.iter().map(|s| (s.2, s.1)).collect::<Vec<_>>()));
            }
            let mean = |values: &[f64]| values.iter().sum::<f64>() / values.len() as f64;
            let reported = by_level[1]["mean"].as_f64().unwrap();
            assert!(
                (reported - mean(&accuracies)).abs() < 1e-12,
                "{name} at {level}: summary {reported}, recomputed {accuracies:?}"
            );
            let reported_auc = auc_by_level[1]["mean"].as_f64().unwrap();
            assert!(
                (reported_auc - mean(&areas)).abs() < 1e-9,
                "{name} at {level}: AUC {reported_auc}, recomputed {areas:?}"
            );
        }
    }
}

#[test]
fn external_dataset_gives_figure_7_reruns_evaluate_on_edit_and_locates_bad_cells() {
    let dir = tempfile::tempdir().unwrap();
    let dataset = dir.path().join("measured.csv");
    std::fs::write(&dataset, "placeholder\n").unwrap();
    let first = manifest(&dataset);
    run(&first, dir.path(), Some(StageId::Extract)).unwrap();
    let output = dir.path().join(first.output_dir());
    let table = MetricsTable::read(&output.join("metrics.parquet")).unwrap();
    std::fs::write(&dataset, sample_csv(&table, 3)).unwrap();

    // The key is computed from the file as it is when the stage is built.
    let with_data = manifest(&dataset);
    run(&with_data, dir.path(), None).unwrap();
    for file in [
        "figures/figure_7.png",
        "figures/figure_7.svg",
        "tables/external.md",
        "tables/external.csv",
        "tables/external_overview.md",
        "tables/external_columns.csv",
    ] {
        assert!(output.join(file).is_file(), "{file} missing");
    }
    let results = summary(&output);
    let external = &results["external"];
    let hash = blake3::hash(&std::fs::read(&dataset).unwrap())
        .to_hex()
        .to_string();
    assert_eq!(external["blake3"], hash);
    let rows: Vec<usize> = (0..table.labels.len()).step_by(3).collect();
    let successes = rows.iter().filter(|&&r| table.labels[r]).count();
    assert_eq!(external["rows"], rows.len());
    assert_eq!(external["successes"], successes);
    let success_share = successes as f64 / rows.len() as f64;
    assert!((external["always_success_accuracy"].as_f64().unwrap() - success_share).abs() < 1e-12);
    assert!(
        (external["always_failure_accuracy"].as_f64().unwrap() - (1.0 - success_share)).abs()
            < 1e-12
    );
    assert_eq!(external["feature_set"], "without_rangefinders.forward");

    // The dataset holds every column: nothing is dropped, and the set trains on its groups'.
    let groups: Vec<MetricGroup> = strings(&results["forward"]["without_rangefinders"]["groups"])
        .iter()
        .map(|g| g.parse().unwrap())
        .collect();
    let expected: Vec<String> = MetricGroup::ALL
        .into_iter()
        .filter(|g| groups.contains(g))
        .flat_map(|g| g.columns().iter().map(|c| c.name.to_owned()))
        .collect();
    assert_eq!(strings(&external["columns_used"]), expected);
    assert!(strings(&external["columns_dropped"]).is_empty());
    assert_eq!(
        external["measured_columns"].as_array().unwrap().len(),
        table.columns.len()
    );

    // The headline set first, then the selection's all/reduced/forward sets not already
    // scored under the same columns; every one of the eight sets is scored or skipped.
    let sets: Vec<String> = external["sets"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["name"].as_str().unwrap().to_owned())
        .collect();
    assert_eq!(sets[0], "without_rangefinders.forward");
    let skipped: Vec<String> = external["skipped_sets"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["name"].as_str().unwrap().to_owned())
        .collect();
    assert_eq!(sets.len() + skipped.len(), 6, "{sets:?} {skipped:?}");
    assert_eq!(
        external["sets"][0]["columns_used"],
        external["columns_used"]
    );
    assert_eq!(
        external["sets"][0]["accuracy_by_level"],
        external["accuracy_by_level"]
    );

    let levels = with_data.noise.levels().len();
    assert_eq!(
        external["accuracy_by_level"].as_array().unwrap().len(),
        levels
    );
    check_against_predictions(external, &output, levels, with_data.noise.repeats);
    // The best level is the level of the highest mean accuracy.
    let best = external["accuracy_by_level"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l[1]["mean"].as_f64().unwrap())
        .fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(external["best_accuracy"]["mean"].as_f64().unwrap(), best);

    if let Ok(keep) = std::env::var("GRASPX_KEEP_FIGURES") {
        std::fs::create_dir_all(&keep).unwrap();
        std::fs::copy(
            output.join("figures/figure_7.png"),
            Path::new(&keep).join("figure_7.png"),
        )
        .unwrap();
    }
    let report = std::fs::read_to_string(output.join("report.md")).unwrap();
    assert!(report.contains("figures/figure_7.png"));
    assert!(
        report.contains("| always predict success | 0 |"),
        "{report}"
    );

    // Editing the file re-runs evaluate and nothing else.
    std::fs::write(&dataset, sample_csv(&table, 4)).unwrap();
    let again = run(&manifest(&dataset), dir.path(), None).unwrap();
    assert_eq!(again.ran(), vec![StageId::Evaluate]);

    // A cell that is not a number, in the set's first column, data row 2: the error names both.
    let column = groups[0].columns()[0].name;
    let mut lines: Vec<String> = sample_csv(&table, 4).lines().map(str::to_owned).collect();
    let index = lines[0].split(',').position(|name| name == column).unwrap();
    let mut cells: Vec<String> = lines[2].split(',').map(str::to_owned).collect();
    cells[index] = "not-a-number".to_owned();
    lines[2] = cells.join(",");
    std::fs::write(&dataset, lines.join("\n") + "\n").unwrap();
    let error = run(&manifest(&dataset), dir.path(), None).unwrap_err();
    let message = format!("{error:#}");
    assert!(
        message.contains(&format!(
            "column `{column}`, row 2: `not-a-number` is not a number"
        )),
        "{message}"
    );
}

const REAL_SETS: &str = r#"
[noise.feature_sets]
real = ["obj_pos", "obj_size", "finger_pos_distal", "finger_obj_dist_distal.f1_mid", "finger_obj_dist_distal.f3_mid", "finger_obj_dist_distal.f1_tip"]
joints = ["joint_proximal", "joint_distal.f1"]
"#;

fn real_robot_csv() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/real-robot/kinova_real_grasps.csv")
}

/// The smoke experiment (with `[select]` lines added) scoring the real grasps after closing.
fn real_manifest(select: &str, evaluate: &str) -> Manifest {
    let smoke = smoke();
    assert!(smoke.contains("[select]\n"));
    let text = format!(
        "{}\n{REAL_SETS}\n[evaluate]\nexternal_dataset = {:?}\nexternal_filter = {{ source = \"real_robot\", moment = \"after_closing\" }}\n{evaluate}\n",
        smoke.replace("[select]\n", &format!("[select]\n{select}")),
        real_robot_csv().display().to_string()
    );
    Manifest::from_str(&text, "smoke+real.toml").unwrap()
}

#[test]
fn real_grasps_train_on_the_measured_columns_and_name_the_dropped_ones() {
    let dir = tempfile::tempdir().unwrap();
    let filled = real_manifest(
        "",
        "external_feature_set = \"real\"\nfill_object_size = true\nexternal_include_selected = false",
    );
    run(&filled, dir.path(), None).unwrap();
    let output = dir.path().join(filled.output_dir());
    let first = summary(&output);
    let external = &first["external"];
    // The 80 real grasps after closing, 48 of them successful (experiments/real-robot/README.md).
    assert_eq!(external["rows"], 80);
    assert_eq!(external["successes"], 48);
    assert_eq!(external["filter"]["source"], "real_robot");
    assert_eq!(external["object_size_filled"], true);
    assert_eq!(external["feature_set"], "real");
    let xyz = |group: &str, finger: &str| -> Vec<String> {
        ["x", "y", "z"]
            .iter()
            .map(|axis| format!("{group}.{finger}{axis}"))
            .collect()
    };
    let mut used = xyz("finger_pos_distal", "f1_");
    used.extend(xyz("finger_pos_distal", "f3_"));
    used.extend(xyz("obj_pos", ""));
    used.extend(xyz("obj_size", ""));
    used.extend([
        "finger_obj_dist_distal.f1_mid".into(),
        "finger_obj_dist_distal.f3_mid".into(),
    ]);
    assert_eq!(strings(&external["columns_used"]), used);
    let mut dropped = xyz("finger_pos_distal", "f2_");
    dropped.push("finger_obj_dist_distal.f1_tip".into());
    assert_eq!(strings(&external["columns_dropped"]), dropped);
    assert_eq!(external["sets"].as_array().unwrap().len(), 1);
    check_against_predictions(
        external,
        &output,
        filled.noise.levels().len(),
        filled.noise.repeats,
    );
    let report = std::fs::read_to_string(output.join("report.md")).unwrap();
    assert!(
        report.contains("| `real` | finger_pos_distal, obj_pos, obj_size, finger_obj_dist_distal.f1_mid, finger_obj_dist_distal.f1_tip, finger_obj_dist_distal.f3_mid | finger_pos_distal (f1_x, f1_y, f1_z, f3_x, f3_y, f3_z), obj_pos, obj_size, finger_obj_dist_distal (f1_mid, f3_mid) | finger_pos_distal (f2_x, f2_y, f2_z), finger_obj_dist_distal (f1_tip) |"),
        "the report names the dropped columns:\n{report}"
    );
    assert!(report.contains("| `real` | 14 of 18 |"), "{report}");

    // Without filling, the real table has no object size: obj_size is dropped too.
    let unfilled = real_manifest(
        "",
        "external_feature_set = \"real\"\nexternal_include_selected = false",
    );
    let again = run(&unfilled, dir.path(), None).unwrap();
    assert_eq!(again.ran(), vec![StageId::Evaluate]);
    let external = &summary(&output)["external"];
    assert_eq!(external["object_size_filled"], false);
    let mut dropped = xyz("finger_pos_distal", "f2_");
    dropped.extend(xyz("obj_size", ""));
    dropped.push("finger_obj_dist_distal.f1_tip".into());
    dropped.sort();
    let mut reported = strings(&external["columns_dropped"]);
    reported.sort();
    assert_eq!(reported, dropped);

    // A set none of whose columns the robot measured fails, naming the set and what is there.
    let joints = real_manifest("", "external_feature_set = \"joints\"");
    let error = format!("{:#}", run(&joints, dir.path(), None).unwrap_err());
    assert!(
        error.contains("[evaluate] external_feature_set \"joints\" (joint_proximal,joint_distal.f1): none of its columns is in"),
        "{error}"
    );
    assert!(
        error.contains("the scored rows measure: finger_pos_proximal.f1_x"),
        "{error}"
    );

    // The default set falls back when its run is not selected: Figure 7 and summary.json name
    // the set actually used, and the report says why.
    let fallback = real_manifest("runs = [\"all_groups\"]\n", "fill_object_size = true");
    run(&fallback, dir.path(), None).unwrap();
    let fell_back = summary(&output);
    assert_eq!(fell_back["external"]["feature_set"], "all_groups.forward");
    assert_eq!(
        fell_back["external"]["sets"][0]["name"],
        "all_groups.forward"
    );
    assert_eq!(fell_back["reference_feature_set"], "all_groups.forward");
    let svg = std::fs::read_to_string(output.join("figures/figure_7.svg")).unwrap();
    assert!(
        svg.contains("all_groups.forward ("),
        "the legend names the set used"
    );
    assert!(!svg.contains("without_rangefinders"));
    let report = std::fs::read_to_string(output.join("report.md")).unwrap();
    assert!(
        report.contains("`[evaluate] external_feature_set` defaults to `without_rangefinders.forward`, which this experiment did not select; `all_groups.forward` is used instead."),
        "{report}"
    );
}
