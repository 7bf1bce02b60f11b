//! Pipeline caching end to end with small real stages: each writes a Parquet file computed
//! from its parameters and its predecessor's file, and counts its invocations.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::Context;
use arrow::array::{Array, Float64Array, Int64Array};
use arrow::datatypes::{DataType, Field, Schema, SchemaRef};
use arrow::record_batch::RecordBatch;
use graspx::engine::parquet_io::{read_parquet, write_parquet_atomic};
use graspx::engine::{
    CleanOptions, EngineError, InputFile, Key, Outcome, ParameterChange, Pipeline, ProgressFactory,
    PublishedState, RunOptions, Stage, StageContext, StageId, StageOutput, StageRecord,
    StageStatus, StaleReason, collect_garbage,
};
use serde_json::{Value, json};

fn schema() -> SchemaRef {
    Arc::new(Schema::new(vec![
        Field::new("index", DataType::Int64, false),
        Field::new("value", DataType::Float64, false),
    ]))
}

/// Writes `<stage>.parquet` with `rows` rows: value = (predecessor value or index) · factor.
/// Optional parameters: `reused_s`, seconds of earlier work it claims to reuse, and
/// `report_cached`, to store in its record whether its predecessor was cached in this run.
struct ScaleStage {
    id: StageId,
    version: u32,
    parameters: Value,
    previous: Option<StageId>,
    calls: Arc<AtomicUsize>,
    fail: bool,
    reads: Option<Vec<InputFile>>,
}

fn file_of(stage: StageId) -> String {
    format!("{stage}.parquet")
}

impl Stage for ScaleStage {
    fn id(&self) -> StageId {
        self.id
    }

    fn code_version(&self) -> u32 {
        self.version
    }

    fn parameters(&self) -> Value {
        self.parameters.clone()
    }

    fn reads(&self) -> Option<Vec<InputFile>> {
        self.reads.clone()
    }

    fn run(&self, ctx: &StageContext) -> anyhow::Result<StageOutput> {
        self.calls.fetch_add(1, Ordering::SeqCst);
        if self.fail {
            anyhow::bail!("deliberate failure in {}", self.id);
        }
        let rows = self.parameters["rows"].as_u64().context("rows")? as usize;
        let factor = self.parameters["factor"].as_f64().context("factor")?;
        let base: Vec<f64> = match self.previous {
            Some(previous) => {
                let batch = read_parquet(&ctx.input_file(previous, &file_of(previous))?)?;
                let values = batch
                    .column(1)
                    .as_any()
                    .downcast_ref::<Float64Array>()
                    .context("value column")?;
                values.values().iter().copied().collect()
            }
            None => (0..rows).map(|i| i as f64).collect(),
        };
        let values: Vec<f64> = base.iter().take(rows).map(|v| v * factor).collect();
        let index: Vec<i64> = (0..values.len() as i64).collect();
        let batch = RecordBatch::try_new(
            schema(),
            vec![
                Arc::new(Int64Array::from(index)),
                Arc::new(Float64Array::from(values)),
            ],
        )?;
        let file = file_of(self.id);
        let written = write_parquet_atomic(&ctx.output_file(&file), &schema(), &[batch])?;
        let mut extra = json!({"factor": factor});
        if self.parameters.get("report_cached").is_some() {
            extra["previous_cached"] = json!(self.previous.map(|p| ctx.input_cached(p)));
        }
        let reused_s = self.parameters.get("reused_s").and_then(Value::as_f64);
        Ok(StageOutput::new()
            .with_file(&file, written)
            .with_extra(extra)
            .with_reused_s(reused_s.unwrap_or(0.0)))
    }
}

/// Per-stage settings of one pipeline build; counters persist across builds.
struct Setup {
    parameters: BTreeMap<StageId, Value>,
    versions: BTreeMap<StageId, u32>,
    failing: Option<StageId>,
    calls: BTreeMap<StageId, Arc<AtomicUsize>>,
    /// The stages that declare what they read, and what.
    reads: BTreeMap<StageId, Vec<InputFile>>,
}

impl Setup {
    fn new() -> Setup {
        let factors = [2.0, 3.0, 0.5, 1.5, 10.0];
        Setup {
            parameters: StageId::ALL
                .iter()
                .zip(factors)
                .map(|(s, f)| (*s, json!({"rows": 20, "factor": f})))
                .collect(),
            versions: StageId::ALL.iter().map(|s| (*s, 1)).collect(),
            failing: None,
            calls: StageId::ALL
                .iter()
                .map(|s| (*s, Arc::new(AtomicUsize::new(0))))
                .collect(),
            reads: BTreeMap::new(),
        }
    }

    /// `stage` declares that it reads its predecessor's file.
    fn declare_reads(&mut self, stage: StageId) {
        let at = StageId::ALL.iter().position(|&s| s == stage).unwrap();
        let previous = StageId::ALL[at - 1];
        let file: &'static str = Box::leak(file_of(previous).into_boxed_str());
        self.reads
            .insert(stage, vec![InputFile::new(previous, file)]);
    }

