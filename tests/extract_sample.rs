//! The metrics table of a small real simulated sample (2 shapes × 1 size × 3 orientations × 4
//! attempts): finite, complete, inside the registry's physical ranges, deterministic, and
//! restricted to the selected groups; and the extract stage end to end in the engine.

mod support;
use support::{float_column, group_width};

use std::collections::BTreeSet;
use std::path::Path;
use std::sync::OnceLock;

use arrow::array::{Array, RecordBatch};
use graspx::engine::Table;
use graspx::engine::parquet_io::{read_parquet, write_parquet_atomic};
use graspx::engine::{
    Pipeline, ProgressFactory, RunOptions, Stage, StageContext, StageId, StageOutput,
};
use graspx::extract::stage::{EPISODES_FILE, ExtractStage, METRICS_FILE};
use graspx::extract::table::{IDENTITY_COLUMNS, metrics_batch, metrics_schema};
use graspx::manifest::Manifest;
use graspx::manifest::{ExtractSection, Moment};
use graspx::simulate::design::Design;
use graspx::simulate::stage::SimulateStage;
use graspx::vocabulary::registry::{COLUMN_COUNT, MetricGroup};

/// Two shapes that both succeed and fail under the paper's protocol, at the large size, from
/// all three orientations, 4 attempts each: 24 attempts.
fn design() -> Design {
    let manifest = Manifest::from_str(
        r#"
[experiment]
name = "extract-sample"
seed = 2024
[simulate]
shapes = ["box", "hourglass"]
sizes = ["large"]
attempts_per_configuration = 4
"#,
        "extract-sample.toml",
    )
    .expect("valid manifest");
    SimulateStage::new(&manifest).design()
}

fn simulate_batch(design: &Design) -> RecordBatch {
    design.simulate_all().expect("scenes compile")
}

/// The sample's episodes, simulated once per test binary.
fn episodes() -> &'static RecordBatch {
    static EPISODES: OnceLock<RecordBatch> = OnceLock::new();
    EPISODES.get_or_init(|| simulate_batch(&design()))
}

fn parquet_bytes(batch: &RecordBatch, dir: &Path, name: &str) -> Vec<u8> {
    let path = dir.join(name);
    write_parquet_atomic(&path, &batch.schema(), std::slice::from_ref(batch)).expect("write");
    std::fs::read(&path).expect("read back")
}

#[test]
fn every_value_is_finite_and_inside_its_physical_range() {
    let episodes = episodes();
    assert_eq!(episodes.num_rows(), 24);
    for moment in Moment::ALL {
        let metrics = metrics_batch(episodes, &MetricGroup::ALL, moment).expect("metrics");
        assert_eq!(metrics.num_rows(), 24);
        assert_eq!(metrics.num_columns(), IDENTITY_COLUMNS.len() + COLUMN_COUNT);
        for group in MetricGroup::ALL {
            assert_eq!(group_width(&metrics, group), group.value_count(), "{group}");
            for column in group.columns() {
                let values = float_column(&metrics, column.name);
                assert_eq!(values.null_count(), 0, "{}", column.name);
                let (min, max) = column.range;
                for (row, &value) in values.values().iter().enumerate() {
                    assert!(
                        value.is_finite(),
                        "{moment} row {row}: {} = {value}",
                        column.name
                    );
                    assert!(
                        (min..=max).contains(&value),
                        "{moment} row {row}: {} = {value} outside [{min}, {max}]",
                        column.name
                    );
                }
            }
        }
    }
}

