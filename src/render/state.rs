//! The one hook between the simulation and pictures: an attempt run again from its design, and
//! the joint positions (qpos) of its scene at the start, at the saved moment (after closing,
//! before the lift: the state the metrics describe) or at the end of the lift.

use mujoco_rs::prelude::*;

use crate::geometry::Vec3;
use crate::simulate::attempt::{self, Episode};
use crate::simulate::design::Design;
use crate::simulate::plan::{AttemptKey, AttemptPlan};
use crate::simulate::world::{World, WorldError};

/// When in the attempt the picture is taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RenderMoment {
    /// The hand at its starting pose, fingers open.
    Start,
    /// After closing, before the lift: the state the metrics are taken from.
    Saved,
    /// At the end of the lift: the object held, or left behind.
    Lifted,
}

impl RenderMoment {
    pub fn name(self) -> &'static str {
        match self {
            RenderMoment::Start => "start",
            RenderMoment::Saved => "saved",
            RenderMoment::Lifted => "lifted",
        }
    }
}

/// An attempt re-simulated: its scene (the model holds the attempt's hand pose), what happened,
/// and the qpos at the requested moment.
pub struct AttemptState {
    pub key: AttemptKey,
    pub plan: AttemptPlan,
    pub world: World,
    pub episode: Episode,
    pub qpos: Vec<f64>,
}

impl AttemptState {
    /// The palm frame origin and the object centre (world, m) in the state drawn.
    pub fn palm_and_object(&self) -> (Vec3, Vec3) {
        let ids = &self.world.ids;
        let mut data = MjData::new(&self.world.model);
        data.qpos_mut().copy_from_slice(&self.qpos);
        data.forward();
        (
            data.site_xpos()[ids.palm_site],
            data.xpos()[ids.object_body],
        )
    }
}

/// Runs attempt `key` of `design` and returns its state at `moment`.
pub fn attempt_state(
    design: &Design,
    key: AttemptKey,
    moment: RenderMoment,
) -> Result<AttemptState, WorldError> {
    let (plan, protocol) = design.setup(key);
    let mut world = World::new(key.shape, key.size, design.timestep)?;
    let episode = attempt::run_attempt(&mut world, key.orientation, &plan, &protocol);
    let qpos = match moment {
        RenderMoment::Start => {
            attempt::start_state(&mut world, key.orientation, &plan, &protocol).qpos
        }
        RenderMoment::Saved => episode.closed.qpos.clone(),
        RenderMoment::Lifted => episode.lifted_qpos.clone(),
    };
    Ok(AttemptState {
        key,
        plan,
        world,
        episode,
        qpos,
    })
}