    fn pipeline(&self, dir: &Path) -> Pipeline {
        let stages: Vec<Box<dyn Stage>> = StageId::ALL
            .iter()
            .enumerate()
            .map(|(i, &id)| {
                Box::new(ScaleStage {
                    id,
                    version: self.versions[&id],
                    parameters: self.parameters[&id].clone(),
                    previous: i.checked_sub(1).map(|p| StageId::ALL[p]),
                    calls: Arc::clone(&self.calls[&id]),
                    fail: self.failing == Some(id),
                    reads: self.reads.get(&id).cloned(),
                }) as Box<dyn Stage>
            })
            .collect();
        Pipeline::new(stages, dir)
            .unwrap()
            .with_progress(ProgressFactory::silent())
    }

    fn counts(&self) -> Vec<usize> {
        StageId::ALL
            .iter()
            .map(|s| self.calls[s].load(Ordering::SeqCst))
            .collect()
    }
}

fn run(setup: &Setup, dir: &Path, options: RunOptions) -> Vec<StageId> {
    setup.pipeline(dir).run(&options).unwrap().ran()
}

fn all() -> RunOptions {
    RunOptions::default()
}

fn statuses(setup: &Setup, dir: &Path) -> Vec<StageStatus> {
    setup
        .pipeline(dir)
        .status()
        .unwrap()
        .into_iter()
        .map(|line| line.status)
        .collect()
}

fn values(path: &Path) -> Vec<f64> {
    let batch = read_parquet(path).unwrap();
    let column = batch.column(1);
    let values = column.as_any().downcast_ref::<Float64Array>().unwrap();
    (0..values.len()).map(|i| values.value(i)).collect()
}

#[test]
fn first_run_computes_everything_and_second_run_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("results/smoke");
    let setup = Setup::new();
    assert_eq!(run(&setup, &out, all()), StageId::ALL.to_vec());
    assert_eq!(setup.counts(), vec![1; 5]);

    let report = setup.pipeline(&out).run(&all()).unwrap();
    assert!(report.ran().is_empty(), "{report:?}");
    assert_eq!(report.cached(), StageId::ALL.to_vec());
    assert_eq!(setup.counts(), vec![1; 5]);
    assert_eq!(report.stages[4].rows[&file_of(StageId::Evaluate)], 20);
}

#[test]
fn results_are_published_and_chain_through_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let setup = Setup::new();
    run(&setup, dir.path(), all());
    let product = 2.0 * 3.0 * 0.5 * 1.5 * 10.0;
    let expected: Vec<f64> = (0..20).map(|i| i as f64 * product).collect();
    assert_eq!(values(&dir.path().join("evaluate.parquet")), expected);

    let state = PublishedState::load(dir.path()).unwrap();
    let keys = setup.pipeline(dir.path()).keys();
    for (stage, key) in &keys {
        assert_eq!(state.key(*stage), Some(*key));
        assert_eq!(state.stages[stage].files, vec![file_of(*stage)]);
        let stored = dir
            .path()
            .join(".cache")
            .join(stage.name())
            .join(key.to_string());
        assert!(stored.join(file_of(*stage)).is_file());
    }
}

#[test]
fn record_describes_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let setup = Setup::new();
    run(&setup, dir.path(), all());
    let keys: BTreeMap<StageId, Key> = setup.pipeline(dir.path()).keys().into_iter().collect();
    let stored = dir
        .path()
        .join(".cache/select")
        .join(keys[&StageId::Select].to_string());
    let record = StageRecord::read_from(&stored).unwrap().unwrap();
    assert_eq!(record.stage, StageId::Select);
    assert_eq!(record.key, keys[&StageId::Select]);
    assert_eq!(record.code_version, 1);
    assert_eq!(record.parameters, json!({"rows": 20, "factor": 0.5}));
    let expected_inputs: BTreeMap<StageId, Key> = [StageId::Simulate, StageId::Extract]
        .into_iter()
        .map(|s| (s, keys[&s]))
        .collect();
    assert_eq!(record.inputs, expected_inputs);
    assert_eq!(record.rows[&file_of(StageId::Select)], 20);
    assert_eq!(record.extra, Some(json!({"factor": 0.5})));
    assert_eq!(record.graspx_version, env!("CARGO_PKG_VERSION"));
    // The stage did work, so its clock moved; a record that lost the time would say 0.
    assert!(
        record.wall_time_s.is_finite() && record.wall_time_s > 0.0,
        "{record:?}"
    );
    assert!(record.finished_at.ends_with('Z') && record.finished_at.len() == 20);
    let text = std::fs::read_to_string(stored.join("record.json")).unwrap();
    assert!(text.contains("\"inputs\": {\n    \"simulate\""), "{text}");
}

/// The stored record of `stage` under its current key.
fn record_of(setup: &Setup, dir: &Path, stage: StageId) -> StageRecord {
    let keys: BTreeMap<StageId, Key> = setup.pipeline(dir).keys().into_iter().collect();
    let stored = dir
        .join(".cache")
        .join(stage.name())
        .join(keys[&stage].to_string());
    StageRecord::read_from(&stored).unwrap().unwrap()
}

