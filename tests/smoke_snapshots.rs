//! The smoke experiment (experiments/smoke.toml) end to end, all stages, into a temporary
//! output directory, with its results pinned as insta snapshots: the report's tables, the
//! group set kept at every selection iteration, a summary of the metrics table and the
//! headline numbers. Numbers are rounded to [`PRECISION`] decimals so the snapshots hold on any
//! x86-64 machine. Run twice (1 and 2 threads) to check that every published file is
//! byte-identical whatever `--jobs` is. Then every published Parquet file is read with pandas,
//! polars and DuckDB, which must see the rows, columns and values graspx wrote (skipped without
//! them outside CI; in CI, where `.ci/run` provisions them, a failure).
//!
//! In CI (CI=true) insta never writes snapshots, so a changed or missing one fails the test;
//! locally `cargo insta review` (or INSTA_UPDATE=always) accepts new ones.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use graspx::dataset::MetricsTable;
use graspx::engine::columns::Artifact;
use graspx::engine::parquet_io::read_parquet;
use graspx::engine::{ProgressFactory, RunOptions};
use graspx::evaluate::report::{TIMINGS_BEGIN, TIMINGS_END};
use graspx::manifest::Manifest;
use graspx::pipeline;
use graspx::select::artifacts::{SelectionRow, join_groups};

mod support;

fn smoke_manifest() -> Manifest {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/smoke.toml");
    Manifest::load(&path).unwrap()
}

/// Runs every stage into `base` and returns the output directory.
fn run(manifest: &Manifest, base: &Path, jobs: usize) -> PathBuf {
    let pipeline = pipeline::pipeline(manifest, base, ProgressFactory::silent()).unwrap();
    pipeline.run(&RunOptions::with_jobs(jobs)).unwrap();
    base.join(manifest.output_dir())
}

/// Every published file (relative path → bytes), without the engine's own bookkeeping.
fn published(output: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(dir: &Path, root: &Path, files: &mut BTreeMap<String, Vec<u8>>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            let name = path
                .strip_prefix(root)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            if name.starts_with(".cache") || name.ends_with(".lock") {
                continue;
            }
            if path.is_dir() {
                walk(&path, root, files);
            } else {
                files.insert(name, std::fs::read(&path).unwrap());
            }
        }
    }
    let mut files = BTreeMap::new();
    walk(output, output, &mut files);
    files
}

/// `report.md` without its block of wall times, the one part that differs between runs.
fn without_timings(report: &[u8]) -> String {
    let text = String::from_utf8(report.to_vec()).unwrap();
    let begin = text.find(TIMINGS_BEGIN).unwrap();
    let end = text.find(TIMINGS_END).unwrap() + TIMINGS_END.len();
    format!("{}{}", &text[..begin], &text[end..])
}

/// Decimal places of the numbers in the snapshots.
const PRECISION: u32 = 4;

fn round(value: f64, precision: u32) -> String {
    let text = format!("{value:.*}", precision as usize);
    // -0.0000 and 0.0000 are the same number; keep the snapshot free of the sign.
    if text
        .trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        text.trim_start_matches('-').to_owned()
    } else {
        text
    }
}

/// `value` with every number rounded to `precision` decimals (as strings, so the snapshot
/// shows exactly those digits).
fn rounded_json(value: &serde_json::Value, precision: u32) -> serde_json::Value {
    use serde_json::Value;
    match value {
        Value::Number(n) if n.is_f64() => {
            Value::String(round(n.as_f64().unwrap_or_default(), precision))
        }
        Value::Array(items) => {
            Value::Array(items.iter().map(|v| rounded_json(v, precision)).collect())
        }
        Value::Object(map) => Value::Object(
            map.iter()
                .map(|(k, v)| (k.clone(), rounded_json(v, precision)))
                .collect(),
        ),
        other => other.clone(),
    }
}

