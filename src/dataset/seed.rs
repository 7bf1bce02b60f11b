//! Keyed seeds: every random draw of the analysis stages is seeded by a hash of the experiment
//! seed and the parts that name the draw (stage tag, run, iteration, candidate, repeat, …), so
//! the same draw gets the same seed whatever thread or order computes it.

use std::fmt::Display;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Domain separator, so these seeds never coincide with hashes used for anything else.
const DOMAIN: &[u8] = b"graspx keyed seed v1";

/// The seed of the draw named by `parts` in the experiment seeded by `experiment_seed`:
/// the first 8 bytes of blake3(domain, seed, each part's text length-prefixed).
///
/// Length prefixes keep `["ab", "c"]` and `["a", "bc"]` apart.
pub fn keyed_seed(experiment_seed: u64, parts: &[&dyn Display]) -> u64 {
    let mut hasher = blake3::Hasher::new();
    hasher.update(DOMAIN);
    hasher.update(&experiment_seed.to_le_bytes());
    for part in parts {
        let text = part.to_string();
        hasher.update(&(text.len() as u64).to_le_bytes());
        hasher.update(text.as_bytes());
    }
    let hash = hasher.finalize();
    let mut first = [0u8; 8];
    first.copy_from_slice(&hash.as_bytes()[..8]);
    u64::from_le_bytes(first)
}

/// A fast, portable RNG seeded with [`keyed_seed`] (ChaCha8: same stream on every platform).
pub fn keyed_rng(experiment_seed: u64, parts: &[&dyn Display]) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(keyed_seed(experiment_seed, parts))
}
