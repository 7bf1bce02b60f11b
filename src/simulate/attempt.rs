//! One grasp attempt in MuJoCo: place the hand, close the fingers, save the state, lift, label.
//!
//! The protocol follows the source paper: the fingers move for `close_duration` (closing at
//! random speeds, or moving randomly in or out), the state is saved, then the hand rises straight
//! up while the fingers keep closing; the attempt succeeds when the object's centre rose at least
//! `success_height`. The first moment a distal link comes within `near_contact_distance` of the
//! object is saved too, for metrics taken before contact.

use mujoco_rs::prelude::*;

use crate::geometry::{self, Mat3, Vec3};
use crate::scene::{hand, pose};
use crate::simulate::plan::AttemptPlan;
use crate::simulate::world::World;
use crate::vocabulary::Orientation;

type Data<'a> = MjData<&'a MjModel>;

/// The timing and thresholds of the protocol (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Protocol {
    pub close_duration: f64,
    pub lift_speed: f64,
    pub lift_duration: f64,
    pub success_height: f64,
    pub near_contact_distance: f64,
    /// Largest depth offset (palm y) the experiment draws at this size; the stand-off absorbs it.
    pub max_depth_offset: f64,
}

/// The saved state at one moment: what the extract stage turns into metrics. World frame unless
/// a field says otherwise.
#[derive(Debug, Clone, PartialEq)]
pub struct Moment {
    /// Simulation time (s) since the attempt started.
    pub time: f64,
    pub palm_pos: Vec3,
    /// Palm frame axes as columns (row-major, as MuJoCo's xmat).
    pub palm_mat: Mat3,
    /// Object bounding-box centre and orientation.
    pub object_pos: Vec3,
    pub object_mat: Mat3,
    /// Hand slide joint positions x, y, z (m).
    pub slides: Vec3,
    /// Proximal and distal joint angles f1..f3 (rad).
    pub proximal: Vec3,
    pub distal: Vec3,
    /// Link centre and tip positions, [finger][link] (m).
    pub link_centres: [[Vec3; 2]; 3],
    pub link_tips: [[Vec3; 2]; 3],
    /// Raw rangefinder readings in `hand::rangefinder_names()` order (m; −1 = no hit).
    pub rangefinders: Vec<f64>,
    pub qpos: Vec<f64>,
    pub qvel: Vec<f64>,
}

/// Everything one attempt produced.
#[derive(Debug, Clone, PartialEq)]
pub struct Episode {
    pub plan: AttemptPlan,
    /// The palm's starting pose in the world.
    pub start_palm_pos: Vec3,
    pub start_palm_mat: Mat3,
    /// State after closing, before the lift.
    pub closed: Moment,
    /// First moment a distal link was within the near-contact distance (the closed state when
    /// none ever was; see `near_found`).
    pub near: Moment,
    pub near_found: bool,
    /// Rise of the object's centre at the end of the lift (m).
    pub object_rise: f64,
    pub success: bool,
    /// The simulation produced non-finite values or MuJoCo warnings.
    pub unstable: bool,
    pub warnings: u32,
    pub steps: u64,
    /// qpos at the end of the lift (for pictures; not stored in `episodes.parquet`).
    pub lifted_qpos: Vec<f64>,
}

fn steps_for(duration: f64, timestep: f64) -> u64 {
    (duration / timestep).round().max(0.0) as u64
}

fn capture(world: &World, data: &mut Data<'_>) -> Moment {
    data.forward();
    let ids = &world.ids;
    let qpos = data.qpos().to_vec();
    let xpos = data.xpos();
    let xmat = data.xmat();
    let site = data.site_xpos();
    let sensors = data.sensordata();
    let pick = |adr: &[usize; 3]| [qpos[adr[0]], qpos[adr[1]], qpos[adr[2]]];
    let mut link_centres = [[[0.0; 3]; 2]; 3];
    let mut link_tips = [[[0.0; 3]; 2]; 3];
    for f in 0..3 {
        for l in 0..2 {
            link_centres[f][l] = site[ids.link_centre_sites[f][l]];
            link_tips[f][l] = site[ids.link_tip_sites[f][l]];
        }
    }
    Moment {
        time: data.time(),
        palm_pos: site[ids.palm_site],
        palm_mat: xmat[ids.palm_body],
        object_pos: xpos[ids.object_body],
        object_mat: xmat[ids.object_body],
        slides: pick(&ids.slide_qpos),
        proximal: pick(&ids.proximal_qpos),
        distal: pick(&ids.distal_qpos),
        link_centres,
        link_tips,
        rangefinders: ids.rangefinder_adr.iter().map(|&a| sensors[a]).collect(),
        qpos,
        qvel: data.qvel().to_vec(),
    }
}

