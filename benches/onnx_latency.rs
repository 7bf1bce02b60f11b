//! Benchmark: single-row latency of one forest, measured side by side in one run — graspx's own
//! `predict_proba_row` (what `graspx predict` runs per row), the float32 ONNX export run by tract
//! (Rust), and both exports (the default double, and float32) run by ONNX Runtime from Python
//! (`onnx_latency.py`, interpreter from `GRASPX_PYTHON` or `python3`; SKIPPED without
//! onnxruntime).
//!
//! The forest: 20 trees (the paper's forest) trained on every metric column of the smoke
//! experiment, simulated here into a temporary directory. Each side scores the same rows one at
//! a time, the ONNX sides as one [1, 1] tensor per column; every side keeps its fastest
//! of 3 passes. Writes `results/benchmarks/onnx_latency.md`.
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

/// Fastest of [`PASSES`] passes of `score` over every row, in µs per row.
fn per_row_micros(rows: usize, mut pass: impl FnMut() -> f64) -> f64 {
    let mut best = f64::INFINITY;
    let mut sink = 0.0;
    sink += pass(); // warm-up
    for _ in 0..PASSES {
        let start = Instant::now();
        sink += pass();
        best = best.min(start.elapsed().as_secs_f64());
    }
    std::hint::black_box(sink);
    best / rows as f64 * 1e6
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

    let graspx = per_row_micros(calls, || {
        let mut sum = 0.0;
        for _ in 0..repeat {
            for row in &rows {
                sum += model.forest.predict_proba_row(std::hint::black_box(row));
            }
        }
        sum
    });

    let mut runnable = tract_onnx::onnx()
        .model_for_path(&onnx_float)
        .expect("tract loads");
    for input in 0..model.columns.len() {
        runnable = runnable
            .with_input_fact(input, f32::fact([1, 1]).into())
            .expect("input fact");
    }
    let runnable = runnable
        .into_optimized()
        .expect("optimise")
        .into_runnable()
        .expect("runnable");
    let tract = per_row_micros(calls, || {
        let mut sum = 0.0;
        for _ in 0..repeat {
            for row in &rows {
                let inputs: TVec<TValue> =
                    row.iter().map(|&x| tensor2(&[[x as f32]]).into()).collect();
                let outputs = runnable.run(inputs).expect("tract runs");
                let scores = outputs[1].to_plain_array_view::<f32>().expect("scores");
                sum += f64::from(scores[[0, 1]]);
            }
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
                String::from_utf8_lossy(&o.stdout)
                    .trim()
                    .parse::<f64>()
                    .ok()
            })
    };
    let (ort_double, ort_float) = (onnxruntime(&onnx_double), onnxruntime(&onnx_float));

    let mut md = String::from("# Single-row latency: graspx against its ONNX export\n\n");
    writeln!(
        md,
        "One forest (20 trees, {} nodes, {} feature columns: every metric of the smoke \
         experiment), {} rows scored one at a time, fastest of {PASSES} passes per side. \
         Generated by `cargo bench --bench onnx_latency`; machine: {} logical CPUs (shared \
         with other jobs while measured).\n",
        model.forest.node_count(),
        model.columns.len(),
        rows.len(),
        std::thread::available_parallelism().map_or(0, |n| n.get())
    )
    .unwrap();
    md.push_str("| runtime | call | µs per row | × graspx |\n|---|---|---:|---:|\n");
    let mut line = |runtime: &str, call: &str, micros: Option<f64>| match micros {
        Some(m) => writeln!(md, "| {runtime} | {call} | {m:.2} | {:.1}× |", m / graspx).unwrap(),
        None => writeln!(md, "| {runtime} | {call} | SKIPPED | |").unwrap(),
    };
    line(
        "graspx (Rust)",
        "`RandomForest::predict_proba_row`, f64 row",
        Some(graspx),
    );
    line(
        "tract 0.23 (Rust)",
        "`SimplePlan::run`, one [1, 1] f32 tensor per column",
        Some(tract),
    );
    line(
        "ONNX Runtime (Python)",
        "`InferenceSession.run`, default export: one [1, 1] float64 array per column",
        ort_double,
    );
    line(
        "ONNX Runtime (Python)",
        "`InferenceSession.run`, `--precision float`: one [1, 1] float32 array per column",
        ort_float,
    );
    if ort_double.is_none() || ort_float.is_none() {
        writeln!(
            md,
            "\nONNX Runtime: SKIPPED ({python} could not run {}; install onnxruntime, numpy and \
             pyarrow, or set GRASPX_PYTHON)",
            script.display()
        )
        .unwrap();
    }
    print!("{md}");
    let out = repo.join("results/benchmarks/onnx_latency.md");
    std::fs::create_dir_all(out.parent().unwrap()).expect("results/benchmarks");
    std::fs::write(&out, md).expect("write the report");
    eprintln!("wrote {}", out.display());
}