#[test]
fn smoke_experiment_results_are_pinned_and_independent_of_jobs() {
    let manifest = smoke_manifest();
    let precision = PRECISION;
    let one = tempfile::tempdir().unwrap();
    let two = tempfile::tempdir().unwrap();

    let started = Instant::now();
    let output = run(&manifest, one.path(), 2);
    eprintln!(
        "smoke experiment, all stages, 2 threads: {:.1} s",
        started.elapsed().as_secs_f64()
    );
    let started = Instant::now();
    let other = run(&manifest, two.path(), 1);
    eprintln!(
        "smoke experiment, all stages, 1 thread: {:.1} s",
        started.elapsed().as_secs_f64()
    );

    let (mut first, mut second) = (published(&output), published(&other));
    assert_eq!(
        first.keys().collect::<Vec<_>>(),
        second.keys().collect::<Vec<_>>()
    );
    let report = (
        first.remove("report.md").unwrap(),
        second.remove("report.md").unwrap(),
    );
    assert_eq!(without_timings(&report.0), without_timings(&report.1));
    for (name, bytes) in &first {
        assert!(
            bytes == &second[name],
            "{name} differs between --jobs 2 and --jobs 1"
        );
    }
    for expected in [
        "summary.json",
        "figures/figure_5.png",
        "figures/figure_6.svg",
        "tables/table_ii.csv",
    ] {
        assert!(first.contains_key(expected), "{expected} not published");
    }

    // The gallery: two pictures per drawn attempt, at least one attempt per shape (a note
    // instead where this machine cannot render; CI installs what rendering needs).
    let text = without_timings(&report.0);
    assert!(text.contains("## Gallery"));
    let pictures = first
        .keys()
        .filter(|name| name.starts_with("figures/gallery/") && name.ends_with(".png"))
        .count();
    if text.contains("> Note: no pictures") {
        support::skip("gallery: this machine cannot render");
    } else {
        let captions =
            text.matches("\n- Success: ").count() + text.matches("\n- Failure: ").count();
        assert!(captions >= manifest.simulate.shapes.len(), "{text}");
        assert_eq!(pictures, 2 * captions);
    }

    // The report's tables, as Markdown (already rounded for people, coarser than `precision`).
    let tables: String = first
        .iter()
        .filter(|(name, _)| name.starts_with("tables/") && name.ends_with(".md"))
        .map(|(name, bytes)| format!("## {name}\n\n{}\n", String::from_utf8_lossy(bytes)))
        .collect();
    insta::assert_snapshot!("smoke_tables", tables);

    // The set kept at every iteration of every search seed, straight from selection.parquet.
    let selection = SelectionRow::read(&output.join(SelectionRow::FILE)).unwrap();
    let path: String = selection
        .iter()
        .filter(|row| row.kept)
        .map(|row| {
            format!(
                "{} seed {} {} {:>2} {:<28} auc {} | {}\n",
                row.run,
                row.search_seed,
                row.direction,
                row.iteration,
                row.candidate.map_or("(start)", |group| group.name()),
                round(row.auc, precision),
                join_groups(&row.groups)
            )
        })
        .collect();
    insta::assert_snapshot!("smoke_selection_path", path);

    // The metrics table: per column mean, min and max over the analysed (stable) attempts.
    let table = MetricsTable::read(&output.join("metrics.parquet")).unwrap();
    let mut metrics = format!(
        "{} analysed attempts, {} successes, {} unstable dropped\n",
        table.labels.len(),
        table.labels.iter().filter(|&&l| l).count(),
        table.unstable_dropped
    );
    for (j, column) in table.columns.iter().enumerate() {
        let values = table.features.column(j);
        let mean = values.sum() / values.len() as f64;
        let min = values.iter().copied().fold(f64::INFINITY, f64::min);
        let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        metrics += &format!(
            "{:<36} mean {:>10} min {:>10} max {:>10}\n",
            column.name,
            round(mean, precision),
            round(min, precision),
            round(max, precision)
        );
    }
    insta::assert_snapshot!("smoke_metrics_summary", metrics);

    // The headline numbers.
    let summary: serde_json::Value = serde_json::from_slice(&first["summary.json"]).unwrap();
    let rounded = serde_json::to_string_pretty(&rounded_json(&summary, precision)).unwrap();
    insta::assert_snapshot!("smoke_summary", rounded);

    let parquet: Vec<&String> = first.keys().filter(|n| n.ends_with(".parquet")).collect();
    assert!(parquet.len() >= 7, "{parquet:?}");
    every_file_reads_in_pandas_polars_and_duckdb(&output, &parquet);
}