#[test]
fn the_record_keeps_what_reused_work_cost_and_later_stages_see_what_was_cached() {
    let dir = tempfile::tempdir().unwrap();
    let mut setup = Setup::new();
    setup.parameters.insert(
        StageId::Simulate,
        json!({"rows": 20, "factor": 2.0, "reused_s": 100.0}),
    );
    let extract = |factor: f64| json!({"rows": 20, "factor": factor, "report_cached": true});
    setup.parameters.insert(StageId::Extract, extract(3.0));
    let first = setup.pipeline(dir.path()).run(&all()).unwrap();
    let simulate = record_of(&setup, dir.path(), StageId::Simulate);
    assert_eq!(simulate.from_scratch, Some(simulate.wall_time_s + 100.0));
    assert_eq!(first.stages[0].from_scratch_s, simulate.from_scratch_s());
    assert_eq!(first.stages[0].wall_time_s, simulate.wall_time_s);
    assert_eq!(
        record_of(&setup, dir.path(), StageId::Extract)
            .extra
            .unwrap()["previous_cached"],
        json!(false)
    );
    // A stage that reuses nothing costs its wall time from scratch.
    let select = record_of(&setup, dir.path(), StageId::Select);
    assert_eq!(select.from_scratch_s(), select.wall_time_s);

    // Extract changes: simulate is cached, takes no time now and keeps its cost from scratch.
    setup.parameters.insert(StageId::Extract, extract(4.0));
    let second = setup.pipeline(dir.path()).run(&all()).unwrap();
    assert_eq!(second.stages[0].outcome, Outcome::Cached);
    assert_eq!(second.stages[0].wall_time_s, 0.0);
    assert_eq!(second.stages[0].from_scratch_s, simulate.from_scratch_s());
    assert_eq!(
        record_of(&setup, dir.path(), StageId::Extract)
            .extra
            .unwrap()["previous_cached"],
        json!(true)
    );
}

#[test]
fn a_record_round_trips_its_cost_and_an_older_one_costs_its_wall_time() {
    let dir = tempfile::tempdir().unwrap();
    let setup = Setup::new();
    run(&setup, dir.path(), all());
    let key = setup.pipeline(dir.path()).keys()[0].1;
    let stored = dir.path().join(".cache/simulate").join(key.to_string());
    let mut record = StageRecord::read_from(&stored).unwrap().unwrap();
    record.from_scratch = Some(record.wall_time_s + 0.1);
    let copy = tempfile::tempdir().unwrap();
    record.write_into(copy.path()).unwrap();
    assert_eq!(
        StageRecord::read_from(copy.path()).unwrap(),
        Some(record.clone())
    );
    let text = std::fs::read_to_string(copy.path().join("record.json")).unwrap();
    assert!(text.contains("\"from_scratch_s\""), "{text}");

    // A record written before the field existed.
    let mut older: Value = serde_json::from_str(&text).unwrap();
    older.as_object_mut().unwrap().remove("from_scratch_s");
    let older: StageRecord = serde_json::from_value(older).unwrap();
    assert_eq!(older.from_scratch, None);
    assert_eq!(older.from_scratch_s(), record.wall_time_s);
}

#[test]
fn changed_parameters_rerun_that_stage_and_later_ones_only() {
    let dir = tempfile::tempdir().unwrap();
    let mut setup = Setup::new();
    run(&setup, dir.path(), all());
    setup
        .parameters
        .insert(StageId::Extract, json!({"rows": 20, "factor": 4.0}));
    assert_eq!(run(&setup, dir.path(), all()), StageId::ALL[1..].to_vec());
    assert_eq!(setup.counts(), vec![1, 2, 2, 2, 2]);
    let product = 2.0 * 4.0 * 0.5 * 1.5 * 10.0;
    assert_eq!(
        values(&dir.path().join("evaluate.parquet"))[3],
        3.0 * product
    );

    // Back to the old parameters: every stage is still in the store.
    setup
        .parameters
        .insert(StageId::Extract, json!({"factor": 3.0, "rows": 20}));
    assert!(run(&setup, dir.path(), all()).is_empty());
    assert_eq!(values(&dir.path().join("evaluate.parquet"))[3], 3.0 * 45.0);
}

#[test]
fn code_version_bump_invalidates_the_stage() {
    let dir = tempfile::tempdir().unwrap();
    let mut setup = Setup::new();
    run(&setup, dir.path(), all());
    setup.versions.insert(StageId::Noise, 2);
    assert_eq!(
        run(&setup, dir.path(), all()),
        vec![StageId::Noise, StageId::Evaluate]
    );
    assert_eq!(setup.counts(), vec![1, 1, 1, 2, 2]);
}

#[test]
fn force_reruns_the_forced_stage_and_everything_after() {
    let dir = tempfile::tempdir().unwrap();
    let setup = Setup::new();
    run(&setup, dir.path(), all());
    let keys_before = setup.pipeline(dir.path()).keys();
    let options = RunOptions {
        force: vec![StageId::Noise, StageId::Select],
        ..RunOptions::default()
    };
    assert_eq!(run(&setup, dir.path(), options), StageId::ALL[2..].to_vec());
    assert_eq!(setup.counts(), vec![1, 1, 2, 2, 2]);
    assert_eq!(setup.pipeline(dir.path()).keys(), keys_before);
    assert!(run(&setup, dir.path(), all()).is_empty());
}

#[test]
fn until_stops_early_and_leaves_later_stages_alone() {
    let dir = tempfile::tempdir().unwrap();
    let setup = Setup::new();
    let options = RunOptions {
        until: Some(StageId::Select),
        ..RunOptions::default()
    };
    assert_eq!(run(&setup, dir.path(), options), StageId::ALL[..3].to_vec());
    assert!(dir.path().join("select.parquet").is_file());
    assert!(!dir.path().join("noise.parquet").exists());
    let status = statuses(&setup, dir.path());
    assert_eq!(status[2], StageStatus::Fresh);
    assert_eq!(status[3], StageStatus::Missing);
    assert_eq!(
        run(&setup, dir.path(), all()),
        vec![StageId::Noise, StageId::Evaluate]
    );
}

