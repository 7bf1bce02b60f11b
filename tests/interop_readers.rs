//! Every Parquet artifact of the smoke experiment opens in the tools the README promises:
//! pandas, polars and DuckDB, each reading the same rows and columns as pyarrow.

mod support;

use std::path::Path;

use graspx::engine::{ProgressFactory, RunOptions};
use graspx::manifest::Manifest;
use graspx::pipeline;

const READ_ALL: &str = r#"
import glob, os, sys
import duckdb, pandas, polars, pyarrow.parquet as pq

files = sorted(glob.glob(os.path.join(sys.argv[1], "*.parquet")))
assert len(files) >= 8, files
for path in files:
    table = pq.read_table(path)
    rows, columns = table.num_rows, table.num_columns
    frame = pandas.read_parquet(path)
    assert frame.shape == (rows, columns), (path, "pandas", frame.shape, rows, columns)
    pl = polars.read_parquet(path)
    assert pl.shape == (rows, columns), (path, "polars", pl.shape, rows, columns)
    counted = duckdb.sql(f"SELECT count(*) FROM read_parquet('{path}')").fetchall()[0][0]
    described = len(duckdb.sql(f"DESCRIBE SELECT * FROM read_parquet('{path}')").fetchall())
    assert (counted, described) == (rows, columns), (path, "duckdb", counted, described)
    print(os.path.basename(path), rows, columns)
print("read", len(files), "files")
"#;

#[test]
fn every_smoke_artifact_reads_in_pandas_polars_and_duckdb() {
    let Some(python) = support::python_with("pyarrow, pandas, polars, duckdb") else {
        return;
    };
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/smoke.toml");
    let manifest = Manifest::load(&path).unwrap();
    let base = tempfile::tempdir().unwrap();
    pipeline::pipeline(&manifest, base.path(), ProgressFactory::silent())
        .unwrap()
        .run(&RunOptions::with_jobs(2))
        .unwrap();
    let output = base.path().join(manifest.output_dir());
    let run = std::process::Command::new(&python)
        .args(["-c", READ_ALL])
        .arg(&output)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    for artifact in ["episodes.parquet", "metrics.parquet", "noise.parquet"] {
        assert!(stdout.contains(artifact), "{artifact} not read:\n{stdout}");
    }
}
