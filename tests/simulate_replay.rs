//! Replays of measured start poses (`[simulate.replay]`):
//!
//! - placement: the object starts where the row measured it relative to the open palm, and a
//!   pose that would put the open hand inside the object backs the hand off just far enough;
//!   an object beyond the fingers' reach is never lifted (and reading refuses such a pose);
//! - reading: rows are kept by the filter, the reference simulator's outcome is matched by
//!   (shape, size, trial), and a missing column is a clear error naming file, column and key;
//! - end to end on the smoke experiment with the authors' real start poses: `replays.parquet`
//!   holds one row per kept pose, and the report and summary.json count its agreements.

mod support;

use std::collections::BTreeMap;
use std::path::Path;

use graspx::engine::parquet_io::read_parquet;
use graspx::engine::{ProgressFactory, RunOptions, StageId, Table};
use graspx::manifest::{Manifest, ReplaySection};
use graspx::pipeline;
use graspx::simulate::replay::{self, read_outcomes, read_start_poses, replay_all};
use graspx::vocabulary::{Orientation, Shape, Size};

const POSES: &str = "source,moment,shape,size,orientation,trial,success,obj_pos.x,obj_pos.y,obj_pos.z\n\
    robot,pre,box,large,normal,0,true,0.0,0.08,0.01\n\
    robot,pre,box,large,normal,1,false,0.0,0.0,0.0\n\
    robot,pre,box,large,normal,2,false,0.01,0.12,0.0\n\
    robot,after,box,large,normal,0,true,0.0,0.05,0.0\n\
    sim,after,box,large,normal,1,true,0.0,0.05,0.0\n";

fn section(filter: &[(&str, &str)], reference: &[(&str, &str)]) -> ReplaySection {
    let map = |pairs: &[(&str, &str)]| -> BTreeMap<String, String> {
        pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect()
    };
    ReplaySection {
        dataset: None,
        filter: map(filter),
        reference_filter: map(reference),
        closing_speed: 0.3,
    }
}

fn write(dir: &Path, text: &str) -> std::path::PathBuf {
    let path = dir.join("poses.csv");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn poses_are_read_by_the_filter_and_matched_with_the_reference() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), POSES);
    let poses = read_start_poses(
        &path,
        &section(
            &[("source", "robot"), ("moment", "pre")],
            &[("source", "sim")],
        ),
    )
    .unwrap();
    assert_eq!(poses.len(), 3);
    assert_eq!(
        poses.iter().map(|p| p.row).collect::<Vec<_>>(),
        [1, 2, 3],
        "file rows from 1"
    );
    assert_eq!(poses[0].shape, Shape::Box);
    assert_eq!(poses[0].size, Size::Large);
    assert_eq!(poses[0].orientation, Orientation::Normal);
    assert_eq!(poses[0].measured, [0.0, 0.08]);
    assert_eq!(
        poses.iter().map(|p| p.real_success).collect::<Vec<_>>(),
        [true, false, false]
    );
    // Only trial 1 has a row of the reference simulator.
    assert_eq!(
        poses
            .iter()
            .map(|p| p.reference_success)
            .collect::<Vec<_>>(),
        [None, Some(true), None]
    );
}

#[test]
fn a_missing_column_names_the_file_the_column_and_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let without_trial = POSES
        .lines()
        .map(|line| {
            let cells: Vec<&str> = line.split(',').collect();
            [&cells[..5], &cells[6..]].concat().join(",")
        })
        .collect::<Vec<_>>()
        .join("\n");
    let path = write(dir.path(), &without_trial);
    let error = read_start_poses(&path, &section(&[("moment", "pre")], &[]))
        .unwrap_err()
        .to_string();
    assert!(error.contains("poses.csv"), "{error}");
    assert!(error.contains("`trial`"), "{error}");
    assert!(error.contains("[simulate.replay]"), "{error}");

    let error = read_start_poses(&write(dir.path(), POSES), &section(&[("moment", "x")], &[]))
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("[simulate.replay] filter") && error.contains("moment: after, pre"),
        "{error}"
    );
}

