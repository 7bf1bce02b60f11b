//! Content keys: a stage's artifacts are named by the blake3 hash of everything that
//! determines them, so an unchanged stage is found in the store instead of recomputed.
//!
//! Encoding hashed by [`Key::for_stage`] (every field framed as `u64 little-endian length ‖ bytes`):
//!
//! ```text
//! "graspx/stage-key/v1"
//! frame(stage name)                      e.g. "extract"
//! frame(code version, decimal)           e.g. "3"
//! frame(canonical JSON of parameters)    see canonical_json: sorted keys, no whitespace
//! frame(number of inputs, decimal)
//! per input, in pipeline order: frame(input stage name) ‖ frame(input key, lowercase hex)
//! ```
//!
//! The graspx version is deliberately not hashed: stages bump their own code version when
//! their output changes, so a release that leaves a stage alone keeps its cache.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::canonical_json::canonical_json;
use super::error::EngineError;
use super::stage_id::StageId;

/// The part of a manifest section that enters a cache key: the section serialised, keeping the
/// fields listed under `key` and dropping those under `not_in_key`. Every field of the struct
/// must be in one of the two lists (the exhaustive pattern does not compile otherwise), so a new
/// field cannot slip into a key, or stay out of one, unnoticed. Field names are the serialised
/// names (the sections rename none).
macro_rules! section_key {
    ($section:expr, $ty:ident { key: [$($kept:ident),* $(,)?], not_in_key: [$($dropped:ident),* $(,)?] $(,)? }) => {{
        let $ty { $($kept: _,)* $($dropped: _,)* } = &$section;
        let mut value = serde_json::to_value(&$section).unwrap_or_default();
        if let Some(map) = value.as_object_mut() {
            map.retain(|name, _| [$(stringify!($kept)),*].contains(&name.as_str()));
        }
        value
    }};
}
pub(crate) use section_key;

const DOMAIN: &[u8] = b"graspx/stage-key/v1";

/// A 32-byte blake3 content key, shown and serialised as 64 lowercase hex digits.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Key([u8; 32]);

impl Key {
    /// The key of `stage` run by code version `code_version` on `parameters` and the
    /// artifacts named by `inputs` (order of `inputs` does not matter).
    pub fn for_stage(
        stage: StageId,
        code_version: u32,
        parameters: &serde_json::Value,
        inputs: &[(StageId, Key)],
    ) -> Key {
        let mut hasher = blake3::Hasher::new();
        hasher.update(DOMAIN);
        let mut frame = |bytes: &[u8]| {
            hasher.update(&(bytes.len() as u64).to_le_bytes());
            hasher.update(bytes);
        };
        frame(stage.name().as_bytes());
        frame(code_version.to_string().as_bytes());
        frame(canonical_json(parameters).as_bytes());
        let mut sorted: Vec<(StageId, Key)> = inputs.to_vec();
        sorted.sort();
        frame(sorted.len().to_string().as_bytes());
        for (input, key) in sorted {
            frame(input.name().as_bytes());
            frame(key.to_string().as_bytes());
        }
        Key(*hasher.finalize().as_bytes())
    }

    pub fn from_bytes(bytes: [u8; 32]) -> Key {
        Key(bytes)
    }

    pub fn as_bytes(&self) -> &[u8; 32] {
        &self.0
    }

    /// The first 12 hex digits, enough to tell keys apart in log lines.
    pub fn short(&self) -> String {
        self.to_string()[..12].to_owned()
    }
}

impl fmt::Display for Key {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for byte in self.0 {
            write!(f, "{byte:02x}")?;
        }
        Ok(())
    }
}

impl fmt::Debug for Key {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Key({self})")
    }
}

impl FromStr for Key {
    type Err = EngineError;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let invalid = || EngineError::InvalidKey {
            text: text.to_owned(),
        };
        let digits = text.as_bytes();
        if digits.len() != 64 {
            return Err(invalid());
        }
        let mut bytes = [0u8; 32];
        for (i, pair) in digits.chunks_exact(2).enumerate() {
            let pair = std::str::from_utf8(pair).map_err(|_| invalid())?;
            bytes[i] = u8::from_str_radix(pair, 16).map_err(|_| invalid())?;
        }
        Ok(Key(bytes))
    }
}

impl Serialize for Key {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for Key {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let text = String::deserialize(deserializer)?;
        text.parse().map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn sim_key() -> Key {
        Key::for_stage(StageId::Simulate, 1, &json!({"seed": 7}), &[])
    }

    #[test]
    fn hex_round_trips_through_display_from_str_and_serde() {
        let key = sim_key();
        let text = key.to_string();
        assert_eq!(text.len(), 64);
        assert_eq!(text.parse::<Key>().unwrap(), key);
        let json = serde_json::to_string(&key).unwrap();
        assert_eq!(serde_json::from_str::<Key>(&json).unwrap(), key);
        assert!("xyz".parse::<Key>().is_err());
        assert!("g".repeat(64).parse::<Key>().is_err());
    }

    #[test]
    fn every_ingredient_changes_the_key() {
        let base = sim_key();
        let params = json!({"seed": 7});
        assert_eq!(base, Key::for_stage(StageId::Simulate, 1, &params, &[]));
        assert_ne!(base, Key::for_stage(StageId::Extract, 1, &params, &[]));
        assert_ne!(base, Key::for_stage(StageId::Simulate, 2, &params, &[]));
        assert_ne!(
            base,
            Key::for_stage(StageId::Simulate, 1, &json!({"seed": 8}), &[])
        );
        let other = Key::for_stage(StageId::Simulate, 9, &params, &[]);
        let a = Key::for_stage(StageId::Extract, 1, &params, &[(StageId::Simulate, base)]);
        let b = Key::for_stage(StageId::Extract, 1, &params, &[(StageId::Simulate, other)]);
        assert_ne!(a, b);
    }

    #[test]
    fn input_order_is_irrelevant() {
        let s = sim_key();
        let e = Key::for_stage(StageId::Extract, 1, &json!({}), &[(StageId::Simulate, s)]);
        let p = json!({"k": 1});
        let forward = Key::for_stage(
            StageId::Noise,
            1,
            &p,
            &[(StageId::Simulate, s), (StageId::Extract, e)],
        );
        let backward = Key::for_stage(
            StageId::Noise,
            1,
            &p,
            &[(StageId::Extract, e), (StageId::Simulate, s)],
        );
        assert_eq!(forward, backward);
    }

    #[test]
    fn key_is_stable_across_builds() {
        // Pins the encoding: if this changes, every user's cache silently invalidates.
        let key = Key::for_stage(StageId::Simulate, 1, &json!({"b": [1, 2.5], "a": "x"}), &[]);
        let again = Key::for_stage(StageId::Simulate, 1, &json!({"a": "x", "b": [1, 2.5]}), &[]);
        assert_eq!(key, again);
        let mut manual = blake3::Hasher::new();
        manual.update(DOMAIN);
        for part in ["simulate", "1", r#"{"a":"x","b":[1,2.5]}"#, "0"] {
            manual.update(&(part.len() as u64).to_le_bytes());
            manual.update(part.as_bytes());
        }
        assert_eq!(key.as_bytes(), manual.finalize().as_bytes());
    }
}
