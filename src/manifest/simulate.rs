//! `[simulate]`: which configurations to simulate and how each grasp attempt unfolds
//! (approach with a random offset and tilt, close the fingers, lift, judge success).

use schemars::JsonSchema;
use serde::{Deserialize, Deserializer, Serialize};

use super::checks::{self, Interval};
use crate::extract::registry::RANGEFINDER_MAX_RANGE;
use crate::scene::hand::FINGER_CTRL_LIMIT;
use crate::vocabulary::{Orientation, Shape, Size};

/// The paper's standard deviation of the hand's tilt noise: 5°.
pub const PAPER_TILT_NOISE_SIGMA: f64 = 5.0 * std::f64::consts::PI / 180.0;
/// The paper's clip of the hand's tilt noise: 10°.
pub const PAPER_TILT_NOISE_CLIP: f64 = 10.0 * std::f64::consts::PI / 180.0;

/// Simulation design and grasp-attempt parameters (SI units). The defaults reproduce the paper:
/// 8 shapes × 3 sizes × 3 orientations × 1875 attempts = 135 000 attempts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct SimulateSection {
    /// Object shapes to simulate (default: all eight). Stored in canonical order.
    #[serde(deserialize_with = "checks::canonical_set")]
    #[schemars(length(min = 1), extend("uniqueItems" = true))]
    pub shapes: Vec<Shape>,
    /// Object sizes to simulate (default: all three). Stored in canonical order.
    #[serde(deserialize_with = "checks::canonical_set")]
    #[schemars(length(min = 1), extend("uniqueItems" = true))]
    pub sizes: Vec<Size>,
    /// Hand orientations to simulate (default: all three). Stored in canonical order.
    #[serde(deserialize_with = "checks::canonical_set")]
    #[schemars(length(min = 1), extend("uniqueItems" = true))]
    pub orientations: Vec<Orientation>,
    /// Grasp attempts per (shape, size, orientation) configuration (default 1875).
    #[serde(deserialize_with = "at_least_one")]
    #[schemars(range(min = 1))]
    pub attempts_per_configuration: u64,
    /// Attempts per cached chunk: the unit of work, caching and resumption (default 250).
    #[serde(deserialize_with = "at_least_one")]
    #[schemars(range(min = 1))]
    pub chunk_size: u64,
    /// Physics timestep in s (default 0.002; allowed 0.0005 to 0.01).
    #[serde(deserialize_with = "timestep")]
    #[schemars(range(min = 0.0005, max = 0.01))]
    pub timestep: f64,
    /// Duration of the finger-closing phase in s (default 1.0).
    #[serde(deserialize_with = "positive_seconds")]
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub close_duration: f64,
    /// Fraction of attempts whose fingers, instead of closing, each move at a random speed in
    /// or out (uniform in ±`random_motion_speed`) for the whole closing phase, in [0, 1]
    /// (default 0.2, the paper's 20 %). The others close at random speeds from `closing_speed`.
    #[serde(deserialize_with = "fraction")]
    #[schemars(range(min = 0.0, max = 1.0))]
    pub random_motion_fraction: f64,
    /// Finger closing speed in rad/s as `[min, max]`, drawn uniformly per finger and attempt
    /// (default [0.5, 1.5]; at most 1.5, the finger actuators' limit). The open fingers lean
    /// 0.6 rad outward, so a finger closing at 0.5 rad/s has not reached a medium object when
    /// the state is saved after 1 s, and one at 1.5 rad/s has closed on it.
    #[serde(deserialize_with = "closing_speed")]
    pub closing_speed: [f64; 2],
    /// Largest magnitude of the random finger motion in rad/s (default 1.5; at most 1.5, the
    /// actuators' limit).
    #[serde(deserialize_with = "finger_speed")]
    #[schemars(extend("minimum" = 0.0, "maximum" = FINGER_CTRL_LIMIT))]
    pub random_motion_speed: f64,
    /// Lift speed in m/s (default 0.2).
    #[serde(deserialize_with = "positive_linear_speed")]
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub lift_speed: f64,
    /// Duration of the lift phase in s (default 1.5).
    #[serde(deserialize_with = "positive_seconds")]
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub lift_duration: f64,
    /// How far in m the object's centre must rise above where it rested for the grasp to count
    /// as a success (default 0.195: the reference implementation's 0.195 m test of the paper's
    /// "20 cm above the table"). Measured at the end of the lift, so a dropped object fails.
    #[serde(deserialize_with = "positive_metres")]
    #[schemars(extend("exclusiveMinimum" = 0.0))]
    pub success_height: f64,
    /// Standard deviation in rad of the hand's random tilt (default 5° = 0.0873).
    #[serde(deserialize_with = "tilt")]
    #[schemars(range(min = 0.0, max = 0.5))]
    pub tilt_noise_sigma: f64,
    /// The hand's random tilt is clipped to ± this many rad (default 10° = 0.1745).
    #[serde(deserialize_with = "tilt")]
    #[schemars(range(min = 0.0, max = 0.5))]
    pub tilt_noise_clip: f64,
    /// Half-extents `[x, y, z]` in m of the box the object's offset from the nominal grasp
    /// point is drawn from uniformly, scaled by the object's size (default [0.03, 0.03, 0.0]).
    #[serde(deserialize_with = "object_offset")]
    pub object_offset: [f64; 3],
    /// Distance in m between hand and object at which contact is "near" (default 0.05; at
    /// most the rangefinders' maximum range, 0.5).
    #[serde(deserialize_with = "near_contact_distance")]
    #[schemars(extend("exclusiveMinimum" = 0.0, "maximum" = RANGEFINDER_MAX_RANGE))]
    pub near_contact_distance: f64,
}

