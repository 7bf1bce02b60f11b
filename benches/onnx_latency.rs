//! Benchmark: latency of one forest, measured side by side in one run, one row per call and
//! 1000 rows per call — graspx's own forest (`predict_proba_row`, what `graspx predict` runs per
//! row; `predict_proba` on a batch), the float32 ONNX export run by tract (Rust), and both
//! exports (the default double, and float32) run by ONNX Runtime from Python
//! (`onnx_latency.py`, interpreter from `GRASPX_PYTHON` or `python3`; SKIPPED without
//! onnxruntime).
//!
//! The forest: 20 trees (the paper's forest) trained on every metric column of the smoke
//! experiment, simulated here into a temporary directory. Each ONNX side feeds the export's one
//! [N, F] input: [1, F] per row, [1000, F] per batch (the rows repeated in order); every side
//! keeps its fastest of 3 passes. Writes `results/benchmarks/onnx_latency.md` (no paths of this
//! machine in it).
//!
//! Run: `cargo bench --bench onnx_latency`.

use std::fmt::Write as _;
use std::path::Path;
use std::process::Command;
use std::time::Instant;

use graspx::classifier::{FeatureTable, TrainedClassifier};
use graspx::engine::{ProgressFactory, RunOptions, StageId};
use graspx::export::{OnnxExport, Precision};
use graspx::forest::RandomForestParams;
use graspx::manifest::Manifest;
use graspx::pipeline;
use tract_onnx::prelude::*;

const PASSES: usize = 3;
const SEED: u64 = 5;
/// Rows per call of the batch measurement.
const BATCH: usize = 1000;
/// Batches per pass.
const BATCHES: usize = 20;

/// Fastest of [`PASSES`] passes of `pass`, in µs per one of its `calls` calls.
fn per_call_micros(calls: usize, mut pass: impl FnMut() -> f64) -> f64 {
    let mut best = f64::INFINITY;
    let mut sink = 0.0;
    sink += pass(); // warm-up
    for _ in 0..PASSES {
        let start = Instant::now();
        sink += pass();
        best = best.min(start.elapsed().as_secs_f64());
    }
    std::hint::black_box(sink);
    best / calls as f64 * 1e6
}