#[test]
fn invalid_options_are_rejected_before_anything_runs() {
    let dir = tempfile::tempdir().unwrap();
    let setup = Setup::new();
    let err = setup
        .pipeline(dir.path())
        .run(&RunOptions {
            until: Some(StageId::Extract),
            force: vec![StageId::Evaluate],
            jobs: 0,
        })
        .unwrap_err();
    assert!(matches!(err, EngineError::ForceAfterUntil { .. }), "{err}");
    assert_eq!(setup.counts(), vec![0; 5]);

    let only_first: Vec<Box<dyn Stage>> = vec![Box::new(ScaleStage {
        id: StageId::Simulate,
        version: 1,
        parameters: json!({"rows": 1, "factor": 1.0}),
        previous: None,
        calls: Arc::new(AtomicUsize::new(0)),
        fail: false,
        reads: None,
    })];
    let pipeline = Pipeline::new(only_first, dir.path()).unwrap();
    let err = pipeline
        .run(&RunOptions {
            until: Some(StageId::Noise),
            ..RunOptions::default()
        })
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        "--until names stage 'noise', which this pipeline does not contain"
    );
}

#[test]
fn stages_out_of_order_are_rejected() {
    let make = |id| -> Box<dyn Stage> {
        Box::new(ScaleStage {
            id,
            version: 1,
            parameters: json!({}),
            previous: None,
            calls: Arc::new(AtomicUsize::new(0)),
            fail: false,
            reads: None,
        })
    };
    let err = Pipeline::new(vec![make(StageId::Extract), make(StageId::Simulate)], "x")
        .err()
        .unwrap();
    assert!(
        err.to_string()
            .contains("'extract' was listed before 'simulate'"),
        "{err}"
    );
    let err = Pipeline::new(vec![make(StageId::Noise), make(StageId::Noise)], "x")
        .err()
        .unwrap();
    assert!(matches!(
        err,
        EngineError::DuplicateStage {
            stage: StageId::Noise
        }
    ));
}

#[test]
fn status_reports_fresh_stale_with_reasons_and_missing() {
    let dir = tempfile::tempdir().unwrap();
    let mut setup = Setup::new();
    assert_eq!(statuses(&setup, dir.path()), vec![StageStatus::Missing; 5]);
    run(&setup, dir.path(), all());
    assert_eq!(statuses(&setup, dir.path()), vec![StageStatus::Fresh; 5]);

    setup
        .parameters
        .insert(StageId::Extract, json!({"rows": 20, "factor": 7.0}));
    setup.versions.insert(StageId::Noise, 3);
    let status = statuses(&setup, dir.path());
    let stale = |reasons: Vec<StaleReason>| StageStatus::Stale { reasons };
    assert_eq!(status[0], StageStatus::Fresh);
    assert_eq!(
        status[1],
        stale(vec![StaleReason::ParametersChanged(vec![
            ParameterChange {
                key: "factor".into(),
                was: "3.0".into(),
                now: "7.0".into(),
            }
        ])])
    );
    assert_eq!(
        status[2],
        stale(vec![StaleReason::InputChanged(StageId::Extract)])
    );
    assert_eq!(
        status[3],
        stale(vec![
            StaleReason::CodeVersionChanged { was: 1, now: 3 },
            StaleReason::InputChanged(StageId::Extract),
            StaleReason::InputChanged(StageId::Select),
        ])
    );
    assert_eq!(
        status[3].to_string(),
        "stale (code version changed (1 → 3); input extract changed; input select changed)"
    );
    assert_eq!(
        status[1].to_string(),
        "stale (parameters changed: factor 3.0 → 7.0)"
    );

    run(&setup, dir.path(), all());
    assert_eq!(statuses(&setup, dir.path()), vec![StageStatus::Fresh; 5]);

    std::fs::remove_dir_all(dir.path().join(".cache")).unwrap();
    assert_eq!(
        statuses(&setup, dir.path()),
        vec![stale(vec![StaleReason::CachedRunMissing]); 5]
    );
}

