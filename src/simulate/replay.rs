//! Replays of measured start poses: does our simulation give the outcome the real grasp had?
//!
//! The paper tests its simulation-trained classifier on real grasps (Figure 7); this asks the
//! simpler question underneath it, for the simulator itself. Each kept row of
//! `[simulate.replay] dataset` is a real grasp's start: the open hand, and the object where the
//! camera found it relative to the palm (`obj_pos.x` across, `obj_pos.y` ahead; palm frame, m).
//! The replay puts our object there, standing on the table, with the hand in the row's
//! orientation without tilt, and runs the design's protocol with every finger closing at
//! `closing_speed` (the authors' own replay of these poses closes all three at 0.3 rad/s:
//! `teleop.py` @ 1a1fb870). Where the measured pose would put the open hand inside the object,
//! the hand backs off along the approach until it just clears it (the distance is reported as
//! `back_off`): the real markers are a few millimetres off, the simulated bodies cannot overlap.
//!
//! The outcome is compared with the row's `success`, and, with `reference_filter`, with another
//! simulator's replay of the same trial (rows matched by `shape`, `size` and `trial`). Nothing
//! here is drawn at random, so a replay depends only on the row and the protocol.

use std::path::Path;
use std::sync::Arc;

use arrow::array::{ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray, UInt32Array};
use arrow::datatypes::{DataType, Field, Schema, SchemaRef};
use rayon::prelude::*;

use crate::classifier::read_batch;
use crate::dataset::measured::{
    self, LABEL_COLUMN, MeasuredError, MeasuredOptions, kept_rows, parsed_cells, required_cells,
    row_objects,
};
use crate::engine::{Table, TableError};
use crate::geometry::{self, Vec3};
use crate::manifest::ReplaySection;
use crate::scene::pose;
use crate::simulate::attempt::{self, Episode};
use crate::simulate::design::Design;
use crate::simulate::plan::{AttemptKey, AttemptPlan, FingerCommand, FingerMotion};
use crate::simulate::world::World;
use crate::vocabulary::{Orientation, Shape, Size};

/// File the simulate stage publishes when replays are configured.
pub const REPLAYS_FILE: &str = "replays.parquet";

const FILTER_KEY: &str = "[simulate.replay] filter";
const REFERENCE_FILTER_KEY: &str = "[simulate.replay] reference_filter";
const PURPOSE: &str = "[simulate.replay]";
/// The measured columns a replay places the object by (palm frame, m).
const POSITION_COLUMNS: [&str; 2] = ["obj_pos.x", "obj_pos.y"];
const ORIENTATION_COLUMN: &str = "orientation";
const TRIAL_COLUMN: &str = "trial";

/// One measured start pose to replay.
#[derive(Debug, Clone, PartialEq)]
pub struct StartPose {
    /// The dataset's data row (from 1).
    pub row: usize,
    pub shape: Shape,
    pub size: Size,
    pub orientation: Orientation,
    /// The trial number, matching the reference simulator's row of the same trial.
    pub trial: u64,
    /// The real grasp's outcome.
    pub real_success: bool,
    /// The reference simulator's outcome for the same trial, when `reference_filter` is set
    /// and has a row for it.
    pub reference_success: Option<bool>,
    /// Measured object position in the palm frame: across (x) and ahead (y), m.
    pub measured: [f64; 2],
}

/// A replayed start pose and what our simulation made of it.
#[derive(Debug, Clone, PartialEq)]
pub struct Replay {
    pub pose: StartPose,
    /// Where the object's centre started in the palm frame (m), after any back-off.
    pub placed: Vec3,
    /// How far the hand backed off along the approach to clear the object (m).
    pub back_off: f64,
    pub episode: Episode,
}

