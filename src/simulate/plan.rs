//! The random draws of one grasp attempt, from a seeded RNG keyed by what the attempt *is*:
//! (experiment seed, shape, size, orientation, attempt within that configuration).
//!
//! Keying by meaning, not by a global index, keeps every attempt's draws fixed when a manifest
//! gains a shape, an orientation or attempts: a larger design contains the smaller one's attempts
//! unchanged, so they can be reused from the cache. The RNG is ChaCha8 with a key hashed (blake3)
//! from the seed and the configuration's names, and the attempt number as its stream.
//!
//! The distributions are the reference implementation's where the paper is silent
//! (OSUrobotics/KinovaGrasping, `gym-kinova-gripper/`; see models/jaco2_3f/README.md):
//! - finger motion: one flag per attempt, closing with probability 1 − `random_motion_fraction`;
//!   each finger then draws its own speed, U(0, 0.4) rad/s when closing, U(−0.4, 0.4) otherwise
//!   (`data_collection_modified_weight.py`:169-182 @ 6e58e23). Two independent draws: one for the
//!   first phase that randomises the fingers' starting angles, one for the measured motion
//!   (:203-204).
//! - object offset by orientation (`kinova_gripper_env.py`:660-674 @ d2a2f04): normal, across the
//!   palm from a triangular distribution and toward the palm uniformly under a taper; rotated,
//!   none; top-down, a uniform radius up to half the object's half-width at a uniform angle.
//! - tilt: the paper's "up to ±5°" bounds it; within the bound, the reference's normal spread of
//!   0.087 rad (`kinova_gripper_env.py`:720), truncated (redrawn) rather than clipped so no mass
//!   piles up at the bound. The reference's −0.087 rad mean is not taken: the paper says ±5°.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal, Triangular};

use crate::geometry::Vec3;
use crate::manifest::ObjectOffsetSection;
use crate::vocabulary::{Orientation, Shape, Size};

/// How the fingers move in a phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FingerMotion {
    /// Each finger closes at its own random speed (80 % of attempts in the paper).
    Closing,
    /// Each finger moves in or out at a random speed (20 %).
    Random,
}

impl FingerMotion {
    pub fn name(self) -> &'static str {
        match self {
            FingerMotion::Closing => "closing",
            FingerMotion::Random => "random",
        }
    }
}

/// One phase's finger command: the motion kind and each finger's velocity target (rad/s;
/// positive closes), f1..f3.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FingerCommand {
    pub motion: FingerMotion,
    pub speed: Vec3,
}

/// The object offset model: how far the object may sit from the nominal grasp point, per
/// orientation, as functions of the object's half-width `s` (m). See [`ObjectOffsetModel::draw`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObjectOffsetModel {
    /// Normal: the across offset is (T − ½)·2·(`across` − s), T ~ Triangular(0, 1, ½).
    pub across: f64,
    /// Normal: the depth offset toward the palm is U(0, 1)·max(0, (`depth` + s) − k·|x|) ...
    pub depth: f64,
    /// ... with the taper k = (`depth_taper` − √2·s)/(`across` − s).
    pub depth_taper: f64,
    /// Top-down: the offset radius is U(0, `top_down_radius`·s) at a uniform angle.
    pub top_down_radius: f64,
}

impl ObjectOffsetModel {
    /// The reference's model (`kinova_gripper_env.py`:660-674 @ d2a2f04), the manifest's default.
    pub fn reference() -> Self {
        Self::from(&ObjectOffsetSection::default())
    }

    /// The largest depth offset toward the palm this model can draw for `orientation` and an
    /// object of half-width `half_width` (m): what the hand's stand-off must absorb.
    pub fn max_depth(&self, orientation: Orientation, half_width: f64) -> f64 {
        match orientation {
            Orientation::Normal => (self.depth + half_width).max(0.0),
            Orientation::TopDown | Orientation::Rotated => 0.0,
        }
    }

