//! The `select` stage: which metric groups predict grasp success (paper Section III-D).
//!
//! Backward elimination over feature groups by test AUC, then forward selection seeded with the
//! elimination's last two groups, for each `[select] runs` start set; every kept set re-trained
//! `repeats` times for mean ± sd; the named sets, importances and final model written for the
//! noise and evaluate stages.

pub mod artifacts;
pub mod search;
pub mod stage;

pub use search::{Direction, Probe, Trial, backward_elimination, forward_selection};
pub use stage::SelectStage;
