//! The run record (`record.json`) kept beside each stage's artifacts: what produced them
//! (stage, key, code version, inputs, parameters) and what they are (row counts, and the size
//! and blake3 of every file), and what they cost: this run's wall time and the wall time of
//! computing them from nothing, which differ when the stage reused earlier work (simulate's
//! cached attempts). Its presence in a final store directory marks the stage as
//! stored; the files matching their digests is what makes it usable (see `verify`).

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::atomic::write_json_atomic;
use super::error::EngineError;
use super::key::Key;
use super::stage_id::StageId;
use super::verify::ArtifactDigest;

/// File name of the record inside a store directory.
pub const RECORD_FILE: &str = "record.json";

/// Everything known about one finished stage run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageRecord {
    pub stage: StageId,
    pub key: Key,
    pub code_version: u32,
    pub inputs: BTreeMap<StageId, Key>,
    pub parameters: serde_json::Value,
    /// Rows per output file, as the stage reported them.
    pub rows: BTreeMap<String, u64>,
    /// Every file the stage wrote (relative, `/`-separated): its size and blake3. A record
    /// without the list (an older graspx) matches no stored file, so its stage runs again.
    #[serde(default)]
    pub artifacts: BTreeMap<String, ArtifactDigest>,
    /// Stage-specific summary (e.g. success rate), if the stage gave one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub extra: Option<serde_json::Value>,
    /// Wall time of the run that wrote this record (s).
    pub wall_time_s: f64,
    /// Wall time the result costs computed from nothing (s): `wall_time_s` plus what the
    /// earlier work the stage reused cost when it was computed (see
    /// [`StageOutput::reused_s`](super::stage::StageOutput::reused_s)). Absent in records of
    /// an older graspx, where it is taken to be `wall_time_s`; read it with
    /// [`Self::from_scratch_s`].
    #[serde(
        default,
        rename = "from_scratch_s",
        skip_serializing_if = "Option::is_none"
    )]
    pub from_scratch: Option<f64>,
    pub graspx_version: String,
    /// RFC 3339 UTC.
    pub finished_at: String,
    /// The stored run this one was served from because the files it reads were byte-identical
    /// (early cut-off, see `super::cutoff`); its files, rows and times are that run's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub served_from: Option<Key>,
}

impl StageRecord {
    /// What the result costs computed from nothing (s); `wall_time_s` if the record says not.
    pub fn from_scratch_s(&self) -> f64 {
        self.from_scratch.unwrap_or(self.wall_time_s)
    }

    /// Writes the record as pretty JSON into `dir`, atomically.
    pub fn write_into(&self, dir: &Path) -> Result<(), EngineError> {
        let path = dir.join(RECORD_FILE);
        write_json_atomic(&path, self)
    }

    /// Reads the record in `dir`: `Ok(None)` if there is none.
    pub fn read_from(dir: &Path) -> Result<Option<StageRecord>, EngineError> {
        let path = dir.join(RECORD_FILE);
        let text = match std::fs::read_to_string(&path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(EngineError::io("read", &path, e)),
        };
        serde_json::from_str(&text)
            .map(Some)
            .map_err(|error| EngineError::Json {
                action: "parse",
                path,
                error,
            })
    }
}
