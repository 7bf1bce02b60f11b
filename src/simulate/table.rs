//! `episodes.parquet`: the Arrow layout of simulated attempts, written and read back.
//!
//! One row per attempt. Identifiers and configuration first, then the draws and the label, then
//! two saved states, `closed.*` (the saved state, after the measured motion) and `near.*` (first
//! near-contact moment). Vectors are fixed-size lists of Float64 in the world frame (m, rad, s);
//! 3×3 matrices are row-major with the body's axes as columns, as MuJoCo's `xmat`.
//!
//! Three layouts build on each other: an *attempt* batch holds what one configuration's attempts
//! are, whatever manifest asked for them (the reusable cache); a *file* batch adds the manifest's
//! `config_index` and whether the class balance `recorded` the attempt; `episodes.parquet` adds
//! the running `episode` number in front.

use std::sync::Arc;

use arrow::array::{
    ArrayRef, BooleanArray, FixedSizeListArray, Float64Array, RecordBatch, StringArray,
    UInt32Array, UInt64Array,
};
use arrow::datatypes::{DataType, Field, Schema, SchemaRef};

use crate::dataset::measured::LABEL_COLUMN;
use crate::engine::{Table, TableError};
use crate::geometry::{Mat3, Vec3, mat3_at, vec3_at};
use crate::simulate::attempt::{Episode, Moment, StoredState};

/// The two saved moments, as column prefixes.
pub const MOMENTS: [&str; 2] = ["closed", "near"];

/// One attempt's row: which configuration and attempt it is, and what happened.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeRow {
    pub shape: &'static str,
    pub size: &'static str,
    pub orientation: &'static str,
    pub attempt_in_config: u32,
    pub object_size: Vec3,
    pub episode: Episode,
}

fn fsl(width: usize) -> DataType {
    DataType::FixedSizeList(
        Arc::new(Field::new("item", DataType::Float64, false)),
        width as i32,
    )
}

fn moment_fields(prefix: &str, nq: usize, nv: usize) -> Vec<Field> {
    let f = |name: &str, t: DataType| Field::new(format!("{prefix}.{name}"), t, false);
    vec![
        f("time", DataType::Float64),
        f("palm_pos", fsl(3)),
        f("palm_mat", fsl(9)),
        f("object_pos", fsl(3)),
        f("object_mat", fsl(9)),
        f("slides", fsl(3)),
        f("proximal", fsl(3)),
        f("distal", fsl(3)),
        f("link_centres", fsl(18)),
        f("link_tips", fsl(18)),
        f("rangefinders", fsl(17)),
        f("finger_contacts", DataType::UInt32),
        f("palm_contacts", DataType::UInt32),
        f("distal_gap", DataType::Float64),
        f("qpos", fsl(nq)),
        f("qvel", fsl(nv)),
    ]
}

/// The attempt layout for a scene with `nq` positions and `nv` velocities.
pub fn attempt_schema(nq: usize, nv: usize) -> SchemaRef {
    let mut fields = vec![
        Field::new("shape", DataType::Utf8, false),
        Field::new("size", DataType::Utf8, false),
        Field::new("orientation", DataType::Utf8, false),
        Field::new("attempt_in_config", DataType::UInt32, false),
        Field::new("seed", DataType::UInt64, false),
        Field::new("start_motion", DataType::Utf8, false),
        Field::new("start_finger_speed", fsl(3), false),
        Field::new("motion", DataType::Utf8, false),
        Field::new("finger_speed", fsl(3), false),
        Field::new("tilt", fsl(3), false),
        Field::new("offset", fsl(3), false),
        Field::new("object_size", fsl(3), false),
        Field::new("start_palm_pos", fsl(3), false),
        Field::new("start_palm_mat", fsl(9), false),
        Field::new(LABEL_COLUMN, DataType::Boolean, false),
        Field::new("completion_end", DataType::Utf8, false),
        Field::new("completion_time", DataType::Float64, false),
        Field::new("lift_end", DataType::Utf8, false),
        Field::new("lift_time", DataType::Float64, false),
        Field::new("object_peak_height", DataType::Float64, false),
        Field::new("unstable", DataType::Boolean, false),
        Field::new("warnings", DataType::UInt32, false),
        Field::new("steps", DataType::UInt64, false),
        Field::new("near_found", DataType::Boolean, false),
    ];
    for prefix in MOMENTS {
        fields.extend(moment_fields(prefix, nq, nv));
    }
    Arc::new(Schema::new(fields))
}

