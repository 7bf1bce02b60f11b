//! One grasp attempt in MuJoCo: place the hand, randomise the fingers, move them, save the
//! state, complete the grasp, lift, label.
//!
//! The phases (durations from the [`Protocol`]):
//! 1. *finger start*: the hand holds still while the fingers move at the plan's first-phase
//!    speeds, which randomises their starting angles (the reference's "prelims").
//! 2. *settle*: every finger command is zero.
//! 3. *measured motion*: the fingers move at the plan's closing speeds for `close_duration`
//!    (the paper: "after 1 second of motion, the state was saved"); the state is saved.
//! 4. *completion*: the simulation restarts from the saved state alone (positions and
//!    velocities; the hand's mount pose is the model's), so nothing the attempt drew can act
//!    after the save. With [`Completion::Common`] (the default) every finger of every attempt
//!    closes at the same speed until the fingers and the object are at rest, at most
//!    `grasp_duration`; with [`Completion::Continue`] the attempt's own measured-motion
//!    commands go on for `grasp_duration` (the protocol before the saved state was made to
//!    decide; kept for the protocol study).
//! 5. *lift*: the hand rises at `lift_speed` while the fingers keep a gentle closing command.
//!    The attempt ends as soon as its outcome is decided: success when the object's centre
//!    reaches `success_height` above the table; failure when the reference's wrist point rises
//!    past `lift_end_height`, or, with `end_when_decided`, as soon as the hand has left the object
//!    behind (no contact, and even the object's ballistic apex stays below both the success
//!    height and the hand's lowest point), or when `lift_duration` runs out.
//!
//! Sensors (the 17 rangefinder ray casts) are evaluated only at the captured moments: the
//! stepping model has MuJoCo's sensor stage disabled, and a capture runs `mj_forward` with the
//! sensing model, compiled from the same scene. Sensors never feed back into the dynamics, so the
//! trajectory and the readings are identical to stepping with sensors on (tested).

use mujoco_rs::mujoco_c::{mj_forward, mjContact};
use mujoco_rs::prelude::*;

use crate::geometry::{self, Mat3, Vec3};
use crate::scene::pose;
use crate::simulate::plan::AttemptPlan;
use crate::simulate::world::World;
use crate::vocabulary::Orientation;
use crate::vocabulary::hand;

/// The simulation state of a world's stepping model.
pub type Data<'a> = MjData<&'a MjModel>;

/// Rounds and tolerance (m) of backing the hand off to its start clearance.
const BACK_OFF_ROUNDS: usize = 8;
const BACK_OFF_TOLERANCE: f64 = 1e-4;
/// Standard gravity (m/s²) for the ballistic bound of a released object.
const GRAVITY: f64 = 9.81;
/// Beyond this distance (m) the smallest distal-link–object distance is reported as this value.
pub const DISTAL_GAP_CUTOFF: f64 = 0.25;
/// How far (m) a finger still closing during the lift could reach below the hand's current
/// lowest point before the lift ends: at most 0.15 rad of further closing on a 0.1 m finger.
const FINGER_LIFT_REACH: f64 = 0.02;

/// The timing and thresholds of the protocol (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Protocol {
    pub finger_start_duration: f64,
    pub settle_duration: f64,
    pub close_duration: f64,
    pub grasp_duration: f64,
    pub lift_speed: f64,
    pub lift_finger_speed: f64,
    pub lift_duration: f64,
    /// Height (m above the table) the object's centre must reach.
    pub success_height: f64,
    /// Height (m above the table) of the wrist point past which a lift has failed.
    pub lift_end_height: f64,
    pub end_when_decided: bool,
    /// What every attempt does between the save and the lift.
    pub completion: Completion,
    pub near_contact_distance: f64,
    /// Smallest distance (m) between any part of the open hand and the object at the start.
    pub start_clearance: f64,
    /// Largest depth offset toward the palm the experiment draws for this object and
    /// orientation; the stand-off absorbs it.
    pub max_depth_offset: f64,
}

/// What the fingers are commanded between the saved state and the lift.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Completion {
    /// Every finger closes at `finger_speed` (rad/s), whatever the attempt drew, so the saved
    /// state alone decides the outcome; with `rest`, the completion ends once the hand and the
    /// object are at rest.
    Common {
        finger_speed: f64,
        rest: Option<Rest>,
    },
    /// The measured motion's own random commands go on for the whole `grasp_duration`.
    Continue,
}

