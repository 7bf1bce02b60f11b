//! graspx: reproducible near-contact grasp-quality research.
//!
//! A TOML manifest ([`manifest`]) drives the stages `simulate → extract → select → noise →
//! evaluate`; each is a cached, pure function of its manifest section and its inputs, with
//! Parquet artifacts. [`scene`] holds the MuJoCo model of the hand and objects; [`cli`] is the
//! command line the `graspx` binary runs.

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