impl Default for SimulateSection {
    fn default() -> Self {
        Self {
            shapes: Shape::ALL.to_vec(),
            sizes: Size::ALL.to_vec(),
            orientations: Orientation::ALL.to_vec(),
            attempts_per_configuration: 1875,
            chunk_size: 250,
            timestep: 0.002,
            close_duration: 1.0,
            random_motion_fraction: 0.2,
            closing_speed: [0.5, 1.5],
            random_motion_speed: 1.5,
            lift_speed: 0.2,
            lift_duration: 1.5,
            success_height: 0.195,
            tilt_noise_sigma: PAPER_TILT_NOISE_SIGMA,
            tilt_noise_clip: PAPER_TILT_NOISE_CLIP,
            object_offset: [0.03, 0.03, 0.0],
            near_contact_distance: 0.05,
        }
    }
}

fn at_least_one<'de, D: Deserializer<'de>>(deserializer: D) -> Result<u64, D::Error> {
    checks::integer_at_least(deserializer, 1)
}

fn timestep<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(deserializer, Interval::closed(0.0005, 0.01, "s"))
}

fn positive_seconds<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(deserializer, Interval::above(0.0, "s"))
}

fn positive_metres<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(deserializer, Interval::above(0.0, "m"))
}

fn positive_linear_speed<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(deserializer, Interval::above(0.0, "m/s"))
}

/// Finger speeds stop at the actuators' limit: a faster request would saturate silently.
fn finger_speed<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(
        deserializer,
        Interval::closed(0.0, FINGER_CTRL_LIMIT, "rad/s"),
    )
}

fn fraction<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(deserializer, Interval::closed(0.0, 1.0, ""))
}

fn closing_speed<'de, D: Deserializer<'de>>(deserializer: D) -> Result<[f64; 2], D::Error> {
    checks::positive_range(deserializer, FINGER_CTRL_LIMIT, "rad/s")
}

fn tilt<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(deserializer, Interval::closed(0.0, 0.5, "rad"))
}

fn object_offset<'de, D: Deserializer<'de>>(deserializer: D) -> Result<[f64; 3], D::Error> {
    checks::triple(deserializer, Interval::closed(0.0, 0.2, "m"))
}

fn near_contact_distance<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    checks::number(
        deserializer,
        Interval::open_closed(0.0, RANGEFINDER_MAX_RANGE, "m"),
    )
}
