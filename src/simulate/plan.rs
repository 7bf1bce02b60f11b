//! The random draws of one grasp attempt, from a seeded RNG keyed by (experiment seed, attempt).
//!
//! Every attempt's draws depend only on the experiment seed and the attempt's global index, never
//! on thread count, chunking or sharding: ChaCha8 with the seed as key and the index as stream.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::geometry::Vec3;

/// How the fingers move during the closing phase.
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

/// The parameters an attempt needs, drawn from the manifest's ranges.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanRanges {
    pub tilt_sigma: f64,
    pub tilt_clip: f64,
    /// Half-extents of the object offset box in the palm frame (m), already scaled by size.
    pub offset_half: Vec3,
    pub closing_speed: [f64; 2],
    pub random_motion_speed: f64,
    pub random_motion_fraction: f64,
}

/// One attempt's draws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttemptPlan {
    /// Seed of this attempt's stream (the experiment seed); with `attempt` it names the draws.
    pub seed: u64,
    /// Global attempt index across the whole experiment.
    pub attempt: u64,
    /// Tilt of the palm about its own x, y, z axes (rad).
    pub tilt: Vec3,
    /// Object offset relative to the nominal target, palm frame (m).
    pub offset: Vec3,
    pub motion: FingerMotion,
    /// Finger velocity commands during closing (rad/s; positive closes), f1..f3.
    pub finger_speed: Vec3,
}

/// Domain-separation constant so simulate's streams never coincide with another stage's.
const SIMULATE_STREAM_KEY: u64 = 0x5349_4d55_4c41_5445; // "SIMULATE"

impl AttemptPlan {
    pub fn draw(seed: u64, attempt: u64, ranges: &PlanRanges) -> AttemptPlan {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ SIMULATE_STREAM_KEY);
        rng.set_stream(attempt);
        let tilt_noise = Normal::new(0.0, ranges.tilt_sigma.max(0.0)).unwrap_or_else(|_| {
            Normal::new(0.0, 0.0).expect("a zero standard deviation is always valid")
        });
        let mut tilt = [0.0; 3];
        for t in &mut tilt {
            *t = tilt_noise
                .sample(&mut rng)
                .clamp(-ranges.tilt_clip, ranges.tilt_clip);
        }
        let mut offset = [0.0; 3];
        for (o, half) in offset.iter_mut().zip(ranges.offset_half) {
            *o = if half > 0.0 {
                rng.gen_range(-half..=half)
            } else {
                0.0
            };
        }
        let motion = if rng.r#gen::<f64>() < ranges.random_motion_fraction {
            FingerMotion::Random
        } else {
            FingerMotion::Closing
        };
        let mut finger_speed = [0.0; 3];
        for s in &mut finger_speed {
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
        AttemptPlan {
            seed,
            attempt,
            tilt,
            offset,
            motion,
            finger_speed,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ranges() -> PlanRanges {
        PlanRanges {
            tilt_sigma: 0.0873,
            tilt_clip: 0.1745,
            offset_half: [0.03, 0.03, 0.0],
            closing_speed: [0.5, 1.5],
            random_motion_speed: 1.5,
            random_motion_fraction: 0.2,
        }
    }

    #[test]
    fn draws_depend_only_on_seed_and_index() {
        let a = AttemptPlan::draw(7, 123, &ranges());
        let b = AttemptPlan::draw(7, 123, &ranges());
        let c = AttemptPlan::draw(7, 124, &ranges());
        let d = AttemptPlan::draw(8, 123, &ranges());
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_ne!(a, d);
    }

    #[test]
    fn draws_stay_inside_their_ranges_and_mix_the_motions() {
        let r = ranges();
        let plans: Vec<_> = (0..2000).map(|i| AttemptPlan::draw(1, i, &r)).collect();
        let random = plans
            .iter()
            .filter(|p| p.motion == FingerMotion::Random)
            .count();
        assert!((300..500).contains(&random), "{random} random of 2000");
        for p in &plans {
            assert!(p.tilt.iter().all(|t| t.abs() <= r.tilt_clip));
            assert!(p.offset[0].abs() <= 0.03 && p.offset[2] == 0.0);
            if p.motion == FingerMotion::Closing {
                let [lo, hi] = r.closing_speed;
                assert!(p.finger_speed.iter().all(|s| (lo..=hi).contains(s)));
            }
        }
    }
}
