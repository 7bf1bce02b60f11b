//! The `simulate` stage for the engine: the manifest's design, simulated file by file.
//!
//! A chunk of this stage is one (shape, size) file of the design (see [`Design`]). Files run in
//! parallel on the engine's thread pool and are written as they finish, so an interrupted run
//! resumes with the files still missing, and a cluster shard simulates whole files. The
//! attempts themselves are cached per configuration in the stage's reuse directory
//! ([`AttemptStore`]), keyed by the physics settings only, so a manifest that differs in its
//! design lists or attempt counts reuses every attempt it shares. The merged `episodes.parquet`
//! depends only on the design, never on thread count, order of completion or what was cached.
//!
//! Every attempt keeps what it cost to simulate, and every file chunk what its attempts cost
//! (as Parquet key-value metadata, dropped when the rows are merged), so the run record says
//! what the result cost from scratch — this run's wall time plus the wall-clock shares of the
//! attempts it reused — and how fast the attempts went (see [`crate::simulate::tally`]).

use std::collections::BTreeMap;

use rayon::prelude::*;
use serde_json::json;

use crate::dataset::measured::{LABEL_COLUMN, MeasuredFile};
use crate::engine::key::section_key;
use crate::engine::parquet_io::{read_parquet_with_metadata, write_parquet_atomic};
use crate::engine::{Chunking, Stage, StageContext, StageId, StageOutput, Table};
use crate::manifest::Manifest;
use crate::manifest::{CompletionMode, SimulateSection};
use crate::simulate::attempt::{Completion, Protocol, Rest};
use crate::simulate::design::{Balance, Design, NQ, NV};
use crate::simulate::plan::{ObjectOffsetModel, PlanRanges};
use crate::simulate::replay::{self, REPLAYS_FILE};
use crate::simulate::store::{AttemptStore, cost_from_metadata, cost_metadata, steps_of};
use crate::simulate::table;
use crate::simulate::tally::{Budget, Cost, FileCost, RunTally};

/// File the stage publishes.
pub const EPISODES_FILE: &str = "episodes.parquet";

/// The stage's code version; part of both the stage key and the attempt cache's key.
const CODE_VERSION: u32 = 5;

/// The simulate section's two keys from one classification of its fields: `physics` (how one
/// attempt goes: the attempt cache's key), `design` (which attempts, how many, which are
/// recorded) and `neither` (how the work is cut). The stage key holds physics and design.
macro_rules! simulate_keys {
    (physics: [$($p:ident),* $(,)?], design: [$($d:ident),* $(,)?], neither: [$($n:ident),* $(,)?] $(,)?) => {
        fn physics_section(section: &SimulateSection) -> serde_json::Value {
            section_key!(
                *section,
                SimulateSection { key: [$($p),*], not_in_key: [$($d,)* $($n),*] }
            )
        }

        fn parameters_section(section: &SimulateSection) -> serde_json::Value {
            section_key!(
                *section,
                SimulateSection { key: [$($p,)* $($d),*], not_in_key: [$($n),*] }
            )
        }
    };
}

simulate_keys!(
    physics: [
        timestep,
        finger_start_duration,
        finger_start_duration_bowls,
        settle_duration,
        close_duration,
        grasp_duration,
        completion,
        completion_speed,
        completion_ends_at_rest,
        rest_finger_speed,
        rest_object_speed,
        rest_duration,
        random_motion_fraction,
        closing_speed,
        random_motion_speed,
        lift_speed,
        lift_finger_speed,
        lift_duration,
        success_height,
        lift_end_height,
        end_when_decided,
        tilt_noise_sigma,
        tilt_noise_clip,
        object_offset,
        near_contact_distance,
        start_clearance,
    ],
    design: [shapes, sizes, orientations, attempts_per_configuration, balance, replay],
    neither: [chunk_size],
);

/// The simulate stage of one experiment.
pub struct SimulateStage {
    pub seed: u64,
    pub section: SimulateSection,
    /// `[simulate.replay] dataset`, hashed when the stage is built.
    pub replay_dataset: Option<MeasuredFile>,
}

