//! graspx: reproducible near-contact grasp-quality research.
//!
//! A TOML manifest ([`manifest`]) drives the stages `simulate → extract → select → noise →
//! evaluate`; each is a cached, pure function of its manifest section and its inputs, with
//! Parquet artifacts. [`scene`] holds the MuJoCo model of the hand and objects; [`cli`] is the
//! command line the `graspx` binary runs.
//!
//! # Layers
//! Data and dependencies flow one way. A module imports only from modules in the layers
//! above its own line, never from its own line's other modules or from below
//! (`tests/layering.rs` reads this list and checks every `crate::` path in `src/`):
//!
//! 1. `geometry`, `stats`, `suggest`, `bounded_read`: 3-D vectors and rotations; mean ± sd;
//!    did-you-mean; reads of user-named files bounded in kind and size.
//! 2. `vocabulary`: the closed lists of names (shapes, sizes, orientations, metric groups and
//!    their columns) and the hand's dimensions.
//! 3. `manifest`, `engine`: what the user asks for; the cached stage engine, which knows no
//!    stage.
//! 4. `scene`: the MuJoCo models (MJCF).
//! 5. `classifier`: the random forest on tables.
//! 6. `dataset`: metric tables, splits and measured data.
//! 7. `simulate`: the first stage.
//! 8. `render`: offscreen pictures of simulated attempts.
//! 9. `extract`: the second stage.
//! 10. `select`: the third stage.
//! 11. `noise`: the fourth stage.
//! 12. `evaluate`: the last stage.
//! 13. `export`: trained forests as ONNX.
//! 14. `pipeline`: the stages in order, as one engine pipeline.
//! 15. `cluster`: the pipeline as Slurm or Kubernetes jobs.
//! 16. `cli`: the command line.

pub mod bounded_read;
pub mod classifier;
pub mod cli;
pub mod cluster;
pub mod dataset;
pub mod engine;
pub mod evaluate;
pub mod export;
pub mod extract;
pub mod geometry;
pub mod manifest;
pub mod noise;
pub mod pipeline;
pub mod render;
pub mod scene;
pub mod select;
pub mod simulate;
pub mod stats;
pub mod suggest;
pub mod vocabulary;

pub use graspx_forest as forest;
