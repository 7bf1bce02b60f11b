//! The `simulate` stage for the engine: the manifest's design, simulated file by file.
//!
//! A chunk of this stage is one (shape, size) file of the design (see [`Design`]). Files run in
//! parallel on the engine's thread pool and are written as they finish, so an interrupted run
//! resumes with the files still missing, and a cluster shard simulates whole files. The
//! attempts themselves are cached per configuration in the stage's reuse directory
//! ([`AttemptStore`]), keyed by the physics settings only, so a manifest that differs in its
//! design lists or attempt counts reuses every attempt it shares. The merged `episodes.parquet`
//! depends only on the design, never on thread count, order of completion or what was cached.

use rayon::prelude::*;
use serde_json::json;

use crate::dataset::measured::{LABEL_COLUMN, MeasuredFile};
use crate::engine::parquet_io::{read_parquet, write_parquet_atomic};
use crate::engine::{Chunking, Stage, StageContext, StageId, StageOutput, Table};
use crate::manifest::Manifest;
use crate::manifest::SimulateSection;
use crate::simulate::attempt::Protocol;
use crate::simulate::design::{Balance, Design, NQ, NV};
use crate::simulate::plan::{ObjectOffsetModel, PlanRanges};
use crate::simulate::replay::{self, REPLAYS_FILE};
use crate::simulate::store::AttemptStore;
use crate::simulate::table;

/// File the stage publishes.
pub const EPISODES_FILE: &str = "episodes.parquet";

/// The stage's code version; part of both the stage key and the attempt cache's key.
const CODE_VERSION: u32 = 3;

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
                .map(MeasuredFile::hash),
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
                near_contact_distance: s.near_contact_distance,
                start_clearance: s.start_clearance,
                max_depth_offset: 0.0,
            },
            finger_start_duration_bowls: s.finger_start_duration_bowls,
            balance: s.balance.enabled.then_some(Balance {
                failure_fraction: s.balance.failure_fraction,
                attempt_limit: s.balance.attempt_limit,
            }),
        }
    }

    /// What a single attempt depends on: the seed, the code and every physics setting, not the
    /// design's lists, attempt counts, chunking or balance.
    fn physics(&self) -> serde_json::Value {
        let mut section = serde_json::to_value(&self.section).unwrap_or_default();
        if let Some(map) = section.as_object_mut() {
            for design_only in [
                "shapes",
                "sizes",
                "orientations",
                "attempts_per_configuration",
                "chunk_size",
                "balance",
                "replay",
            ] {
                map.remove(design_only);
            }
        }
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
        CODE_VERSION
    }

    fn parameters(&self) -> serde_json::Value {
        let mut section = serde_json::to_value(&self.section).unwrap_or_default();
        if let Some(map) = section.as_object_mut() {
            // How the work is cut changes no value.
            map.remove("chunk_size");
        }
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
        let estimate = design.file_target() * pending.len() as u64;
        let progress = ctx.progress("attempts", estimate);
        if pending.len() < indices.len() {
            progress.println(&format!(
                "simulate: resuming: {} of {} (shape, size) files already done",
                indices.len() - pending.len(),
                indices.len()
            ));
        }
        pending
            .par_iter()
            .try_for_each(|&index| -> anyhow::Result<()> {
                let file = files[index as usize];
                let rows = design.run_file(file, &store, &|| progress.inc(1))?;
                chunks.write_chunk(index, &schema, &rows.batches)?;
                Ok(())
            })?;
        progress.finish_reusing(
            store.reused(),
            "from the attempt cache, .cache/simulate/reuse (`graspx clean --all` removes it)",
        );
        Ok(())
    }

    fn run(&self, ctx: &StageContext) -> anyhow::Result<StageOutput> {
        let chunks = self.layout().chunk_set(ctx.chunks_dir())?;
        let all: Vec<u64> = (0..chunks.chunk_count()).collect();
        self.run_chunks(ctx, &all)?;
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
        for index in all {
            let file = read_parquet(&chunks.path(index))?;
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
        Ok(output.with_extra(json!({
            "attempts": rows,
            "recorded": summary.recorded,
            "successes": summary.successes,
            "natural_success_rate": summary.successes as f64 / rows.max(1) as f64,
            "recorded_successes": summary.recorded_successes,
            "recorded_success_rate":
                summary.recorded_successes as f64 / summary.recorded.max(1) as f64,
            "unstable": summary.unstable,
            "replays": replay_summary,
        })))
    }
}

impl SimulateStage {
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