/// When a completion counts as at rest: every finger joint slower than `finger_speed`
/// (rad/s) and the object's centre slower than `object_speed` (m/s), for `duration` (s) without
/// a break. A finger at rest has stalled on the object, on another finger or at its limit; the
/// lift's command then meets the same state it would meet later.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rest {
    pub finger_speed: f64,
    pub object_speed: f64,
    pub duration: f64,
}

/// How an attempt's completion ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CompletionEnd {
    /// The fingers and the object came to rest.
    Rest,
    /// `grasp_duration` ran out.
    TimeLimit,
}

impl CompletionEnd {
    pub const ALL: [CompletionEnd; 2] = [CompletionEnd::Rest, CompletionEnd::TimeLimit];

    pub fn name(self) -> &'static str {
        match self {
            CompletionEnd::Rest => "rest",
            CompletionEnd::TimeLimit => "time_limit",
        }
    }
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
    /// MuJoCo contacts between a finger link and the object, and between the palm and it.
    pub finger_contacts: u32,
    pub palm_contacts: u32,
    /// Smallest distance (m) between a distal link's surface and the object's, capped at
    /// [`DISTAL_GAP_CUTOFF`]; negative when they overlap.
    pub distal_gap: f64,
    pub qpos: Vec<f64>,
    pub qvel: Vec<f64>,
}

/// How an attempt's lift ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LiftEnd {
    /// The object's centre reached the success height.
    Success,
    /// The wrist rose past the lift's end height without the object.
    HandRose,
    /// The hand had left the object behind: the outcome could no longer change.
    Decided,
    /// The lift's time ran out.
    TimeLimit,
}

impl LiftEnd {
    pub const ALL: [LiftEnd; 4] = [
        LiftEnd::Success,
        LiftEnd::HandRose,
        LiftEnd::Decided,
        LiftEnd::TimeLimit,
    ];

    pub fn name(self) -> &'static str {
        match self {
            LiftEnd::Success => "success",
            LiftEnd::HandRose => "hand_rose",
            LiftEnd::Decided => "decided",
            LiftEnd::TimeLimit => "time_limit",
        }
    }

    /// The end in words, for captions.
    pub fn description(self) -> &'static str {
        match self {
            LiftEnd::Success => "the object reached the success height",
            LiftEnd::HandRose => "the wrist rose past the lift's end without the object",
            LiftEnd::Decided => "the hand had left the object behind",
            LiftEnd::TimeLimit => "the lift's time ran out",
        }
    }
}

/// Everything one attempt produced.
#[derive(Debug, Clone, PartialEq)]
pub struct Episode {
    pub plan: AttemptPlan,
    /// The palm's starting pose in the world.
    pub start_palm_pos: Vec3,
    pub start_palm_mat: Mat3,
    /// The saved state: after the measured motion, before the grasp completes.
    pub closed: Moment,
    /// First moment before the save at which a distal link was within the near-contact
    /// distance (the saved state when none ever was; see `near_found`).
    pub near: Moment,
    pub near_found: bool,
    /// Highest height (m above the table) the object's centre reached during the lift.
    pub object_peak_height: f64,
    pub success: bool,
    pub end: LiftEnd,
    /// How the completion ended and how long it took (s).
    pub completion_end: CompletionEnd,
    pub completion_time: f64,
    /// Duration of the lift until the outcome was decided (s).
    pub lift_time: f64,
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

/// The contacts MuJoCo found in the last step.
pub fn contacts<'d>(data: &'d Data<'_>) -> &'d [mjContact] {
    let raw = data.ffi();
    let count = raw.ncon.max(0) as usize;
    if count == 0 || raw.contact.is_null() {
        return &[];
    }
    // SAFETY: MuJoCo keeps `ncon` initialised contacts at `contact` until the next step, and the
    // slice borrows `data`, so no step can run while it lives.
    unsafe { std::slice::from_raw_parts(raw.contact, count) }
}

/// The contacts of the last step between the object and another geom, with that geom's id.
fn object_contacts<'d>(
    world: &'d World,
    data: &'d Data<'_>,
) -> impl Iterator<Item = (usize, &'d mjContact)> {
    let ids = &world.ids;
    contacts(data).iter().filter_map(move |contact| {
        let [a, b] = [contact.geom[0] as usize, contact.geom[1] as usize];
        if ids.is_object_geom(a) {
            Some((b, contact))
        } else if ids.is_object_geom(b) {
            Some((a, contact))
        } else {
            None
        }
    })
}