/// Where a file batch inserts its two columns: after shape, size, orientation.
const FILE_COLUMNS_AT: usize = 3;

fn file_fields() -> [Field; 2] {
    [
        Field::new("config_index", DataType::UInt32, false),
        Field::new("recorded", DataType::Boolean, false),
    ]
}

/// The file layout: the attempt layout with `config_index` and `recorded`.
pub fn file_schema(nq: usize, nv: usize) -> SchemaRef {
    let mut fields: Vec<Field> = attempt_schema(nq, nv)
        .fields()
        .iter()
        .map(|f| f.as_ref().clone())
        .collect();
    for (i, field) in file_fields().into_iter().enumerate() {
        fields.insert(FILE_COLUMNS_AT + i, field);
    }
    Arc::new(Schema::new(fields))
}

/// The `episodes.parquet` layout: `episode` (the row number) and the file layout.
pub fn schema(nq: usize, nv: usize) -> SchemaRef {
    let mut fields = vec![Field::new("episode", DataType::UInt64, false)];
    fields.extend(
        file_schema(nq, nv)
            .fields()
            .iter()
            .map(|f| f.as_ref().clone()),
    );
    Arc::new(Schema::new(fields))
}

/// A file batch from an attempt batch: every row of configuration `config_index`, with the
/// balance's verdict per row.
pub fn to_file_batch(
    attempts: &RecordBatch,
    config_index: u32,
    recorded: &[bool],
    nq: usize,
    nv: usize,
) -> Result<RecordBatch, arrow::error::ArrowError> {
    let mut columns = attempts.columns().to_vec();
    let rows = attempts.num_rows();
    columns.insert(
        FILE_COLUMNS_AT,
        Arc::new(UInt32Array::from(vec![config_index; rows])),
    );
    columns.insert(
        FILE_COLUMNS_AT + 1,
        Arc::new(BooleanArray::from(recorded.to_vec())),
    );
    RecordBatch::try_new(file_schema(nq, nv), columns)
}

/// An `episodes.parquet` batch from a file batch whose first row is episode `first`.
pub fn to_episodes_batch(
    file: &RecordBatch,
    first: u64,
    nq: usize,
    nv: usize,
) -> Result<RecordBatch, arrow::error::ArrowError> {
    let rows = file.num_rows() as u64;
    let mut columns: Vec<ArrayRef> =
        vec![Arc::new(UInt64Array::from_iter_values(first..first + rows))];
    columns.extend(file.columns().iter().cloned());
    RecordBatch::try_new(schema(nq, nv), columns)
}

fn list_column(width: usize, rows: impl Iterator<Item = Vec<f64>>) -> ArrayRef {
    let values: Vec<f64> = rows
        .flat_map(|r| {
            debug_assert_eq!(r.len(), width);
            r
        })
        .collect();
    let field = Arc::new(Field::new("item", DataType::Float64, false));
    Arc::new(FixedSizeListArray::new(
        field,
        width as i32,
        Arc::new(Float64Array::from(values)),
        None,
    ))
}

fn flat_links(links: &[[Vec3; 2]; 3]) -> Vec<f64> {
    links
        .iter()
        .flat_map(|f| f.iter().flat_map(|p| p.iter().copied()))
        .collect()
}

