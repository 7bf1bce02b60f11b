//! Early cut-off: a stage whose key is new (something upstream changed) but whose declared
//! input files ([`Stage::reads`]) are byte-identical to those of a stored run with the same code
//! version and parameters is served from that run instead of recomputed, as Make and DVC stop a
//! chain at an unchanged file. The stored run's files are hard-linked under the new key with a
//! record that says where they came from (`served_from`), so later stages key on it as usual and
//! can cut off in turn. A stage that declares no reads never cuts off.

use std::collections::BTreeMap;
use std::collections::btree_map::Entry;
use std::fs;
use std::path::Path;

use super::error::EngineError;
use super::key::Key;
use super::plan::PlannedStage;
use super::record::StageRecord;
use super::stage::{InputFile, Stage};
use super::stage_id::StageId;
use super::store::{ArtifactStore, list_dir};
use super::timestamp::now_rfc3339;
use super::verify::{ArtifactDigest, Verifier};

/// A stored run of `planned`'s stage that reads the same bytes, committed under `planned.key`;
/// `None` when the stage declares no reads or no stored run matches. `current` holds the
/// records of this run's earlier stages.
pub fn serve_unchanged(
    stage: &dyn Stage,
    planned: &PlannedStage,
    current: &BTreeMap<StageId, StageRecord>,
    store: &ArtifactStore,
    verifier: &Verifier,
) -> Result<Option<StageRecord>, EngineError> {
    let Some(reads) = stage.reads() else {
        return Ok(None);
    };
    let Some(wanted) = digests(&reads, |input| current.get(&input).cloned()) else {
        return Ok(None);
    };
    for candidate in stored_keys(store, planned.stage)? {
        if candidate == planned.key {
            continue;
        }
        let Some(record) = store.read_record(planned.stage, candidate) else {
            continue;
        };
        let same_stage = record.code_version == planned.code_version
            && record.parameters == planned.parameters
            && record.inputs.keys().eq(planned.inputs.keys());
        if !same_stage {
            continue;
        }
        let read_then = digests(&reads, |input| {
            store.read_record(input, *record.inputs.get(&input)?)
        });
        if read_then.as_ref() != Some(&wanted) {
            continue;
        }
        let Some(record) = store.lookup(planned.stage, candidate, verifier).fresh() else {
            continue;
        };
        return commit_served(store, planned, record).map(Some);
    }
    Ok(None)
}

/// The digest of every file in `reads`, from the records `record_of` finds; `None` if a record
/// is missing. A declared file the stage did not write is `None` in the map, so "absent then
/// and now" matches.
fn digests(
    reads: &[InputFile],
    mut record_of: impl FnMut(StageId) -> Option<StageRecord>,
) -> Option<BTreeMap<InputFile, Option<ArtifactDigest>>> {
    let mut records: BTreeMap<StageId, StageRecord> = BTreeMap::new();
    let mut out = BTreeMap::new();
    for read in reads {
        let record = match records.entry(read.stage) {
            Entry::Occupied(known) => known.into_mut(),
            Entry::Vacant(new) => new.insert(record_of(read.stage)?),
        };
        let digest = record.artifacts.get(read.file).cloned();
        out.insert(*read, digest);
    }
    Some(out)
}

/// Keys of the finished runs of `stage` in the store, ascending.
fn stored_keys(store: &ArtifactStore, stage: StageId) -> Result<Vec<Key>, EngineError> {
    Ok(list_dir(&store.stage_dir(stage))?
        .iter()
        .filter_map(|path| path.file_name()?.to_str()?.parse().ok())
        .collect())
}

/// Links `from`'s files under `planned.key` with a record of its own.
fn commit_served(
    store: &ArtifactStore,
    planned: &PlannedStage,
    from: StageRecord,
) -> Result<StageRecord, EngineError> {
    let source = store.artifact_dir(planned.stage, from.key);
    let temp = store.begin(planned.stage, planned.key)?;
    for file in from.artifacts.keys() {
        link_or_copy(&source.join(file), &temp.join(file))?;
    }
    let record = StageRecord {
        key: planned.key,
        inputs: planned.inputs.clone(),
        wall_time_s: 0.0,
        from_scratch: Some(from.from_scratch_s()),
        finished_at: now_rfc3339(),
        served_from: Some(from.served_from.unwrap_or(from.key)),
        ..from
    };
    store.commit(&temp, &record)?;
    Ok(record)
}

fn link_or_copy(from: &Path, to: &Path) -> Result<(), EngineError> {
    if let Some(parent) = to.parent() {
        fs::create_dir_all(parent).map_err(|e| EngineError::io("create directory", parent, e))?;
    }
    if fs::hard_link(from, to).is_ok() {
        return Ok(());
    }
    fs::copy(from, to)
        .map(|_| ())
        .map_err(|e| EngineError::io("copy", from, e))
}
