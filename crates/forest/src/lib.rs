//! graspx-forest: a random forest for binary classification on linfa datasets, built to
//! train the paper's hundreds of 20-tree forests quickly and reproducibly.
//!
//! scikit-learn's `RandomForestClassifier` semantics (bootstrap per tree, a fresh random
//! feature subset at every split, gini/entropy, depth and leaf limits, balanced class weights,
//! probabilities = mean leaf class fraction, mean-impurity-decrease importances), made fast by
//! quantising every feature once into ≤ 256 bins ([`bins`]) and searching splits on class
//! histograms with the parent − sibling trick, then searching raw values inside every bin
//! where a bound says a better cut could lie, so that the best cut is the exact search's
//! and falls between the node's values as scikit-learn's does ([`grow`]).
//! Every tree draws from its own
//! ChaCha8 stream keyed by (seed, tree index), so a forest is identical whatever the thread
//! count; trees train in the caller's current rayon pool. With [`RandomForestParams::oob`]
//! the forest also scores each training row on the trees that left it out of bag
//! ([`OutOfBag`]).
//!
//! ```
//! use graspx_forest::{Fit, RandomForestParams};
//! use ndarray::{Array1, Array2};
//! let records = Array2::from_shape_fn((200, 2), |(i, j)| ((i * (j + 3)) % 17) as f64);
//! let targets = Array1::from_shape_fn(200, |i| records[[i, 0]] > 8.0);
//! let forest = RandomForestParams::new().trees(5).seed(1)
//!     .fit(&linfa::Dataset::new(records.clone(), targets))?;
//! let p = forest.predict_proba(records.view());
//! assert!(p.iter().all(|p| (0.0..=1.0).contains(p)));
//! # Ok::<(), graspx_forest::ForestError>(())
//! ```

mod bins;
mod error;
mod forest;
mod grow;
pub mod importance;
pub mod metrics;
mod params;
mod split;
mod table;
mod tree;

/// The version of the fitting algorithm: bumped by every change that alters a fitted forest for
/// the same data, parameters and seed (a speed-up that keeps every forest identical leaves it).
/// Stages that train forests put it into their cache keys, so results of an older algorithm are
/// recomputed; `tests/algorithm_version.rs` fails when a forest changes without a bump.
/// 1: histogram splits; 2: cuts refined between a node's raw values next to the best bin edge;
/// 3: every bin whose bound could beat the best cut searched on raw values (exact search);
/// 4: every node keeps its rows in row order (a stable partition), which changes the order in
/// which weights are summed: forests with whole-number weights (uniform class weights) are
/// identical to version 3's, `balanced` ones may differ in the last bits of their sums.
pub const ALGORITHM_VERSION: u32 = 4;

pub use error::ForestError;
pub use forest::{FORMAT_VERSION, OutOfBag, RandomForest};
pub use importance::sum_by_group;
pub use linfa::traits::{Fit, Predict, PredictInplace};
pub use params::{ClassWeight, Criterion, MaxFeatures, RandomForestParams};
pub use table::QuantisedTable;
pub use tree::NodeView;