fn moment_columns(
    rows: &[EpisodeRow],
    pick: impl Fn(&EpisodeRow) -> &Moment,
    nq: usize,
    nv: usize,
) -> Vec<ArrayRef> {
    let m = |r| pick(r);
    vec![
        Arc::new(Float64Array::from_iter_values(
            rows.iter().map(|r| m(r).time),
        )),
        list_column(3, rows.iter().map(|r| m(r).palm_pos.to_vec())),
        list_column(9, rows.iter().map(|r| m(r).palm_mat.to_vec())),
        list_column(3, rows.iter().map(|r| m(r).object_pos.to_vec())),
        list_column(9, rows.iter().map(|r| m(r).object_mat.to_vec())),
        list_column(3, rows.iter().map(|r| m(r).slides.to_vec())),
        list_column(3, rows.iter().map(|r| m(r).proximal.to_vec())),
        list_column(3, rows.iter().map(|r| m(r).distal.to_vec())),
        list_column(18, rows.iter().map(|r| flat_links(&m(r).link_centres))),
        list_column(18, rows.iter().map(|r| flat_links(&m(r).link_tips))),
        list_column(17, rows.iter().map(|r| m(r).rangefinders.clone())),
        Arc::new(UInt32Array::from_iter_values(
            rows.iter().map(|r| m(r).finger_contacts),
        )),
        Arc::new(UInt32Array::from_iter_values(
            rows.iter().map(|r| m(r).palm_contacts),
        )),
        Arc::new(Float64Array::from_iter_values(
            rows.iter().map(|r| m(r).distal_gap),
        )),
        list_column(nq, rows.iter().map(|r| m(r).qpos.clone())),
        list_column(nv, rows.iter().map(|r| m(r).qvel.clone())),
    ]
}

/// Builds one attempt batch from rows of one scene layout.
pub fn to_attempt_batch(
    rows: &[EpisodeRow],
    nq: usize,
    nv: usize,
) -> Result<RecordBatch, arrow::error::ArrowError> {
    let strings = |f: &dyn Fn(&EpisodeRow) -> &str| {
        Arc::new(StringArray::from_iter_values(rows.iter().map(f))) as ArrayRef
    };
    let bools = |f: &dyn Fn(&EpisodeRow) -> bool| {
        Arc::new(BooleanArray::from(rows.iter().map(f).collect::<Vec<_>>())) as ArrayRef
    };
    let floats = |f: &dyn Fn(&EpisodeRow) -> f64| {
        Arc::new(Float64Array::from_iter_values(rows.iter().map(f))) as ArrayRef
    };
    let plan = |r: &EpisodeRow| r.episode.plan;
    let mut columns: Vec<ArrayRef> = vec![
        strings(&|r| r.shape),
        strings(&|r| r.size),
        strings(&|r| r.orientation),
        Arc::new(UInt32Array::from_iter_values(
            rows.iter().map(|r| r.attempt_in_config),
        )),
        Arc::new(UInt64Array::from_iter_values(
            rows.iter().map(|r| plan(r).seed),
        )),
        strings(&|r| r.episode.plan.start.motion.name()),
        list_column(3, rows.iter().map(|r| plan(r).start.speed.to_vec())),
        strings(&|r| r.episode.plan.closing.motion.name()),
        list_column(3, rows.iter().map(|r| plan(r).closing.speed.to_vec())),
        list_column(3, rows.iter().map(|r| plan(r).tilt.to_vec())),
        list_column(3, rows.iter().map(|r| plan(r).offset.to_vec())),
        list_column(3, rows.iter().map(|r| r.object_size.to_vec())),
        list_column(3, rows.iter().map(|r| r.episode.start_palm_pos.to_vec())),
        list_column(9, rows.iter().map(|r| r.episode.start_palm_mat.to_vec())),
        bools(&|r| r.episode.success),
        strings(&|r| r.episode.completion_end.name()),
        floats(&|r| r.episode.completion_time),
        strings(&|r| r.episode.end.name()),
        floats(&|r| r.episode.lift_time),
        floats(&|r| r.episode.object_peak_height),
        bools(&|r| r.episode.unstable),
        Arc::new(UInt32Array::from_iter_values(
            rows.iter().map(|r| r.episode.warnings),
        )),
        Arc::new(UInt64Array::from_iter_values(
            rows.iter().map(|r| r.episode.steps),
        )),
        bools(&|r| r.episode.near_found),
    ];
    columns.extend(moment_columns(rows, |r| &r.episode.closed, nq, nv));
    columns.extend(moment_columns(rows, |r| &r.episode.near, nq, nv));
    RecordBatch::try_new(attempt_schema(nq, nv), columns)
}

