//! `[simulate]`: which configurations to simulate and how each grasp attempt unfolds
//! (approach with a random offset and tilt, close the fingers, lift, judge success).

use std::collections::BTreeMap;
use std::path::PathBuf;

use schemars::JsonSchema;
use serde::{Deserialize, Deserializer, Serialize};

use super::checks::{self, Integers, Interval, Pair};
use crate::vocabulary::hand::FINGER_CTRL_LIMIT;
use crate::vocabulary::{Orientation, Shape, Size};

/// The reference's spread of the hand's tilt noise, 0.087 rad ≈ 5° (`kinova_gripper_env.py`:720
/// @ d2a2f04).
pub const PAPER_TILT_NOISE_SIGMA: f64 = 0.087;
/// The paper's bound on the hand's tilt: "up to ±5 degrees tilt in all axes" (Section III-B).
pub const PAPER_TILT_NOISE_CLIP: f64 = 5.0 * std::f64::consts::PI / 180.0;

/// Where the object sits relative to the nominal grasp point, per orientation, as functions of
/// the object's half-width s (m): the reference's model (`kinova_gripper_env.py`:660-674 @
/// d2a2f04). Normal: across the palm (T − ½)·2·(`across` − s) with T ~ Triangular(0, 1, ½), and
/// toward the palm U(0, 1)·max(0, (`depth` + s) − k·|x|) with k = (`depth_taper` − √2·s)/(`across`
/// − s). Rotated: none. Top-down: a radius U(0, `top_down_radius`·s) at a uniform angle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct ObjectOffsetSection {
    /// m (default 0.08).
    #[serde(deserialize_with = "offset_length")]
    #[schemars(transform = &OFFSET_LENGTH)]
    pub across: f64,
    /// m (default 0.03).
    #[serde(deserialize_with = "offset_length")]
    #[schemars(transform = &OFFSET_LENGTH)]
    pub depth: f64,
    /// m (default 0.07).
    #[serde(deserialize_with = "offset_length")]
    #[schemars(transform = &OFFSET_LENGTH)]
    pub depth_taper: f64,
    /// Fraction of the object's half-width (default 0.5).
    #[serde(deserialize_with = "fraction")]
    #[schemars(transform = &FRACTION)]
    pub top_down_radius: f64,
}

impl Default for ObjectOffsetSection {
    /// The reference's model (`kinova_gripper_env.py`:660-674 @ d2a2f04).
    fn default() -> Self {
        Self {
            across: 0.08,
            depth: 0.03,
            depth_taper: 0.07,
            top_down_radius: 0.5,
        }
    }
}

/// The reference's class balance (`data_collection_modified_weight.py`:192, 245-255 @ 6e58e23):
/// per (shape, size) file, failures are recorded only while fewer than `failure_fraction` of
/// the file's target rows are failures, then only successes, until the target rows are recorded
/// or `attempt_limit` × target attempts were made. `success_fraction` caps the successes the same
/// way (our addition; off by default, as in the reference): the reference's simulation succeeded
/// rarely enough that its failure cap alone gave the paper's 24 % positives (Section III-C), ours
/// succeeds more often, so `experiments/paper.toml` caps both to record the paper's composition.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct BalanceSection {
    /// Record by the reference's rule (default false: every attempt is recorded).
    pub enabled: bool,
    /// Largest share of a file's target that may be failures (default 0.75).
    #[serde(deserialize_with = "fraction")]
    #[schemars(transform = &FRACTION)]
    pub failure_fraction: f64,
    /// Attempts allowed per file, as a multiple of its target (default 2: the reference's
    /// `range(episode_num*2)`).
    #[serde(deserialize_with = "attempt_limit")]
    #[schemars(transform = &ATTEMPT_LIMIT)]
    pub attempt_limit: f64,
    /// Largest share of a file's target that may be successes (default 1: no cap, the
    /// reference's rule). With `failure_fraction` it must add up to at least 1, or no file could
    /// reach its target.
    #[serde(
        deserialize_with = "fraction",
        skip_serializing_if = "BalanceSection::uncapped_successes"
    )]
    #[schemars(transform = &FRACTION)]
    pub success_fraction: f64,
}