    /// An offset in the palm frame (m): x across the palm (the finger-opposition axis), y along
    /// the approach (negative: toward the palm), z across the palm's other axis.
    fn draw(&self, orientation: Orientation, half_width: f64, rng: &mut ChaCha8Rng) -> Vec3 {
        let s = half_width;
        match orientation {
            Orientation::Normal => {
                let span = (self.across - s).max(0.0);
                let t = if span > 0.0 {
                    Triangular::new(0.0, 1.0, 0.5)
                        .expect("a valid triangular distribution")
                        .sample(rng)
                } else {
                    0.5
                };
                let x = (t - 0.5) * 2.0 * span;
                let taper = if span > 0.0 {
                    (self.depth_taper - std::f64::consts::SQRT_2 * s) / span
                } else {
                    0.0
                };
                let depth_limit = ((self.depth + s) - taper * x.abs()).max(0.0);
                let toward_palm = rng.r#gen::<f64>() * depth_limit;
                [x, -toward_palm, 0.0]
            }
            Orientation::Rotated => [0.0; 3],
            Orientation::TopDown => {
                let angle = rng.gen_range(0.0..std::f64::consts::TAU);
                let radius = rng.r#gen::<f64>() * self.top_down_radius * s;
                [radius * angle.sin(), 0.0, radius * angle.cos()]
            }
        }
    }
}

impl From<&ObjectOffsetSection> for ObjectOffsetModel {
    fn from(section: &ObjectOffsetSection) -> Self {
        Self {
            across: section.across,
            depth: section.depth,
            depth_taper: section.depth_taper,
            top_down_radius: section.top_down_radius,
        }
    }
}

/// The ranges the draws come from (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanRanges {
    /// Spread (rad) and bound (rad) of each tilt angle: a normal truncated at ±bound.
    pub tilt_sigma: f64,
    pub tilt_clip: f64,
    pub offsets: ObjectOffsetModel,
    pub closing_speed: [f64; 2],
    pub random_motion_speed: f64,
    pub random_motion_fraction: f64,
}

/// Which attempt a plan belongs to: its configuration and its number within it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct AttemptKey {
    pub shape: Shape,
    pub size: Size,
    pub orientation: Orientation,
    pub attempt: u64,
}

/// One attempt's draws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttemptPlan {
    /// The experiment seed the draws came from.
    pub seed: u64,
    pub key: AttemptKey,
    /// Tilt of the palm about its own x, y, z axes (rad).
    pub tilt: Vec3,
    /// Object offset relative to the nominal target, palm frame (m).
    pub offset: Vec3,
    /// The first phase, which randomises the fingers' starting angles.
    pub start: FingerCommand,
    /// The measured motion before the state is saved; it goes on until the grasp closes.
    pub closing: FingerCommand,
}

/// Domain-separation label so simulate's streams never coincide with another stage's.
const SIMULATE_STREAM_LABEL: &str = "graspx simulate attempt v2";

/// The RNG of one attempt.
pub fn attempt_rng(seed: u64, key: &AttemptKey) -> ChaCha8Rng {
    let mut hasher = blake3::Hasher::new();
    hasher.update(SIMULATE_STREAM_LABEL.as_bytes());
    hasher.update(&seed.to_le_bytes());
    for name in [key.shape.name(), key.size.name(), key.orientation.name()] {
        hasher.update(&(name.len() as u64).to_le_bytes());
        hasher.update(name.as_bytes());
    }
    let mut rng = ChaCha8Rng::from_seed(*hasher.finalize().as_bytes());
    rng.set_stream(key.attempt);
    rng
}

fn finger_command(ranges: &PlanRanges, rng: &mut ChaCha8Rng) -> FingerCommand {
    let motion = if rng.r#gen::<f64>() < ranges.random_motion_fraction {
        FingerMotion::Random
    } else {
        FingerMotion::Closing
    };
    let mut speed = [0.0; 3];
    for s in &mut speed {
        *s = match motion {
            FingerMotion::Closing => {
                let [lo, hi] = ranges.closing_speed;
                if hi > lo { rng.gen_range(lo..=hi) } else { lo }
            }
            FingerMotion::Random => {
                let v = ranges.random_motion_speed;
                if v > 0.0 { rng.gen_range(-v..=v) } else { 0.0 }
            }
        };
    }
    FingerCommand { motion, speed }
}

