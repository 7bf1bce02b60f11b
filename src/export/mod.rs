//! Trained classifiers in formats that other runtimes load, so a model trained by graspx can
//! score grasps on a robot without graspx: [`onnx`] writes the forest as an ONNX-ML
//! `TreeEnsembleClassifier` for ONNX Runtime (Python, C++, …) and other ONNX runtimes.

pub mod onnx;

pub use onnx::{ExportError, OnnxExport, Precision, f32_threshold};