impl BalanceSection {
    /// Whether successes are recorded without a cap (then the key and the resolved manifest
    /// omit `success_fraction`, as they did before it existed).
    fn uncapped_successes(fraction: &f64) -> bool {
        *fraction >= 1.0
    }
}

impl Default for BalanceSection {
    fn default() -> Self {
        Self {
            enabled: false,
            failure_fraction: 0.75,
            attempt_limit: 2.0,
            success_fraction: 1.0,
        }
    }
}

/// Replays of measured start poses (e.g. the authors' real-robot grasps): each kept row of
/// `dataset` places the object where that grasp found it relative to the open hand
/// (`obj_pos.x`, `obj_pos.y`, palm frame, m), runs this section's protocol with every finger
/// closing at `closing_speed`, and compares the simulated outcome with the row's `success`
/// (`replays.parquet`, the report's "Replaying the real start poses"). The rows need `shape`,
/// `size`, `orientation` and `trial` columns. The object stands on the table: the measured
/// height (`obj_pos.z`) is not used, since the real table's camera fix makes it the least
/// reliable value (experiments/real-robot/README.md). Replays do not touch the design's
/// attempts or their cache.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct ReplaySection {
    /// CSV or Parquet file of measured start poses (default: none, no replays). Relative to
    /// the project root.
    #[serde(
        default,
        deserialize_with = "replay_dataset",
        skip_serializing_if = "Option::is_none"
    )]
    #[schemars(with = "PathBuf")]
    pub dataset: Option<PathBuf>,
    /// The rows to replay, as `column = value` pairs a row must all match, e.g.
    /// `{ source = "real_robot", moment = "pre_close" }` (default: every row).
    #[serde(
        deserialize_with = "checks::row_filter",
        skip_serializing_if = "BTreeMap::is_empty"
    )]
    #[schemars(schema_with = "checks::row_filter_schema")]
    pub filter: BTreeMap<String, String>,
    /// Optional rows of the same file holding another simulator's replay of the same trials
    /// (matched by `shape`, `size` and `trial`), e.g. `{ source = "ref_sim_replay" }`: their
    /// `success` is reported beside ours (default: none).
    #[serde(
        deserialize_with = "checks::row_filter",
        skip_serializing_if = "BTreeMap::is_empty"
    )]
    #[schemars(schema_with = "checks::row_filter_schema")]
    pub reference_filter: BTreeMap<String, String>,
    /// Closing speed of every finger (rad/s; default 0.3, the authors' own replay of these
    /// start poses: `teleop.py` @ 1a1fb870, `action=np.array([0,0,0,0.3, 0.3, 0.3])`).
    #[serde(deserialize_with = "replay_closing_speed")]
    #[schemars(transform = &REPLAY_CLOSING_SPEED)]
    pub closing_speed: f64,
}

impl Default for ReplaySection {
    fn default() -> Self {
        Self {
            dataset: None,
            filter: BTreeMap::new(),
            reference_filter: BTreeMap::new(),
            closing_speed: 0.3,
        }
    }
}

fn replay_dataset<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Option<PathBuf>, D::Error> {
    checks::path_with_extension(deserializer, &["csv", "parquet"]).map(Some)
}

const REPLAY_CLOSING_SPEED: Interval = Interval::closed(0.0, FINGER_CTRL_LIMIT, "rad/s");

fn replay_closing_speed<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(deserializer, REPLAY_CLOSING_SPEED)
}

