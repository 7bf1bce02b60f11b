//! The `simulate` stage: grasp attempts in MuJoCo, one row per attempt in `episodes.parquet`.

pub mod attempt;
pub mod plan;
pub mod world;
