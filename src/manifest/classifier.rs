//! `[classifier]`: the random forest that predicts grasp success from the metrics.

use std::borrow::Cow;
use std::fmt;

use schemars::{JsonSchema, Schema, SchemaGenerator, json_schema};
use serde::de::{self, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::checks::{self, Integers, Interval};
use crate::vocabulary::{UnknownName, named_enum};

named_enum! {
    /// The impurity measure a tree split minimises.
    pub enum Criterion ("split criterion") {
        /// Gini impurity.
        Gini = "gini",
        /// Shannon entropy (information gain).
        Entropy = "entropy",
    }
}

named_enum! {
    /// How the two classes (success, failure) are weighted during training.
    pub enum ClassWeight ("class weight") {
        /// Every attempt counts the same.
        Uniform = "none",
        /// Classes weighted inversely to their frequency.
        Balanced = "balanced",
    }
}

/// How many features each split considers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MaxFeatures {
    /// √(number of features).
    Sqrt,
    /// log₂(number of features).
    Log2,
    /// Every feature.
    All,
    /// This fraction of the features, in (0, 1].
    Fraction(f64),
}

impl MaxFeatures {
    const NAMES: [&'static str; 3] = ["sqrt", "log2", "all"];
    const FRACTION: Interval = Interval::open_closed(0.0, 1.0, "");
}

impl Serialize for MaxFeatures {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            MaxFeatures::Sqrt => serializer.serialize_str("sqrt"),
            MaxFeatures::Log2 => serializer.serialize_str("log2"),
            MaxFeatures::All => serializer.serialize_str("all"),
            MaxFeatures::Fraction(fraction) => serializer.serialize_f64(*fraction),
        }
    }
}

impl<'de> Deserialize<'de> for MaxFeatures {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct MaxFeaturesVisitor;

        impl Visitor<'_> for MaxFeaturesVisitor {
            type Value = MaxFeatures;

            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("\"sqrt\", \"log2\", \"all\" or a number in (0, 1]")
            }

            fn visit_str<E: de::Error>(self, text: &str) -> Result<MaxFeatures, E> {
                match text {
                    "sqrt" => Ok(MaxFeatures::Sqrt),
                    "log2" => Ok(MaxFeatures::Log2),
                    "all" => Ok(MaxFeatures::All),
                    other => Err(E::custom(
                        UnknownName::new("max_features rule", other, &MaxFeatures::NAMES)
                            .serde_message(),
                    )),
                }
            }

            fn visit_f64<E: de::Error>(self, fraction: f64) -> Result<MaxFeatures, E> {
                if MaxFeatures::FRACTION.contains(fraction) {
                    Ok(MaxFeatures::Fraction(fraction))
                } else {
                    Err(checks::problem("out of range", MaxFeatures::FRACTION))
                }
            }

            fn visit_i64<E: de::Error>(self, whole: i64) -> Result<MaxFeatures, E> {
                // Only 1 is a fraction in (0, 1]; TOML spells it as an integer.
                self.visit_f64(whole as f64)
            }

            fn visit_u64<E: de::Error>(self, whole: u64) -> Result<MaxFeatures, E> {
                self.visit_f64(whole as f64)
            }
        }

        deserializer.deserialize_any(MaxFeaturesVisitor)
    }
}

impl JsonSchema for MaxFeatures {
    fn schema_name() -> Cow<'static, str> {
        "MaxFeatures".into()
    }

    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "description": "How many features each split considers: \"sqrt\", \"log2\", \"all\", or a fraction of the features in (0, 1].",
            "oneOf": [
                { "type": "string", "enum": MaxFeatures::NAMES },
                { "type": "number", "exclusiveMinimum": 0.0, "maximum": 1.0 }
            ]
        })
    }
}

/// Random-forest settings (defaults: the paper's 20-tree forest).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct ClassifierSection {
    /// Number of trees (default 20).
    #[serde(deserialize_with = "at_least_one")]
    #[schemars(transform = &AT_LEAST_ONE)]
    pub trees: usize,
    /// Features considered per split: "sqrt", "log2", "all" or a fraction in (0, 1]
    /// (default "sqrt").
    pub max_features: MaxFeatures,
    /// Split criterion: "gini" or "entropy" (default "gini").
    pub criterion: Criterion,
    /// Maximum tree depth (default: unlimited).
    #[serde(
        default,
        deserialize_with = "optional_at_least_one",
        skip_serializing_if = "Option::is_none"
    )]
    #[schemars(with = "usize", transform = &AT_LEAST_ONE)]
    pub max_depth: Option<usize>,
    /// Fewest attempts a node needs to be split (default 2).
    #[serde(deserialize_with = "min_samples_split")]
    #[schemars(transform = &MIN_SAMPLES_SPLIT)]
    pub min_samples_split: usize,
    /// Fewest attempts a leaf may hold (default 1).
    #[serde(deserialize_with = "at_least_one")]
    #[schemars(transform = &AT_LEAST_ONE)]
    pub min_samples_leaf: usize,
    /// Class weighting: "none" or "balanced" (default "none").
    pub class_weight: ClassWeight,
    /// Worker threads for training (default: all cores). Results do not depend on it.
    #[serde(
        default,
        deserialize_with = "optional_at_least_one",
        skip_serializing_if = "Option::is_none"
    )]
    #[schemars(with = "usize", transform = &AT_LEAST_ONE)]
    pub threads: Option<usize>,
}

impl Default for ClassifierSection {
    fn default() -> Self {
        Self {
            trees: 20,
            max_features: MaxFeatures::Sqrt,
            criterion: Criterion::Gini,
            max_depth: None,
            min_samples_split: 2,
            min_samples_leaf: 1,
            class_weight: ClassWeight::Uniform,
            threads: None,
        }
    }
}

const AT_LEAST_ONE: Integers = Integers::at_least(1);

fn at_least_one<'de, D: Deserializer<'de>>(deserializer: D) -> Result<usize, D::Error> {
    checks::integer(deserializer, AT_LEAST_ONE)
}

fn optional_at_least_one<'de, D: Deserializer<'de>>(
    deserializer: D,
) -> Result<Option<usize>, D::Error> {
    at_least_one(deserializer).map(Some)
}

const MIN_SAMPLES_SPLIT: Integers = Integers::at_least(2);

fn min_samples_split<'de, D: Deserializer<'de>>(deserializer: D) -> Result<usize, D::Error> {
    checks::integer(deserializer, MIN_SAMPLES_SPLIT)
}