/// The contacts of the last step between a finger link and the object (what
/// `Moment::finger_contacts` counts).
pub fn finger_object_contacts<'d>(
    world: &'d World,
    data: &'d Data<'_>,
) -> impl Iterator<Item = &'d mjContact> {
    object_contacts(world, data)
        .filter(|(other, _)| world.ids.finger_geoms.contains(other))
        .map(|(_, contact)| contact)
}

/// (finger–object, palm–object) contact counts.
fn hand_object_contacts(world: &World, data: &Data<'_>) -> (u32, u32) {
    let ids = &world.ids;
    let mut finger = 0;
    let mut palm = 0;
    for (other, _) in object_contacts(world, data) {
        if other == ids.palm_geom {
            palm += 1;
        } else if ids.finger_geoms.contains(&other) {
            finger += 1;
        }
    }
    (finger, palm)
}

fn distal_gap(world: &World, data: &mut Data<'_>) -> f64 {
    let ids = &world.ids;
    let mut gap = DISTAL_GAP_CUTOFF;
    for &link in &ids.distal_geoms {
        for &piece in &ids.object_geoms {
            gap = gap.min(data.geom_distance(link, piece, DISTAL_GAP_CUTOFF, None));
        }
    }
    gap
}

fn capture(world: &World, data: &mut Data<'_>) -> Moment {
    // SAFETY: the sensing model is compiled from the same scene as the stepping model `data`
    // was made for, so every array has the same size; it differs only in computing sensors.
    unsafe { mj_forward(world.sensing_model.ffi(), data.ffi_mut()) };
    let (finger_contacts, palm_contacts) = hand_object_contacts(world, data);
    let gap = distal_gap(world, data);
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
        finger_contacts,
        palm_contacts,
        distal_gap: gap,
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

/// Whether the lift's outcome can no longer become a success: the object touches no part of
/// the hand, and neither its centre nor its top can rise, ballistically, to the success height
/// or to the hand's lowest reachable point, while the hand only goes up.
fn hand_left_object_behind(world: &World, data: &Data<'_>, success_height: f64) -> bool {
    let ids = &world.ids;
    if hand_object_contacts(world, data) != (0, 0) {
        return false;
    }
    let z = data.xpos()[ids.object_body][2];
    let vz = data.qvel()[ids.object_dof + 2];
    let apex = z + vz.max(0.0).powi(2) / (2.0 * GRAVITY);
    if apex >= success_height {
        return false;
    }
    let xpos = data.geom_xpos();
    let rbound = world.model.geom_rbound();
    let hand_lowest = ids
        .hand_geoms
        .iter()
        .map(|&g| xpos[g][2] - rbound[g])
        .fold(f64::INFINITY, f64::min);
    apex + world.object_bounding_radius < hand_lowest - FINGER_LIFT_REACH
}

fn warning_count(data: &Data<'_>) -> u32 {
    data.warning().iter().map(|w| w.number.max(0) as u32).sum()
}

/// Moves the hand of `world`'s models to the attempt's starting pose.
fn place_hand(
    world: &mut World,
    orientation: Orientation,
    plan: &AttemptPlan,
    protocol: &Protocol,
) -> pose::PalmPose {
    let start = pose::place_palm(
        orientation,
        &world.object,
        plan.tilt,
        plan.offset,
        protocol.max_depth_offset,
    );
    let quat = geometry::mat_to_quat(&start.rotation);
    let approach = [start.rotation[1], start.rotation[4], start.rotation[7]];
    let mut position = start.position;
    // Back the open hand off along the approach until every part of it clears the object by
    // `start_clearance`. Distances change at most one-for-one with the hand's displacement, so
    // each correction is at most what is needed and a few rounds converge. Top down the start is
    // the reference's height (`pose::TOP_DOWN_PALM_HEIGHT`), kept unless it touches the object:
    // a hand geom within the contact margin, where MuJoCo would already make a contact. A start
    // clear of the object by less than `start_clearance` is the reference's own (its open
    // fingertips start 3.5-3.8 cm above a bowl's rim), so only an actual touch moves the hand.
    for round in 0..BACK_OFF_ROUNDS {
        world.set_hand_pose(position, quat);
        let mut data = MjData::new(&world.model);
        data.forward();
        let cutoff = protocol.start_clearance.max(TOP_DOWN_TOUCH);
        let gap = hand_object_gap(world, &mut data, cutoff);
        let reference_start = round == 0 && orientation == Orientation::TopDown;
        if gap >= protocol.start_clearance - BACK_OFF_TOLERANCE
            || (reference_start && gap > TOP_DOWN_TOUCH)
        {
            break;
        }
        let step = protocol.start_clearance - gap + BACK_OFF_TOLERANCE;
        position = geometry::sub(position, geometry::scale(approach, step));
    }
    pose::PalmPose {
        position,
        rotation: start.rotation,
    }
}

/// The gap (m) below which a top-down start touches the object: the contact margin.
const TOP_DOWN_TOUCH: f64 = crate::scene::CONTACT_MARGIN;

/// The smallest distance (m) between any hand geom and the object, capped at `cutoff`.
fn hand_object_gap(world: &World, data: &mut Data<'_>, cutoff: f64) -> f64 {
    let ids = &world.ids;
    let mut gap = cutoff;
    for &part in &ids.hand_geoms {
        for &piece in &ids.object_geoms {
            gap = gap.min(data.geom_distance(part, piece, cutoff, None));
        }
    }
    gap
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

/// Steps `data` `count` times, calling `each` before and `observe` after every step.
fn run_phase(
    data: &mut Data<'_>,
    count: u64,
    steps: &mut u64,
    mut each: impl FnMut(&mut Data<'_>),
    observe: &mut dyn FnMut(&Data<'_>),
) {
    for _ in 0..count {
        each(data);
        data.step();
        observe(data);
        *steps += 1;
    }
}

/// What happened from a saved state on: the completion and the lift.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub success: bool,
    pub end: LiftEnd,
    pub completion_end: CompletionEnd,
    pub completion_time: f64,
    pub lift_time: f64,
    pub object_peak_height: f64,
    /// The state stayed finite throughout.
    pub finite: bool,
    pub warnings: u32,
    pub steps: u64,
    /// qpos at the end of the lift.
    pub lifted_qpos: Vec<f64>,
}

/// A fresh simulation state holding only `qpos` and `qvel`: what a saved state is. Everything
/// else MuJoCo carries from step to step (the solver's warm start, the last contacts) starts
/// from its default, so the continuation is a function of the saved values alone.
fn resume<'w>(world: &'w World, qpos: &[f64], qvel: &[f64], time: f64) -> Data<'w> {
    let mut data = MjData::new(&world.model);
    data.qpos_mut().copy_from_slice(qpos);
    data.qvel_mut().copy_from_slice(qvel);
    // SAFETY: `time` is a plain number MuJoCo reads only to report and to evaluate
    // time-dependent inputs; writing it leaves every array as allocated.
    unsafe { data.ffi_mut().time = time };
    data
}

/// The grasp's completion and lift from a saved state (`qpos`, `qvel` at `time`), with the hand
/// mounted at `palm_mat`'s orientation (already set on `world`). `own_command` is the
/// attempt's measured-motion command, used only by [`Completion::Continue`].
pub fn complete_and_lift(
    world: &World,
    qpos: &[f64],
    qvel: &[f64],
    time: f64,
    palm_mat: &Mat3,
    own_command: Vec3,
    protocol: &Protocol,
) -> Outcome {
    let saved = SavedState {
        qpos,
        qvel,
        time,
        palm_mat,
    };
    complete_and_lift_observed(world, &saved, own_command, protocol, &mut |_| {})
}

/// A saved state as [`complete_and_lift`] takes it.
struct SavedState<'s> {
    qpos: &'s [f64],
    qvel: &'s [f64],
    time: f64,
    palm_mat: &'s Mat3,
}

