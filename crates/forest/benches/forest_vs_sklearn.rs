//! Benchmark: graspx-forest against scikit-learn's `RandomForestClassifier(n_estimators=20,
//! max_features="sqrt")` on the same data, in one run: fit and predict time, accuracy and AUC,
//! on 1 and 2 threads, plus our single-row prediction latency.
//!
//! Data: a fixed-seed synthetic set (135 000 rows, 108 000 train / 27 000 test, a non-linear
//! label with ~25 % positives) with 76 and with its first 12 features, and — when
//! `results/paper/metrics.parquet` or `results/smoke/metrics.parquet` exists — those
//! experiments' stable rows (label `success`, every Float64 metric): the data the forests are
//! for, where binned and exact split search may not agree as closely as on the synthetic set.
//! Rust writes each set once as .npy; the Python script
//! (`sklearn_forest.py`, interpreter from `GRASPX_PYTHON` or `python3`) reads the same files.
//! The table goes to stdout and `results/benchmarks/forest_vs_sklearn.md`.
//!
//! Run: `cargo bench -p graspx-forest --bench forest_vs_sklearn`.

use std::fmt::Write as _;
use std::fs::{self, File};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use std::time::Instant;

use arrow::array::AsArray;
use arrow::datatypes::{DataType, Float64Type};
use graspx_forest::metrics::{accuracy, roc_auc};
use graspx_forest::{Fit, RandomForestParams};
use ndarray::{Array1, Array2, ArrayView2, s};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const SEED: u64 = 20_240_611;
const TRAIN_ROWS: usize = 108_000;
const TEST_ROWS: usize = 27_000;
const THREADS: [usize; 2] = [1, 2];
/// Fits per configuration and side, alternating between the sides; the table keeps each
/// side's fastest (the fit least disturbed by other jobs on a shared machine).
const REPEATS: usize = 3;

struct DataSet {
    name: String,
    train_x: Array2<f64>,
    train_y: Array1<bool>,
    test_x: Array2<f64>,
    test_y: Array1<bool>,
}

struct Row {
    data: String,
    implementation: String,
    threads: usize,
    fit_s: f64,
    /// Process CPU time of the fit (user + system, all threads): unlike wall time, barely
    /// moved by other jobs competing for the cores.
    fit_cpu_s: f64,
    predict_s: f64,
    accuracy: f64,
    auc: f64,
}

