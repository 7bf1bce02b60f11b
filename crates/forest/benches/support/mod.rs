//! What both forest benchmarks share: data sets as .npy files for the scikit-learn script,
//! running that script, the paper run's metrics as a data set, CPU time and machine load.

// Each benchmark uses only part of this.
#![allow(dead_code)]

use std::fs::{self, File};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use arrow::array::AsArray;
use arrow::datatypes::{DataType, Float64Type};
use ndarray::{Array1, Array2, ArrayView2, s};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;

/// A train/test split of one table.
pub struct DataSet {
    pub name: String,
    pub train_x: Array2<f64>,
    pub train_y: Array1<bool>,
    pub test_x: Array2<f64>,
    pub test_y: Array1<bool>,
}

/// An experiment's stable rows: every Float64 column, label `success`, a seeded 80/20 split.
pub fn experiment_metrics(experiment: &str, path: &Path, seed: u64) -> Option<DataSet> {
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
    keep.shuffle(&mut ChaCha8Rng::seed_from_u64(seed));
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

/// This process's CPU time so far (user + system, every thread), from /proc/self/stat.
pub fn process_cpu_seconds() -> f64 {
    let stat = fs::read_to_string("/proc/self/stat").expect("/proc/self/stat (Linux)");
    // Fields after the parenthesised command name: state is the first, utime the 12th.
    let after_name = &stat[stat.rfind(')').expect("stat format") + 2..];
    let fields: Vec<&str> = after_name.split_whitespace().collect();
    let ticks: f64 = fields[11].parse::<f64>().unwrap() + fields[12].parse::<f64>().unwrap();
    ticks / clock_ticks_per_second()
}

/// `getconf CLK_TCK` (100 on every Linux this runs on, but asked rather than assumed), asked
/// once per run.
pub fn clock_ticks_per_second() -> f64 {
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

/// The machine's load average (Linux), since timings on a shared machine depend on it.
pub fn load_average() -> String {
    fs::read_to_string("/proc/loadavg")
        .map(|text| {
            text.split_whitespace()
                .take(3)
                .collect::<Vec<_>>()
                .join(", ")
        })
        .unwrap_or_else(|_| "unknown".into())
}

pub fn write_npy_f64(path: &Path, x: ArrayView2<f64>) {
    let data: Vec<u8> = x.iter().flat_map(|v| v.to_le_bytes()).collect();
    write_npy(
        path,
        "<f8",
        &format!("({}, {})", x.nrows(), x.ncols()),
        &data,
    );
}

pub fn write_npy_bool(path: &Path, y: &Array1<bool>) {
    let data: Vec<u8> = y.iter().map(|&b| b as u8).collect();
    write_npy(path, "|u1", &format!("({},)", y.len()), &data);
}

/// NumPy .npy version 1.0: magic, header dict padded to a multiple of 64 bytes, raw C-order data.
pub fn write_npy(path: &Path, dtype: &str, shape: &str, data: &[u8]) {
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

pub fn write_set(prefix: &Path, set: &DataSet) {
    let p = |suffix: &str| PathBuf::from(format!("{}_{suffix}.npy", prefix.display()));
    write_npy_f64(&p("train_x"), set.train_x.view());
    write_npy_bool(&p("train_y"), &set.train_y);
    write_npy_f64(&p("test_x"), set.test_x.view());
    write_npy_bool(&p("test_y"), &set.test_y);
}

/// One scikit-learn fit as the Python script reports it.
pub struct SklearnFit {
    pub threads: usize,
    pub fit_s: f64,
    pub fit_cpu_s: f64,
    pub predict_s: f64,
    pub accuracy: f64,
    pub auc: f64,
    pub version: String,
}

/// Runs `sklearn_forest.py` on the set written at `prefix`; Err names why it could not.
pub fn sklearn(
    python: &str,
    prefix: &Path,
    seed: u64,
    threads: usize,
) -> Result<SklearnFit, String> {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/sklearn_forest.py");
    let output = Command::new(python)
        .arg(script)
        .arg(prefix)
        .arg(seed.to_string())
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
    let line = stdout
        .lines()
        .last()
        .ok_or_else(|| format!("{python} printed no result"))?;
    let value: serde_json::Value =
        serde_json::from_str(line).map_err(|e| format!("{e}: {line}"))?;
    let number = |key: &str| value[key].as_f64().unwrap_or(f64::NAN);
    Ok(SklearnFit {
        threads: number("threads") as usize,
        fit_s: number("fit_s"),
        fit_cpu_s: number("fit_cpu_s"),
        predict_s: number("predict_s"),
        accuracy: number("accuracy"),
        auc: number("auc"),
        version: value["version"].as_str().unwrap_or("?").to_owned(),
    })
}

/// The interpreter as a committed report names it: its file name (`python3`, or a venv's
/// `python` and that it came from GRASPX_PYTHON), never this machine's absolute path.
pub fn python_shown(python: &str) -> String {
    let name = Path::new(python)
        .file_name()
        .map_or_else(|| python.to_owned(), |n| n.to_string_lossy().into_owned());
    if std::env::var_os("GRASPX_PYTHON").is_some() {
        format!("`{name}` (GRASPX_PYTHON)")
    } else {
        format!("`{name}`")
    }
}
