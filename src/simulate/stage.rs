//! The `simulate` stage for the engine: the manifest's design, simulated chunk by chunk.
//!
//! Chunks of attempt indices run in parallel on the engine's thread pool and are written as they
//! finish, so an interrupted run resumes with the chunks still missing; the merged
//! `episodes.parquet` depends only on the design, never on thread count or order of completion.

use rayon::prelude::*;
use serde_json::json;

use crate::engine::{Chunking, Stage, StageContext, StageId, StageOutput};
use crate::manifest::Manifest;
use crate::manifest::SimulateSection;
use crate::simulate::attempt::Protocol;
use crate::simulate::design::{Design, NQ, NV};
use crate::simulate::plan::PlanRanges;
use crate::simulate::table;

/// File the stage publishes.
pub const EPISODES_FILE: &str = "episodes.parquet";

/// The simulate stage of one experiment.
pub struct SimulateStage {
    pub seed: u64,
    pub section: SimulateSection,
}

impl SimulateStage {
    pub fn new(manifest: &Manifest) -> SimulateStage {
        SimulateStage {
            seed: manifest.experiment.seed,
            section: manifest.simulate.clone(),
        }
    }

    /// The design the manifest declares, configurations in the manifest's order.
    pub fn design(&self) -> Design {
        let s = &self.section;
        let manifest_order = Manifest::configurations_of(s);
        Design {
            seed: self.seed,
            configurations: manifest_order
                .map(|c| (c.shape, c.size, c.orientation))
                .collect(),
            attempts_per_configuration: s.attempts_per_configuration,
            timestep: s.timestep,
            ranges: PlanRanges {
                tilt_sigma: s.tilt_noise_sigma,
                tilt_clip: s.tilt_noise_clip,
                offset_half: s.object_offset,
                closing_speed: s.closing_speed,
                random_motion_speed: s.random_motion_speed,
                random_motion_fraction: s.random_motion_fraction,
            },
            protocol: Protocol {
                close_duration: s.close_duration,
                lift_speed: s.lift_speed,
                lift_duration: s.lift_duration,
                success_height: s.success_height,
                near_contact_distance: s.near_contact_distance,
                max_depth_offset: 0.0,
            },
        }
    }

    /// Attempts in chunks of `chunk_size`, by global attempt index.
    fn layout(&self) -> Chunking {
        Chunking {
            items: self.design().total_attempts(),
            chunk_size: self.section.chunk_size,
        }
    }
}

impl Stage for SimulateStage {
    fn id(&self) -> StageId {
        StageId::Simulate
    }

    fn code_version(&self) -> u32 {
        // 2: the open fingers lean outward (they leaned inward), finger actuators reach 1.5 rad/s.
        2
    }

    fn parameters(&self) -> serde_json::Value {
        json!({ "seed": self.seed, "simulate": self.section })
    }

    fn chunking(&self) -> Option<Chunking> {
        Some(self.layout())
    }

    fn run_chunks(&self, ctx: &StageContext, indices: &[u64]) -> anyhow::Result<()> {
        let design = self.design();
        let chunks = self.layout().chunk_set(ctx.chunks_dir())?;
        let schema = table::schema(NQ, NV);
        let pending: Vec<u64> = indices
            .iter()
            .copied()
            .filter(|&i| !chunks.is_done(i))
            .collect();
        let attempts = |list: &[u64]| -> u64 {
            list.iter()
                .map(|&i| chunks.range(i).map(|r| r.end - r.start).unwrap_or(0))
                .sum()
        };
        let mut progress = ctx.progress("attempts", attempts(indices));
        let done = attempts(indices) - attempts(&pending);
        progress.resume_from(done);
        if pending.len() < indices.len() {
            progress.println(&format!(
                "simulate: resuming: {} of {} chunks ({done} attempts) already done",
                indices.len() - pending.len(),
                indices.len()
            ));
        }
        pending
            .par_iter()
            .try_for_each(|&index| -> anyhow::Result<()> {
                let rows = design.simulate(chunks.range(index)?, &|| progress.inc(1))?;
                let batch = table::to_batch(&rows, NQ, NV)?;
                chunks.write_chunk(index, &schema, &[batch])?;
                Ok(())
            })?;
        progress.finish();
        Ok(())
    }

    fn run(&self, ctx: &StageContext) -> anyhow::Result<StageOutput> {
        let chunks = self.layout().chunk_set(ctx.chunks_dir())?;
        let all: Vec<u64> = (0..chunks.chunk_count()).collect();
        self.run_chunks(ctx, &all)?;
        let schema = table::schema(NQ, NV);
        let rows = chunks.merge(&ctx.output_file(EPISODES_FILE), &schema)?;
        let summary = summarise(&ctx.output_file(EPISODES_FILE))?;
        if summary.unstable > 0 {
            ctx.note(&format!(
                "simulate: {} of {} attempts were unstable (flagged in the `unstable` column)",
                summary.unstable, rows
            ));
        }
        Ok(StageOutput::new()
            .with_file(EPISODES_FILE, rows)
            .with_extra(json!({
                "attempts": rows,
                "successes": summary.successes,
                "success_rate": summary.successes as f64 / rows.max(1) as f64,
                "unstable": summary.unstable,
            })))
    }
}

struct Summary {
    successes: u64,
    unstable: u64,
}

fn summarise(path: &std::path::Path) -> anyhow::Result<Summary> {
    let batch = crate::engine::parquet_io::read_parquet(path)?;
    let count = |name: &str| -> anyhow::Result<u64> {
        Ok(table::bool_column(&batch, name)?.true_count() as u64)
    };
    Ok(Summary {
        successes: count("success")?,
        unstable: count("unstable")?,
    })
}