/// What graspx itself reads in a Parquet file: rows, column names, and the sum of its first
/// top-level Float64 column (if any), the value the Python readers must agree on.
fn own_reading(path: &Path) -> (usize, Vec<String>, Option<(String, f64)>) {
    use arrow::array::{Array, Float64Array};
    let batch = read_parquet(path).unwrap();
    let schema = batch.schema();
    let columns = schema.fields().iter().map(|f| f.name().clone()).collect();
    let probe = schema
        .fields()
        .iter()
        .position(|f| f.data_type() == &arrow::datatypes::DataType::Float64)
        .map(|at| {
            let values = batch
                .column(at)
                .as_any()
                .downcast_ref::<Float64Array>()
                .unwrap();
            let sum = (0..values.len())
                .filter(|&i| values.is_valid(i))
                .map(|i| values.value(i))
                .sum();
            (schema.field(at).name().clone(), sum)
        });
    (batch.num_rows(), columns, probe)
}

const READERS: &str = r#"
import json, sys
import duckdb, pandas, polars
out = []
for item in json.loads(sys.argv[1]):
    path, probe = item["path"], item["probe"]
    frame = pandas.read_parquet(path)
    out.append(dict(reader="pandas", path=path, rows=len(frame), columns=[str(c) for c in frame.columns],
                    sum=float(frame[probe].sum()) if probe else None))
    frame = polars.read_parquet(path)
    out.append(dict(reader="polars", path=path, rows=frame.height, columns=frame.columns,
                    sum=float(frame[probe].sum()) if probe else None))
    con = duckdb.connect()
    rows = con.execute("SELECT count(*) FROM read_parquet(?)", [path]).fetchone()[0]
    columns = [d[0] for d in con.execute("SELECT * FROM read_parquet(?) LIMIT 0", [path]).description]
    total = None
    if probe:
        quoted = '"' + probe.replace('"', '""') + '"'
        total = float(con.execute(f"SELECT sum({quoted}) FROM read_parquet(?)", [path]).fetchone()[0])
    out.append(dict(reader="duckdb", path=path, rows=rows, columns=columns, sum=total))
print(json.dumps(out))
"#;

/// The Python readers the README promises see what graspx wrote, file by file.
fn every_file_reads_in_pandas_polars_and_duckdb(output: &Path, files: &[&String]) {
    let Some(python) = support::python_with("pandas, polars, duckdb, pyarrow") else {
        return;
    };
    let expected: BTreeMap<String, _> = files
        .iter()
        .map(|name| {
            let path = output.join(name).display().to_string();
            (path, own_reading(&output.join(name)))
        })
        .collect();
    let request: Vec<serde_json::Value> = expected
        .iter()
        .map(|(path, (_, _, probe))| {
            serde_json::json!({ "path": path, "probe": probe.as_ref().map(|(name, _)| name) })
        })
        .collect();
    let run = std::process::Command::new(python)
        .args(["-c", READERS, &serde_json::Value::from(request).to_string()])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "the Python readers failed:\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let readings: Vec<serde_json::Value> = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(readings.len(), 3 * files.len());
    for reading in &readings {
        let path = reading["path"].as_str().unwrap();
        let reader = reading["reader"].as_str().unwrap();
        let (rows, columns, probe) = &expected[path];
        assert_eq!(reading["rows"], *rows, "{reader} on {path}");
        assert_eq!(
            reading["columns"],
            serde_json::json!(columns),
            "{reader} on {path}"
        );
        if let Some((column, sum)) = probe {
            let theirs = reading["sum"].as_f64().unwrap();
            assert!(
                (theirs - sum).abs() <= 1e-9 * sum.abs().max(1.0),
                "{reader} on {path}: sum of {column} is {theirs}, graspx reads {sum}"
            );
        }
    }
}
