//! A synthetic `metrics.parquet` for the analysis tests: every registry column drawn uniformly
//! in the middle half of its physical range, and a label driven only by `obj_pos.y` and
//! `obj_size.z` (success when their normalised sum exceeds 1), so a selection has exactly two
//! informative groups to find. A few rows are unstable and hold NaN, which the analysis must
//! drop.

#![allow(dead_code)]

use std::path::Path;
use std::sync::Arc;

use arrow::array::{
    ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray, UInt32Array, UInt64Array,
};
use graspx::engine::parquet_io::write_parquet_atomic;
use graspx::engine::{Stage, StageContext, StageId, StageOutput};
use graspx::extract::table::metrics_schema;
use graspx::vocabulary::registry::{self, MetricGroup};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub const SHAPES: [&str; 2] = ["box", "cylinder"];
pub const SIZES: [&str; 2] = ["large", "small"];
/// Every this-many-th row is unstable.
pub const UNSTABLE_EVERY: usize = 50;

/// Where a value lies in the middle half of its column's range, as a fraction in [0, 1].
fn middle_half(range: (f64, f64), fraction: f64) -> f64 {
    let width = range.1 - range.0;
    range.0 + width * (0.25 + 0.5 * fraction)
}

/// The synthetic table: `rows` rows drawn with `seed`.
pub fn metrics_batch(rows: usize, seed: u64) -> RecordBatch {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let columns = registry::all_columns();
    let mut fractions = vec![vec![0.0; rows]; columns.len()];
    for row in 0..rows {
        for column in fractions.iter_mut() {
            column[row] = rng.r#gen::<f64>();
        }
    }
    let index = |name: &str| columns.iter().position(|c| c.name == name).unwrap();
    let (pos_y, size_z) = (index("obj_pos.y"), index("obj_size.z"));
    let unstable: Vec<bool> = (0..rows).map(|row| row % UNSTABLE_EVERY == 7).collect();
    let success: Vec<bool> = (0..rows)
        .map(|row| fractions[pos_y][row] + fractions[size_z][row] > 1.0)
        .collect();
    let mut arrays: Vec<ArrayRef> = vec![
        Arc::new(UInt64Array::from_iter_values(0..rows as u64)),
        Arc::new(StringArray::from_iter_values(
            (0..rows).map(|r| SHAPES[r % 2]),
        )),
        Arc::new(StringArray::from_iter_values(
            (0..rows).map(|r| SIZES[(r / 2) % 2]),
        )),
        Arc::new(StringArray::from_iter_values((0..rows).map(|_| "normal"))),
        Arc::new(UInt32Array::from_iter_values(
            (0..rows).map(|r| (r % 4) as u32),
        )),
        Arc::new(BooleanArray::from(success)),
        Arc::new(BooleanArray::from(unstable.clone())),
        Arc::new(BooleanArray::from(vec![true; rows])),
    ];
    for (column, values) in columns.iter().zip(&fractions) {
        arrays.push(Arc::new(Float64Array::from_iter_values(
            values.iter().enumerate().map(|(row, &fraction)| {
                if unstable[row] {
                    f64::NAN
                } else {
                    middle_half(column.range, fraction)
                }
            }),
        )));
    }
    RecordBatch::try_new(metrics_schema(&MetricGroup::ALL), arrays).unwrap()
}

pub fn write_metrics(path: &Path, rows: usize, seed: u64) {
    let batch = metrics_batch(rows, seed);
    write_parquet_atomic(path, &batch.schema(), &[batch]).unwrap();
}

/// Stands in for the extract stage in engine tests: writes the synthetic table.
pub struct SyntheticExtract {
    pub rows: usize,
    pub seed: u64,
}

impl Stage for SyntheticExtract {
    fn id(&self) -> StageId {
        StageId::Extract
    }

    fn code_version(&self) -> u32 {
        1
    }

    fn parameters(&self) -> serde_json::Value {
        serde_json::json!({ "rows": self.rows, "seed": self.seed })
    }

    fn run(&self, ctx: &StageContext) -> anyhow::Result<StageOutput> {
        write_metrics(&ctx.output_file("metrics.parquet"), self.rows, self.seed);
        Ok(StageOutput::new().with_file("metrics.parquet", self.rows as u64))
    }
}