impl SimulateStage {
    pub fn new(manifest: &Manifest) -> SimulateStage {
        SimulateStage {
            seed: manifest.experiment.seed,
            section: manifest.simulate.clone(),
            replay_dataset: manifest
                .simulate
                .replay
                .dataset
                .as_deref()
                .map(|path| MeasuredFile::hash(&manifest.resolve(path))),
        }
    }

    /// The design the manifest declares, configurations in the manifest's order.
    pub fn design(&self) -> Design {
        let s = &self.section;
        Design {
            seed: self.seed,
            shapes: s.shapes.clone(),
            sizes: s.sizes.clone(),
            orientations: s.orientations.clone(),
            attempts_per_configuration: s.attempts_per_configuration,
            chunk_size: s.chunk_size,
            timestep: s.timestep,
            ranges: PlanRanges {
                tilt_sigma: s.tilt_noise_sigma,
                tilt_clip: s.tilt_noise_clip,
                offsets: ObjectOffsetModel::from(&s.object_offset),
                closing_speed: s.closing_speed,
                random_motion_speed: s.random_motion_speed,
                random_motion_fraction: s.random_motion_fraction,
            },
            protocol: Protocol {
                finger_start_duration: s.finger_start_duration,
                settle_duration: s.settle_duration,
                close_duration: s.close_duration,
                grasp_duration: s.grasp_duration,
                lift_speed: s.lift_speed,
                lift_finger_speed: s.lift_finger_speed,
                lift_duration: s.lift_duration,
                success_height: s.success_height,
                lift_end_height: s.lift_end_height,
                end_when_decided: s.end_when_decided,
                completion: match s.completion {
                    CompletionMode::Continue => Completion::Continue,
                    CompletionMode::Common => Completion::Common {
                        finger_speed: s.completion_speed,
                        rest: s.completion_ends_at_rest.then_some(Rest {
                            finger_speed: s.rest_finger_speed,
                            object_speed: s.rest_object_speed,
                            duration: s.rest_duration,
                        }),
                    },
                },
                near_contact_distance: s.near_contact_distance,
                start_clearance: s.start_clearance,
                max_depth_offset: 0.0,
            },
            finger_start_duration_bowls: s.finger_start_duration_bowls,
            balance: s.balance.enabled.then_some(Balance {
                failure_fraction: s.balance.failure_fraction,
                attempt_limit: s.balance.attempt_limit,
                success_fraction: s.balance.success_fraction,
            }),
        }
    }

    /// What a single attempt depends on: the seed, the code and every physics setting, not the
    /// design's lists, attempt counts, chunking or balance.
    fn physics(&self) -> serde_json::Value {
        let section = physics_section(&self.section);
        json!({ "code_version": CODE_VERSION, "seed": self.seed, "physics": section })
    }

    fn attempt_store(&self, ctx: &StageContext) -> AttemptStore {
        let physics = crate::engine::canonical_json::canonical_json(&self.physics());
        let key = blake3::hash(physics.as_bytes()).to_hex();
        AttemptStore::new(&ctx.reuse_dir().join("attempts"), &key[..32])
    }

    /// One chunk per (shape, size) file.
    fn layout(&self) -> Chunking {
        Chunking {
            items: self.design().files().len() as u64,
            chunk_size: 1,
        }
    }
}

impl Stage for SimulateStage {
    fn id(&self) -> StageId {
        StageId::Simulate
    }

    fn code_version(&self) -> u32 {
        // 3: the reference's protocol (first phase, measured motion, grasp, early-ending lift),
        // hand and offsets; attempts keyed by configuration; files as chunks; class balance.
        // 4: the completion restarts from the saved state alone and is common to every attempt
        // (ending at rest); the bowls as the reference's pieces and, top down, its start height; hand self-pairs that
        // never touch excluded from collision.
        CODE_VERSION
    }

    fn parameters(&self) -> serde_json::Value {
        let section = parameters_section(&self.section);
        json!({
            "seed": self.seed,
            "simulate": section,
            "replay_dataset_blake3": self.replay_dataset.as_ref().map(MeasuredFile::key),
        })
    }

    fn chunking(&self) -> Option<Chunking> {
        Some(self.layout())
    }

    fn run_chunks(&self, ctx: &StageContext, indices: &[u64]) -> anyhow::Result<()> {
        self.simulate_files(ctx, indices).map(|_| ())
    }