fn truncated_normal(sigma: f64, bound: f64, rng: &mut ChaCha8Rng) -> f64 {
    if sigma <= 0.0 || bound <= 0.0 {
        return 0.0;
    }
    let normal = Normal::new(0.0, sigma).expect("a positive standard deviation");
    loop {
        let v: f64 = normal.sample(rng);
        if v.abs() <= bound {
            return v;
        }
    }
}

impl AttemptPlan {
    /// The draws of attempt `key` for an object of half-width `half_width` (m).
    pub fn draw(seed: u64, key: AttemptKey, half_width: f64, ranges: &PlanRanges) -> AttemptPlan {
        let mut rng = attempt_rng(seed, &key);
        let mut tilt = [0.0; 3];
        for t in &mut tilt {
            *t = truncated_normal(ranges.tilt_sigma, ranges.tilt_clip, &mut rng);
        }
        let offset = ranges.offsets.draw(key.orientation, half_width, &mut rng);
        let start = finger_command(ranges, &mut rng);
        let closing = finger_command(ranges, &mut rng);
        AttemptPlan {
            seed,
            key,
            tilt,
            offset,
            start,
            closing,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ranges() -> PlanRanges {
        PlanRanges {
            tilt_sigma: 0.0873,
            tilt_clip: 0.0873,
            offsets: ObjectOffsetModel::reference(),
            closing_speed: [0.0, 0.4],
            random_motion_speed: 0.4,
            random_motion_fraction: 0.2,
        }
    }

    fn key(orientation: Orientation, attempt: u64) -> AttemptKey {
        AttemptKey {
            shape: Shape::Box,
            size: Size::Large,
            orientation,
            attempt,
        }
    }

    #[test]
    fn draws_depend_only_on_seed_and_key() {
        let r = ranges();
        let a = AttemptPlan::draw(7, key(Orientation::Normal, 123), 0.025, &r);
        let b = AttemptPlan::draw(7, key(Orientation::Normal, 123), 0.025, &r);
        let c = AttemptPlan::draw(7, key(Orientation::Normal, 124), 0.025, &r);
        let d = AttemptPlan::draw(8, key(Orientation::Normal, 123), 0.025, &r);
        let e = AttemptPlan::draw(7, key(Orientation::Rotated, 123), 0.025, &r);
        assert_eq!(a, b);
        assert_ne!(a.tilt, c.tilt);
        assert_ne!(a.tilt, d.tilt);
        assert_ne!(a.tilt, e.tilt);
    }

    #[test]
    fn draws_stay_inside_their_ranges_and_mix_the_motions() {
        let r = ranges();
        let s = 0.025;
        let plans: Vec<_> = (0..4000)
            .map(|i| AttemptPlan::draw(1, key(Orientation::Normal, i), s, &r))
            .collect();
        let random = plans
            .iter()
            .filter(|p| p.closing.motion == FingerMotion::Random)
            .count();
        assert!((650..950).contains(&random), "{random} random of 4000");
        for p in &plans {
            assert!(p.tilt.iter().all(|t| t.abs() <= r.tilt_clip));
            assert!(p.offset[0].abs() <= 0.08 - s + 1e-12);
            assert!(p.offset[1] <= 0.0 && -p.offset[1] <= 0.03 + s + 1e-12);
            for command in [p.start, p.closing] {
                let bound = match command.motion {
                    FingerMotion::Closing => 0.0..=0.4,
                    FingerMotion::Random => -0.4..=0.4,
                };
                assert!(command.speed.iter().all(|v| bound.contains(v)));
            }
        }
        // The triangular across-offset concentrates near the centre.
        let central = plans
            .iter()
            .filter(|p| p.offset[0].abs() < 0.5 * (0.08 - s))
            .count();
        assert!(central > 2800, "{central} of 4000 in the central half");
    }

    #[test]
    fn rotated_has_no_offset_and_top_down_stays_within_its_radius() {
        let r = ranges();
        for i in 0..500 {
            let rotated = AttemptPlan::draw(3, key(Orientation::Rotated, i), 0.03, &r);
            assert_eq!(rotated.offset, [0.0; 3]);
            let top = AttemptPlan::draw(3, key(Orientation::TopDown, i), 0.03, &r);
            let radius = top.offset[0].hypot(top.offset[2]);
            assert!(radius <= 0.015 + 1e-12 && top.offset[1] == 0.0);
        }
    }
}
