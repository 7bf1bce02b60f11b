//! The select stage's tables — `selection.parquet`, `repeats.parquet`, `feature_sets.parquet`,
//! `importances.parquet`, `survival.parquet`, `margins.parquet` — one module each, owning the
//! row type, the Arrow schema, the writer and the reader ([`Artifact`]). The select stage writes
//! these rows and the noise and evaluate stages (and the tests) read the same rows back, so a
//! column is named, typed and parsed in one place. Vocabulary values (runs, roles, directions,
//! groups) stay enums in the rows and are stored as their names.

pub mod feature_sets;
pub mod importances;
pub mod margins;
pub mod repeats;
pub mod selection;
pub mod survival;

use arrow::array::StringArray;

pub use self::feature_sets::FeatureSetRow;
pub use self::importances::ImportanceRow;
pub use self::margins::MarginRow;
pub use self::repeats::RepeatRow;
pub use self::selection::SelectionRow;
pub use self::survival::SurvivalRow;
pub use crate::engine::columns::Artifact;
use crate::engine::table::{Column, TableError};
use crate::vocabulary::registry::MetricGroup;

pub const SELECTION_FILE: &str = "selection.parquet";
pub const REPEATS_FILE: &str = "repeats.parquet";
pub const FEATURE_SETS_FILE: &str = "feature_sets.parquet";
pub const IMPORTANCES_FILE: &str = "importances.parquet";
pub const SURVIVAL_FILE: &str = "survival.parquet";
pub const MARGINS_FILE: &str = "margins.parquet";

/// `model_<run>.json`: the run's final classifier.
pub fn model_file(run: &str) -> String {
    format!("model_{run}.json")
}

/// A group list as the tables store it: names joined with commas, in registry order. The one
/// writer of a `groups` cell; [`split_groups`] is its reader.
pub fn join_groups(groups: &[MetricGroup]) -> String {
    crate::extract::table::canonical_groups(groups)
        .iter()
        .map(|group| group.name())
        .collect::<Vec<_>>()
        .join(",")
}

/// The groups of a [`join_groups`] cell; an unknown name is a located error.
pub fn split_groups(
    column: &Column<'_, StringArray>,
    row: usize,
) -> Result<Vec<MetricGroup>, TableError> {
    column
        .get(row)?
        .split(',')
        .map(|name| name.parse().map_err(|e| column.invalid(row, e)))
        .collect()
}

/// How many metric values (columns) `groups` hold.
pub fn metric_count(groups: &[MetricGroup]) -> u32 {
    groups.iter().map(|group| group.value_count() as u32).sum()
}

#[cfg(test)]
pub(crate) mod test_support {
    //! Round trips shared by the artifact modules' tests.

    use super::Artifact;

    /// `rows` → batch → rows, checking the batch has the published schema.
    pub fn round_trip<A: Artifact + std::fmt::Debug + PartialEq>(rows: &[A]) {
        let batch = A::to_batch(rows).unwrap();
        assert_eq!(batch.schema(), A::schema());
        assert_eq!(A::from_batch(A::FILE, &batch).unwrap(), rows);
    }

    /// The batch of `rows` with the string column `column` replaced by `values`.
    pub fn with_strings<A: Artifact>(
        rows: &[A],
        column: &str,
        values: &[&str],
    ) -> arrow::array::RecordBatch {
        let batch = A::to_batch(rows).unwrap();
        let index = batch.schema().index_of(column).unwrap();
        let mut columns = batch.columns().to_vec();
        columns[index] = crate::engine::columns::strings(values.iter());
        arrow::array::RecordBatch::try_new(batch.schema(), columns).unwrap()
    }
}