/// A saved moment read back from `episodes.parquet`: what extract needs, world frame.
#[derive(Debug, Clone, PartialEq)]
pub struct SavedMoment {
    pub palm_pos: Vec3,
    pub palm_mat: Mat3,
    pub object_pos: Vec3,
    pub object_mat: Mat3,
    pub slides: Vec3,
    pub proximal: Vec3,
    pub distal: Vec3,
    pub link_centres: [[Vec3; 2]; 3],
    pub link_tips: [[Vec3; 2]; 3],
    pub rangefinders: [f64; 17],
}

impl From<&Moment> for SavedMoment {
    fn from(m: &Moment) -> Self {
        let mut rangefinders = [0.0; 17];
        rangefinders.copy_from_slice(&m.rangefinders);
        SavedMoment {
            palm_pos: m.palm_pos,
            palm_mat: m.palm_mat,
            object_pos: m.object_pos,
            object_mat: m.object_mat,
            slides: m.slides,
            proximal: m.proximal,
            distal: m.distal,
            link_centres: m.link_centres,
            link_tips: m.link_tips,
            rangefinders,
        }
    }
}

/// Row `row` of an 18-wide links column: per finger, its two links' points.
fn links(values: &[f64], row: usize) -> [[Vec3; 2]; 3] {
    std::array::from_fn(|finger| {
        std::array::from_fn(|link| vec3_at(values, 6 * row + 2 * finger + link))
    })
}

/// Reads the moment `prefix` ("closed" or "near") of every row of an episodes (or replays)
/// table.
pub fn read_moments(table: &Table<'_>, prefix: &str) -> Result<Vec<SavedMoment>, TableError> {
    let c = |name: &str, width| table.fixed_f64_lists(&format!("{prefix}.{name}"), width);
    let (palm_pos, palm_mat) = (c("palm_pos", 3)?, c("palm_mat", 9)?);
    let (object_pos, object_mat) = (c("object_pos", 3)?, c("object_mat", 9)?);
    let (slides, proximal, distal) = (c("slides", 3)?, c("proximal", 3)?, c("distal", 3)?);
    let (centres, tips, ranges) = (
        c("link_centres", 18)?,
        c("link_tips", 18)?,
        c("rangefinders", 17)?,
    );
    Ok((0..table.rows())
        .map(|row| {
            let mut rangefinders = [0.0; 17];
            rangefinders.copy_from_slice(&ranges[17 * row..17 * row + 17]);
            SavedMoment {
                palm_pos: vec3_at(palm_pos, row),
                palm_mat: mat3_at(palm_mat, row),
                object_pos: vec3_at(object_pos, row),
                object_mat: mat3_at(object_mat, row),
                slides: vec3_at(slides, row),
                proximal: vec3_at(proximal, row),
                distal: vec3_at(distal, row),
                link_centres: links(centres, row),
                link_tips: links(tips, row),
                rangefinders,
            }
        })
        .collect())
}

/// What the completion and the lift start from, read back from `episodes.parquet`: the hand's
/// mount (`start_palm_pos`, `start_palm_mat`) and the saved moment's positions, velocities and
/// time. No column of the attempt's draws is read.
pub fn read_stored_states(
    table: &Table<'_>,
    nq: usize,
    nv: usize,
) -> Result<Vec<StoredState>, TableError> {
    let palm_pos = table.fixed_f64_lists("start_palm_pos", 3)?;
    let palm_mat = table.fixed_f64_lists("start_palm_mat", 9)?;
    let qpos = table.fixed_f64_lists("closed.qpos", nq)?;
    let qvel = table.fixed_f64_lists("closed.qvel", nv)?;
    let time = table.f64s("closed.time")?.values()?;
    Ok((0..table.rows())
        .map(|row| StoredState {
            palm_pos: vec3_at(palm_pos, row),
            palm_mat: mat3_at(palm_mat, row),
            qpos: qpos[nq * row..nq * (row + 1)].to_vec(),
            qvel: qvel[nv * row..nv * (row + 1)].to_vec(),
            time: time[row],
        })
        .collect())
}