fn main() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let scratch = std::env::temp_dir().join("graspx-forest-bench");
    fs::create_dir_all(&scratch).expect("scratch directory");

    let load_at_start = load_average();
    let (x, y) = synthetic(TRAIN_ROWS + TEST_ROWS, 76);
    let mut sets = vec![split_in_order("synthetic, 76 features", &x, &y)];
    sets.push(split_in_order(
        "synthetic, 12 features",
        &x.slice(s![.., ..12]).to_owned(),
        &y,
    ));
    for experiment in ["paper", "smoke"] {
        let path = repo.join(format!("results/{experiment}/metrics.parquet"));
        match experiment_metrics(experiment, &path) {
            Some(set) => sets.push(set),
            None => println!(
                "{experiment} metrics: SKIPPED ({} not found or unreadable)",
                path.display()
            ),
        }
    }

    let python = std::env::var("GRASPX_PYTHON").unwrap_or_else(|_| "python3".into());
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/sklearn_forest.py");
    let mut rows = Vec::new();
    let mut notes = Vec::new();
    let mut latency_line = String::new();
    for (index, set) in sets.iter().enumerate() {
        let positives =
            set.train_y.iter().filter(|&&t| t).count() as f64 / set.train_y.len() as f64;
        println!(
            "== {}: {} train / {} test rows, {} features, {:.1} % positive",
            set.name,
            set.train_x.nrows(),
            set.test_x.nrows(),
            set.train_x.ncols(),
            100.0 * positives
        );
        if index == 0 {
            latency_line = single_row_latency(set);
            println!("{latency_line}");
        }
        let prefix = scratch.join(format!("set{index}"));
        write_set(&prefix, set);
        // The two sides take turns, fit by fit, so that both see the same spells of load on
        // a shared machine; each keeps its fastest fit.
        let mut sklearn_skipped = None;
        for threads in THREADS {
            let (mut our_best, mut their_best) = (None, None);
            for _ in 0..REPEATS {
                our_best = Some(fastest(our_best, ours(set, threads)));
                if sklearn_skipped.is_some() {
                    continue;
                }
                match sklearn(&python, &script, &prefix, &set.name, threads) {
                    Ok((row, version)) => {
                        their_best = Some(fastest(their_best, row));
                        if !notes.iter().any(|n: &String| n.contains("scikit-learn")) {
                            notes.push(format!("scikit-learn {version} via `{python}`"));
                        }
                    }
                    Err(reason) => sklearn_skipped = Some(reason),
                }
            }
            for row in [our_best, their_best].into_iter().flatten() {
                print_row(&row);
                rows.push(row);
            }
        }
        if let Some(reason) = sklearn_skipped {
            let line = format!("scikit-learn on {}: SKIPPED ({reason})", set.name);
            println!("{line}");
            notes.push(line);
        }
    }
    if sets.iter().any(|set| set.name.starts_with("smoke")) {
        notes.push(
            "the smoke metrics have a few hundred training rows: both sides fit them in \
             milliseconds, so their ratio measures fixed per-fit costs (thread pool, Python \
             call overhead), not tree growing; the ≥ 10× target is for the synthetic sets"
                .to_owned(),
        );
    }
    notes.push(format!(
        "load average (1, 5, 15 min) at start: {load_at_start}; at end: {}",
        load_average()
    ));
    let markdown = report(&rows, &latency_line, &notes);
    let out = repo.join("results/benchmarks/forest_vs_sklearn.md");
    fs::create_dir_all(out.parent().unwrap()).expect("results/benchmarks");
    fs::write(&out, &markdown).expect("write the benchmark table");
    println!("\n{markdown}\nwrote {}", out.display());
}

