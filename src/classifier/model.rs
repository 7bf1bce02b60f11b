//! A trained classifier as saved to disk: the forest plus the feature columns it reads (in
//! order) and the label it predicts, so `graspx predict` can pick the same columns from any
//! table. JSON, written atomically.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::error::ClassifierError;
use crate::bounded_read::{MODEL_LIMIT, read_regular};
use crate::engine::atomic::write_file_atomic;
use crate::forest::RandomForest;

/// A forest with the names of its feature columns and of its label.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainedClassifier {
    pub columns: Vec<String>,
    pub label: String,
    pub forest: RandomForest,
}

impl TrainedClassifier {
    /// Writes the model as JSON to `path` (atomically: never a half-written file).
    pub fn save(&self, path: &Path) -> Result<(), ClassifierError> {
        let text = serde_json::to_vec(self).map_err(|e| ClassifierError::Model {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        write_file_atomic(path, &text)?;
        Ok(())
    }

    /// Reads a model written by [`save`](Self::save); a model from another forest format
    /// version, or one whose column list does not fit its forest, is refused.
    pub fn load(path: &Path) -> Result<TrainedClassifier, ClassifierError> {
        let model_error = |reason: String| ClassifierError::Model {
            path: path.to_path_buf(),
            reason,
        };
        let bytes = read_regular(path, "the model", MODEL_LIMIT).map_err(|e| {
            ClassifierError::ReadModel {
                path: path.to_path_buf(),
                reason: e.to_string(),
            }
        })?;
        // Two steps, so that a syntax error keeps its line and column while a well-formed JSON
        // of the wrong shape is not pinned to the position where the parser noticed (the end
        // of an object, on a model written as one line: the end of the file).
        let value: serde_json::Value = serde_json::from_slice(&bytes).map_err(|e| {
            model_error(format!(
                "not JSON ({e}); give a model JSON written by `graspx train` or the select \
                 stage{}",
                if path.extension().is_some_and(|x| x == "onnx") {
                    " (an .onnx file is an export graspx writes, not reads)"
                } else {
                    ""
                }
            ))
        })?;
        let model: TrainedClassifier =
            serde_json::from_value(value).map_err(|e| model_error(e.to_string()))?;
        if model.columns.len() != model.forest.features() {
            return Err(model_error(format!(
                "{} column names for a forest of {} features",
                model.columns.len(),
                model.forest.features()
            )));
        }
        Ok(model)
    }
}