#[test]
fn the_sample_exercises_both_labels_and_both_moments() {
    let table = Table::new("episodes.parquet", episodes());
    let success = table.bools("success").expect("success").array();
    assert!(
        success.true_count() > 0 && success.false_count() > 0,
        "{} of 24 succeed",
        success.true_count()
    );
    let closed = metrics_batch(
        episodes(),
        &[MetricGroup::FingerPosDistal],
        Moment::AfterClosing,
    )
    .expect("closed");
    let near = metrics_batch(
        episodes(),
        &[MetricGroup::FingerPosDistal],
        Moment::NearContact,
    )
    .expect("near");
    let found = table.bools("near_found").expect("near_found").array();
    let (closed_y, near_y) = (
        float_column(&closed, "finger_pos_distal.f1_y"),
        float_column(&near, "finger_pos_distal.f1_y"),
    );
    let mut differ = 0;
    for row in 0..24 {
        if found.value(row) {
            differ += usize::from(closed_y.value(row) != near_y.value(row));
        } else {
            assert_eq!(
                closed_y.value(row),
                near_y.value(row),
                "without near contact, near is the closed state"
            );
        }
    }
    assert!(differ > 0, "near-contact states differ from closed ones");
}

#[test]
fn the_wrist_displacement_is_the_slide_motion_seen_from_the_start() {
    let metrics = metrics_batch(
        episodes(),
        &[MetricGroup::WristPos, MetricGroup::HandSlides],
        Moment::AfterClosing,
    )
    .expect("metrics");
    let norm = |group: &str, row: usize| -> f64 {
        ["x", "y", "z"]
            .iter()
            .map(|axis| {
                float_column(&metrics, &format!("{group}.{axis}"))
                    .value(row)
                    .powi(2)
            })
            .sum::<f64>()
            .sqrt()
    };
    let mut moved = 0;
    for row in 0..24 {
        let (wrist, slides) = (norm("wrist_pos", row), norm("hand_slides", row));
        // Equal up to the slides' saturation at their limits (sub-millimetre).
        assert!(
            (wrist - slides).abs() < 1e-3,
            "row {row}: wrist {wrist} vs slides {slides}"
        );
        moved += usize::from(wrist > 1e-4);
    }
    assert!(moved > 0, "contact pushes the hand in some attempts");
}

#[test]
fn identity_columns_are_copied_from_the_episodes() {
    let episodes = episodes();
    let metrics =
        metrics_batch(episodes, &[MetricGroup::Gravity], Moment::AfterClosing).expect("metrics");
    for (name, data_type) in IDENTITY_COLUMNS {
        let copied = metrics.column_by_name(name).expect("identity column");
        assert_eq!(copied.data_type(), &data_type, "{name}");
        assert_eq!(
            copied.as_ref(),
            episodes
                .column_by_name(name)
                .expect("episodes column")
                .as_ref(),
            "{name}"
        );
    }
}

#[test]
fn metrics_are_byte_identical_across_runs_and_thread_counts() {
    let dir = tempfile::tempdir().expect("temp dir");
    let compute = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        pool.install(|| {
            metrics_batch(episodes(), &MetricGroup::ALL, Moment::NearContact).expect("metrics")
        })
    };
    let one = parquet_bytes(&compute(1), dir.path(), "one.parquet");
    let again = parquet_bytes(&compute(1), dir.path(), "again.parquet");
    let three = parquet_bytes(&compute(3), dir.path(), "three.parquet");
    assert_eq!(one, again);
    assert_eq!(one, three);
}

#[test]
fn only_selected_groups_appear_in_registry_order() {
    let episodes = episodes();
    let selected = [
        MetricGroup::RangeLocation,
        MetricGroup::FingerPosProximal,
        MetricGroup::Gravity,
        MetricGroup::Gravity,
    ];
    let metrics = metrics_batch(episodes, &selected, Moment::AfterClosing).expect("metrics");
    let names: Vec<String> = metrics
        .schema()
        .fields()
        .iter()
        .map(|field| field.name().clone())
        .collect();
    let mut expected: Vec<String> = IDENTITY_COLUMNS
        .iter()
        .map(|(name, _)| (*name).to_owned())
        .collect();
    for group in [
        MetricGroup::FingerPosProximal,
        MetricGroup::Gravity,
        MetricGroup::RangeLocation,
    ] {
        expected.extend(group.columns().iter().map(|column| column.name.to_owned()));
    }
    assert_eq!(names, expected);
    assert_eq!(metrics.schema(), metrics_schema(&selected));
    let groups: BTreeSet<&str> = names
        .iter()
        .filter_map(|name| name.split_once('.'))
        .map(|(group, _)| group)
        .collect();
    assert_eq!(
        groups,
        BTreeSet::from(["finger_pos_proximal", "gravity", "range_location"])
    );

    // A selection's values are the full table's.
    let full = metrics_batch(episodes, &MetricGroup::ALL, Moment::AfterClosing).expect("full");
    for name in names.iter().skip(IDENTITY_COLUMNS.len()) {
        assert_eq!(
            float_column(&metrics, name),
            float_column(&full, name),
            "{name}"
        );
    }
    assert!(
        metrics_batch(episodes, &[], Moment::AfterClosing).is_err(),
        "no groups is an error"
    );
}

