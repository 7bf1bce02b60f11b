//! `metrics.parquet` as the analysis stages use it: one contiguous feature matrix of the
//! registry's metric columns, the success labels, and each row's (shape, size) stratum, with
//! unstable attempts dropped (and counted) once, here, for every analysis stage.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use arrow::array::RecordBatch;
use ndarray::{Array1, Array2, ArrayView2};

use super::error::DatasetError;
use crate::dataset::measured::LABEL_COLUMN;
use crate::engine::Table;
use crate::engine::parquet_io::read_parquet;
use crate::vocabulary::features::{FeatureItem, feature_columns};
use crate::vocabulary::registry::{self, MetricColumn, MetricGroup};

/// The stable attempts of a metrics table, ready for training.
#[derive(Debug, Clone)]
pub struct MetricsTable {
    /// Where the table came from, for messages.
    pub path: PathBuf,
    /// The registry columns present, in table (registry) order; column `j` of `features`.
    pub columns: Vec<&'static MetricColumn>,
    /// Rows × columns, row-major.
    pub features: Array2<f64>,
    /// `success` per row (positive = success).
    pub labels: Vec<bool>,
    /// `episode` per row, for messages.
    pub episodes: Vec<u64>,
    /// Index into `strata_names` per row: the row's (shape, size).
    pub strata: Vec<u32>,
    /// The distinct `(shape, size)` pairs, sorted.
    pub strata_names: Vec<(String, String)>,
    /// Rows dropped because their episode was unstable.
    pub unstable_dropped: usize,
}

impl MetricsTable {
    /// Reads `metrics.parquet` at `path`.
    pub fn read(path: &Path) -> Result<MetricsTable, DatasetError> {
        let batch = read_parquet(path).map_err(|error| DatasetError::Read {
            path: path.to_path_buf(),
            error: Box::new(error),
        })?;
        MetricsTable::from_batch(&batch, path)
    }

    /// The table of a metrics batch (`path` only labels messages).
    pub fn from_batch(batch: &RecordBatch, path: &Path) -> Result<MetricsTable, DatasetError> {
        let file = path.display().to_string();
        let table = Table::new(&file, batch);
        let unstable = table.bools("unstable")?.complete()?;
        let success = table.bools(LABEL_COLUMN)?.complete()?;
        let episode = table.u64s("episode")?.complete()?;
        let shape = table.strings("shape")?.complete()?;
        let size = table.strings("size")?.complete()?;
        let kept: Vec<usize> = (0..batch.num_rows())
            .filter(|&row| !unstable.value(row))
            .collect();
        let unstable_dropped = batch.num_rows() - kept.len();
        if kept.is_empty() {
            return Err(DatasetError::NoRows {
                path: path.to_path_buf(),
                unstable: unstable_dropped,
            });
        }

        let metric_columns: Vec<&'static MetricColumn> = registry::all_columns()
            .iter()
            .filter(|column| table.has(column.name))
            .collect();
        let mut features = Array2::<f64>::zeros((kept.len(), metric_columns.len()));
        for (j, column) in metric_columns.iter().enumerate() {
            let values = table.f64s(column.name)?.complete()?;
            for (i, &row) in kept.iter().enumerate() {
                let value = values.value(row);
                if !value.is_finite() {
                    let episode = episode.value(row);
                    return Err(table
                        .invalid(
                            column.name,
                            row,
                            format!("{value} (episode {episode}); metrics must be finite numbers"),
                        )
                        .into());
                }
                features[[i, j]] = value;
            }
        }

        let mut stratum_of: BTreeMap<(String, String), u32> = BTreeMap::new();
        for &row in &kept {
            stratum_of.insert((shape.value(row).to_owned(), size.value(row).to_owned()), 0);
        }
        for (index, value) in stratum_of.values_mut().enumerate() {
            *value = index as u32;
        }
        let strata = kept
            .iter()
            .map(|&row| stratum_of[&(shape.value(row).to_owned(), size.value(row).to_owned())])
            .collect();
        Ok(MetricsTable {
            path: path.to_path_buf(),
            columns: metric_columns,
            features,
            labels: kept.iter().map(|&row| success.value(row)).collect(),
            episodes: kept.iter().map(|&row| episode.value(row)).collect(),
            strata,
            strata_names: stratum_of.into_keys().collect(),
            unstable_dropped,
        })
    }

    pub fn rows(&self) -> usize {
        self.labels.len()
    }

    /// The groups whose every column is in the table, in registry order.
    pub fn groups(&self) -> Vec<MetricGroup> {
        MetricGroup::ALL
            .into_iter()
            .filter(|group| self.column_indices(&[*group]).is_ok())
            .collect()
    }

    /// The feature-matrix column indices of `groups`' columns, in registry order whatever
    /// order the groups are given in.
    pub fn column_indices(&self, groups: &[MetricGroup]) -> Result<Vec<usize>, DatasetError> {
        let mut indices = Vec::new();
        for group in MetricGroup::ALL.into_iter().filter(|g| groups.contains(g)) {
            for wanted in group.columns() {
                let index = self
                    .columns
                    .iter()
                    .position(|column| column.name == wanted.name)
                    .ok_or_else(|| DatasetError::MissingGroup {
                        path: self.path.clone(),
                        group,
                    })?;
                indices.push(index);
            }
        }
        Ok(indices)
    }

    /// The feature-matrix column indices of the columns `items` stand for (groups or single
    /// columns), in registry order, each once.
    pub fn feature_indices(&self, items: &[FeatureItem]) -> Result<Vec<usize>, DatasetError> {
        self.indices_of(&feature_columns(items))
    }

    /// The feature-matrix column indices of `columns`, in the order given.
    pub fn indices_of(&self, columns: &[&MetricColumn]) -> Result<Vec<usize>, DatasetError> {
        columns
            .iter()
            .map(|wanted| {
                self.columns
                    .iter()
                    .position(|column| column.name == wanted.name)
                    .ok_or_else(|| DatasetError::MissingGroup {
                        path: self.path.clone(),
                        group: registry::group_of(wanted.name)
                            .expect("every registry column belongs to its group"),
                    })
            })
            .collect()
    }

    /// A contiguous copy of the cells at `rows` × `columns` (the per-model training matrix).
    pub fn gather(&self, rows: &[usize], columns: &[usize]) -> Array2<f64> {
        gather(self.features.view(), rows, columns)
    }

    /// What forest seeds of a column set are keyed by: its column names, in order (so a
    /// result depends on what was trained, not on which named set asked for it).
    pub fn column_key(&self, columns: &[usize]) -> String {
        columns
            .iter()
            .map(|&c| self.columns[c].name)
            .collect::<Vec<_>>()
            .join(",")
    }

    /// The labels of `rows`.
    pub fn labels_of(&self, rows: &[usize]) -> Array1<bool> {
        rows.iter().map(|&row| self.labels[row]).collect()
    }
}

/// A contiguous copy of `matrix`'s cells at `rows` × `columns`.
pub fn gather(matrix: ArrayView2<f64>, rows: &[usize], columns: &[usize]) -> Array2<f64> {
    Array2::from_shape_fn((rows.len(), columns.len()), |(i, j)| {
        matrix[[rows[i], columns[j]]]
    })
}
