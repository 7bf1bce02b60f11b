//! Accuracy suite: graspx-forest against scikit-learn's `RandomForestClassifier(n_estimators=20,
//! max_features="sqrt")` on every synthetic family of `tests/common/families.rs` (wide tables of
//! mostly noise, interactions, thresholds and few-level columns, periodic terms, correlated
//! and duplicated columns, rare positives), several seeds each, one thread on both sides, plus
//! the paper run's metrics when `results/paper/metrics.parquet` exists. Per family: the mean
//! held-out AUC over the seeds on each side and the fit speed-up: total scikit-learn fit CPU
//! time over ours (the process's CPU time during each fit, so other jobs on a shared machine
//! do not count; the two sides take turns fit by fit), wall times beside.
//!
//! Rows per table: `GRASPX_SUITE_ROWS` (default 100 000; 80 % train, 20 % test, in order).
//! Seeds per family: `GRASPX_SUITE_SEEDS` (default 5). `GRASPX_SUITE_ONLY`: run only the
//! families whose name contains it (the table is then written to `forest_suite.only.md`, so
//! the committed full table stays).
//! The paper metrics: `GRASPX_SUITE_PAPER_METRICS` (default `results/paper/metrics.parquet`).
//! Python from `GRASPX_PYTHON` (or `python3`) with scikit-learn. The table goes to stdout and
//! `results/benchmarks/forest_suite.md`.
//!
//! Run: `cargo bench -p graspx-forest --bench forest_suite`.

#[path = "../tests/common/families.rs"]
mod families;
mod support;

use std::fmt::Write as _;
use std::fs;
use std::path::Path;
use std::time::Instant;

use graspx_forest::metrics::roc_auc;
use graspx_forest::{Fit, RandomForestParams};
use ndarray::{Array1, Array2, s};
use support::{DataSet, experiment_metrics, load_average, process_cpu_seconds, sklearn, write_set};

/// Seeds per family unless `GRASPX_SUITE_SEEDS` says otherwise.
const DEFAULT_SEEDS: u64 = 5;
/// The paper metrics' split seed (as in `forest_vs_sklearn`).
const PAPER_SEED: u64 = 20_240_611;

/// One family's results over its seeds.
struct Line {
    name: String,
    about: String,
    shape: String,
    ours_auc: Vec<f64>,
    theirs_auc: Vec<f64>,
    ours_fit_s: f64,
    theirs_fit_s: f64,
    ours_cpu_s: f64,
    theirs_cpu_s: f64,
}