/// [`complete_and_lift`], calling `observe` after every step (for studies of the physics).
fn complete_and_lift_observed(
    world: &World,
    saved: &SavedState<'_>,
    own_command: Vec3,
    protocol: &Protocol,
    observe: &mut dyn FnMut(&Data<'_>),
) -> Outcome {
    let (qpos, qvel, time, palm_mat) = (saved.qpos, saved.qvel, saved.time, saved.palm_mat);
    let ids = &world.ids;
    let timestep = world.model.opt().timestep;
    let mut data = resume(world, qpos, qvel, time);
    let set_fingers = |data: &mut Data<'_>, speed: Vec3| set_finger_speeds(world, data, speed);
    let mut steps = 0;
    let grasp_steps = steps_for(protocol.grasp_duration, timestep);
    let mut completion_end = CompletionEnd::TimeLimit;
    let mut completion_steps = 0;
    match protocol.completion {
        Completion::Continue => {
            set_fingers(&mut data, own_command);
            run_phase(&mut data, grasp_steps, &mut steps, |_| {}, observe);
            completion_steps = grasp_steps;
        }
        Completion::Common { finger_speed, rest } => {
            set_fingers(&mut data, [finger_speed; 3]);
            let rest_steps = rest.map(|r| steps_for(r.duration, timestep).max(1));
            let mut still = 0;
            for _ in 0..grasp_steps {
                data.step();
                observe(&data);
                steps += 1;
                completion_steps += 1;
                if let (Some(rest), Some(needed)) = (rest, rest_steps) {
                    if at_rest(world, &data, &rest) {
                        still += 1;
                        if still >= needed {
                            completion_end = CompletionEnd::Rest;
                            break;
                        }
                    } else {
                        still = 0;
                    }
                }
            }
        }
    }
    let mut finite = data.qpos().iter().all(|v| v.is_finite());

    set_fingers(&mut data, [protocol.lift_finger_speed; 3]);
    data.ctrl_mut()[ids.slide_actuators[2]] = protocol.lift_speed;
    let approach = [palm_mat[1], palm_mat[4], palm_mat[7]];
    let wrist_below_palm = hand::WRIST_BEHIND_PALM * approach[2];
    let mut peak = f64::NEG_INFINITY;
    let mut end = LiftEnd::TimeLimit;
    let lift_steps = steps_for(protocol.lift_duration, timestep);
    let mut lift_taken = 0;
    for _ in 0..lift_steps {
        data.step();
        observe(&data);
        steps += 1;
        lift_taken += 1;
        let height = data.xpos()[ids.object_body][2];
        if !height.is_finite() {
            finite = false;
            break;
        }
        peak = peak.max(height);
        if height >= protocol.success_height {
            end = LiftEnd::Success;
            break;
        }
        let wrist_height = data.site_xpos()[ids.palm_site][2] - wrist_below_palm;
        if wrist_height > protocol.lift_end_height {
            end = LiftEnd::HandRose;
            break;
        }
        if protocol.end_when_decided
            && hand_left_object_behind(world, &data, protocol.success_height)
        {
            end = LiftEnd::Decided;
            break;
        }
    }
    finite &= data.qpos().iter().all(|v| v.is_finite());
    Outcome {
        success: finite && end == LiftEnd::Success,
        end,
        completion_end,
        completion_time: completion_steps as f64 * timestep,
        lift_time: lift_taken as f64 * timestep,
        object_peak_height: peak,
        finite,
        warnings: warning_count(&data),
        steps,
        lifted_qpos: data.qpos().to_vec(),
    }
}

/// A saved state as `episodes.parquet` stores it: the hand's mount in the world (the palm's
/// start position and orientation; the carriage's slides are in `qpos`) and the saved moment's
/// positions, velocities and time.
#[derive(Debug, Clone, PartialEq)]
pub struct StoredState {
    pub palm_pos: Vec3,
    pub palm_mat: Mat3,
    pub qpos: Vec<f64>,
    pub qvel: Vec<f64>,
    pub time: f64,
}

/// The outcome from a stored saved state alone: the hand mounted where the attempt had it,
/// then the completion and the lift, with no draw of the attempt (a `continue` completion gets
/// no command of its own, so it cannot reproduce its attempts: that is the point of `common`).
pub fn outcome_from_stored(
    world: &mut World,
    stored: &StoredState,
    protocol: &Protocol,
) -> Outcome {
    mount_stored_hand(world, stored);
    complete_and_lift(
        world,
        &stored.qpos,
        &stored.qvel,
        stored.time,
        &stored.palm_mat,
        [0.0; 3],
        protocol,
    )
}

/// Mounts `world`'s hand where the attempt of `stored` had it.
pub fn mount_stored_hand(world: &mut World, stored: &StoredState) {
    world.set_hand_pose(stored.palm_pos, geometry::mat_to_quat(&stored.palm_mat));
}

/// A stored saved state rebuilt for inspection, in a world whose hand [`mount_stored_hand`]
/// mounted: the stored positions and velocities after `mj_forward`, so its contacts are the
/// saved moment's.
pub fn stored_state_data<'w>(world: &'w World, stored: &StoredState) -> Data<'w> {
    let mut data = resume(world, &stored.qpos, &stored.qvel, stored.time);
    data.forward();
    data
}

