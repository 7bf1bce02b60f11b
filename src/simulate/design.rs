//! The experiment's attempts laid out by global index, and how to simulate any range of them.
//!
//! Configurations (shape, size, orientation) come in the manifest's fixed order; attempt `k` of
//! configuration `c` has global index `c · attempts + k`. Work is split into chunks of indices, so
//! any chunk can run anywhere (another thread, another node) and give the same rows.

use crate::scene::hand;
use crate::simulate::attempt::{self, Protocol};
use crate::simulate::plan::{AttemptPlan, PlanRanges};
use crate::simulate::table::EpisodeRow;
use crate::simulate::world::{World, WorldError};
use crate::vocabulary::{Orientation, Shape, Size};

/// Everything that determines the simulated rows.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    pub seed: u64,
    pub configurations: Vec<(Shape, Size, Orientation)>,
    pub attempts_per_configuration: u64,
    pub timestep: f64,
    /// Ranges at the large size; lengths are scaled by each object's size.
    pub ranges: PlanRanges,
    /// Protocol; `max_depth_offset` is ignored here and derived from the scaled offset range.
    pub protocol: Protocol,
}

impl Design {
    pub fn total_attempts(&self) -> u64 {
        self.configurations.len() as u64 * self.attempts_per_configuration
    }

    /// (configuration index, attempt within it) of a global index.
    pub fn locate(&self, global: u64) -> (usize, u64) {
        (
            (global / self.attempts_per_configuration) as usize,
            global % self.attempts_per_configuration,
        )
    }

    fn scaled(&self, size: Size) -> (PlanRanges, Protocol) {
        let s = size.scale();
        let mut ranges = self.ranges;
        ranges.offset_half = [
            ranges.offset_half[0] * s,
            ranges.offset_half[1] * s,
            ranges.offset_half[2] * s,
        ];
        let mut protocol = self.protocol;
        protocol.max_depth_offset = ranges.offset_half[1];
        (ranges, protocol)
    }

    /// What attempt `global` is and how it runs.
    pub fn setup(&self, global: u64) -> AttemptSetup {
        let (config_index, attempt_in_config) = self.locate(global);
        let (shape, size, orientation) = self.configurations[config_index];
        let (ranges, protocol) = self.scaled(size);
        AttemptSetup {
            config_index,
            attempt_in_config,
            shape,
            size,
            orientation,
            plan: AttemptPlan::draw(self.seed, global, &ranges),
            protocol,
        }
    }

    /// Simulates the attempts with the given global indices, in order, calling `tick` after each.
    /// Consecutive attempts of one (shape, size) share a compiled scene.
    pub fn simulate(
        &self,
        indices: impl IntoIterator<Item = u64>,
        tick: &(dyn Fn() + Sync),
    ) -> Result<Vec<EpisodeRow>, WorldError> {
        let mut rows = Vec::new();
        let mut world: Option<(Shape, Size, World)> = None;
        for global in indices {
            let AttemptSetup {
                config_index,
                attempt_in_config,
                shape,
                size,
                orientation,
                plan,
                protocol,
            } = self.setup(global);
            let reuse = matches!(&world, Some((s, z, _)) if *s == shape && *z == size);
            if !reuse {
                world = Some((shape, size, World::new(shape, size, self.timestep)?));
            }
            let (_, _, w) = world.as_mut().expect("set above");
            let episode = attempt::run_attempt(w, orientation, &plan, &protocol);
            rows.push(EpisodeRow {
                shape: shape.name(),
                size: size.name(),
                orientation: orientation.name(),
                config_index: config_index as u32,
                attempt_in_config: attempt_in_config as u32,
                object_size: w.object.dimensions,
                episode,
            });
            tick();
        }
        Ok(rows)
    }
}

/// One attempt's place in the design and its draws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttemptSetup {
    pub config_index: usize,
    pub attempt_in_config: u64,
    pub shape: Shape,
    pub size: Size,
    pub orientation: Orientation,
    pub plan: AttemptPlan,
    pub protocol: Protocol,
}

/// Positions and velocities of every scene: 3 slides + 6 finger joints + the object's free joint.
pub const NQ: usize = 3 + 2 * hand::FINGERS.len() + 7;
pub const NV: usize = 3 + 2 * hand::FINGERS.len() + 6;