fn main() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let scratch = std::env::temp_dir().join("graspx-forest-suite");
    fs::create_dir_all(&scratch).expect("scratch directory");
    let rows: usize = std::env::var("GRASPX_SUITE_ROWS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(100_000);
    let seeds: u64 = std::env::var("GRASPX_SUITE_SEEDS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(DEFAULT_SEEDS);
    let only = std::env::var("GRASPX_SUITE_ONLY").ok();
    let settings = Settings { rows, seeds, only };
    let python = std::env::var("GRASPX_PYTHON").unwrap_or_else(|_| "python3".into());
    let load_at_start = load_average();
    let started = Instant::now();
    let mut lines = Vec::new();
    let mut notes = Vec::new();
    let mut version = String::from("?");
    for family in families::FAMILIES
        .iter()
        .filter(|family| settings.includes(family.name))
    {
        let mut line = Line {
            name: family.name.into(),
            about: family.about.into(),
            shape: String::new(),
            ours_auc: Vec::new(),
            theirs_auc: Vec::new(),
            ours_fit_s: 0.0,
            theirs_fit_s: 0.0,
            ours_cpu_s: 0.0,
            theirs_cpu_s: 0.0,
        };
        for seed in 0..seeds {
            let (x, y) = (family.generate)(rows, seed);
            let set = split_in_order(family.name, &x, &y);
            line.shape = shape(&set);
            match compare(&set, seed, &python, &scratch, &mut line) {
                Ok(v) => version = v,
                Err(reason) => {
                    println!("scikit-learn: SKIPPED ({reason})");
                    notes.push(format!("scikit-learn could not run: {reason}"));
                    write_report(&repo, &lines, &notes, &settings);
                    return;
                }
            }
        }
        lines.push(line);
    }
    // The paper run's output may live in another checkout (read only).
    let paper_from_env = std::env::var_os("GRASPX_SUITE_PAPER_METRICS");
    // How the report names it: never this machine's absolute path.
    let paper_shown = if paper_from_env.is_some() {
        "the file GRASPX_SUITE_PAPER_METRICS names"
    } else {
        "results/paper/metrics.parquet"
    };
    let paper = paper_from_env
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| repo.join("results/paper/metrics.parquet"));
    match experiment_metrics("paper", &paper, PAPER_SEED).filter(|_| settings.includes("paper")) {
        Some(set) => {
            let mut line = Line {
                name: set.name.clone(),
                about: "the paper run's stable rows, label `success`, every metric column; \
                        one seeded 80/20 split, one forest seed per suite seed"
                    .into(),
                shape: shape(&set),
                ours_auc: Vec::new(),
                theirs_auc: Vec::new(),
                ours_fit_s: 0.0,
                theirs_fit_s: 0.0,
                ours_cpu_s: 0.0,
                theirs_cpu_s: 0.0,
            };
            for seed in 0..seeds {
                if let Err(reason) = compare(&set, seed, &python, &scratch, &mut line) {
                    notes.push(format!(
                        "paper metrics: scikit-learn could not run: {reason}"
                    ));
                    break;
                }
            }
            lines.push(line);
        }
        None => notes.push(format!(
            "paper metrics: not in the table ({paper_shown} is not on this machine; the paper \
             run writes it)"
        )),
    }
    notes.push(format!(
        "scikit-learn {version} via {}",
        support::python_shown(&python)
    ));
    notes.push(format!(
        "load average (1, 5, 15 min) at start: {load_at_start}; at end: {}; {:.0} s in all",
        load_average(),
        started.elapsed().as_secs_f64()
    ));
    write_report(&repo, &lines, &notes, &settings);
}

/// What the suite runs: rows per synthetic table, seeds per family, and a family filter.
struct Settings {
    rows: usize,
    seeds: u64,
    only: Option<String>,
}

impl Settings {
    fn includes(&self, family: &str) -> bool {
        self.only
            .as_deref()
            .is_none_or(|only| family.contains(only))
    }
}

fn shape(set: &DataSet) -> String {
    let positives = set.train_y.iter().filter(|&&t| t).count() as f64 / set.train_y.len() as f64;
    format!(
        "{} × {}, {:.0} % positive",
        set.train_x.nrows() + set.test_x.nrows(),
        set.train_x.ncols(),
        100.0 * positives
    )
}

fn split_in_order(name: &str, x: &Array2<f64>, y: &Array1<bool>) -> DataSet {
    let train = x.nrows() * 4 / 5;
    DataSet {
        name: name.into(),
        train_x: x.slice(s![..train, ..]).to_owned(),
        train_y: y.slice(s![..train]).to_owned(),
        test_x: x.slice(s![train.., ..]).to_owned(),
        test_y: y.slice(s![train..]).to_owned(),
    }
}

/// One seed: our fit, then scikit-learn's on the same files; returns scikit-learn's version.
fn compare(
    set: &DataSet,
    seed: u64,
    python: &str,
    scratch: &Path,
    line: &mut Line,
) -> Result<String, String> {
    let prefix = scratch.join("set");
    write_set(&prefix, set);
    let params = RandomForestParams::new()
        .trees(20)
        .seed(seed)
        .threads(Some(1));
    let data = linfa::DatasetBase::new(set.train_x.view(), set.train_y.view());
    let (cpu, start) = (process_cpu_seconds(), Instant::now());
    let forest = params.fit(&data).expect("fit");
    let fit_s = start.elapsed().as_secs_f64();
    let fit_cpu_s = process_cpu_seconds() - cpu;
    let p = forest.predict_proba(set.test_x.view());
    let auc = roc_auc(p.as_slice().unwrap(), set.test_y.as_slice().unwrap()).expect("AUC");
    let theirs = sklearn(python, &prefix, seed, 1)?;
    println!(
        "{:<26} seed {seed}: ours AUC {auc:.4} fit {fit_s:>6.2} s (CPU {fit_cpu_s:.2} s) | \
         scikit-learn AUC {:.4} fit {:>6.2} s (CPU {:.2} s)",
        set.name, theirs.auc, theirs.fit_s, theirs.fit_cpu_s
    );
    line.ours_auc.push(auc);
    line.theirs_auc.push(theirs.auc);
    line.ours_fit_s += fit_s;
    line.theirs_fit_s += theirs.fit_s;
    line.ours_cpu_s += fit_cpu_s;
    line.theirs_cpu_s += theirs.fit_cpu_s;
    Ok(theirs.version)
}

