//! Key planning: each stage's key from its code version, parameters and the keys of the
//! stages before it, computed without running anything (used by both `run` and `status`).

use std::collections::BTreeMap;

use super::key::Key;
use super::stage::{InputFile, Stage};
use super::stage_id::StageId;

/// A stage with its key worked out.
#[derive(Debug, Clone)]
pub struct PlannedStage {
    pub stage: StageId,
    pub code_version: u32,
    pub parameters: serde_json::Value,
    /// Keys of every stage before this one in the pipeline.
    pub inputs: BTreeMap<StageId, Key>,
    pub key: Key,
    /// The files the stage declares it reads ([`Stage::reads`]).
    pub reads: Option<Vec<InputFile>>,
}

/// Keys of all `stages`, in order; each stage's inputs are the stages listed before it.
pub fn plan_keys(stages: &[Box<dyn Stage>]) -> Vec<PlannedStage> {
    let mut planned: Vec<PlannedStage> = Vec::with_capacity(stages.len());
    for stage in stages {
        let inputs: BTreeMap<StageId, Key> = planned.iter().map(|p| (p.stage, p.key)).collect();
        let input_list: Vec<(StageId, Key)> = inputs.iter().map(|(s, k)| (*s, *k)).collect();
        let parameters = stage.parameters();
        let code_version = stage.code_version();
        let key = Key::for_stage(stage.id(), code_version, &parameters, &input_list);
        planned.push(PlannedStage {
            stage: stage.id(),
            code_version,
            parameters,
            inputs,
            key,
            reads: stage.reads(),
        });
    }
    planned
}