#[test]
fn failed_stage_keeps_earlier_results_and_reruns_from_the_failure() {
    let dir = tempfile::tempdir().unwrap();
    let mut setup = Setup::new();
    setup.failing = Some(StageId::Select);
    let err = setup.pipeline(dir.path()).run(&all()).unwrap_err();
    assert_eq!(
        err.to_string(),
        "stage 'select' failed: deliberate failure in select"
    );
    assert_eq!(setup.counts(), vec![1, 1, 1, 0, 0]);
    // A failed run publishes nothing; the stages it finished stay stored for the next run.
    assert!(!dir.path().join("extract.parquet").exists());
    assert!(!dir.path().join("select.parquet").exists());
    let leftovers: Vec<_> = std::fs::read_dir(dir.path().join(".cache/select"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| !n.ends_with(".chunks"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");

    setup.failing = None;
    assert_eq!(run(&setup, dir.path(), all()), StageId::ALL[2..].to_vec());
}

/// Issue 23, item 1: a later stage failing used to leave the folder mixed (the new select
/// results beside the old evaluate's report) without a word. Now the folder keeps the previous
/// run whole, `status` says the last run failed, and the next good run publishes everything.
#[test]
fn a_failed_run_leaves_the_previous_results_whole_and_status_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path();
    let mut setup = Setup::new();
    run(&setup, out, all());
    let before: Vec<Vec<f64>> = StageId::ALL
        .iter()
        .map(|s| values(&out.join(file_of(*s))))
        .collect();
    assert_eq!(setup.pipeline(out).publication_note().unwrap(), None);

    // Fewer rows from select on (as `[select] repeats` 3 → 2), and evaluate fails.
    setup
        .parameters
        .insert(StageId::Select, json!({"rows": 10, "factor": 0.5}));
    setup.failing = Some(StageId::Evaluate);
    setup.pipeline(out).run(&all()).unwrap_err();
    let after: Vec<Vec<f64>> = StageId::ALL
        .iter()
        .map(|s| values(&out.join(file_of(*s))))
        .collect();
    assert_eq!(
        after, before,
        "the folder still holds one run, the previous"
    );
    let note = setup.pipeline(out).publication_note().unwrap().unwrap();
    assert!(note.contains("the last run failed at evaluate"), "{note}");
    assert!(
        note.contains("computed but not published: select, noise"),
        "{note}"
    );

    setup.failing = None;
    assert_eq!(run(&setup, out, all()), StageId::ALL[4..].to_vec());
    assert_eq!(values(&out.join(file_of(StageId::Select))).len(), 10);
    assert_eq!(values(&out.join(file_of(StageId::Evaluate))).len(), 10);
    assert_eq!(setup.pipeline(out).publication_note().unwrap(), None);
    let state = PublishedState::load(out).unwrap();
    assert!(state.failed.is_none() && !state.publishing);
}

struct WritesReserved;

impl Stage for WritesReserved {
    fn id(&self) -> StageId {
        StageId::Simulate
    }
    fn code_version(&self) -> u32 {
        1
    }
    fn parameters(&self) -> Value {
        json!({})
    }
    fn run(&self, ctx: &StageContext) -> anyhow::Result<StageOutput> {
        std::fs::write(ctx.output_file("state.json"), b"{}")?;
        Ok(StageOutput::new())
    }
}

struct ClaimsMissingFile;

impl Stage for ClaimsMissingFile {
    fn id(&self) -> StageId {
        StageId::Simulate
    }
    fn code_version(&self) -> u32 {
        1
    }
    fn parameters(&self) -> Value {
        json!({})
    }
    fn run(&self, _ctx: &StageContext) -> anyhow::Result<StageOutput> {
        Ok(StageOutput::new().with_file("episodes.parquet", 5))
    }
}

#[test]
fn bad_stage_outputs_are_reported_and_not_stored() {
    let dir = tempfile::tempdir().unwrap();
    let silent = ProgressFactory::silent();
    let err = Pipeline::new(vec![Box::new(WritesReserved)], dir.path())
        .unwrap()
        .with_progress(silent.clone())
        .run(&all())
        .unwrap_err();
    assert!(matches!(err, EngineError::ReservedFileName { .. }), "{err}");
    assert!(!dir.path().join("state.json").exists());

    let err = Pipeline::new(vec![Box::new(ClaimsMissingFile)], dir.path())
        .unwrap()
        .with_progress(silent)
        .run(&all())
        .unwrap_err();
    assert!(
        err.to_string()
            .contains("reported rows for 'episodes.parquet', but it wrote no such file"),
        "{err}"
    );
}

#[test]
fn leftovers_of_a_killed_run_are_swept() {
    let dir = tempfile::tempdir().unwrap();
    let setup = Setup::new();
    run(&setup, dir.path(), all());
    let simulate_key = setup.pipeline(dir.path()).keys()[0].1;
    let dead_temp = dir
        .path()
        .join(".cache/simulate")
        .join(format!("{simulate_key}.tmp-999999"));
    std::fs::create_dir_all(&dead_temp).unwrap();
    std::fs::write(dead_temp.join("simulate.parquet"), b"partial").unwrap();
    let dead_publish = dir.path().join(".simulate.parquet.tmp-999999-0");
    std::fs::write(&dead_publish, b"partial").unwrap();

    assert!(run(&setup, dir.path(), all()).is_empty());
    assert!(!dead_temp.exists());
    assert!(!dead_publish.exists());
}

#[test]
fn deleted_published_file_is_restored_from_the_store() {
    let dir = tempfile::tempdir().unwrap();
    let setup = Setup::new();
    run(&setup, dir.path(), all());
    std::fs::remove_file(dir.path().join("noise.parquet")).unwrap();
    assert!(run(&setup, dir.path(), all()).is_empty());
    assert!(dir.path().join("noise.parquet").is_file());
}

#[test]
fn clean_removes_only_what_the_engine_wrote() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("results/smoke");
    let setup = Setup::new();
    run(&setup, &out, all());
    std::fs::write(out.join("notes.txt"), b"mine").unwrap();
    let report = setup.pipeline(&out).clean(CleanOptions::default()).unwrap();
    assert!(report.removed.contains(&out.join("evaluate.parquet")));
    let remaining: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(remaining, vec!["notes.txt".to_owned()]);

    std::fs::remove_file(out.join("notes.txt")).unwrap();
    run(&setup, &out, all());
    setup.pipeline(&out).clean(CleanOptions::default()).unwrap();
    assert!(!out.exists());
    assert!(dir.path().join("results").exists());
    assert_eq!(setup.counts(), vec![2; 5]);
}

#[test]
fn clean_keeps_the_reuse_folders_unless_all_and_a_dry_run_removes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("results/smoke");
    let setup = Setup::new();
    run(&setup, &out, all());
    // What the simulate stage keeps across keys: the attempt cache.
    let reuse = out.join(".cache/simulate/reuse/attempts");
    std::fs::create_dir_all(&reuse).unwrap();
    std::fs::write(reuse.join("attempts-0000000-0000010.parquet"), b"hour").unwrap();
    let listed = setup
        .pipeline(&out)
        .clean(CleanOptions {
            all: true,
            dry_run: true,
        })
        .unwrap();
    assert!(listed.removed.contains(&out.join(".cache")), "{listed:?}");
    assert!(listed.bytes >= 4);
    assert!(
        out.join("evaluate.parquet").is_file(),
        "a dry run removes nothing"
    );
    assert!(reuse.is_dir());

    let report = setup.pipeline(&out).clean(CleanOptions::default()).unwrap();
    assert!(report.removed.contains(&out.join("evaluate.parquet")));
    assert_eq!(report.kept, vec![out.join(".cache/simulate/reuse")]);
    assert!(reuse.join("attempts-0000000-0000010.parquet").is_file());
    assert!(!out.join("evaluate.parquet").exists());
    assert!(!out.join(".cache/evaluate").exists());

    setup
        .pipeline(&out)
        .clean(CleanOptions {
            all: true,
            dry_run: false,
        })
        .unwrap();
    assert!(!out.exists());
}