fn mean(values: &[f64]) -> f64 {
    values.iter().sum::<f64>() / values.len().max(1) as f64
}

/// The mean of `values` and its standard error (sample standard deviation over √n).
fn mean_and_error(values: &[f64]) -> (f64, f64) {
    let m = mean(values);
    let n = values.len() as f64;
    if values.len() < 2 {
        return (m, f64::NAN);
    }
    let variance = values.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (variance / n).sqrt())
}

fn write_report(repo: &Path, lines: &[Line], notes: &[String], settings: &Settings) {
    let Settings { rows, seeds, .. } = settings;
    let mut md = String::new();
    writeln!(md, "# graspx-forest accuracy suite against scikit-learn\n").unwrap();
    writeln!(
        md,
        "20 trees, max_features = sqrt, gini, bootstrap, fully grown, one thread on both \
         sides; {seeds} seeds per family (the seed makes the table and seeds both forests), \
         {rows} rows per synthetic table, the first 80 % for training. Generated by \
         `cargo bench -p graspx-forest --bench forest_suite`; machine: {} logical CPUs, shared \
         with other jobs while measured (the two sides take turns fit by fit). AUC: mean over \
         the seeds of the held-out AUC; Δ = ours − scikit-learn (target ≥ −0.003), ± its standard \
         error over the seeds (each seed draws a new table and new forests on both sides, so \
         per-seed Δ scatters by several thousandths even between two exact CART forests); speed-up: \
         scikit-learn's total fit CPU time (the process's, during the fits) over ours; wall \
         times beside.\n",
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(0)
    )
    .unwrap();
    writeln!(
        md,
        "| family | table | AUC ours | AUC scikit-learn | Δ ± s.e. | per-seed Δ (min, max) | fit CPU ours (s) | fit CPU scikit-learn (s) | speed-up | fit wall ours / scikit-learn (s) |"
    )
    .unwrap();
    writeln!(md, "|---|---|---:|---:|---:|---|---:|---:|---:|---:|").unwrap();
    for line in lines {
        let deltas: Vec<f64> = line
            .ours_auc
            .iter()
            .zip(&line.theirs_auc)
            .map(|(a, b)| a - b)
            .collect();
        let (low, high) = deltas
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &d| {
                (l.min(d), h.max(d))
            });
        let (delta, error) = mean_and_error(&deltas);
        writeln!(
            md,
            "| {} | {} | {:.4} | {:.4} | {:+.4} ± {:.4} | {:+.4}, {:+.4} | {:.2} | {:.2} | {:.1}× | {:.1} / {:.1} |",
            line.name,
            line.shape,
            mean(&line.ours_auc),
            mean(&line.theirs_auc),
            delta,
            error,
            low,
            high,
            line.ours_cpu_s,
            line.theirs_cpu_s,
            line.theirs_cpu_s / line.ours_cpu_s,
            line.ours_fit_s,
            line.theirs_fit_s
        )
        .unwrap();
    }
    writeln!(md, "\nFamilies:\n").unwrap();
    for line in lines {
        writeln!(md, "- **{}**: {}", line.name, line.about).unwrap();
    }
    writeln!(md).unwrap();
    for note in notes {
        writeln!(md, "- {note}").unwrap();
    }
    let file = if settings.only.is_some() {
        "forest_suite.only.md"
    } else {
        "forest_suite.md"
    };
    let out = repo.join("results/benchmarks").join(file);
    fs::create_dir_all(out.parent().unwrap()).expect("results/benchmarks");
    let temp = out.with_extension("md.tmp");
    fs::write(&temp, &md).expect("write the suite table");
    fs::rename(&temp, &out).expect("move the suite table into place");
    println!("\n{md}\nwrote {}", out.display());
}
