//! The protocol study: the same design under both completions (`common`: every attempt closes
//! the same way after the save; `continue`: each attempt's own random commands go on), side by
//! side. Reads two finished runs' `episodes.parquet`, `metrics.parquet` and `summary.json` and
//! prints Markdown: natural and recorded positives, the 3-group selection's accuracy and AUC,
//! and what the commands that no sensor sees are worth: 20-tree forests (5 stratified repeats
//! of an 80/20 split, mean AUC) on `obj_pos` + `obj_size` + the pre-save commanded finger speeds,
//! against `obj_pos` + `obj_size` + `joint_proximal` and + `finger_obj_dist_distal`.
//!
//! Run with `cargo run --release --example protocol_study -- results/A results/B`.

use std::path::Path;

use arrow::array::{Array, FixedSizeListArray, Float64Array};
use graspx::dataset::model::fit_and_score;
use graspx::dataset::seed::keyed_rng;
use graspx::dataset::split::stratified_split;
use graspx::engine::Table;
use graspx::engine::parquet_io::read_parquet;
use graspx::forest::RandomForestParams;
use ndarray::{Array1, Array2};

struct Run {
    name: String,
    dir: std::path::PathBuf,
    natural: (u64, u64),
    recorded: (u64, u64),
    /// Per recorded row: the metric columns by name, the commanded speeds, the label.
    metrics: arrow::record_batch::RecordBatch,
    speeds: Vec<[f64; 3]>,
    labels: Vec<bool>,
    summary: serde_json::Value,
}

/// The `episode` column: the key that joins metrics rows to their attempts.
fn episode_numbers(batch: &arrow::record_batch::RecordBatch) -> Vec<u64> {
    Table::new("episode numbers", batch)
        .u64s("episode")
        .expect("an episode column")
        .array()
        .values()
        .to_vec()
}

fn load(dir: &Path) -> Run {
    let episodes = read_parquet(&dir.join("episodes.parquet")).expect("episodes.parquet");
    let table = Table::new("episodes.parquet", &episodes);
    let success = table.bools("success").unwrap().values().unwrap();
    let recorded = table.bools("recorded").unwrap().values().unwrap();
    let count = |keep: &dyn Fn(usize) -> bool| {
        let rows: Vec<usize> = (0..success.len()).filter(|&i| keep(i)).collect();
        (
            rows.iter().filter(|&&i| success[i]).count() as u64,
            rows.len() as u64,
        )
    };
    let natural = count(&|_| true);
    let recorded_counts = count(&|i| recorded[i]);
    let speeds_all = episodes
        .column_by_name("finger_speed")
        .expect("finger_speed")
        .as_any()
        .downcast_ref::<FixedSizeListArray>()
        .expect("a fixed-size list")
        .values()
        .as_any()
        .downcast_ref::<Float64Array>()
        .expect("floats")
        .values()
        .to_vec();
    let episode_ids = episode_numbers(&episodes);
    let metrics = read_parquet(&dir.join("metrics.parquet")).expect("metrics.parquet");
    let metric_episodes = episode_numbers(&metrics);
    let row_of: std::collections::HashMap<u64, usize> = episode_ids
        .iter()
        .enumerate()
        .map(|(i, &e)| (e, i))
        .collect();
    let speeds = metric_episodes
        .iter()
        .map(|e| {
            let i = row_of[e];
            [
                speeds_all[3 * i],
                speeds_all[3 * i + 1],
                speeds_all[3 * i + 2],
            ]
        })
        .collect();
    let labels = Table::new("metrics.parquet", &metrics)
        .bools("success")
        .unwrap()
        .values()
        .unwrap();
    // A run stopped after extract has no summary; its selection cells then read "not run".
    let summary: serde_json::Value = std::fs::read_to_string(dir.join("summary.json"))
        .ok()
        .and_then(|text| serde_json::from_str(&text).ok())
        .unwrap_or(serde_json::Value::Null);
    Run {
        name: dir.file_name().unwrap().to_string_lossy().into_owned(),
        dir: dir.to_path_buf(),
        natural,
        recorded: recorded_counts,
        metrics,
        speeds,
        labels,
        summary,
    }
}

/// The columns of `groups` (named `group.item`) as a matrix, plus the speeds if asked.
fn matrix(run: &Run, groups: &[&str], with_speeds: bool) -> Array2<f64> {
    let schema = run.metrics.schema();
    let columns: Vec<&Float64Array> = schema
        .fields()
        .iter()
        .enumerate()
        .filter(|(_, f)| {
            groups
                .iter()
                .any(|g| f.name().starts_with(&format!("{g}.")))
        })
        .map(|(i, _)| {
            run.metrics
                .column(i)
                .as_any()
                .downcast_ref::<Float64Array>()
                .unwrap()
        })
        .collect();
    let width = columns.len() + if with_speeds { 3 } else { 0 };
    let rows = run.labels.len();
    Array2::from_shape_fn((rows, width), |(r, c)| {
        if c < columns.len() {
            columns[c].value(r)
        } else {
            run.speeds[r][c - columns.len()]
        }
    })
}