#[test]
fn gc_removes_the_stored_runs_no_current_key_uses() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let mut setup = Setup::new();
    run(&setup, &out, all());
    let old_keys = setup.pipeline(&out).keys();
    // An edit of the last stage, run, then edited again and not run: the first evaluate run
    // is neither current nor published.
    setup
        .parameters
        .insert(StageId::Evaluate, json!({"rows": 5, "factor": 1.0}));
    run(&setup, &out, all());
    setup
        .parameters
        .insert(StageId::Evaluate, json!({"rows": 6, "factor": 1.0}));
    let current: std::collections::BTreeSet<(StageId, Key)> =
        setup.pipeline(&out).keys().into_iter().collect();
    let first_evaluate = out.join(".cache/evaluate").join(old_keys[4].1.to_string());
    assert!(first_evaluate.is_dir());
    let dry = collect_garbage(&out, &current, true).unwrap();
    assert_eq!(dry.removed, vec![first_evaluate.clone()]);
    assert!(first_evaluate.is_dir());
    let report = collect_garbage(&out, &current, false).unwrap();
    assert_eq!(report.removed, vec![first_evaluate.clone()]);
    assert!(!first_evaluate.exists());
    // The published evaluate run and every other stage's run stay.
    let statuses = statuses(&setup, &out);
    assert_eq!(statuses[..4], vec![StageStatus::Fresh; 4]);
}

#[test]
fn run_reports_outcomes_in_order() {
    let dir = tempfile::tempdir().unwrap();
    let mut setup = Setup::new();
    run(&setup, dir.path(), all());
    setup
        .parameters
        .insert(StageId::Evaluate, json!({"rows": 5, "factor": 1.0}));
    let report = setup.pipeline(dir.path()).run(&all()).unwrap();
    let outcomes: Vec<Outcome> = report.stages.iter().map(|s| s.outcome).collect();
    assert_eq!(
        outcomes,
        vec![
            Outcome::Cached,
            Outcome::Cached,
            Outcome::Cached,
            Outcome::Cached,
            Outcome::Ran
        ]
    );
    assert_eq!(report.stages[4].rows[&file_of(StageId::Evaluate)], 5);
    assert_eq!(report.stages[0].wall_time_s, 0.0);
}

#[test]
fn progress_notes_say_what_ran_and_what_was_cached() {
    let dir = tempfile::tempdir().unwrap();
    let setup = Setup::new();
    run(&setup, dir.path(), all());
    let (progress, lines) = ProgressFactory::capture();
    setup
        .pipeline(dir.path())
        .with_progress(progress)
        .run(&all())
        .unwrap();
    let text = lines.text();
    let key = setup.pipeline(dir.path()).keys()[0].1;
    assert!(
        text.starts_with(&format!("simulate: cached ({})", key.short())),
        "{text}"
    );
    assert_eq!(text.lines().count(), 5, "{text}");
}

#[cfg(unix)]
#[test]
fn published_files_are_read_only_links_into_the_store() {
    use std::os::unix::fs::MetadataExt;
    let dir = tempfile::tempdir().unwrap();
    let setup = Setup::new();
    run(&setup, dir.path(), all());
    let published = dir.path().join("simulate.parquet");
    let key = setup.pipeline(dir.path()).keys()[0].1;
    let stored = dir
        .path()
        .join(".cache/simulate")
        .join(key.to_string())
        .join("simulate.parquet");
    let (a, b) = (
        std::fs::metadata(&published).unwrap(),
        std::fs::metadata(&stored).unwrap(),
    );
    assert_eq!((a.dev(), a.ino()), (b.dev(), b.ino()));
    assert!(a.permissions().readonly());
    // Forcing a re-run replaces read-only files without trouble.
    let options = RunOptions {
        force: vec![StageId::Simulate],
        ..RunOptions::default()
    };
    assert_eq!(run(&setup, dir.path(), options).len(), 5);
}