/// Whether any distal link is within `distance` of the object. A cheap bounding-sphere test
/// skips MuJoCo's exact geom distance when a link is clearly far away.
fn distal_within(world: &World, data: &mut Data<'_>, distance: f64) -> bool {
    let ids = &world.ids;
    let object_radius = 0.5 * geometry::norm(world.object.dimensions);
    let link_radius = 0.5 * hand::DISTAL_LENGTH + hand::DISTAL_RADIUS;
    let object_centre = data.xpos()[ids.object_body];
    for &link in &ids.distal_geoms {
        let gap = geometry::norm(geometry::sub(data.geom_xpos()[link], object_centre))
            - object_radius
            - link_radius;
        if gap > distance {
            continue;
        }
        for &piece in &ids.object_geoms {
            if data.geom_distance(link, piece, distance, None) < distance {
                return true;
            }
        }
    }
    false
}

fn warning_count(data: &Data<'_>) -> u32 {
    data.warning().iter().map(|w| w.number.max(0) as u32).sum()
}

/// Moves the hand of `world`'s model to the attempt's starting pose.
fn place_hand(
    world: &mut World,
    orientation: Orientation,
    plan: &AttemptPlan,
    protocol: &Protocol,
) -> pose::PalmPose {
    let start = pose::place_palm(
        orientation,
        world.object.dimensions,
        plan.tilt,
        plan.offset,
        protocol.max_depth_offset,
    );
    let ids = &world.ids;
    let (hand_body, palm_body) = (ids.hand_body, ids.palm_body);
    world.model.body_pos_mut()[hand_body] = start.position;
    world.model.body_quat_mut()[palm_body] = geometry::mat_to_quat(&start.rotation);
    start
}

/// The state at the start of an attempt, before anything moves: for tests and hand-placed poses.
pub fn start_state(
    world: &mut World,
    orientation: Orientation,
    plan: &AttemptPlan,
    protocol: &Protocol,
) -> Moment {
    place_hand(world, orientation, plan, protocol);
    let mut data = MjData::new(&world.model);
    capture(world, &mut data)
}

/// Runs one attempt of `orientation` in `world` (whose model is adjusted to the attempt's pose).
pub fn run_attempt(
    world: &mut World,
    orientation: Orientation,
    plan: &AttemptPlan,
    protocol: &Protocol,
) -> Episode {
    let ids = world.ids.clone();
    let start = place_hand(world, orientation, plan, protocol);
    let timestep = world.model.opt().timestep;
    let model = &world.model;
    let mut data = MjData::new(model);
    let world_ref: &World = world;
    data.forward();
    let rest_height = data.xpos()[ids.object_body][2];

    for (f, &speed) in plan.finger_speed.iter().enumerate() {
        data.ctrl_mut()[ids.finger_actuators[f]] = speed;
    }
    let mut near = None;
    let mut steps = 0;
    let mut finite = true;
    for _ in 0..steps_for(protocol.close_duration, timestep) {
        if near.is_none() && distal_within(world_ref, &mut data, protocol.near_contact_distance) {
            near = Some(capture(world_ref, &mut data));
        }
        data.step();
        steps += 1;
    }
    let closed = capture(world_ref, &mut data);
    finite &= closed.qpos.iter().all(|v| v.is_finite());

    for &a in &ids.finger_actuators {
        data.ctrl_mut()[a] = hand::FINGER_CTRL_LIMIT;
    }
    data.ctrl_mut()[ids.slide_actuators[2]] = protocol.lift_speed;
    for _ in 0..steps_for(protocol.lift_duration, timestep) {
        data.step();
        steps += 1;
    }
    let final_height = data.xpos()[ids.object_body][2];
    finite &= data.qpos().iter().all(|v| v.is_finite()) && final_height.is_finite();
    let warnings = warning_count(&data);
    let object_rise = final_height - rest_height;
    let near_found = near.is_some();
    Episode {
        plan: *plan,
        start_palm_pos: start.position,
        start_palm_mat: start.rotation,
        near: near.unwrap_or_else(|| closed.clone()),
        closed,
        near_found,
        object_rise,
        success: finite && object_rise >= protocol.success_height,
        unstable: !finite || warnings > 0,
        warnings,
        steps,
        lifted_qpos: data.qpos().to_vec(),
    }
}
