//! `graspx export --format onnx` checked by runtimes no one here wrote: the smoke experiment's
//! select-stage models and a forest trained on all its metric columns are exported, then loaded
//! by tract (a Rust ONNX runtime) and by Python's `onnx` checker and ONNX Runtime, which score
//! every row of `metrics.parquet` and must give `graspx predict`'s probabilities to 1e-6 and its
//! labels: the default (`--precision double`) export on the metrics as they are (ONNX Runtime;
//! tract refuses double thresholds, checked too), the `--precision float` export (the one tract
//! runs) on the metrics rounded to float32, the inputs it is exact for, by both runtimes. Both
//! feed the model's one `[N, F]` input with the table's columns in the order the model's
//! metadata names, as a user would.

mod support;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use graspx::classifier::{FeatureTable, TrainedClassifier};
use graspx::engine::parquet_io::{read_parquet, write_parquet_atomic};
use graspx::engine::{ProgressFactory, RunOptions, StageId};
use graspx::export::onnx::{IR_VERSION, ML_OPSET, OPSET};
use graspx::manifest::Manifest;
use graspx::pipeline;
use tract_onnx::prelude::*;

const TOLERANCE: f64 = 1e-6;

fn graspx(args: &[&str]) -> Output {
    support::graspx_ok(Path::new("."), args)
}

fn path_str(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// The smoke experiment through the select stage; returns its output directory.
fn smoke_until_select(base: &Path) -> PathBuf {
    let manifest =
        Manifest::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/smoke.toml"))
            .unwrap();
    pipeline::pipeline(&manifest, base, ProgressFactory::silent())
        .unwrap()
        .run(&RunOptions::with_jobs(2).until(StageId::Select))
        .unwrap();
    base.join(manifest.output_dir())
}

/// One model to check: its JSON, one ONNX export, the table it scores and `graspx predict`'s
/// probabilities on that table.
struct Case {
    name: String,
    model: TrainedClassifier,
    onnx: PathBuf,
    table: PathBuf,
    expected: Vec<f64>,
}

/// `precision` None: the default (double).
fn case(dir: &Path, json: &Path, precision: Option<&str>, table: &Path) -> Case {
    let stem = json.file_stem().unwrap().to_string_lossy();
    let shown = precision.unwrap_or("double");
    let name = format!("{stem} ({shown})");
    let onnx = dir.join(format!("{stem}_{shown}.onnx"));
    let mut args = vec![
        "export",
        "--model",
        path_str(json),
        "--format",
        "onnx",
        "--output",
        path_str(&onnx),
    ];
    if let Some(precision) = precision {
        args.extend(["--precision", precision]);
    }
    graspx(&args);
    let printed = graspx(&[
        "predict",
        "--model",
        path_str(json),
        "--input",
        path_str(table),
    ]);
    let expected: Vec<f64> = String::from_utf8(printed.stdout)
        .unwrap()
        .lines()
        .skip(1)
        .map(|line| line.parse().unwrap())
        .collect();
    Case {
        name,
        model: TrainedClassifier::load(json).unwrap(),
        onnx,
        table: table.to_path_buf(),
        expected,
    }
}

/// Probabilities and labels against `graspx predict`, row by row.
fn compare(case: &Case, runtime: &str, probabilities: &[[f64; 2]], labels: &[i64]) {
    assert_eq!(probabilities.len(), case.expected.len(), "{}", case.name);
    assert_eq!(labels.len(), case.expected.len(), "{}", case.name);
    let mut worst = 0.0f64;
    for (row, ((&p, [q0, q1]), &label)) in case
        .expected
        .iter()
        .zip(probabilities)
        .zip(labels)
        .enumerate()
    {
        let error = (q1 - p).abs().max((q0 - (1.0 - p)).abs());
        worst = worst.max(error);
        assert!(
            error <= TOLERANCE,
            "{runtime}, {}: row {row}: graspx predict {p}, ONNX [{q0}, {q1}]",
            case.name
        );
        if (p - 0.5).abs() > TOLERANCE {
            assert_eq!(
                label,
                i64::from(p > 0.5),
                "{runtime}, {}: row {row} (p = {p})",
                case.name
            );
        }
    }
    println!(
        "{runtime}, {}: {} rows, largest difference {worst:.2e}",
        case.name,
        case.expected.len()
    );
}

/// Scores the rows with tract: one [N, F] float32 tensor, the model's columns in order.
fn check_with_tract(case: &Case) {
    let table = FeatureTable::read(&case.table, Some(&case.model.columns), None).unwrap();
    let rows = table.records.nrows();
    let values: Vec<f32> = table.records.iter().map(|&x| x as f32).collect();
    let inputs: TVec<TValue> = tvec![
        Tensor::from_shape(&[rows, table.records.ncols()], &values)
            .unwrap()
            .into()
    ];
    let model = tract_onnx::onnx()
        .model_for_path(&case.onnx)
        .unwrap()
        .into_optimized()
        .unwrap()
        .into_runnable()
        .unwrap();
    let outputs = model.run(inputs).unwrap();
    assert_eq!(outputs[1].shape(), [rows, 2]);
    let scores: Vec<f32> = outputs[1]
        .to_plain_array_view::<f32>()
        .unwrap()
        .iter()
        .copied()
        .collect();
    let probabilities: Vec<[f64; 2]> = scores
        .chunks(2)
        .map(|pair| [f64::from(pair[0]), f64::from(pair[1])])
        .collect();
    // tract's label output for the binary layout is the arg-max of the raw per-class sums
    // (class 0 holds them all), not of the probabilities, so labels come from the latter here.
    let labels: Vec<i64> = probabilities
        .iter()
        .map(|[_, q1]| i64::from(*q1 > 0.5))
        .collect();
    compare(case, "tract", &probabilities, &labels);
}

/// tract 0.23 reads `TreeEnsembleClassifier` thresholds only from the float32 `nodes_values`
/// attribute (and casts inputs to float32), so it refuses the double export at load, naming the
/// attribute: the float export is the one for tract. Should tract learn
/// `nodes_values_as_tensor`, this fails and the double export joins the tract checks.
fn tract_refuses_double(case: &Case) {
    let error = match tract_onnx::onnx().model_for_path(&case.onnx) {
        Ok(_) => panic!("{}: tract now loads the double export", case.name),
        Err(error) => format!("{error:?}"),
    };
    assert!(error.contains("nodes_values"), "{}: {error}", case.name);
}

#[derive(serde::Deserialize)]
struct PythonRun {
    ir_version: i64,
    opsets: std::collections::BTreeMap<String, i64>,
    inputs: Vec<String>,
    input_types: Vec<String>,
    input_shapes: Vec<Vec<serde_json::Value>>,
    outputs: Vec<String>,
    metadata: std::collections::BTreeMap<String, String>,
    label: Vec<i64>,
    probabilities: Vec<[f64; 2]>,
}

/// `onnx.checker.check_model` and ONNX Runtime, through tests/python/onnx_predict.py.
fn check_with_onnxruntime(python: &str, case: &Case) {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/onnx_predict.py");
    let output = Command::new(python)
        .arg(&script)
        .arg(&case.onnx)
        .arg(&case.table)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}: {}",
        case.name,
        String::from_utf8_lossy(&output.stderr)
    );
    let run: PythonRun = serde_json::from_slice(&output.stdout).unwrap();
    assert_eq!(run.ir_version, IR_VERSION);
    assert_eq!(run.opsets["ai.onnx"], OPSET);
    assert_eq!(run.opsets["ai.onnx.ml"], ML_OPSET);
    assert_eq!(run.inputs, ["features"], "one input");
    assert_eq!(
        run.input_shapes,
        [vec![
            serde_json::Value::from("N"),
            serde_json::Value::from(case.model.columns.len())
        ]],
        "[N, F] with a free batch dimension"
    );
    let element = if case.name.contains("(float)") {
        "tensor(float)"
    } else {
        "tensor(double)"
    };
    assert!(
        run.input_types.iter().all(|t| t == element),
        "{}: inputs {:?}",
        case.name,
        run.input_types
    );
    assert_eq!(run.outputs, ["label", "probabilities"]);
    assert_eq!(run.metadata["graspx.label"], case.model.label);
    let columns: Vec<String> = serde_json::from_str(&run.metadata["graspx.columns"]).unwrap();
    assert_eq!(
        columns, case.model.columns,
        "the column order in the metadata"
    );
    compare(case, "onnxruntime", &run.probabilities, &run.label);
}