fn main() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = tempfile::tempdir().expect("temp dir");
    let manifest = Manifest::load(&repo.join("experiments/smoke.toml")).expect("smoke manifest");
    pipeline::pipeline(&manifest, dir.path(), ProgressFactory::silent())
        .expect("pipeline")
        .run(&RunOptions::with_jobs(2).until(StageId::Extract))
        .expect("smoke run");
    let metrics = dir
        .path()
        .join(manifest.output_dir())
        .join("metrics.parquet");
    let table = FeatureTable::read(&metrics, None, Some("success")).expect("metrics table");
    let labels = table.labels.clone().expect("success labels");
    let forest = RandomForestParams::new()
        .trees(20)
        .seed(SEED)
        .fit_records(table.records.view(), labels.view())
        .expect("fit");
    let model = TrainedClassifier {
        columns: table.columns.clone(),
        label: "success".into(),
        forest,
    };
    let export = |precision: Precision| {
        let path = dir
            .path()
            .join(format!("model_{}.onnx", precision.element_name()));
        let bytes = OnnxExport::new(&model, precision).expect("export").bytes;
        std::fs::write(&path, bytes).expect("write");
        path
    };
    let (onnx_double, onnx_float) = (export(Precision::Double), export(Precision::Float));
    let rows: Vec<Vec<f64>> = table
        .records
        .rows()
        .into_iter()
        .map(|r| r.to_vec())
        .collect();
    // Enough calls per pass to time the fast sides well.
    let repeat = 20_000usize.div_ceil(rows.len());
    let calls = repeat * rows.len();

    let features = model.columns.len();
    let batch = ndarray::Array2::from_shape_fn((BATCH, features), |(i, j)| rows[i % rows.len()][j]);
    let graspx_row = per_call_micros(calls, || {
        let mut sum = 0.0;
        for _ in 0..repeat {
            for row in &rows {
                sum += model.forest.predict_proba_row(std::hint::black_box(row));
            }
        }
        sum
    });
    let graspx_batch = per_call_micros(BATCHES, || {
        let mut sum = 0.0;
        for _ in 0..BATCHES {
            sum += model
                .forest
                .predict_proba(std::hint::black_box(batch.view()))
                .sum();
        }
        sum
    });

    let tract_plan = |n: usize| {
        tract_onnx::onnx()
            .model_for_path(&onnx_float)
            .expect("tract loads")
            .with_input_fact(0, f32::fact([n, features]).into())
            .expect("input fact")
            .into_optimized()
            .expect("optimise")
            .into_runnable()
            .expect("runnable")
    };
    let (row_plan, batch_plan) = (tract_plan(1), tract_plan(BATCH));
    let row_tensors: Vec<Tensor> = rows
        .iter()
        .map(|row| {
            let values: Vec<f32> = row.iter().map(|&x| x as f32).collect();
            Tensor::from_shape(&[1, features], &values).expect("row tensor")
        })
        .collect();
    let batch_values: Vec<f32> = batch.iter().map(|&x| x as f32).collect();
    let batch_tensor = Tensor::from_shape(&[BATCH, features], &batch_values).expect("batch");
    let tract_row = per_call_micros(calls, || {
        let mut sum = 0.0;
        for _ in 0..repeat {
            for row in &row_tensors {
                let outputs = row_plan.run(tvec![row.clone().into()]).expect("tract runs");
                let scores = outputs[1].to_plain_array_view::<f32>().expect("scores");
                sum += f64::from(scores[[0, 1]]);
            }
        }
        sum
    });
    let tract_batch = per_call_micros(BATCHES, || {
        let mut sum = 0.0;
        for _ in 0..BATCHES {
            let outputs = batch_plan
                .run(tvec![batch_tensor.clone().into()])
                .expect("tract runs");
            let scores = outputs[1].to_plain_array_view::<f32>().expect("scores");
            sum += f64::from(scores[[0, 1]]);
        }
        sum
    });

    let python = std::env::var("GRASPX_PYTHON").unwrap_or_else(|_| "python3".into());
    let script = repo.join("benches/onnx_latency.py");
    let onnxruntime = |onnx: &Path| {
        Command::new(&python)
            .arg(&script)
            .arg(onnx)
            .arg(&metrics)
            .arg(PASSES.to_string())
            .output()
            .ok()
            .filter(|o| o.status.success())
            .and_then(|o| {
                let text = String::from_utf8_lossy(&o.stdout).into_owned();
                let mut numbers = text.split_whitespace().map(|n| n.parse::<f64>().ok());
                Some((numbers.next()??, numbers.next()??))
            })
    };
    let (ort_double, ort_float) = (onnxruntime(&onnx_double), onnxruntime(&onnx_float));

    let mut md = String::from("# Latency: graspx against its ONNX export\n\n");
    writeln!(
        md,
        "One forest (20 trees, {} nodes, {features} feature columns: every metric of the smoke \
         experiment), scored one row per call ({} rows, each call one [1, {features}] input) and \
         {BATCH} rows per call (one [{BATCH}, {features}] input, the rows repeated in order); \
         fastest of {PASSES} passes per side. Generated by `cargo bench --bench onnx_latency`; \
         machine: {} logical CPUs (shared with other jobs while measured).\n",
        model.forest.node_count(),
        rows.len(),
        std::thread::available_parallelism().map_or(0, |n| n.get())
    )
    .unwrap();
    md.push_str(
        "| runtime | call | µs per row, one row per call | × graspx | µs per 1000-row batch | \
         × graspx |\n|---|---|---:|---:|---:|---:|\n",
    );
    let mut line = |runtime: &str, call: &str, micros: Option<(f64, f64)>| match micros {
        Some((row, batch)) => writeln!(
            md,
            "| {runtime} | {call} | {row:.2} | {:.1}× | {batch:.0} | {:.1}× |",
            row / graspx_row,
            batch / graspx_batch
        )
        .unwrap(),
        None => writeln!(md, "| {runtime} | {call} | SKIPPED | | SKIPPED | |").unwrap(),
    };
    line(
        "graspx (Rust)",
        "`predict_proba_row` per row, `predict_proba` per batch (f64)",
        Some((graspx_row, graspx_batch)),
    );
    line(
        "tract 0.23 (Rust)",
        "`SimplePlan::run`, `--precision float` export (f32)",
        Some((tract_row, tract_batch)),
    );
    line(
        "ONNX Runtime (Python)",
        "`InferenceSession.run`, default export (float64)",
        ort_double,
    );
    line(
        "ONNX Runtime (Python)",
        "`InferenceSession.run`, `--precision float` export (float32)",
        ort_float,
    );
    if ort_double.is_none() || ort_float.is_none() {
        writeln!(
            md,
            "\nONNX Runtime: SKIPPED (the interpreter of GRASPX_PYTHON, or python3, could not run \
             benches/onnx_latency.py; install onnxruntime, numpy and pyarrow, or set \
             GRASPX_PYTHON)"
        )
        .unwrap();
    }
    print!("{md}");
    let out = repo.join("results/benchmarks/onnx_latency.md");
    std::fs::create_dir_all(out.parent().unwrap()).expect("results/benchmarks");
    std::fs::write(&out, md).expect("write the report");
    eprintln!("wrote results/benchmarks/onnx_latency.md");
}