/// Commands each finger's velocity actuator (rad/s, positive closes), f1..f3.
fn set_finger_speeds(world: &World, data: &mut Data<'_>, speed: Vec3) {
    for (f, &v) in speed.iter().enumerate() {
        data.ctrl_mut()[world.ids.finger_actuators[f]] = v;
    }
}

/// Whether every finger joint and the object move slower than `rest`'s bounds.
fn at_rest(world: &World, data: &Data<'_>, rest: &Rest) -> bool {
    let ids = &world.ids;
    let qvel = data.qvel();
    let fingers_still = ids
        .proximal_dof
        .iter()
        .chain(&ids.distal_dof)
        .all(|&d| qvel[d].abs() < rest.finger_speed);
    let v = &qvel[ids.object_dof..ids.object_dof + 3];
    fingers_still && geometry::norm([v[0], v[1], v[2]]) < rest.object_speed
}

/// Runs one attempt of `orientation` in `world` (whose models are adjusted to the attempt's pose).
pub fn run_attempt(
    world: &mut World,
    orientation: Orientation,
    plan: &AttemptPlan,
    protocol: &Protocol,
) -> Episode {
    run_attempt_observed(world, orientation, plan, protocol, &mut |_, _| {})
}

/// [`run_attempt`], calling `observe` with the simulation state after every physics step: for
/// studies of the physics (which contacts occur, how the solver converges), never for results.
pub fn run_attempt_observed(
    world: &mut World,
    orientation: Orientation,
    plan: &AttemptPlan,
    protocol: &Protocol,
    observe: &mut dyn FnMut(&World, &Data<'_>),
) -> Episode {
    let start = place_hand(world, orientation, plan, protocol);
    // The mount exactly as stored, so a stored saved state reproduces the attempt bit for bit.
    world.set_hand_pose(start.position, geometry::mat_to_quat(&start.rotation));
    let world: &World = world;
    let observe = &mut |data: &Data<'_>| observe(world, data);
    let timestep = world.model.opt().timestep;
    let mut data = MjData::new(&world.model);
    data.forward();
    let mut steps = 0;
    let mut near = None;
    let set_fingers = |data: &mut Data<'_>, speed: Vec3| set_finger_speeds(world, data, speed);
    let mut watch_near = |data: &mut Data<'_>| {
        if near.is_none() && distal_within(world, data, protocol.near_contact_distance) {
            near = Some(capture(world, data));
        }
    };

    set_fingers(&mut data, plan.start.speed);
    let start_steps = steps_for(protocol.finger_start_duration, timestep);
    run_phase(&mut data, start_steps, &mut steps, &mut watch_near, observe);
    set_fingers(&mut data, [0.0; 3]);
    let settle_steps = steps_for(protocol.settle_duration, timestep);
    run_phase(
        &mut data,
        settle_steps,
        &mut steps,
        &mut watch_near,
        observe,
    );
    set_fingers(&mut data, plan.closing.speed);
    let close_steps = steps_for(protocol.close_duration, timestep);
    run_phase(&mut data, close_steps, &mut steps, &mut watch_near, observe);
    let closed = capture(world, &mut data);
    let saved_finite = closed.qpos.iter().all(|v| v.is_finite());
    let saved_warnings = warning_count(&data);
    drop(data);

    let saved = SavedState {
        qpos: &closed.qpos,
        qvel: &closed.qvel,
        time: closed.time,
        palm_mat: &start.rotation,
    };
    let outcome = complete_and_lift_observed(world, &saved, plan.closing.speed, protocol, observe);
    let finite = saved_finite && outcome.finite;
    let warnings = saved_warnings + outcome.warnings;
    let near_found = near.is_some();
    Episode {
        plan: *plan,
        start_palm_pos: start.position,
        start_palm_mat: start.rotation,
        near: near.unwrap_or_else(|| closed.clone()),
        closed,
        near_found,
        object_peak_height: outcome.object_peak_height,
        success: finite && outcome.success,
        end: outcome.end,
        completion_end: outcome.completion_end,
        completion_time: outcome.completion_time,
        lift_time: outcome.lift_time,
        unstable: !finite || warnings > 0,
        warnings,
        steps: steps + outcome.steps,
        lifted_qpos: outcome.lifted_qpos,
    }
}