/// Reads the start poses `section` selects (the file's rows in order).
pub fn read_start_poses(
    path: &Path,
    section: &ReplaySection,
) -> Result<Vec<StartPose>, MeasuredError> {
    let batch = read_batch(path)?;
    let table = measured::measured_from_batch(
        path,
        &batch,
        MeasuredOptions {
            filter_key: FILTER_KEY,
            filter: &section.filter,
            fill_object_size: false,
            // Agreement is a count: a set of successes alone (or one row) is a fair question.
            both_outcomes: false,
        },
    )?;
    let kept: Vec<usize> = table.rows.iter().map(|row| row - 1).collect();
    let positions = POSITION_COLUMNS
        .iter()
        .map(|&column| {
            table
                .position(column)
                .map(|j| table.values.column(j).to_vec())
                .ok_or_else(|| MeasuredError::RequiredColumn {
                    path: path.to_path_buf(),
                    column,
                    purpose: PURPOSE,
                    hint: " with a value in every replayed row (the object's position ahead of and across the open palm, palm frame, m)".to_owned(),
                })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let file = path.display().to_string();
    let data = Table::supplied(&file, &batch);
    let objects = row_objects(&data, &kept, PURPOSE)?;
    let orientations: Vec<Orientation> = parsed_cells(&data, &kept, ORIENTATION_COLUMN, PURPOSE)?;
    let trials = trial_numbers(&data, &kept)?;
    for (i, &row) in kept.iter().enumerate() {
        let [x, y] = [positions[0][i], positions[1][i]];
        let (shape, size) = objects[i];
        within_reach(&data, row, [x, y], shape, size)?;
    }
    let reference = reference_outcomes(&data, section)?;
    Ok((0..kept.len())
        .map(|i| {
            let (shape, size) = objects[i];
            let trial = trials[i];
            StartPose {
                row: table.rows[i],
                shape,
                size,
                orientation: orientations[i],
                reference_success: reference
                    .iter()
                    .find(|(s, z, t, _)| *s == shape && *z == size && *t == trial)
                    .map(|(.., success)| *success),
                trial,
                real_success: table.labels[i],
                measured: [positions[0][i], positions[1][i]],
            }
        })
        .collect())
}

/// The `trial` of each kept row, a whole number (text that is not one would silently match no
/// reference row).
fn trial_numbers(data: &Table<'_>, kept: &[usize]) -> Result<Vec<u64>, MeasuredError> {
    let cells = required_cells(data, kept, TRIAL_COLUMN, PURPOSE)?;
    kept.iter()
        .zip(cells)
        .map(|(&row, cell)| {
            cell.parse::<u64>().map_err(|_| {
                MeasuredError::needs(PURPOSE, " (the trial number, a whole number ≥ 0)")(
                    data.invalid(
                        TRIAL_COLUMN,
                        row,
                        format!("`{cell}` is not a trial number (a whole number ≥ 0)"),
                    ),
                )
            })
        })
        .collect()
}

/// How far from the palm-frame origin (m) a fingertip of the open or closing hand can be: the
/// farthest finger joint, plus both links and the distal cap. An object whose nearest point is
/// farther than this cannot be touched by any finger.
pub fn hand_reach() -> f64 {
    use crate::vocabulary::hand::{DISTAL_RADIUS, finger_base, link_length};
    let base = (0..3)
        .map(|finger| geometry::norm(finger_base(finger)))
        .fold(0.0, f64::max);
    base + link_length(0) + link_length(1) + DISTAL_RADIUS
}

/// Refuses a start pose that puts the object out of the hand's reach: with the object's centre
/// at `position` (palm frame, m), even its farthest corner stays beyond [`hand_reach`], so the
/// replay could only fail, and the likely cause is a unit slip (mm for m) in the file.
fn within_reach(
    data: &Table<'_>,
    row: usize,
    position: [f64; 2],
    shape: Shape,
    size: Size,
) -> Result<(), MeasuredError> {
    let dimensions = crate::scene::objects::ObjectGeometry::new(shape, size).dimensions;
    let half_diagonal = geometry::norm(dimensions) / 2.0;
    let distance = position[0].hypot(position[1]);
    let reach = hand_reach();
    if distance - half_diagonal <= reach {
        return Ok(());
    }
    Err(MeasuredError::Table(data.invalid(
        POSITION_COLUMNS.join("`, `").as_str(),
        row,
        format!(
            "the object ({} {}) is {distance:.3} m from the palm, out of the hand's reach ({reach:.3} m plus the object's half-diagonal {half_diagonal:.3} m); positions are in metres in the palm frame (a value in millimetres?), or drop the row with the filter",
            size.name(),
            shape.name()
        ),
    )))
}

/// (shape, size, trial, success) of the reference simulator's rows, if `reference_filter` is set.
fn reference_outcomes(
    data: &Table<'_>,
    section: &ReplaySection,
) -> Result<Vec<(Shape, Size, u64, bool)>, MeasuredError> {
    if section.reference_filter.is_empty() {
        return Ok(Vec::new());
    }
    let kept = kept_rows(data, &section.reference_filter, REFERENCE_FILTER_KEY)?;
    let objects = row_objects(data, &kept, PURPOSE)?;
    let trials = trial_numbers(data, &kept)?;
    let labels = crate::classifier::label_values(data, LABEL_COLUMN).map_err(
        MeasuredError::needs(PURPOSE, " (each grasp's outcome, true/false)"),
    )?;
    Ok(kept
        .iter()
        .zip(objects)
        .zip(trials)
        .map(|((&row, (shape, size)), trial)| (shape, size, trial, labels[row]))
        .collect())
}

/// The attempt plan that starts the object at `pose`'s measured position, fingers open and
/// closing at `closing_speed`. `index` only names the attempt.
fn plan_of(design: &Design, pose: &StartPose, index: u64, closing_speed: f64) -> AttemptPlan {
    let object = crate::scene::objects::ObjectGeometry::new(pose.shape, pose.size);
    let depth = pose::nominal_depth(pose.orientation, &object);
    let still = FingerCommand {
        motion: FingerMotion::Closing,
        speed: [0.0; 3],
    };
    AttemptPlan {
        seed: design.seed,
        key: AttemptKey {
            shape: pose.shape,
            size: pose.size,
            orientation: pose.orientation,
            attempt: index,
        },
        tilt: [0.0; 3],
        offset: [pose.measured[0], pose.measured[1] - depth, 0.0],
        start: still,
        closing: FingerCommand {
            motion: FingerMotion::Closing,
            speed: [closing_speed; 3],
        },
    }
}

/// Replays every pose under `design`'s protocol (in parallel; the result is in `poses` order
/// and does not depend on the thread count), calling `tick` after each.
pub fn replay_all(
    design: &Design,
    poses: &[StartPose],
    closing_speed: f64,
    tick: &(dyn Fn() + Sync),
) -> anyhow::Result<Vec<Replay>> {
    poses
        .par_iter()
        .enumerate()
        .map(|(index, pose)| {
            let mut world = World::new(pose.shape, pose.size, design.timestep)?;
            let plan = plan_of(design, pose, index as u64, closing_speed);
            let mut protocol = design.protocol;
            protocol.finger_start_duration = 0.0;
            protocol.max_depth_offset = 0.0;
            // Only an overlap moves the hand: the measured pose is the start.
            protocol.start_clearance = 0.0;
            let episode = attempt::run_attempt(&mut world, pose.orientation, &plan, &protocol);
            let centre = [0.0, 0.0, world.object.dimensions[2] / 2.0];
            let placed = geometry::mat_t_vec(
                &episode.start_palm_mat,
                geometry::sub(centre, episode.start_palm_pos),
            );
            let back_off = (placed[1] - pose.measured[1]).max(0.0);
            tick();
            Ok(Replay {
                pose: pose.clone(),
                placed,
                back_off,
                episode,
            })
        })
        .collect()
}

/// The Arrow schema of `replays.parquet`.
pub fn replays_schema() -> SchemaRef {
    let f64_field = |name: &str| Field::new(name, DataType::Float64, false);
    let palm_m = |name: &str| {
        f64_field(name).with_metadata(
            [("unit", "m"), ("frame", "palm")]
                .into_iter()
                .map(|(k, v)| (k.to_owned(), v.to_owned()))
                .collect::<std::collections::HashMap<String, String>>(),
        )
    };
    let text = |name: &str| Field::new(name, DataType::Utf8, false);
    Arc::new(Schema::new(vec![
        Field::new("row", DataType::UInt32, false),
        text("shape"),
        text("size"),
        text("orientation"),
        text("trial"),
        Field::new("real_success", DataType::Boolean, false),
        Field::new("reference_success", DataType::Boolean, true),
        palm_m("measured_obj_pos.x"),
        palm_m("measured_obj_pos.y"),
        palm_m("placed_obj_pos.x"),
        palm_m("placed_obj_pos.y"),
        palm_m("placed_obj_pos.z"),
        f64_field("back_off"),
        Field::new(LABEL_COLUMN, DataType::Boolean, false),
        text("lift_end"),
        f64_field("object_peak_height"),
        Field::new("closed.finger_contacts", DataType::UInt32, false),
        f64_field("closed.distal_gap"),
        Field::new("unstable", DataType::Boolean, false),
    ]))
}

/// `replays` as one batch of [`replays_schema`].
pub fn replays_batch(replays: &[Replay]) -> Result<RecordBatch, arrow::error::ArrowError> {
    let floats = |f: &dyn Fn(&Replay) -> f64| -> ArrayRef {
        Arc::new(Float64Array::from_iter_values(replays.iter().map(f)))
    };
    let texts = |f: &dyn Fn(&Replay) -> String| -> ArrayRef {
        Arc::new(StringArray::from_iter_values(replays.iter().map(f)))
    };
    let flags = |f: &dyn Fn(&Replay) -> bool| -> ArrayRef {
        Arc::new(BooleanArray::from_iter(replays.iter().map(|r| Some(f(r)))))
    };
    let columns: Vec<ArrayRef> = vec![
        Arc::new(UInt32Array::from_iter_values(
            replays.iter().map(|r| r.pose.row as u32),
        )),
        texts(&|r| r.pose.shape.name().to_owned()),
        texts(&|r| r.pose.size.name().to_owned()),
        texts(&|r| r.pose.orientation.name().to_owned()),
        texts(&|r| r.pose.trial.to_string()),
        flags(&|r| r.pose.real_success),
        Arc::new(BooleanArray::from_iter(
            replays.iter().map(|r| r.pose.reference_success),
        )),
        floats(&|r| r.pose.measured[0]),
        floats(&|r| r.pose.measured[1]),
        floats(&|r| r.placed[0]),
        floats(&|r| r.placed[1]),
        floats(&|r| r.placed[2]),
        floats(&|r| r.back_off),
        flags(&|r| r.episode.success),
        texts(&|r| r.episode.end.name().to_owned()),
        floats(&|r| r.episode.object_peak_height),
        Arc::new(UInt32Array::from_iter_values(
            replays.iter().map(|r| r.episode.closed.finger_contacts),
        )),
        floats(&|r| r.episode.closed.distal_gap),
        flags(&|r| r.episode.unstable),
    ];
    RecordBatch::try_new(replays_schema(), columns)
}

/// What the report reads back from one row of `replays.parquet`.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayOutcome {
    pub shape: Shape,
    pub size: Size,
    pub real_success: bool,
    pub reference_success: Option<bool>,
    pub success: bool,
    pub back_off: f64,
}

/// Reads the rows of a `replays.parquet` table.
pub fn read_outcomes(table: &Table<'_>) -> Result<Vec<ReplayOutcome>, TableError> {
    let shapes = table.strings("shape")?;
    let sizes = table.strings("size")?;
    let real = table.bools("real_success")?;
    let reference = table.bools("reference_success")?;
    let success = table.bools(LABEL_COLUMN)?;
    let back_off = table.f64s("back_off")?;
    (0..table.rows())
        .map(|row| {
            Ok(ReplayOutcome {
                shape: shapes.parse(row)?,
                size: sizes.parse(row)?,
                real_success: real.get(row)?,
                reference_success: reference.optional(row),
                success: success.get(row)?,
                back_off: back_off.get(row)?,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outcomes_batch(shape: &str, reference: Option<bool>) -> RecordBatch {
        RecordBatch::try_from_iter([
            (
                "shape",
                Arc::new(StringArray::from(vec![shape])) as ArrayRef,
            ),
            (
                "size",
                Arc::new(StringArray::from(vec!["small"])) as ArrayRef,
            ),
            (
                "real_success",
                Arc::new(BooleanArray::from(vec![true])) as ArrayRef,
            ),
            (
                "reference_success",
                Arc::new(BooleanArray::from(vec![reference])) as ArrayRef,
            ),
            (
                LABEL_COLUMN,
                Arc::new(BooleanArray::from(vec![false])) as ArrayRef,
            ),
            (
                "back_off",
                Arc::new(Float64Array::from(vec![0.002])) as ArrayRef,
            ),
        ])
        .unwrap()
    }

    #[test]
    fn outcomes_read_back_and_an_unknown_shape_is_located() {
        let batch = outcomes_batch("box", None);
        let outcomes = read_outcomes(&Table::new(REPLAYS_FILE, &batch)).unwrap();
        assert_eq!(
            outcomes,
            [ReplayOutcome {
                shape: Shape::Box,
                size: Size::Small,
                real_success: true,
                reference_success: None,
                success: false,
                back_off: 0.002,
            }]
        );
        let batch = outcomes_batch("bx", Some(true));
        let error = read_outcomes(&Table::new(REPLAYS_FILE, &batch))
            .unwrap_err()
            .to_string();
        assert!(
            error.starts_with("replays.parquet: column `shape`, row 0: unknown shape \"bx\""),
            "{error}"
        );
        assert!(error.contains("did you mean \"box\""), "{error}");
    }
}
