//! The `extract` stage: near-contact spatial metrics from saved episode states.

pub mod docs;
pub mod metrics;
pub mod stage;
pub mod table;
