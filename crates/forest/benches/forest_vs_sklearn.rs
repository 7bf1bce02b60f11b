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

mod support;

use std::fmt::Write as _;
use std::fs;
use std::path::Path;
use std::time::Instant;

use graspx_forest::metrics::{accuracy, roc_auc};
use graspx_forest::{Fit, RandomForestParams};
use ndarray::{Array1, Array2, s};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use support::{DataSet, experiment_metrics, load_average, process_cpu_seconds, sklearn, write_set};

const SEED: u64 = 20_240_611;
const TRAIN_ROWS: usize = 108_000;
const TEST_ROWS: usize = 27_000;
const THREADS: [usize; 2] = [1, 2];
/// Fits per configuration and side, alternating between the sides; the table keeps each
/// side's fastest (the fit least disturbed by other jobs on a shared machine).
const REPEATS: usize = 3;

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
        match experiment_metrics(experiment, &path, SEED) {
            Some(set) => sets.push(set),
            None => println!(
                "{experiment} metrics: SKIPPED ({} not found or unreadable)",
                path.display()
            ),
        }
    }

    let python = std::env::var("GRASPX_PYTHON").unwrap_or_else(|_| "python3".into());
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
                match sklearn(&python, &prefix, SEED, threads) {
                    Ok(fit) => {
                        let version = fit.version.clone();
                        let row = Row {
                            data: set.name.clone(),
                            implementation: "scikit-learn".into(),
                            threads: fit.threads,
                            fit_s: fit.fit_s,
                            fit_cpu_s: fit.fit_cpu_s,
                            predict_s: fit.predict_s,
                            accuracy: fit.accuracy,
                            auc: fit.auc,
                        };
                        their_best = Some(fastest(their_best, row));
                        if !notes.iter().any(|n: &String| n.contains("scikit-learn")) {
                            notes.push(format!(
                                "scikit-learn {version} via {}",
                                support::python_shown(&python)
                            ));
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