    fn run(&self, ctx: &StageContext) -> anyhow::Result<StageOutput> {
        let chunks = self.layout().chunk_set(ctx.chunks_dir())?;
        let all: Vec<u64> = (0..chunks.chunk_count()).collect();
        let computed = self.simulate_files(ctx, &all)?;
        let pending = chunks.pending_chunks();
        if let Some(first) = pending.first() {
            anyhow::bail!(
                "simulate: {} of {} files are missing after the run (first: chunk {first} in {})",
                pending.len(),
                chunks.chunk_count(),
                ctx.chunks_dir().display()
            );
        }
        let mut batches = Vec::new();
        let mut first = 0u64;
        // Summed in file order, so that the same attempts give the same sums in every run.
        let mut cost = FileCost::default();
        for index in all {
            let path = chunks.path(index);
            let (file, metadata) = read_parquet_with_metadata(&path)?;
            let file_cost = match computed.get(&index) {
                Some(now) => *now,
                // Written by an earlier, interrupted run or by a cluster shard.
                None => FileCost {
                    simulated: Cost::default(),
                    reused: match cost_from_metadata(&metadata) {
                        Some(cost) => cost,
                        None => {
                            let rows = file.num_rows() as u64;
                            Cost {
                                attempts: rows,
                                steps: steps_of(&file, &path.display().to_string())?,
                                untimed: rows,
                                ..Cost::default()
                            }
                        }
                    },
                },
            };
            cost.simulated = cost.simulated.plus(file_cost.simulated);
            cost.reused = cost.reused.plus(file_cost.reused);
            // A fresh batch of the episodes layout: the chunk's metadata stays behind.
            batches.push(table::to_episodes_batch(&file, first, NQ, NV)?);
            first += file.num_rows() as u64;
        }
        let path = ctx.output_file(EPISODES_FILE);
        let rows = write_parquet_atomic(&path, &table::schema(NQ, NV), &batches)?;
        let summary = summarise(&path)?;
        let mut output = StageOutput::new().with_file(EPISODES_FILE, rows);
        let mut replay_summary = serde_json::Value::Null;
        if let Some(dataset) = &self.replay_dataset {
            let (file_rows, counts) = self.replay(ctx, dataset)?;
            output = output.with_file(REPLAYS_FILE, file_rows);
            replay_summary = counts;
        }
        if summary.unstable > 0 {
            ctx.note(&format!(
                "simulate: {} of {} attempts were unstable (flagged in the `unstable` column)",
                summary.unstable, rows
            ));
        }
        Ok(output.with_reused_s(cost.reused.wall_s).with_extra(json!({
            "attempts": rows,
            "recorded": summary.recorded,
            "successes": summary.successes,
            "natural_success_rate": summary.successes as f64 / rows.max(1) as f64,
            "recorded_successes": summary.recorded_successes,
            "recorded_success_rate":
                summary.recorded_successes as f64 / summary.recorded.max(1) as f64,
            "unstable": summary.unstable,
            "replays": replay_summary,
            "cost": { "simulated": cost.simulated, "reused": cost.reused },
        })))
    }
}

impl SimulateStage {
    /// Simulates the files `indices` not yet done, each written as a chunk that keeps what its
    /// attempts cost; returns the costs of the files done now, by index.
    ///
    /// The bar counts attempts simulated or loaded from the cache against a running estimate
    /// of the attempts the files will take (see [`Budget::total`]): with the class balance
    /// each file takes from its target to its attempt limit, as its walk decides.
    fn simulate_files(
        &self,
        ctx: &StageContext,
        indices: &[u64],
    ) -> anyhow::Result<BTreeMap<u64, FileCost>> {
        let design = self.design();
        let files = design.files();
        let chunks = self.layout().chunk_set(ctx.chunks_dir())?;
        let store = self.attempt_store(ctx);
        let schema = table::file_schema(NQ, NV);
        let pending: Vec<u64> = indices
            .iter()
            .copied()
            .filter(|&i| !chunks.is_done(i))
            .collect();
        let target = design.file_target();
        let limit = design.balance.map_or(target, |b| b.limit(target));
        if pending.len() < indices.len() {
            ctx.note(&format!(
                "simulate: resuming: {} of {} (shape, size) files already done",
                indices.len() - pending.len(),
                indices.len()
            ));
        }
        let budget = Budget::new(pending.iter().map(|_| (target, limit)));
        let tally = RunTally::new(ctx.progress("attempts", 0), budget);
        let costs = pending
            .par_iter()
            .enumerate()
            .map(|(slot, &index)| -> anyhow::Result<(u64, FileCost)> {
                let file = files[index as usize];
                let rows = design.run_file(file, &store, &tally.file(slot))?;
                let metadata = cost_metadata(&rows.cost.total());
                chunks.write_chunk_with_metadata(index, &schema, &rows.batches, &metadata)?;
                Ok((index, rows.cost))
            })
            .collect::<anyhow::Result<BTreeMap<_, _>>>()?;
        if let Some(bar) = tally.bar() {
            // The attempts the tally counted as loaded are the ones read from the store.
            bar.finish_reusing(
                bar.resumed(),
                "the attempt cache: .cache/simulate/reuse; `graspx clean --all` removes it",
            );
        }
        Ok(costs)
    }

