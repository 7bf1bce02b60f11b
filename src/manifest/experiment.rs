//! `[experiment]`: what the experiment is called, its master seed and where results go.

use std::path::PathBuf;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::checks::{self, Integers};

/// Identity of the experiment. `name` is the only key a manifest must give.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ExperimentSection {
    /// Experiment name (required): lowercase letters, digits, `_` and `-`. Used in the default
    /// output directory and in reports.
    #[serde(deserialize_with = "checks::identifier")]
    #[schemars(regex(pattern = r"^[a-z0-9_-]+$"))]
    pub name: String,
    /// Master seed: every random draw in every stage derives from it and the item's index.
    #[serde(default, deserialize_with = "seed")]
    #[schemars(transform = &SEED)]
    pub seed: u64,
    /// Directory for results and cached artifacts, relative to the project root (the nearest
    /// folder above the manifest holding a `graspx.root` file, else the manifest's folder;
    /// default: `results/<name>`; always filled in after loading).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "PathBuf")]
    pub output: Option<PathBuf>,
    /// Free-text description shown in reports.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schemars(with = "String")]
    pub description: Option<String>,
}

impl ExperimentSection {
    /// The output directory used when the manifest gives none.
    pub fn default_output(name: &str) -> PathBuf {
        PathBuf::from("results").join(name)
    }
}

const SEED: Integers = Integers::at_least(0);

fn seed<'de, D: serde::Deserializer<'de>>(deserializer: D) -> Result<u64, D::Error> {
    checks::integer(deserializer, SEED)
}