/// Simulation design and grasp-attempt parameters (SI units). The defaults reproduce the paper,
/// and where it is silent the authors' reference implementation (OSUrobotics/KinovaGrasping,
/// `gym-kinova-gripper/`, cited per key; models/jaco2_3f/README.md lists every value):
/// 8 shapes × 3 sizes × 3 orientations × 1875 attempts = 135 000 attempts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct SimulateSection {
    /// Object shapes to simulate (default: all eight). Stored in canonical order.
    #[serde(deserialize_with = "checks::canonical_set")]
    #[schemars(transform = &checks::CanonicalSet)]
    pub shapes: Vec<Shape>,
    /// Object sizes to simulate (default: all three). Stored in canonical order.
    #[serde(deserialize_with = "checks::canonical_set")]
    #[schemars(transform = &checks::CanonicalSet)]
    pub sizes: Vec<Size>,
    /// Hand orientations to simulate (default: all three). Stored in canonical order.
    #[serde(deserialize_with = "checks::canonical_set")]
    #[schemars(transform = &checks::CanonicalSet)]
    pub orientations: Vec<Orientation>,
    /// Grasp attempts per (shape, size, orientation) configuration (default 1875). With
    /// `balance.enabled`, the rows to record per configuration instead: a (shape, size) file's
    /// target is this times the number of orientations.
    #[serde(deserialize_with = "at_least_one")]
    #[schemars(transform = &AT_LEAST_ONE)]
    pub attempts_per_configuration: u64,
    /// Attempts per cached chunk: the unit of work and resumption (default 250). It changes no
    /// value, so it is not part of the stage's cache key.
    #[serde(deserialize_with = "at_least_one")]
    #[schemars(transform = &AT_LEAST_ONE)]
    pub chunk_size: u64,
    /// Physics timestep in s (default 0.004, from the convergence study in
    /// models/jaco2_3f/README.md; allowed 0.0005 to 0.01).
    #[serde(deserialize_with = "timestep")]
    #[schemars(transform = &TIMESTEP)]
    pub timestep: f64,
    /// First phase, in s: the hand holds still while the fingers move at a first random
    /// command, randomising their starting angles before the measured motion (default 0). The
    /// reference runs 4.04 s (101 steps of 0.04 s, `data_collection_modified_weight.py`:184,
    /// 212-219 @ 6e58e23), but the paper saves the state "after 1 second of motion" and
    /// describes that motion as the fingers' starting-angle noise (Section III-B, III-C); with
    /// the reference's first phase 46 % of saved states have a finger touching the object
    /// (540 attempts, models/jaco2_3f/README.md), not "near, but not quite grasping".
    #[serde(deserialize_with = "nonnegative_seconds")]
    #[schemars(transform = &NONNEGATIVE_SECONDS)]
    pub finger_start_duration: f64,
    /// The first phase for the two bowls, in s (default 0, as `finger_start_duration`; the
    /// reference's is 6.04 s, 151 steps, `data_collection_modified_weight.py`:283-285, 304-306).
    #[serde(deserialize_with = "nonnegative_seconds")]
    #[schemars(transform = &NONNEGATIVE_SECONDS)]
    pub finger_start_duration_bowls: f64,
    /// Pause with every finger command at zero after the first phase, in s (default 0; the
    /// reference's 9 steps, 0.36 s, `data_collection_modified_weight.py`:223-224, settle its
    /// first phase, which we do not run).
    #[serde(deserialize_with = "nonnegative_seconds")]
    #[schemars(transform = &NONNEGATIVE_SECONDS)]
    pub settle_duration: f64,
    /// The measured finger motion before the state is saved, in s (default 1.0: the paper's
    /// "after 1 second of motion, the state was saved", Section III-C).
    #[serde(deserialize_with = "positive_seconds")]
    #[schemars(transform = &POSITIVE_SECONDS)]
    pub close_duration: f64,
    /// Longest completion after the save, in s (default 6.04): the fingers close for at most
    /// this long before the lift. The reference commands the fingers for 4.04 s of first phase
    /// and 3 s of closing before its lift (`data_collection_modified_weight.py`:212-229 @
    /// 6e58e23); we give them the same 7.04 s in all, one before the save and the rest after.
    /// With `completion_ends_at_rest` the completion usually ends much sooner.
    #[serde(deserialize_with = "nonnegative_seconds")]
    #[schemars(transform = &NONNEGATIVE_SECONDS)]
    pub grasp_duration: f64,
    /// What the fingers do between the saved state and the lift (default `common`):
    /// - `common`: every finger of every attempt closes at `completion_speed`, whatever the
    ///   attempt drew, so the saved state alone decides the outcome. The paper's future is the
    ///   same for every attempt ("After 1 second of motion, the state was saved and the hand
    ///   would try to lift the object", Section III-C; the reference's lift command is the same
    ///   for all, `data_collection_modified_weight.py`:230-232 @ 6e58e23; the real robot closed
    ///   every grasp with one controller, Section III-F).
    /// - `continue`: each attempt's own random measured-motion commands go on for
    ///   `grasp_duration` (graspx before 2026-12; kept for the protocol study, since with it the
    ///   saved joint angles read out the commands that decide the grasp).
    pub completion: CompletionMode,
    /// Closing speed of every finger during a `common` completion, in rad/s (default 0.3: the
    /// speed of the authors' own replay, `teleop.py` @ 1a1fb870, `action=np.array([0,0,0,0.3,
    /// 0.3, 0.3])`, which `[simulate.replay]` also uses).
    #[serde(deserialize_with = "completion_speed")]
    #[schemars(transform = &COMPLETION_SPEED)]
    pub completion_speed: f64,
    /// End a `common` completion once the hand and the object are at rest (default true):
    /// every finger joint slower than `rest_finger_speed` and the object's centre slower than
    /// `rest_object_speed` for `rest_duration` without a break (the fingers stalled on the
    /// object, on each other or at their limits). Labels agree with running the full
    /// `grasp_duration` (study in models/jaco2_3f/README.md); only time is saved.
    pub completion_ends_at_rest: bool,
    /// rad/s (default 0.02: a free finger closes at 0.27 rad/s under the 0.3 rad/s command; one
    /// squeezing an object that still turns or slides creeps at 0.04-0.07 rad/s, and such creep
    /// can still change the outcome (with 0.1 rad/s, 12 of 432 labels changed), so only a finger
    /// that has truly stopped counts).
    #[serde(deserialize_with = "rest_speed")]
    #[schemars(transform = &REST_SPEED)]
    pub rest_finger_speed: f64,
    /// m/s (default 0.005).
    #[serde(deserialize_with = "rest_speed")]
    #[schemars(transform = &REST_SPEED)]
    pub rest_object_speed: f64,
    /// s (default 0.1).
    #[serde(deserialize_with = "positive_seconds")]
    #[schemars(transform = &POSITIVE_SECONDS)]
    pub rest_duration: f64,
    /// Fraction of attempts whose fingers, instead of closing, each move at a random speed in
    /// or out (uniform in ±`random_motion_speed`), in [0, 1] (default 0.2, the paper's 20 %).
    /// The others close at random speeds from `closing_speed`. Drawn once per attempt for all
    /// three fingers, separately for the first phase and the measured motion (reference
    /// `data_collection_modified_weight.py`:169-182, 203-204).
    #[serde(deserialize_with = "fraction")]
    #[schemars(transform = &FRACTION)]
    pub random_motion_fraction: f64,
    /// Finger closing speed in rad/s as `[min, max]`, drawn uniformly per finger (default
    /// [0.0, 0.4], the reference's `np.random.uniform(0.0, 0.4)`; at most 0.8, the actuators'
    /// limit).
    #[serde(deserialize_with = "closing_speed")]
    #[schemars(transform = &CLOSING_SPEED)]
    pub closing_speed: [f64; 2],
    /// Largest magnitude of the random finger motion in rad/s (default 0.4, the reference's
    /// `np.random.uniform(-0.4, 0.4)`; at most 0.8, the actuators' limit).
    #[serde(deserialize_with = "finger_speed")]
    #[schemars(transform = &FINGER_SPEED)]
    pub random_motion_speed: f64,
    /// Lift speed in m/s, straight up (default 0.15: the reference's lift action,
    /// `data_collection_modified_weight.py`:230-232).
    #[serde(deserialize_with = "positive_linear_speed")]
    #[schemars(transform = &POSITIVE_LINEAR_SPEED)]
    pub lift_speed: f64,
    /// Finger closing command during the lift in rad/s (default 0.05, the reference's, same
    /// lines).
    #[serde(deserialize_with = "finger_speed")]
    #[schemars(transform = &FINGER_SPEED)]
    pub lift_finger_speed: f64,
    /// Longest lift in s (default 3.0). Our choice: the reference ends a failed lift only by its
    /// wrist height (`lift_end_height`) or its gym time limit, whose registered 100 steps
    /// contradict its own schedule; 3 s lets the wrist rise 0.45 m at the default speed.
    #[serde(deserialize_with = "positive_seconds")]
    #[schemars(transform = &POSITIVE_SECONDS)]
    pub lift_duration: f64,
    /// Height in m above the table the object's centre must reach, at any moment of the lift,
    /// for a success, which ends the attempt (default 0.195: the reference's test
    /// `abs(z - 0.2) < 0.005 or z >= 0.2`, `kinova_gripper_env.py`:394-399 @ d2a2f04, of the
    /// paper's "20 cm above the table").
    #[serde(deserialize_with = "positive_metres")]
    #[schemars(transform = &POSITIVE_METRES)]
    pub success_height: f64,
    /// Height in m above the table of the wrist (the reference's `wrist_pose`, 0.4 mm behind
    /// the palm centre, `hand::REFERENCE_WRIST_POINT`) past which a lift has failed (default
    /// 0.4: the reference's `obs[20] > obj_target + 0.2`, `kinova_gripper_env.py`:400-405).
    #[serde(deserialize_with = "positive_metres")]
    #[schemars(transform = &POSITIVE_METRES)]
    pub lift_end_height: f64,
    /// End a failed lift as soon as its outcome is decided (default true): the object touches
    /// no part of the hand and even its ballistic apex stays below the success height and the
    /// hand's lowest reachable point. Labels are identical to running the lift out (tested);
    /// only time is saved.
    pub end_when_decided: bool,
    /// Standard deviation in rad of the hand's random tilt about each palm axis (default 0.087,
    /// the reference's spread).
    #[serde(deserialize_with = "tilt")]
    #[schemars(transform = &TILT)]
    pub tilt_noise_sigma: f64,
    /// Bound in rad of the hand's random tilt; draws beyond it are redrawn (default 5° =
    /// 0.0873, the paper's "up to ±5 degrees").
    #[serde(deserialize_with = "tilt")]
    #[schemars(transform = &TILT)]
    pub tilt_noise_clip: f64,
    /// The object's offset from the nominal grasp point, per orientation.
    pub object_offset: ObjectOffsetSection,
    /// Distance in m between a distal link and the object at which contact is "near" (default
    /// 0.05, the paper's "less than 5 cm away").
    #[serde(deserialize_with = "near_contact_distance")]
    #[schemars(transform = &NEAR_CONTACT_DISTANCE)]
    pub near_contact_distance: f64,
    /// Smallest distance in m between any part of the open hand and the object when an attempt
    /// starts (default 0.03): after placing the hand at the orientation's pose, tilt and offset,
    /// it is backed off along the approach until no part of it is closer. Our choice: the
    /// reference's fixed start poses can put an open finger, or the palm, inside a large object
    /// (its palm sits 7 cm from the object's axis while a large hourglass reaches 4.25 cm and
    /// its depth offset another 7 cm), so its saved states are often already grasping. 3 cm is
    /// the smallest of 1, 2 and 3 cm that keeps saved states off the object: 22 %, 11 % and
    /// 0.7 % of them had a finger touching it (540 attempts, models/jaco2_3f/README.md).
    #[serde(deserialize_with = "start_clearance")]
    #[schemars(transform = &START_CLEARANCE)]
    pub start_clearance: f64,
    /// The reference's class balance (off by default; on in `experiments/paper.toml`).
    pub balance: BalanceSection,
    /// Replays of measured start poses (off by default; the real-robot grasps in
    /// `experiments/paper.toml`).
    pub replay: ReplaySection,
}