/// 76 features: 6 informative (non-linear), the rest noise and noisy copies; label = top 25 %
/// of a non-linear score plus noise.
fn synthetic(rows: usize, features: usize) -> (Array2<f64>, Array1<bool>) {
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    let mut x = Array2::zeros((rows, features));
    for mut row in x.rows_mut() {
        for j in 0..features {
            row[j] = match j % 3 {
                0 => rng.r#gen::<f64>() * 2.0 - 1.0,
                1 => {
                    let (u, v): (f64, f64) = (rng.r#gen(), rng.r#gen());
                    (-2.0 * (1.0 - u).ln()).sqrt() * (std::f64::consts::TAU * v).cos()
                }
                _ => (rng.r#gen::<f64>() * 20.0).round() / 10.0,
            };
        }
        // Features 12+ include noisy copies of the informative ones (as correlated metrics).
        for j in (12..features).step_by(7) {
            row[j] = row[j % 6] + 0.3 * (rng.r#gen::<f64>() - 0.5);
        }
    }
    let score: Vec<f64> = x
        .rows()
        .into_iter()
        .map(|r| {
            (3.0 * r[0]).sin() + r[1] * r[2] + r[3] * r[3] - r[4].abs()
                + 0.5 * r[5]
                + 0.6 * (rng.r#gen::<f64>() - 0.5)
        })
        .collect();
    let mut sorted = score.clone();
    sorted.sort_by(f64::total_cmp);
    let cut = sorted[(0.75 * rows as f64) as usize];
    (x, score.iter().map(|&s| s > cut).collect())
}

fn split_in_order(name: &str, x: &Array2<f64>, y: &Array1<bool>) -> DataSet {
    DataSet {
        name: name.into(),
        train_x: x.slice(s![..TRAIN_ROWS, ..]).to_owned(),
        train_y: y.slice(s![..TRAIN_ROWS]).to_owned(),
        test_x: x.slice(s![TRAIN_ROWS.., ..]).to_owned(),
        test_y: y.slice(s![TRAIN_ROWS..]).to_owned(),
    }
}

/// An experiment's stable rows: every Float64 column, label `success`, a seeded 80/20 split.
fn experiment_metrics(experiment: &str, path: &Path) -> Option<DataSet> {
    let file = File::open(path).ok()?;
    let reader = ParquetRecordBatchReaderBuilder::try_new(file)
        .ok()?
        .build()
        .ok()?;
    let batches: Vec<_> = reader.collect::<Result<_, _>>().ok()?;
    let schema = batches.first()?.schema();
    let batch = arrow::compute::concat_batches(&schema, &batches).ok()?;
    let bools = |name: &str| -> Option<Vec<bool>> {
        let column = batch.column_by_name(name)?.as_boolean_opt()?.clone();
        Some((0..column.len()).map(|i| column.value(i)).collect())
    };
    let success = bools("success")?;
    let unstable = bools("unstable").unwrap_or_else(|| vec![false; success.len()]);
    let metric_columns: Vec<usize> = schema
        .fields()
        .iter()
        .enumerate()
        .filter(|(_, f)| f.data_type() == &DataType::Float64)
        .map(|(i, _)| i)
        .collect();
    let mut keep: Vec<usize> = (0..success.len()).filter(|&i| !unstable[i]).collect();
    keep.shuffle(&mut ChaCha8Rng::seed_from_u64(SEED));
    let x = Array2::from_shape_fn((keep.len(), metric_columns.len()), |(i, j)| {
        batch
            .column(metric_columns[j])
            .as_primitive::<Float64Type>()
            .value(keep[i])
    });
    if x.iter().any(|v| !v.is_finite()) || keep.len() < 10 {
        return None;
    }
    let y: Array1<bool> = keep.iter().map(|&i| success[i]).collect();
    let train = keep.len() * 4 / 5;
    Some(DataSet {
        name: format!("{experiment} metrics ({} columns)", metric_columns.len()),
        train_x: x.slice(s![..train, ..]).to_owned(),
        train_y: y.slice(s![..train]).to_owned(),
        test_x: x.slice(s![train.., ..]).to_owned(),
        test_y: y.slice(s![train..]).to_owned(),
    })
}

fn ours(set: &DataSet, threads: usize) -> Row {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let params = RandomForestParams::new().trees(20).seed(SEED);
        let data = linfa::DatasetBase::new(set.train_x.view(), set.train_y.view());
        let (cpu, start) = (process_cpu_seconds(), Instant::now());
        let forest = params.fit(&data).expect("fit");
        let fit_s = start.elapsed().as_secs_f64();
        let fit_cpu_s = process_cpu_seconds() - cpu;
        let start = Instant::now();
        let p = forest.predict_proba(set.test_x.view());
        let predict_s = start.elapsed().as_secs_f64();
        let (accuracy, auc) = scores(p.as_slice().unwrap(), set.test_y.as_slice().unwrap());
        Row {
            data: set.name.clone(),
            implementation: "graspx-forest".into(),
            threads,
            fit_s,
            fit_cpu_s,
            predict_s,
            accuracy,
            auc,
        }
    })
}

/// `new`, with the shorter of the two fit times (wall and CPU, each) if there was a `best`.
fn fastest(best: Option<Row>, new: Row) -> Row {
    match best {
        None => new,
        Some(best) => Row {
            fit_s: best.fit_s.min(new.fit_s),
            fit_cpu_s: best.fit_cpu_s.min(new.fit_cpu_s),
            ..new
        },
    }
}

/// This process's CPU time so far (user + system, every thread), from /proc/self/stat.
fn process_cpu_seconds() -> f64 {
    let stat = fs::read_to_string("/proc/self/stat").expect("/proc/self/stat (Linux)");
    // Fields after the parenthesised command name: state is the first, utime the 12th.
    let after_name = &stat[stat.rfind(')').expect("stat format") + 2..];
    let fields: Vec<&str> = after_name.split_whitespace().collect();
    let ticks: f64 = fields[11].parse::<f64>().unwrap() + fields[12].parse::<f64>().unwrap();
    ticks / clock_ticks_per_second()
}

/// `getconf CLK_TCK` (100 on every Linux this runs on, but asked rather than assumed), asked
/// once per run.
fn clock_ticks_per_second() -> f64 {
    static TICKS: OnceLock<f64> = OnceLock::new();
    *TICKS.get_or_init(|| {
        Command::new("getconf")
            .arg("CLK_TCK")
            .output()
            .ok()
            .and_then(|o| String::from_utf8_lossy(&o.stdout).trim().parse().ok())
            .unwrap_or(100.0)
    })
}

fn scores(p: &[f64], truth: &[bool]) -> (f64, f64) {
    let predicted: Vec<bool> = p.iter().map(|&p| p > 0.5).collect();
    (accuracy(&predicted, truth), roc_auc(p, truth).expect("AUC"))
}

fn single_row_latency(set: &DataSet) -> String {
    let forest = RandomForestParams::new()
        .trees(20)
        .seed(SEED)
        .threads(Some(2))
        .fit(&linfa::DatasetBase::new(
            set.train_x.view(),
            set.train_y.view(),
        ))
        .expect("fit");
    let rows: Vec<Vec<f64>> = set
        .test_x
        .rows()
        .into_iter()
        .take(20_000)
        .map(|r| r.to_vec())
        .collect();
    let mut sink = 0.0;
    for row in &rows {
        sink += forest.predict_proba_row(row); // warm-up
    }
    let repeats = 3;
    let start = Instant::now();
    for _ in 0..repeats {
        for row in &rows {
            sink += forest.predict_proba_row(std::hint::black_box(row));
        }
    }
    let per_row = start.elapsed().as_secs_f64() / (repeats * rows.len()) as f64;
    std::hint::black_box(sink);
    format!(
        "single-row predict_proba_row (20 trees, {} nodes, {}): {:.2} µs per row",
        forest.node_count(),
        set.name,
        per_row * 1e6
    )
}

/// The machine's load average (Linux), since timings on a shared machine depend on it.
fn load_average() -> String {
    fs::read_to_string("/proc/loadavg")
        .map(|text| {
            text.split_whitespace()
                .take(3)
                .collect::<Vec<_>>()
                .join(", ")
        })
        .unwrap_or_else(|_| "unknown".into())
}

fn print_row(row: &Row) {
    println!(
        "{:<28} {:<14} threads {}  fit {:>7.2} s (CPU {:>7.2} s)  predict {:>6.3} s  accuracy {:.4}  AUC {:.4}",
        row.data,
        row.implementation,
        row.threads,
        row.fit_s,
        row.fit_cpu_s,
        row.predict_s,
        row.accuracy,
        row.auc
    );
}

fn write_npy_f64(path: &Path, x: ArrayView2<f64>) {
    let data: Vec<u8> = x.iter().flat_map(|v| v.to_le_bytes()).collect();
    write_npy(
        path,
        "<f8",
        &format!("({}, {})", x.nrows(), x.ncols()),
        &data,
    );
}

fn write_npy_bool(path: &Path, y: &Array1<bool>) {
    let data: Vec<u8> = y.iter().map(|&b| b as u8).collect();
    write_npy(path, "|u1", &format!("({},)", y.len()), &data);
}

/// NumPy .npy version 1.0: magic, header dict padded to a multiple of 64 bytes, raw C-order data.
fn write_npy(path: &Path, dtype: &str, shape: &str, data: &[u8]) {
    let mut header = format!("{{'descr': '{dtype}', 'fortran_order': False, 'shape': {shape}, }}");
    let unpadded = 10 + header.len() + 1;
    header.push_str(&" ".repeat((64 - unpadded % 64) % 64));
    header.push('\n');
    let mut file = File::create(path).expect("npy file");
    file.write_all(b"\x93NUMPY\x01\x00").unwrap();
    file.write_all(&(header.len() as u16).to_le_bytes())
        .unwrap();
    file.write_all(header.as_bytes()).unwrap();
    file.write_all(data).unwrap();
}

fn write_set(prefix: &Path, set: &DataSet) {
    let p = |suffix: &str| PathBuf::from(format!("{}_{suffix}.npy", prefix.display()));
    write_npy_f64(&p("train_x"), set.train_x.view());
    write_npy_bool(&p("train_y"), &set.train_y);
    write_npy_f64(&p("test_x"), set.test_x.view());
    write_npy_bool(&p("test_y"), &set.test_y);
}

fn sklearn(
    python: &str,
    script: &Path,
    prefix: &Path,
    name: &str,
    threads: usize,
) -> Result<(Row, String), String> {
    let output = Command::new(python)
        .arg(script)
        .arg(prefix)
        .arg(SEED.to_string())
        .arg(threads.to_string())
        .output()
        .map_err(|e| format!("cannot run {python}: {e}"))?;
    let stdout = String::from_utf8_lossy(&output.stdout);
    if let Some(line) = stdout.lines().find(|l| l.starts_with("SKIPPED")) {
        return Err(line.trim_start_matches("SKIPPED: ").to_owned());
    }
    if !output.status.success() {
        return Err(format!(
            "{python} failed: {}",
            String::from_utf8_lossy(&output.stderr)
        ));
    }
    let mut rows = Vec::new();
    let mut version = String::new();
    for line in stdout.lines() {
        let value: serde_json::Value =
            serde_json::from_str(line).map_err(|e| format!("{e}: {line}"))?;
        let number = |key: &str| value[key].as_f64().unwrap_or(f64::NAN);
        version = value["version"].as_str().unwrap_or("?").to_owned();
        rows.push(Row {
            data: name.to_owned(),
            implementation: "scikit-learn".into(),
            threads: number("threads") as usize,
            fit_s: number("fit_s"),
            fit_cpu_s: number("fit_cpu_s"),
            predict_s: number("predict_s"),
            accuracy: number("accuracy"),
            auc: number("auc"),
        });
    }
    let row = rows
        .pop()
        .ok_or_else(|| format!("{python} printed no result"))?;
    Ok((row, version))
}

fn report(rows: &[Row], latency: &str, notes: &[String]) -> String {
    let mut md = String::new();
    writeln!(
        md,
        "# graspx-forest vs scikit-learn RandomForestClassifier\n"
    )
    .unwrap();
    writeln!(
        md,
        "20 trees, max_features = sqrt, gini, bootstrap, fully grown (both sides' defaults). \
         Generated by `cargo bench -p graspx-forest --bench forest_vs_sklearn`; machine: {} \
         logical CPUs (shared with other jobs while measured). The two sides take turns fit by fit \
         and each row keeps its side's fastest of {} fits; *fit CPU* is the process's CPU \
         time during a fit (all threads).\n",
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(0),
        REPEATS
    )
    .unwrap();
    writeln!(md, "| data | implementation | threads | fit (s) | fit CPU (s) | predict (s) | accuracy | AUC | fit speed-up | CPU speed-up |").unwrap();
    writeln!(md, "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|").unwrap();
    for row in rows {
        let sklearn_row = rows
            .iter()
            .find(|r| {
                r.data == row.data && r.threads == row.threads && r.implementation == "scikit-learn"
            })
            .filter(|_| row.implementation == "graspx-forest");
        // CPU time comes in clock ticks (10 ms): a ratio of a few ticks says nothing.
        let ratio = |of: fn(&Row) -> f64, shortest: f64| {
            sklearn_row
                .map(|sk| match (of(sk), of(row)) {
                    (theirs, ours) if theirs.min(ours) >= shortest => {
                        format!("{:.1}×", theirs / ours)
                    }
                    _ => "–".to_owned(),
                })
                .unwrap_or_default()
        };
        writeln!(
            md,
            "| {} | {} | {} | {:.3} | {:.2} | {:.3} | {:.4} | {:.4} | {} | {} |",
            row.data,
            row.implementation,
            row.threads,
            row.fit_s,
            row.fit_cpu_s,
            row.predict_s,
            row.accuracy,
            row.auc,
            ratio(|r| r.fit_s, 0.0),
            ratio(|r| r.fit_cpu_s, 0.1),
        )
        .unwrap();
    }
    writeln!(md, "\n{latency}\n").unwrap();
    for note in notes {
        writeln!(md, "- {note}").unwrap();
    }
    md
}
