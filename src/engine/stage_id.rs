//! The pipeline's stage names: the single source of truth for their spelling and order,
//! used by the engine, the store layout, records and the command line (`--until`, `--force`).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::error::EngineError;

/// One stage of the fixed pipeline `simulate → extract → select → noise → evaluate`.
///
/// `Ord` follows pipeline order, so a `BTreeMap<StageId, _>` iterates in run order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StageId {
    Simulate,
    Extract,
    Select,
    Noise,
    Evaluate,
}

impl StageId {
    /// Every stage, in pipeline order.
    pub const ALL: [StageId; 5] = [
        StageId::Simulate,
        StageId::Extract,
        StageId::Select,
        StageId::Noise,
        StageId::Evaluate,
    ];

    /// The lowercase name used on the command line, in paths and in JSON.
    pub const fn name(self) -> &'static str {
        match self {
            StageId::Simulate => "simulate",
            StageId::Extract => "extract",
            StageId::Select => "select",
            StageId::Noise => "noise",
            StageId::Evaluate => "evaluate",
        }
    }

    /// Position in the pipeline, starting at 0 for `simulate`.
    pub fn position(self) -> usize {
        self as usize
    }

    /// The stage whose name is closest to `text`, if any is close enough to be a likely typo.
    pub fn closest(text: &str) -> Option<StageId> {
        let name = crate::suggest::did_you_mean(text, StageId::ALL.map(StageId::name))?;
        StageId::ALL.into_iter().find(|stage| stage.name() == name)
    }
}

impl fmt::Display for StageId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for StageId {
    type Err = EngineError;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        StageId::ALL
            .into_iter()
            .find(|stage| stage.name() == text)
            .ok_or_else(|| EngineError::UnknownStage {
                name: text.to_owned(),
                suggestion: StageId::closest(text),
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_through_from_str_and_serde() {
        for stage in StageId::ALL {
            assert_eq!(stage.name().parse::<StageId>().unwrap(), stage);
            let json = serde_json::to_string(&stage).unwrap();
            assert_eq!(json, format!("\"{}\"", stage.name()));
            assert_eq!(serde_json::from_str::<StageId>(&json).unwrap(), stage);
        }
    }

    #[test]
    fn order_and_position_follow_the_pipeline() {
        let positions: Vec<usize> = StageId::ALL.iter().map(|s| s.position()).collect();
        assert_eq!(positions, vec![0, 1, 2, 3, 4]);
        assert!(StageId::Simulate < StageId::Evaluate);
    }

    #[test]
    fn typo_suggests_the_nearest_stage() {
        let err = "simulte".parse::<StageId>().unwrap_err();
        let text = err.to_string();
        assert!(text.contains("did you mean 'simulate'"), "{text}");
        assert!(
            text.contains("simulate, extract, select, noise, evaluate"),
            "{text}"
        );
        assert_eq!(StageId::closest("evalute"), Some(StageId::Evaluate));
        assert_eq!(StageId::closest("zzzzzz"), None);
    }
}
