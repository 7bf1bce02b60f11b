//! The `simulate` stage: grasp attempts in MuJoCo, one row per attempt in `episodes.parquet`,
//! and optional replays of measured start poses in `replays.parquet`.

pub mod attempt;
pub mod design;
pub mod plan;
pub mod replay;
pub mod stage;
pub mod store;
pub mod table;
pub mod tally;
pub mod world;