#[test]
fn the_object_starts_where_it_was_measured_unless_the_hand_would_overlap_it() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), POSES);
    let mut poses = read_start_poses(&path, &section(&[("moment", "pre")], &[])).unwrap();
    // Reading refuses a pose this far (issue 23, item 6); the replay itself still handles one.
    poses[2].measured = [0.01, 0.35];
    let design = support::default_design();
    let replays = replay_all(&design, &poses, 0.3, &|| {}).unwrap();
    assert_eq!(replays.len(), 3);

    // 8 cm ahead: clear of the open hand, placed exactly there.
    let clear = &replays[0];
    assert_eq!(clear.back_off, 0.0);
    assert!((clear.placed[0] - 0.0).abs() < 1e-9, "{:?}", clear.placed);
    assert!((clear.placed[1] - 0.08).abs() < 1e-9, "{:?}", clear.placed);

    // At the palm itself: the hand backs off until its open fingers and palm just clear the
    // box (2.5 cm half-depth), keeping the measured lateral position.
    let overlapping = &replays[1];
    assert!(
        overlapping.placed[1] > 0.025,
        "the palm face is outside the box: {:?}",
        overlapping.placed
    );
    assert!(overlapping.back_off > 0.025, "{}", overlapping.back_off);
    assert!(
        overlapping.placed[0].abs() < 1e-9,
        "{:?}",
        overlapping.placed
    );
    assert_eq!(overlapping.episode.near.palm_contacts, 0);

    // 35 cm ahead: beyond the fingers' reach (about 10 cm), never lifted.
    let far = &replays[2];
    assert!(!far.episode.success);
    assert!(far.episode.object_peak_height < 0.07);
    assert!(far.episode.closed.distal_gap > 0.15);

    // Same pose, same result: no draw is random.
    let again = replay_all(&design, &poses[..1], 0.3, &|| {}).unwrap();
    assert_eq!(again[0].episode, replays[0].episode);
}

#[test]
fn the_smoke_experiment_replays_the_real_start_poses_and_reports_the_agreement() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let smoke = std::fs::read_to_string(root.join("experiments/smoke.toml")).unwrap();
    let dataset = root.join("experiments/real-robot/kinova_real_grasps.csv");
    let text = format!(
        "{smoke}\n[simulate.replay]\ndataset = {:?}\nfilter = {{ source = \"real_robot\", moment = \"pre_close\", size = \"small\", shape = \"box\" }}\nreference_filter = {{ source = \"ref_sim_replay\" }}\n",
        dataset.display().to_string()
    );
    let manifest = Manifest::from_str(&text, "smoke+replay.toml").unwrap();
    let base = tempfile::tempdir().unwrap();
    let pipeline = pipeline::pipeline(&manifest, base.path(), ProgressFactory::silent()).unwrap();
    pipeline.run(&RunOptions::with_jobs(2)).unwrap();
    let output = base.path().join(manifest.output_dir());
    let replays = read_parquet(&output.join(replay::REPLAYS_FILE)).unwrap();
    let outcomes = read_outcomes(&Table::new(replay::REPLAYS_FILE, &replays)).unwrap();
    assert_eq!(outcomes.len(), 10, "the 10 small boxes");
    assert!(
        outcomes
            .iter()
            .all(|o| o.shape == Shape::Box && o.size == Size::Small)
    );
    let agree = outcomes
        .iter()
        .filter(|o| o.success == o.real_success)
        .count();
    let reference_agree = outcomes
        .iter()
        .filter(|o| o.reference_success == Some(o.real_success))
        .count();

    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(output.join("summary.json")).unwrap()).unwrap();
    let replays = &summary["replays"];
    assert_eq!(replays["replayed"], 10);
    assert_eq!(replays["agree_with_real"], agree);
    assert_eq!(replays["reference_agree_with_real"], reference_agree);
    assert_eq!(
        replays["real_successes"],
        outcomes.iter().filter(|o| o.real_success).count()
    );
    let report = std::fs::read_to_string(output.join("report.md")).unwrap();
    assert!(report.contains("Replaying the measured start poses in our simulation"));
    assert!(report.contains("| all | 10 |"), "the table's total row");
    assert!(report.contains(&format!("{agree} / 10 (")), "our agreement");

    // Another replay filter changes replays.parquet but not episodes.parquet: simulate and the
    // report run again, while extract, select and noise, which read only episodes, metrics and
    // feature sets, are served from their stored runs (early cut-off).
    let metrics = std::fs::read(output.join("metrics.parquet")).unwrap();
    let larger = Manifest::from_str(
        &text.replace("size = \"small\"", "size = \"large\""),
        "smoke+replay.toml",
    )
    .unwrap();
    let pipeline = pipeline::pipeline(&larger, base.path(), ProgressFactory::silent()).unwrap();
    let rerun = pipeline.run(&RunOptions::with_jobs(2)).unwrap();
    assert_eq!(rerun.ran(), [StageId::Simulate, StageId::Evaluate]);
    assert_eq!(
        rerun.cached(),
        [StageId::Extract, StageId::Select, StageId::Noise]
    );
    assert_eq!(
        std::fs::read(output.join("metrics.parquet")).unwrap(),
        metrics
    );
    let replays = read_parquet(&output.join(replay::REPLAYS_FILE)).unwrap();
    let outcomes = read_outcomes(&Table::new(replay::REPLAYS_FILE, &replays)).unwrap();
    assert!(
        outcomes.iter().all(|o| o.size == Size::Large),
        "the new replays are published"
    );
}
