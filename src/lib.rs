//! graspx: reproducible near-contact grasp-quality research.
//!
//! A TOML manifest drives the stages `simulate → extract → select → noise → evaluate`; each is
//! a cached, pure function of its manifest section and its inputs, with Parquet artifacts.

pub mod geometry;
pub mod scene;
pub mod simulate;
pub mod vocabulary;