#[test]
fn a_table_without_a_moment_is_rejected_with_the_column_named() {
    let episodes = episodes();
    let without: Vec<usize> = (0..episodes.num_columns())
        .filter(|&i| episodes.schema().field(i).name() != "near.link_tips")
        .collect();
    let trimmed = episodes.project(&without).expect("projection");
    let error = metrics_batch(&trimmed, &MetricGroup::ALL, Moment::NearContact)
        .expect_err("missing column");
    assert!(error.to_string().contains("near.link_tips"), "{error}");
    assert!(metrics_batch(&trimmed, &MetricGroup::ALL, Moment::AfterClosing).is_ok());
}

/// Writes the sample's episodes as the simulate stage does.
struct SampleSimulate;

impl Stage for SampleSimulate {
    fn id(&self) -> StageId {
        StageId::Simulate
    }

    fn code_version(&self) -> u32 {
        1
    }

    fn parameters(&self) -> serde_json::Value {
        serde_json::json!({ "sample": "extract_sample" })
    }

    fn run(&self, ctx: &StageContext) -> anyhow::Result<StageOutput> {
        let batch = episodes();
        let rows = write_parquet_atomic(
            &ctx.output_file(EPISODES_FILE),
            &batch.schema(),
            std::slice::from_ref(batch),
        )?;
        Ok(StageOutput::new().with_file(EPISODES_FILE, rows))
    }
}

#[test]
fn the_stage_writes_the_metrics_table_and_is_cached() {
    let dir = tempfile::tempdir().expect("temp dir");
    let section = ExtractSection {
        groups: vec![MetricGroup::ObjPos, MetricGroup::RangePalm],
        moment: Moment::NearContact,
    };
    let pipeline = |section: &ExtractSection| {
        let stages: Vec<Box<dyn Stage>> = vec![
            Box::new(SampleSimulate),
            Box::new(ExtractStage::new(section.clone())),
        ];
        Pipeline::new(stages, dir.path())
            .expect("pipeline")
            .with_progress(ProgressFactory::silent())
    };
    let report = pipeline(&section).run(&RunOptions::default()).expect("run");
    assert_eq!(report.ran(), [StageId::Simulate, StageId::Extract]);
    assert_eq!(report.stages[1].rows.get(METRICS_FILE), Some(&24));

    let written = read_parquet(&dir.path().join(METRICS_FILE)).expect("published metrics");
    let expected = metrics_batch(episodes(), &section.groups, section.moment).expect("metrics");
    assert_eq!(written.schema(), metrics_schema(&section.groups));
    assert_eq!(written, expected);

    let again = pipeline(&section)
        .run(&RunOptions::default())
        .expect("rerun");
    assert_eq!(again.cached(), [StageId::Simulate, StageId::Extract]);
    let other = ExtractSection {
        moment: Moment::AfterClosing,
        ..section
    };
    let changed = pipeline(&other)
        .run(&RunOptions::default())
        .expect("changed moment");
    assert_eq!(
        changed.ran(),
        [StageId::Extract],
        "a new moment re-runs extract only"
    );
}