impl Default for SimulateSection {
    fn default() -> Self {
        Self {
            shapes: Shape::ALL.to_vec(),
            sizes: Size::ALL.to_vec(),
            orientations: Orientation::ALL.to_vec(),
            attempts_per_configuration: 1875,
            chunk_size: 250,
            timestep: 0.004,
            finger_start_duration: 0.0,
            finger_start_duration_bowls: 0.0,
            settle_duration: 0.0,
            close_duration: 1.0,
            grasp_duration: 6.04,
            completion: CompletionMode::Common,
            completion_speed: 0.3,
            completion_ends_at_rest: true,
            rest_finger_speed: 0.02,
            rest_object_speed: 0.005,
            rest_duration: 0.1,
            random_motion_fraction: 0.2,
            closing_speed: [0.0, 0.4],
            random_motion_speed: 0.4,
            lift_speed: 0.15,
            lift_finger_speed: 0.05,
            lift_duration: 3.0,
            success_height: 0.195,
            lift_end_height: 0.4,
            end_when_decided: true,
            tilt_noise_sigma: PAPER_TILT_NOISE_SIGMA,
            tilt_noise_clip: PAPER_TILT_NOISE_CLIP,
            object_offset: ObjectOffsetSection::default(),
            near_contact_distance: 0.05,
            start_clearance: 0.03,
            balance: BalanceSection::default(),
            replay: ReplaySection::default(),
        }
    }
}

