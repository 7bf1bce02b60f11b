//! The shared analysis library of the select and noise stages: the metrics table as a feature
//! matrix ([`MetricsTable`]), seeded stratified train/test splits, Equation 3 noise, keyed
//! seeds, training-and-scoring one forest, and measured tables from outside graspx (real-robot
//! grasps: [`measured`]), which the evaluate stage scores and the simulate stage replays.
//!
//! Everything random here takes its seed from [`keyed_seed`], so a result depends on what it
//! is (experiment seed, stage, run, repeat, …), never on which thread computed it.

pub mod error;
pub mod lines;
pub mod measured;
pub mod model;
pub mod perturb;
pub mod score;
pub mod seed;
pub mod split;
pub mod table;

pub use error::DatasetError;
pub use model::{FittedModel, fit_and_score};
pub use perturb::{Perturbation, column_spans, perturb_columns};
pub use score::{Confusion, Score};
pub use seed::{keyed_rng, keyed_seed};
pub use split::{Split, stratified_split, stratified_split_of};
pub use table::MetricsTable;