/// The stored file of `stage` (the one its record lists), made writable so a test can damage it.
fn stored_file(setup: &Setup, dir: &Path, stage: StageId) -> std::path::PathBuf {
    let key = setup
        .pipeline(dir)
        .keys()
        .into_iter()
        .find(|(s, _)| *s == stage)
        .unwrap()
        .1;
    let path = dir
        .join(".cache")
        .join(stage.name())
        .join(key.to_string())
        .join(file_of(stage));
    let mut permissions = std::fs::metadata(&path).unwrap().permissions();
    #[allow(clippy::permissions_set_readonly_false)]
    permissions.set_readonly(false);
    std::fs::set_permissions(&path, permissions).unwrap();
    path
}

#[test]
fn a_truncated_removed_or_rewritten_cache_entry_is_recomputed_to_the_same_bytes() {
    type Damage = fn(&Path);
    let damages: [(&str, Damage, &str); 3] = [
        (
            "truncated",
            |path| {
                let file = std::fs::OpenOptions::new().write(true).open(path).unwrap();
                file.set_len(100).unwrap();
            },
            "is 100 bytes, its record says",
        ),
        (
            "removed",
            |path| std::fs::remove_file(path).unwrap(),
            "is missing",
        ),
        (
            "rewritten",
            |path| {
                // Same length, one byte changed: only the hash can tell.
                let mut bytes = std::fs::read(path).unwrap();
                let middle = bytes.len() / 2;
                bytes[middle] ^= 0xff;
                std::fs::write(path, bytes).unwrap();
            },
            "differs from its record (blake3)",
        ),
    ];
    for (what, damage, message) in damages {
        let dir = tempfile::tempdir().unwrap();
        let setup = Setup::new();
        run(&setup, dir.path(), all());
        let original: Vec<Vec<u8>> = StageId::ALL
            .iter()
            .map(|s| std::fs::read(dir.path().join(file_of(*s))).unwrap())
            .collect();
        let damaged = stored_file(&setup, dir.path(), StageId::Extract);
        damage(&damaged);

        let status = statuses(&setup, dir.path());
        let StageStatus::Corrupt(corruption) = &status[1] else {
            panic!("{what}: extract is {:?}, not corrupt", status[1]);
        };
        assert_eq!(corruption.file, damaged, "{what}");
        let line = status[1].to_string();
        assert!(
            line.starts_with("corrupt (") && line.contains(message),
            "{what}: {line}"
        );
        assert_eq!(status[0], StageStatus::Fresh, "{what}");

        let (progress, lines) = ProgressFactory::capture();
        let report = setup
            .pipeline(dir.path())
            .with_progress(progress)
            .run(&all())
            .unwrap();
        assert_eq!(report.ran(), vec![StageId::Extract], "{what}");
        assert_eq!(
            report.stages[1].repaired.as_ref().map(|c| &c.file),
            Some(&damaged),
            "{what}"
        );
        let warning = format!(
            "warning: extract: the stored run is damaged: {}",
            damaged.display()
        );
        assert!(lines.text().contains(&warning), "{what}: {}", lines.text());
        assert_eq!(setup.counts(), vec![1, 2, 1, 1, 1], "{what}");
        for (stage, bytes) in StageId::ALL.iter().zip(&original) {
            assert_eq!(
                &std::fs::read(dir.path().join(file_of(*stage))).unwrap(),
                bytes,
                "{what}: {stage}"
            );
        }
        assert_eq!(statuses(&setup, dir.path()), vec![StageStatus::Fresh; 5]);
    }
}

#[test]
fn a_damaged_input_is_recomputed_before_the_stage_that_reads_it() {
    let dir = tempfile::tempdir().unwrap();
    let mut setup = Setup::new();
    run(&setup, dir.path(), all());
    let damaged = stored_file(&setup, dir.path(), StageId::Simulate);
    std::fs::write(&damaged, b"not parquet").unwrap();
    // Extract changes, so it must read simulate's file: the damaged copy is never read.
    setup
        .parameters
        .insert(StageId::Extract, json!({"rows": 20, "factor": 4.0}));
    let report = setup.pipeline(dir.path()).run(&all()).unwrap();
    assert_eq!(report.ran(), StageId::ALL.to_vec());
    assert!(report.stages[0].repaired.is_some());
    let product = 2.0 * 4.0 * 0.5 * 1.5 * 10.0;
    assert_eq!(
        values(&dir.path().join("evaluate.parquet"))[3],
        3.0 * product
    );
}

#[test]
fn a_replaced_published_file_is_published_again_from_the_store() {
    let dir = tempfile::tempdir().unwrap();
    let setup = Setup::new();
    run(&setup, dir.path(), all());
    let published = dir.path().join(file_of(StageId::Noise));
    let original = std::fs::read(&published).unwrap();
    std::fs::remove_file(&published).unwrap();
    std::fs::write(&published, b"someone else's file").unwrap();
    assert!(run(&setup, dir.path(), all()).is_empty());
    assert_eq!(std::fs::read(&published).unwrap(), original);
}