impl SimulateSection {
    /// The first phase's duration for `shape` (s).
    pub fn finger_start_duration_of(&self, shape: Shape) -> f64 {
        if shape.is_bowl() {
            self.finger_start_duration_bowls
        } else {
            self.finger_start_duration
        }
    }
}

/// What the fingers do between the saved state and the lift (see `SimulateSection::completion`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum CompletionMode {
    /// Every attempt closes its fingers at the same speed: the saved state decides.
    Common,
    /// Each attempt's own random commands go on.
    Continue,
}

const COMPLETION_SPEED: Interval = Interval::closed(0.0, FINGER_CTRL_LIMIT, "rad/s");

fn completion_speed<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(deserializer, COMPLETION_SPEED)
}

const REST_SPEED: Interval = Interval::above(0.0, "");

fn rest_speed<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(deserializer, REST_SPEED)
}

const AT_LEAST_ONE: Integers = Integers::at_least(1);

fn at_least_one<'de, D: Deserializer<'de>>(deserializer: D) -> Result<u64, D::Error> {
    checks::integer(deserializer, AT_LEAST_ONE)
}

const TIMESTEP: Interval = Interval::closed(0.0005, 0.01, "s");

fn timestep<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(deserializer, TIMESTEP)
}

const NONNEGATIVE_SECONDS: Interval = Interval::closed(0.0, 60.0, "s");

