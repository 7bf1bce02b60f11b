//! The `noise` stage: how the classifier holds up when the metrics are noisy (paper Section
//! III-E, Equation 3), for the selected and the manifest's named feature sets, with noise in
//! training and test data or in test data only.

pub mod artifacts;
pub mod stage;

pub use stage::NoiseStage;