#[test]
fn a_cached_run_hashes_each_artifact_once() {
    let dir = tempfile::tempdir().unwrap();
    let setup = Setup::new();
    let pipeline = setup.pipeline(dir.path());
    pipeline.run(&all()).unwrap();
    // Hashed as it was written, and not again when stored, published or checked.
    assert_eq!(pipeline.files_hashed(), 5);
    pipeline.run(&all()).unwrap();
    pipeline.status().unwrap();
    assert_eq!(pipeline.files_hashed(), 5);

    // A new command checks each stored file once; the published hard links are the same files.
    let next = setup.pipeline(dir.path());
    let report = next.run(&all()).unwrap();
    assert!(report.ran().is_empty());
    next.status().unwrap();
    assert_eq!(next.files_hashed(), 5);
}

#[test]
fn a_record_without_digests_is_not_trusted() {
    let dir = tempfile::tempdir().unwrap();
    let setup = Setup::new();
    run(&setup, dir.path(), all());
    let key = setup.pipeline(dir.path()).keys()[4].1;
    let record_path = dir
        .path()
        .join(".cache/evaluate")
        .join(key.to_string())
        .join("record.json");
    let mut record: Value = serde_json::from_slice(&std::fs::read(&record_path).unwrap()).unwrap();
    record.as_object_mut().unwrap().remove("artifacts");
    let mut permissions = std::fs::metadata(&record_path).unwrap().permissions();
    #[allow(clippy::permissions_set_readonly_false)]
    permissions.set_readonly(false);
    std::fs::set_permissions(&record_path, permissions).unwrap();
    std::fs::write(&record_path, serde_json::to_vec(&record).unwrap()).unwrap();
    let status = statuses(&setup, dir.path());
    assert!(
        status[4]
            .to_string()
            .contains("is not listed in its record"),
        "{}",
        status[4]
    );
    assert_eq!(run(&setup, dir.path(), all()), vec![StageId::Evaluate]);
}

#[test]
fn a_stage_whose_declared_inputs_are_unchanged_is_served_from_the_cache() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path();
    let mut setup = Setup::new();
    setup.declare_reads(StageId::Extract);
    setup.declare_reads(StageId::Select);
    run(&setup, out, all());
    let before = std::fs::read(out.join("evaluate.parquet")).unwrap();

    // A simulate parameter that changes nothing it writes: simulate runs again and writes the
    // same bytes, so extract and select (which say what they read) are served from their runs;
    // noise and evaluate, which do not say, run again.
    setup.parameters.get_mut(&StageId::Simulate).unwrap()["note"] = json!("a comment");
    let status = statuses(&setup, out);
    assert_eq!(
        status[1],
        StageStatus::Stale {
            reasons: vec![
                StaleReason::InputChanged(StageId::Simulate),
                StaleReason::ServedIfUnchanged(setup.reads[&StageId::Extract].clone()),
            ]
        }
    );
    assert_eq!(
        status[1].to_string(),
        "stale (input simulate changed; served from the cache if simulate's simulate.parquet \
         comes out unchanged)"
    );
    let report = setup.pipeline(out).run(&all()).unwrap();
    assert_eq!(
        report.ran(),
        [StageId::Simulate, StageId::Noise, StageId::Evaluate]
    );
    assert_eq!(report.cached(), [StageId::Extract, StageId::Select]);
    assert_eq!(setup.counts(), vec![2, 1, 1, 2, 2]);
    assert_eq!(std::fs::read(out.join("evaluate.parquet")).unwrap(), before);
    let extract = &report.stages[1];
    let record = StageRecord::read_from(&out.join(".cache/extract").join(extract.key.to_string()))
        .unwrap()
        .unwrap();
    let first_extract = std::fs::read_dir(out.join(".cache/extract"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .find(|name| *name != extract.key.to_string())
        .expect("the first run's extract stays stored");
    assert_eq!(
        record.served_from.map(|k| k.to_string()),
        Some(first_extract)
    );
    assert!(
        statuses(&setup, out)
            .iter()
            .all(|s| *s == StageStatus::Fresh)
    );

    // A change in what simulate writes reaches extract, and through it select.
    setup.parameters.get_mut(&StageId::Simulate).unwrap()["factor"] = json!(4.0);
    let report = setup.pipeline(out).run(&all()).unwrap();
    assert_eq!(report.ran(), StageId::ALL.to_vec());
    assert_eq!(setup.counts(), vec![3, 2, 2, 3, 3]);
    let doubled: Vec<f64> = values(&out.join("evaluate.parquet"));
    let expected: Vec<f64> = (0..20)
        .map(|i| i as f64 * 4.0 * 3.0 * 0.5 * 1.5 * 10.0)
        .collect();
    assert_eq!(doubled, expected);

    // --force recomputes a stage even when its inputs are unchanged.
    setup.parameters.get_mut(&StageId::Simulate).unwrap()["note"] = json!("another");
    let forced = RunOptions {
        force: vec![StageId::Extract],
        ..all()
    };
    let report = setup.pipeline(out).run(&forced).unwrap();
    assert_eq!(report.ran(), StageId::ALL.to_vec());
}

#[test]
fn a_stage_that_declares_its_reads_cannot_read_another_file() {
    let dir = tempfile::tempdir().unwrap();
    let mut setup = Setup::new();
    setup.reads.insert(
        StageId::Extract,
        vec![InputFile::new(StageId::Simulate, "other.parquet")],
    );
    let error = setup.pipeline(dir.path()).run(&all()).unwrap_err();
    let message = error.to_string();
    assert!(
        message.contains("read simulate.parquet of 'simulate', which it does not declare"),
        "{message}"
    );
}