fn nonnegative_seconds<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(deserializer, NONNEGATIVE_SECONDS)
}

const START_CLEARANCE: Interval = Interval::closed(0.0, 0.1, "m");

fn start_clearance<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(deserializer, START_CLEARANCE)
}

const ATTEMPT_LIMIT: Interval = Interval::closed(1.0, 100.0, "");

fn attempt_limit<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(deserializer, ATTEMPT_LIMIT)
}

const OFFSET_LENGTH: Interval = Interval::closed(0.0, 0.3, "m");

fn offset_length<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(deserializer, OFFSET_LENGTH)
}

const POSITIVE_SECONDS: Interval = Interval::above(0.0, "s");

fn positive_seconds<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(deserializer, POSITIVE_SECONDS)
}

const POSITIVE_METRES: Interval = Interval::above(0.0, "m");

fn positive_metres<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(deserializer, POSITIVE_METRES)
}

const POSITIVE_LINEAR_SPEED: Interval = Interval::above(0.0, "m/s");

fn positive_linear_speed<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(deserializer, POSITIVE_LINEAR_SPEED)
}

/// Finger speeds stop at the actuators' limit: a faster request would saturate silently.
const FINGER_SPEED: Interval = Interval::closed(0.0, FINGER_CTRL_LIMIT, "rad/s");

fn finger_speed<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(deserializer, FINGER_SPEED)
}

const FRACTION: Interval = Interval::closed(0.0, 1.0, "");

fn fraction<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(deserializer, FRACTION)
}

const CLOSING_SPEED: Pair = Pair::up_to(FINGER_CTRL_LIMIT, "rad/s");

fn closing_speed<'de, D: Deserializer<'de>>(deserializer: D) -> Result<[f64; 2], D::Error> {
    checks::ordered_pair(deserializer, CLOSING_SPEED)
}

const TILT: Interval = Interval::closed(0.0, 0.5, "rad");

fn tilt<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(deserializer, TILT)
}

const NEAR_CONTACT_DISTANCE: Interval = Interval::open_closed(0.0, 0.25, "m");

fn near_contact_distance<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(deserializer, NEAR_CONTACT_DISTANCE)
}
