//! What a named feature set may list: whole metric groups (the unit of feature selection) or
//! single registry columns (`group.item`), so that a set can name exactly the values a
//! measured dataset holds, e.g. `["obj_pos", "finger_obj_dist_distal.f1_mid"]`.
//!
//! A set stands for the union of its items' columns, in registry order, each column once; the
//! registry ([`super::registry`]) stays the single source of truth for both kinds of name.

use std::borrow::Cow;
use std::fmt;
use std::str::FromStr;
use std::sync::LazyLock;

use schemars::{JsonSchema, Schema, SchemaGenerator, json_schema};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::UnknownName;
use super::registry::{self, MetricColumn, MetricGroup};

/// One entry of a feature set: a whole group or one column of the registry.
///
/// The order (groups first, in registry order, then columns in registry order) is the
/// canonical order a manifest's lists are sorted into, so a set of groups only serialises
/// exactly as a list of [`MetricGroup`]s does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum FeatureItem {
    Group(MetricGroup),
    /// Index into [`registry::all_columns`].
    Column(usize),
}

/// What one item is called in messages.
pub const ITEM_KIND: &str = "metric group or column";

/// Every accepted name: the groups, then the columns, in registry order.
static ITEM_NAMES: LazyLock<Vec<&'static str>> = LazyLock::new(|| {
    MetricGroup::NAMES
        .into_iter()
        .chain(registry::all_columns().iter().map(|column| column.name))
        .collect()
});

impl FeatureItem {
    /// The item's name as a manifest writes it.
    pub fn name(self) -> &'static str {
        match self {
            FeatureItem::Group(group) => group.name(),
            FeatureItem::Column(index) => registry::all_columns()[index].name,
        }
    }

    /// The registry columns the item stands for.
    pub fn columns(self) -> &'static [MetricColumn] {
        match self {
            FeatureItem::Group(group) => group.columns(),
            FeatureItem::Column(index) => std::slice::from_ref(&registry::all_columns()[index]),
        }
    }

    /// The group the item's columns belong to.
    pub fn group(self) -> MetricGroup {
        match self {
            FeatureItem::Group(group) => group,
            FeatureItem::Column(index) => registry::group_of(registry::all_columns()[index].name)
                .expect("every registry column belongs to its group"),
        }
    }
}

impl From<MetricGroup> for FeatureItem {
    fn from(group: MetricGroup) -> Self {
        FeatureItem::Group(group)
    }
}

impl fmt::Display for FeatureItem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for FeatureItem {
    type Err = UnknownName;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        if let Ok(group) = text.parse::<MetricGroup>() {
            return Ok(FeatureItem::Group(group));
        }
        registry::all_columns()
            .iter()
            .position(|column| column.name == text)
            .map(FeatureItem::Column)
            .ok_or_else(|| UnknownName::new(ITEM_KIND, text, &ITEM_NAMES))
    }
}

impl Serialize for FeatureItem {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for FeatureItem {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        // Parsing inside the visitor lets the deserialiser attach the string's own span.
        struct NameVisitor;

        impl serde::de::Visitor<'_> for NameVisitor {
            type Value = FeatureItem;

            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "a {ITEM_KIND} name")
            }

            fn visit_str<E: serde::de::Error>(self, text: &str) -> Result<FeatureItem, E> {
                text.parse()
                    .map_err(|unknown: UnknownName| E::custom(unknown.serde_message()))
            }
        }

        deserializer.deserialize_str(NameVisitor)
    }
}

impl JsonSchema for FeatureItem {
    fn schema_name() -> Cow<'static, str> {
        "FeatureItem".into()
    }

    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "description": "A metric group (e.g. \"obj_pos\") or one of its columns (e.g. \"finger_obj_dist_distal.f1_mid\"); see docs/metrics.md.",
            "type": "string",
            "enum": *ITEM_NAMES
        })
    }
}

/// The columns `items` stand for: registry order, each once.
pub fn feature_columns(items: &[FeatureItem]) -> Vec<&'static MetricColumn> {
    registry::all_columns()
        .iter()
        .filter(|column| {
            items
                .iter()
                .any(|item| item.columns().iter().any(|c| c.name == column.name))
        })
        .collect()
}

/// `items` comma-joined in canonical order (a set's label in artifacts and tables).
pub fn join_items(items: &[FeatureItem]) -> String {
    let mut sorted = items.to_vec();
    sorted.sort();
    sorted.dedup();
    sorted
        .iter()
        .map(|item| item.name())
        .collect::<Vec<_>>()
        .join(",")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_and_columns_parse_and_stand_for_their_columns() {
        let group: FeatureItem = "obj_pos".parse().unwrap();
        assert_eq!(group, FeatureItem::Group(MetricGroup::ObjPos));
        let column: FeatureItem = "finger_obj_dist_distal.f1_mid".parse().unwrap();
        assert_eq!(column.name(), "finger_obj_dist_distal.f1_mid");
        assert_eq!(column.group(), MetricGroup::FingerObjDistDistal);
        assert!(group < column, "groups sort before columns");
        let names: Vec<&str> = feature_columns(&[column, group, "obj_pos.y".parse().unwrap()])
            .iter()
            .map(|c| c.name)
            .collect();
        assert_eq!(
            names,
            [
                "obj_pos.x",
                "obj_pos.y",
                "obj_pos.z",
                "finger_obj_dist_distal.f1_mid"
            ]
        );
        assert_eq!(
            join_items(&[column, group]),
            "obj_pos,finger_obj_dist_distal.f1_mid"
        );
    }

    #[test]
    fn an_unknown_name_suggests_the_closest_group_or_column() {
        let error = "obj_pos.w".parse::<FeatureItem>().unwrap_err();
        assert_eq!(error.kind, ITEM_KIND);
        assert_eq!(error.suggestion, Some("obj_pos.x"));
        assert_eq!(
            error.allowed.len(),
            MetricGroup::ALL.len() + registry::COLUMN_COUNT
        );
        assert_eq!(
            "wrist".parse::<FeatureItem>().unwrap_err().suggestion,
            Some("wrist_pos")
        );
    }
}