#[test]
fn exported_forests_predict_the_smoke_metrics_like_graspx_predict() {
    let dir = tempfile::tempdir().unwrap();
    let output = smoke_until_select(dir.path());
    let metrics = output.join("metrics.parquet");
    // A forest on every metric column: many more thresholds than the selected models.
    let full = dir.path().join("all_columns.json");
    graspx(&[
        "train",
        "--input",
        path_str(&metrics),
        "--label",
        "success",
        "--seed",
        "3",
        "--output",
        path_str(&full),
    ]);
    let mut jsons = vec![full];
    let mut saved: Vec<PathBuf> = std::fs::read_dir(&output)
        .unwrap()
        .map(|entry| entry.unwrap().path())
        .filter(|path| {
            let name = path.file_name().unwrap().to_string_lossy();
            name.starts_with("model_") && name.ends_with(".json")
        })
        .collect();
    saved.sort();
    assert!(!saved.is_empty(), "the select stage saves its models");
    jsons.extend(saved);
    // The metrics as a float32 sensor would deliver them: every Float64 column rounded.
    let rounded = dir.path().join("metrics_f32.parquet");
    round_to_f32(&metrics, &rounded);
    let floats: Vec<Case> = jsons
        .iter()
        .map(|json| case(dir.path(), json, Some("float"), &rounded))
        .collect();
    let doubles: Vec<Case> = jsons
        .iter()
        .map(|json| case(dir.path(), json, None, &metrics))
        .collect();
    assert!(
        floats[0].model.columns.len() > 70,
        "trained on every column"
    );
    for case in &floats {
        check_with_tract(case);
    }
    tract_refuses_double(&doubles[0]);
    let Some(python) = support::python_with("onnx, onnxruntime, numpy, pyarrow.parquet") else {
        return;
    };
    for case in floats.iter().chain(&doubles) {
        check_with_onnxruntime(&python, case);
    }
}

/// Writes `input` with every Float64 column rounded to float32 (and stored as Float64 again).
fn round_to_f32(input: &Path, output: &Path) {
    use arrow::array::{Array, ArrayRef, Float64Array, RecordBatch};
    use arrow::datatypes::DataType;
    use std::sync::Arc;
    let batch = read_parquet(input).unwrap();
    let columns: Vec<ArrayRef> = batch
        .columns()
        .iter()
        .map(|column| match column.data_type() {
            DataType::Float64 => {
                let values = column.as_any().downcast_ref::<Float64Array>().unwrap();
                assert_eq!(values.null_count(), 0);
                let rounded: Vec<f64> = values
                    .values()
                    .iter()
                    .map(|&x| f64::from(x as f32))
                    .collect();
                Arc::new(Float64Array::from(rounded)) as ArrayRef
            }
            _ => Arc::clone(column),
        })
        .collect();
    let rounded = RecordBatch::try_new(batch.schema(), columns).unwrap();
    write_parquet_atomic(output, &batch.schema(), &[rounded]).unwrap();
}
