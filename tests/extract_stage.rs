//! The extract stage in the real pipeline (simulate → extract → a downstream reader): its
//! output is cached, and changing `[extract]` re-runs extract and what reads it, never simulate.

use std::path::Path;

use graspx::engine::atomic::write_file_atomic;
use graspx::engine::parquet_io::read_parquet;
use graspx::engine::{
    Pipeline, ProgressFactory, RunOptions, RunReport, Stage, StageContext, StageId, StageOutput,
};
use graspx::extract::stage::METRICS_FILE;
use graspx::manifest::Manifest;
use graspx::pipeline;
use graspx::vocabulary::registry::MetricGroup;

const MANIFEST: &str = r#"
[experiment]
name = "tiny"
seed = 5
output = "out"

[simulate]
shapes = ["box"]
sizes = ["medium"]
orientations = ["normal", "top_down"]
attempts_per_configuration = 3
chunk_size = 3
"#;

/// A later stage standing in for select: it reads the metrics table and counts its columns.
struct MetricsReader;

impl Stage for MetricsReader {
    fn id(&self) -> StageId {
        StageId::Select
    }

    fn code_version(&self) -> u32 {
        1
    }

    fn parameters(&self) -> serde_json::Value {
        serde_json::json!({})
    }

    fn run(&self, ctx: &StageContext) -> anyhow::Result<StageOutput> {
        let metrics = read_parquet(&ctx.input_file(StageId::Extract, METRICS_FILE)?)?;
        let file = "columns.txt";
        write_file_atomic(
            &ctx.output_file(file),
            metrics.num_columns().to_string().as_bytes(),
        )?;
        Ok(StageOutput::new().with_file(file, 1))
    }
}

fn run(dir: &Path, text: &str) -> RunReport {
    let manifest = Manifest::from_str(text, "tiny.toml").expect("manifest");
    let mut stages: Vec<Box<dyn Stage>> = pipeline::stages(&manifest)
        .into_iter()
        .filter(|stage| stage.id() <= StageId::Extract)
        .collect();
    stages.push(Box::new(MetricsReader));
    let output = dir.join(manifest.output_dir());
    Pipeline::new(stages, output)
        .expect("pipeline")
        .with_progress(ProgressFactory::silent())
        .run(&RunOptions::with_jobs(2))
        .expect("run")
}

#[test]
fn extract_is_cached_and_its_section_reruns_it_and_later_stages_only() {
    let dir = tempfile::tempdir().expect("temp dir");
    let first = run(dir.path(), MANIFEST);
    assert_eq!(
        first.ran(),
        [StageId::Simulate, StageId::Extract, StageId::Select]
    );
    assert_eq!(first.stages[1].rows.get(METRICS_FILE), Some(&6));
    let all_groups = std::fs::read_to_string(dir.path().join("out/columns.txt")).expect("read");
    // Every published table has the schema that schemas/ documents for it.
    let documented = pipeline::artifact_schemas();
    for file in ["episodes", "metrics"] {
        let table = read_parquet(&dir.path().join(format!("out/{file}.parquet"))).expect(file);
        let (_, schema) = documented
            .iter()
            .find(|(name, _)| *name == format!("{file}.arrow.json"))
            .unwrap_or_else(|| panic!("no schema for {file}"));
        assert_eq!(table.schema_ref(), schema, "{file}");
    }

    let again = run(dir.path(), MANIFEST);
    assert_eq!(
        again.cached(),
        [StageId::Simulate, StageId::Extract, StageId::Select]
    );

    let two_groups = format!("{MANIFEST}\n[extract]\ngroups = [\"obj_pos\", \"gravity\"]\n");
    let changed = run(dir.path(), &two_groups);
    assert_eq!(changed.cached(), [StageId::Simulate]);
    assert_eq!(changed.ran(), [StageId::Extract, StageId::Select]);
    let metrics = read_parquet(&dir.path().join("out").join(METRICS_FILE)).expect("metrics");
    let metric_columns: Vec<&str> = metrics
        .schema_ref()
        .fields()
        .iter()
        .map(|field| field.name().as_str())
        .filter(|name| name.contains('.'))
        .collect();
    let expected: Vec<&str> = [MetricGroup::ObjPos, MetricGroup::Gravity]
        .iter()
        .flat_map(|group| group.columns().iter().map(|column| column.name))
        .collect();
    assert_eq!(metric_columns, expected);
    let fewer = std::fs::read_to_string(dir.path().join("out/columns.txt")).expect("read");
    assert_ne!(all_groups, fewer, "the later stage saw the new table");

    let near = format!("{two_groups}moment = \"near_contact\"\n");
    let moved = run(dir.path(), &near);
    assert_eq!(moved.cached(), [StageId::Simulate]);
    assert_eq!(moved.ran(), [StageId::Extract, StageId::Select]);

    // Back to the first manifest: every stage is served from the cache again.
    let back = run(dir.path(), MANIFEST);
    assert_eq!(
        back.cached(),
        [StageId::Simulate, StageId::Extract, StageId::Select]
    );
}
