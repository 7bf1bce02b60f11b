//! `noise.parquet`: one row per (mode, feature set, noise level, repeat) — its row type, schema,
//! writer and reader ([`Artifact`]), shared by the noise stage, evaluate and the tests.

use std::sync::Arc;

use arrow::array::RecordBatch;
use arrow::datatypes::{Schema, SchemaRef};
use arrow::error::ArrowError;

use crate::engine::columns::{Artifact, f64_field, f64s, strings, u32_field, u32s, utf8_field};
use crate::engine::table::{Table, TableError};
use crate::manifest::NoiseMode;
use crate::vocabulary::features::{FeatureItem, join_items};

pub const NOISE_FILE: &str = "noise.parquet";

/// One classifier scored at one noise level.
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseRow {
    pub mode: NoiseMode,
    pub feature_set: String,
    /// The set's groups or columns; stored comma-joined in canonical order ([`join_items`]).
    pub groups: Vec<FeatureItem>,
    pub metric_count: u32,
    /// p.
    pub level: f64,
    pub repeat: u32,
    pub accuracy: f64,
    pub auc: f64,
    /// Accuracy of always predicting failure on this repeat's test split.
    pub baseline_accuracy: f64,
}

impl Artifact for NoiseRow {
    const FILE: &'static str = NOISE_FILE;

    fn schema() -> SchemaRef {
        Arc::new(Schema::new(vec![
            utf8_field("mode"),
            utf8_field("feature_set"),
            utf8_field("groups"),
            u32_field("metric_count"),
            f64_field("level"),
            u32_field("repeat"),
            f64_field("accuracy"),
            f64_field("auc"),
            f64_field("baseline_accuracy"),
        ]))
    }

    fn to_batch(rows: &[Self]) -> Result<RecordBatch, ArrowError> {
        let floats = |get: fn(&NoiseRow) -> f64| f64s(rows.iter().map(get));
        RecordBatch::try_new(
            Self::schema(),
            vec![
                strings(rows.iter().map(|row| row.mode.name())),
                strings(rows.iter().map(|row| row.feature_set.as_str())),
                strings(rows.iter().map(|row| join_items(&row.groups))),
                u32s(rows.iter().map(|row| row.metric_count)),
                floats(|row| row.level),
                u32s(rows.iter().map(|row| row.repeat)),
                floats(|row| row.accuracy),
                floats(|row| row.auc),
                floats(|row| row.baseline_accuracy),
            ],
        )
    }

    fn from_batch(file: &str, batch: &RecordBatch) -> Result<Vec<Self>, TableError> {
        let table = Table::new(file, batch);
        let (mode, feature_set, groups, metric_count) = (
            table.strings("mode")?,
            table.strings("feature_set")?,
            table.strings("groups")?,
            table.u32s("metric_count")?,
        );
        let (level, repeat, accuracy, auc, baseline) = (
            table.f64s("level")?,
            table.u32s("repeat")?,
            table.f64s("accuracy")?,
            table.f64s("auc")?,
            table.f64s("baseline_accuracy")?,
        );
        (0..table.rows())
            .map(|row| {
                Ok(NoiseRow {
                    mode: mode.parse(row)?,
                    feature_set: feature_set.get(row)?.to_owned(),
                    groups: groups
                        .get(row)?
                        .split(',')
                        .map(|item| item.parse().map_err(|e| groups.invalid(row, e)))
                        .collect::<Result<_, _>>()?,
                    metric_count: metric_count.get(row)?,
                    level: level.get(row)?,
                    repeat: repeat.get(row)?,
                    accuracy: accuracy.get(row)?,
                    auc: auc.get(row)?,
                    baseline_accuracy: baseline.get(row)?,
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vocabulary::registry::MetricGroup;

    fn rows() -> Vec<NoiseRow> {
        vec![NoiseRow {
            mode: NoiseMode::TestOnly,
            feature_set: "pose".into(),
            groups: vec![
                FeatureItem::Group(MetricGroup::ObjPos),
                "finger_obj_dist_distal.f1_mid".parse().unwrap(),
            ],
            metric_count: 4,
            level: 0.1,
            repeat: 2,
            accuracy: 0.8,
            auc: 0.85,
            baseline_accuracy: 0.7,
        }]
    }

    #[test]
    fn rows_survive_a_round_trip() {
        let batch = NoiseRow::to_batch(&rows()).unwrap();
        assert_eq!(batch.schema(), NoiseRow::schema());
        assert_eq!(NoiseRow::from_batch(NOISE_FILE, &batch).unwrap(), rows());
    }

    #[test]
    fn a_wrong_mode_is_located() {
        let batch = NoiseRow::to_batch(&rows()).unwrap();
        let mut columns = batch.columns().to_vec();
        columns[0] = strings(["train_only"].iter());
        let batch = RecordBatch::try_new(batch.schema(), columns).unwrap();
        let error = NoiseRow::from_batch(NOISE_FILE, &batch)
            .unwrap_err()
            .to_string();
        assert!(
            error.starts_with(
                "noise.parquet: column `mode`, row 0: unknown noise mode \"train_only\""
            ),
            "{error}"
        );
    }
}
