//! The `evaluate` stage: turns the artifacts of `select` and `noise` into the paper's tables
//! (II, III, feature importances), figures (5, 6, 7), a `report.md` that sets our numbers
//! beside the paper's, and a machine-readable `summary.json`.
//!
//! Builders take parsed rows (the select and noise stages' artifact modules,
//! [`crate::select::artifacts`] and [`crate::noise::artifacts`]), never files, so every table and figure can be
//! tested on in-memory data; only [`stage`] (and [`measured`], which reads the external
//! dataset) touches the file system.

pub mod assemble;
pub mod external;
pub mod external_tables;
pub mod figures;
pub mod fonts;
pub mod metric_count;
pub mod paper;
pub mod plot;
pub mod predictions;
pub mod quote;
pub mod replays;
pub mod report;
pub mod stability;
pub mod stage;
pub mod success_rates;
pub mod summary;
pub mod table;
pub mod tables;
pub mod timings;
pub mod without_bowls;

pub use stage::EvaluateStage;
