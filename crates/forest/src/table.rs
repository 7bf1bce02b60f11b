//! A training table quantised once for many forests: the select, noise and Figure 7 stages
//! train dozens of forests on different column subsets of the same training rows, and each
//! fit used to quantise its columns afresh. A column's bins depend on its values alone, so
//! [`QuantisedTable`] quantises every column of the rows once and
//! [`RandomForestParams::fit_quantised`](crate::RandomForestParams::fit_quantised) grows,
//! on any subset of them, exactly the forest `fit_records` grows on that subset.

use ndarray::ArrayView2;
use rayon::prelude::*;

use crate::bins::Column;

/// Every column of a training table, quantised (rows × features, as given to [`new`](Self::new)).
pub struct QuantisedTable {
    rows: usize,
    /// Per column: its quantisation, or its first non-finite value (row, value), which makes
    /// the column unusable for training (refused when a fit asks for it, as `fit_records`
    /// refuses such records).
    columns: Vec<Result<Column, (usize, f64)>>,
}

impl QuantisedTable {
    /// Quantises every column of `records` (one column per rayon task in the current pool).
    pub fn new(records: ArrayView2<f64>) -> QuantisedTable {
        let columns = (0..records.ncols())
            .into_par_iter()
            .map(|feature| {
                let column = records.column(feature);
                match column.iter().position(|value| !value.is_finite()) {
                    Some(row) => Err((row, column[row])),
                    None => Ok(Column::quantise(column.to_vec())),
                }
            })
            .collect();
        QuantisedTable {
            rows: records.nrows(),
            columns,
        }
    }

    /// Training rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Columns.
    pub fn features(&self) -> usize {
        self.columns.len()
    }

    /// Column `index`, or its first non-finite value; `None` past the last column.
    pub(crate) fn column(&self, index: usize) -> Option<Result<&Column, (usize, f64)>> {
        self.columns
            .get(index)
            .map(|column| column.as_ref().map_err(|&bad| bad))
    }
}