/// Mean test AUC over 5 stratified 80/20 splits of 20-tree forests.
fn auc(run: &Run, x: &Array2<f64>) -> f64 {
    let strata = vec![0u32; run.labels.len()];
    let mut total = 0.0;
    for repeat in 0..5u64 {
        let mut rng = keyed_rng(2024, &[&"protocol study", &repeat]);
        let split = stratified_split(&strata, &run.labels, 0.2, true, &mut rng);
        let take = |rows: &[usize]| x.select(ndarray::Axis(0), rows);
        let labels = |rows: &[usize]| rows.iter().map(|&r| run.labels[r]).collect::<Vec<_>>();
        let params = RandomForestParams::new().trees(20).seed(repeat);
        let fitted = fit_and_score(
            &params,
            take(&split.train),
            Array1::from(labels(&split.train)),
            take(&split.test).view(),
            &labels(&split.test),
        )
        .expect("both outcomes in each part");
        total += fitted.score.auc;
    }
    total / 5.0
}

/// The groups of `selection` ("With rangefinders" or "Without rangefinders") that were in the
/// 3-group set of at least one search seed, as `group (k of n)`, from the run's
/// `tables/survival.csv`.
fn survivors(run: &Run, selection: &str) -> String {
    let path = run.dir.join("tables/survival.csv");
    let Ok(text) = std::fs::read_to_string(&path) else {
        return format!("no {}", path.display());
    };
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).expect(name);
    let (run_at, group_at, reduced_at) = (column("run"), column("group"), column("in_reduced"));
    let kept: Vec<String> = lines
        .map(|line| line.split(',').collect::<Vec<_>>())
        .filter(|cells| cells[run_at] == selection && !cells[reduced_at].starts_with("0 of"))
        .map(|cells| format!("{} ({})", cells[group_at], cells[reduced_at]))
        .collect();
    kept.join(", ")
}

fn pct(n: (u64, u64)) -> String {
    format!(
        "{:.1} % ({} of {})",
        100.0 * n.0 as f64 / n.1 as f64,
        n.0,
        n.1
    )
}

fn main() {
    let dirs: Vec<String> = std::env::args().skip(1).collect();
    assert!(
        dirs.len() == 2,
        "usage: protocol_study RESULTS_COMMON RESULTS_CONTINUE"
    );
    let runs: Vec<Run> = dirs.iter().map(|d| load(Path::new(d))).collect();
    println!("| | {} | {} |\n|---|---|---|", runs[0].name, runs[1].name);
    println!(
        "| natural positives (every simulated attempt) | {} | {} |",
        pct(runs[0].natural),
        pct(runs[1].natural)
    );
    println!(
        "| recorded positives (class balance) | {} | {} |",
        pct(runs[0].recorded),
        pct(runs[1].recorded)
    );
    for set in ["all_groups", "without_rangefinders"] {
        let cell = |run: &Run| {
            let s = &run.summary["reduced"][set];
            if s.is_null() {
                return "not run".to_owned();
            }
            format!(
                "{}: accuracy {:.3} ± {:.3}, AUC {:.3} ± {:.3}",
                s["groups"]
                    .as_array()
                    .map(|g| g
                        .iter()
                        .filter_map(|v| v.as_str())
                        .collect::<Vec<_>>()
                        .join(" + "))
                    .unwrap_or_default(),
                s["accuracy"]["mean"].as_f64().unwrap_or(f64::NAN),
                s["accuracy"]["sd"].as_f64().unwrap_or(f64::NAN),
                s["auc"]["mean"].as_f64().unwrap_or(f64::NAN),
                s["auc"]["sd"].as_f64().unwrap_or(f64::NAN),
            )
        };
        println!(
            "| backward elimination, {set} (search seed 0) | {} | {} |",
            cell(&runs[0]),
            cell(&runs[1])
        );
    }
    // Over every search seed: the groups that reached each run's 3-group set, with how often
    // (the evaluate stage's survival table).
    for selection in ["With rangefinders", "Without rangefinders"] {
        let cell = |run: &Run| survivors(run, selection);
        println!(
            "| in the 3-group set over all search seeds, {} | {} | {} |",
            selection.to_lowercase(),
            cell(&runs[0]),
            cell(&runs[1])
        );
    }
    let sets: [(&str, &[&str], bool); 3] = [
        (
            "obj_pos + obj_size + pre-save commanded speeds",
            &["obj_pos", "obj_size"],
            true,
        ),
        (
            "obj_pos + obj_size + joint_proximal",
            &["obj_pos", "obj_size", "joint_proximal"],
            false,
        ),
        (
            "obj_pos + obj_size + finger_obj_dist_distal",
            &["obj_pos", "obj_size", "finger_obj_dist_distal"],
            false,
        ),
    ];
    for (label, groups, speeds) in sets {
        let a: Vec<String> = runs
            .iter()
            .map(|r| format!("{:.3}", auc(r, &matrix(r, groups, speeds))))
            .collect();
        println!("| AUC, {label} | {} | {} |", a[0], a[1]);
    }
}
