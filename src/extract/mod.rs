//! The `extract` stage: near-contact spatial metrics from saved episode states.

pub mod registry;
