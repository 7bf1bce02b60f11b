//! graspx: reproducible near-contact grasp-quality research.
//!
//! A TOML manifest ([`manifest`]) drives the stages `simulate → extract → select → noise →
//! evaluate`; each is a cached, pure function of its manifest section and its inputs, with
//! Parquet artifacts. [`scene`] holds the MuJoCo model of the hand and objects.

pub mod engine;
pub mod extract;
pub mod geometry;
pub mod manifest;
pub mod scene;
pub mod simulate;
pub mod vocabulary;
