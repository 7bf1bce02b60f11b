//! A trained classifier as saved to disk: the forest plus the feature columns it reads (in
//! order) and the label it predicts, so `graspx predict` can pick the same columns from any
//! table. JSON, written atomically.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::error::ClassifierError;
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
        let text = std::fs::read_to_string(path).map_err(|e| ClassifierError::Read {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        let model: TrainedClassifier =
            serde_json::from_str(&text).map_err(|e| model_error(e.to_string()))?;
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