    /// Replays the measured start poses of `dataset` and writes `replays.parquet`; returns its
    /// rows and the agreement counts for the stage's record.
    fn replay(
        &self,
        ctx: &StageContext,
        dataset: &MeasuredFile,
    ) -> anyhow::Result<(u64, serde_json::Value)> {
        dataset.ensure_unchanged()?;
        let section = &self.section.replay;
        let poses = replay::read_start_poses(&dataset.path, section)?;
        let progress = ctx.progress("replays", poses.len() as u64);
        let replays = replay::replay_all(&self.design(), &poses, section.closing_speed, &|| {
            progress.inc(1)
        })?;
        progress.finish();
        let rows = write_parquet_atomic(
            &ctx.output_file(REPLAYS_FILE),
            &replay::replays_schema(),
            &[replay::replays_batch(&replays)?],
        )?;
        let agree = replays
            .iter()
            .filter(|r| r.episode.success == r.pose.real_success)
            .count();
        let compared: Vec<_> = replays
            .iter()
            .filter_map(|r| r.pose.reference_success.map(|s| (s, r.pose.real_success)))
            .collect();
        Ok((
            rows,
            json!({
                "replayed": replays.len(),
                "agree_with_real": agree,
                "reference_compared": compared.len(),
                "reference_agree_with_real": compared.iter().filter(|(s, real)| s == real).count(),
            }),
        ))
    }
}

struct Summary {
    successes: u64,
    recorded: u64,
    recorded_successes: u64,
    unstable: u64,
}

fn summarise(path: &std::path::Path) -> anyhow::Result<Summary> {
    let batch = crate::engine::parquet_io::read_parquet(path)?;
    let file = path.display().to_string();
    let table = Table::new(&file, &batch);
    let success = table.bools(LABEL_COLUMN)?;
    let recorded = table.bools("recorded")?;
    let unstable = table.bools("unstable")?;
    let mut summary = Summary {
        successes: 0,
        recorded: 0,
        recorded_successes: 0,
        unstable: 0,
    };
    for row in 0..table.rows() {
        let (success, recorded) = (success.get(row)?, recorded.get(row)?);
        summary.successes += u64::from(success);
        summary.recorded += u64::from(recorded);
        summary.recorded_successes += u64::from(recorded && success);
        summary.unstable += u64::from(unstable.get(row)?);
    }
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The keys are the section minus what their lists leave out, field for field: every
    /// serialised field is named in a list (none is lost to a renamed field).
    #[test]
    fn the_keys_are_the_section_minus_the_fields_left_out() {
        let manifest = Manifest::from_str("[experiment]\nname = \"keys\"\n", "keys.toml").unwrap();
        let stage = SimulateStage::new(&manifest);
        let section = serde_json::to_value(&stage.section).unwrap();
        let without = |dropped: &[&str]| {
            let mut value = section.clone();
            for name in dropped {
                assert!(
                    value.as_object_mut().unwrap().remove(*name).is_some(),
                    "{name}"
                );
            }
            value
        };
        assert_eq!(stage.parameters()["simulate"], without(&["chunk_size"]));
        let design_only = [
            "shapes",
            "sizes",
            "orientations",
            "attempts_per_configuration",
            "chunk_size",
            "balance",
            "replay",
        ];
        assert_eq!(stage.physics()["physics"], without(&design_only));
    }
}
