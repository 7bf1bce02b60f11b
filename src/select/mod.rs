//! The `select` stage: which metric groups predict grasp success (paper Section III-D).
//!
//! Backward elimination over feature groups by AUC, then forward selection seeded with the
//! elimination's last two groups, for each `[select] runs` start set, scored on rows no
//! reported number uses (out-of-bag or an inner split); every kept set re-trained `repeats`
//! times on fresh splits for mean ± sd; the whole search repeated under `search_seeds` seeds
//! to show how often each group survives; the named sets, importances and final model written
//! for the noise and evaluate stages.

pub mod artifacts;
pub mod scoring;
pub mod search;
pub mod stability;
pub mod stage;

pub use search::{Direction, Probe, Scored, Trial, backward_elimination, forward_selection};
pub use stage::SelectStage;
