//! Validating deserialisers for manifest values (used with `#[serde(deserialize_with)]`).
//!
//! Rejecting a bad value while deserialising — rather than checking the finished struct — lets
//! the TOML deserialiser attach the value's own span to the error, so the diagnostic points at
//! the exact line and column. The section types stay plain (`f64`, `Vec<Shape>`, …) for the
//! stages that read them.
//!
//! Each limit is declared once, as a constant ([`Interval`], [`Integers`], [`Pair`]): the same
//! value is the check (`deserialize_with`) and the schema's bounds (`#[schemars(transform =
//! &LIMIT)]`, through its [`Transform`] impl), so `schemas/manifest.schema.json` cannot drift from
//! what loading accepts.
//!
//! Every error raised here has the two-line form `summary` / `allowed: …` built by [`problem`];
//! the diagnostics module parses that form back into its parts.

use std::collections::BTreeMap;
use std::fmt;
use std::path::PathBuf;

use schemars::Schema;
use schemars::transform::Transform;
use serde::{Deserialize, Deserializer};
use serde_json::json;

/// The prefix of the second line of a check's error message.
pub(crate) const ALLOWED_PREFIX: &str = "allowed: ";

/// The error a check reports: a one-line summary and what would be accepted.
pub(crate) fn problem<E: serde::de::Error>(
    summary: impl fmt::Display,
    allowed: impl fmt::Display,
) -> E {
    E::custom(format!("{summary}\n{ALLOWED_PREFIX}{allowed}"))
}

/// A set of allowed real numbers, with its unit for messages.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Interval {
    min: f64,
    min_open: bool,
    max: f64,
    max_open: bool,
    unit: &'static str,
}

impl Interval {
    /// `[min, max]`.
    pub(crate) const fn closed(min: f64, max: f64, unit: &'static str) -> Self {
        Self {
            min,
            min_open: false,
            max,
            max_open: false,
            unit,
        }
    }

    /// `(min, max)`.
    pub(crate) const fn open(min: f64, max: f64, unit: &'static str) -> Self {
        Self {
            min,
            min_open: true,
            max,
            max_open: true,
            unit,
        }
    }

    /// `(min, max]`.
    pub(crate) const fn open_closed(min: f64, max: f64, unit: &'static str) -> Self {
        Self {
            min,
            min_open: true,
            max,
            max_open: false,
            unit,
        }
    }

    /// `(min, ∞)`.
    pub(crate) const fn above(min: f64, unit: &'static str) -> Self {
        Self {
            min,
            min_open: true,
            max: f64::INFINITY,
            max_open: true,
            unit,
        }
    }

    pub(crate) fn contains(&self, value: f64) -> bool {
        let above_min = if self.min_open {
            value > self.min
        } else {
            value >= self.min
        };
        let below_max = if self.max_open {
            value < self.max
        } else {
            value <= self.max
        };
        value.is_finite() && above_min && below_max
    }
}

/// The interval as JSON Schema bounds on a number.
impl Transform for &Interval {
    fn transform(&mut self, schema: &mut Schema) {
        if self.min.is_finite() {
            let key = if self.min_open {
                "exclusiveMinimum"
            } else {
                "minimum"
            };
            schema.insert(key.to_owned(), json!(self.min));
        }
        if self.max.is_finite() {
            let key = if self.max_open {
                "exclusiveMaximum"
            } else {
                "maximum"
            };
            schema.insert(key.to_owned(), json!(self.max));
        }
    }
}

impl fmt::Display for Interval {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.max.is_infinite() {
            let relation = if self.min_open { ">" } else { "≥" };
            write!(f, "a number {relation} {}", self.min)?;
        } else {
            let open = if self.min_open { '(' } else { '[' };
            let close = if self.max_open { ')' } else { ']' };
            write!(f, "a number in {open}{}, {}{close}", self.min, self.max)?;
        }
        if !self.unit.is_empty() {
            write!(f, " {}", self.unit)?;
        }
        Ok(())
    }
}

/// A real number inside `interval` (NaN and infinities are always rejected).
pub(crate) fn number<'de, D: Deserializer<'de>>(
    deserializer: D,
    interval: Interval,
) -> Result<f64, D::Error> {
    let value = f64::deserialize(deserializer)?;
    if interval.contains(value) {
        Ok(value)
    } else {
        Err(problem("out of range", interval))
    }
}

/// A set of allowed integers, `[min, max]` (TOML integers are 64-bit signed).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Integers {
    min: i64,
    max: i64,
}

impl Integers {
    /// `[min, ∞)`.
    pub(crate) const fn at_least(min: i64) -> Self {
        Self { min, max: i64::MAX }
    }
}

impl fmt::Display for Integers {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.max == i64::MAX {
            write!(f, "an integer ≥ {}", self.min)
        } else {
            write!(f, "an integer in [{}, {}]", self.min, self.max)
        }
    }
}

/// The set as JSON Schema bounds on an integer.
impl Transform for &Integers {
    fn transform(&mut self, schema: &mut Schema) {
        schema.insert("minimum".to_owned(), json!(self.min));
        if self.max != i64::MAX {
            schema.insert("maximum".to_owned(), json!(self.max));
        }
    }
}

/// An integer in `allowed`.
pub(crate) fn integer<'de, D, T>(deserializer: D, allowed: Integers) -> Result<T, D::Error>
where
    D: Deserializer<'de>,
    T: TryFrom<i64>,
{
    let value = i64::deserialize(deserializer)?;
    if !(allowed.min..=allowed.max).contains(&value) {
        return Err(problem("out of range", allowed));
    }
    T::try_from(value).map_err(|_| problem("out of range", allowed))
}

/// What [`canonical_set`] accepts, as JSON Schema: at least one item, none twice.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CanonicalSet;

impl Transform for &CanonicalSet {
    fn transform(&mut self, schema: &mut Schema) {
        schema.insert("minItems".to_owned(), json!(1));
        schema.insert("uniqueItems".to_owned(), json!(true));
    }
}

/// A non-empty list without repeats, sorted into the canonical order so that two manifests
/// naming the same set serialise (and so hash) identically.
pub(crate) fn canonical_set<'de, D, T>(deserializer: D) -> Result<Vec<T>, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de> + Ord + fmt::Display,
{
    let mut items = Vec::<T>::deserialize(deserializer)?;
    if items.is_empty() {
        return Err(problem("empty list", "a list of at least one name"));
    }
    items.sort();
    if let Some(pair) = items.windows(2).find(|pair| pair[0] == pair[1]) {
        return Err(problem(
            format!("\"{}\" is listed twice", pair[0]),
            "each name at most once",
        ));
    }
    Ok(items)
}

const IDENTIFIER_RULE: &str = "lowercase letters, digits, '_' and '-' (at least one character)";

fn is_identifier(text: &str) -> bool {
    !text.is_empty()
        && text
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_' || c == '-')
}

/// A name made of `[a-z0-9_-]+`, safe to use in file and directory names.
pub(crate) fn identifier<'de, D: Deserializer<'de>>(deserializer: D) -> Result<String, D::Error> {
    let text = String::deserialize(deserializer)?;
    if is_identifier(&text) {
        Ok(text)
    } else {
        Err(problem("invalid name", IDENTIFIER_RULE))
    }
}

/// A table whose keys are identifiers and whose values are canonical sets.
pub(crate) fn named_sets<'de, D, T>(deserializer: D) -> Result<BTreeMap<String, Vec<T>>, D::Error>
where
    D: Deserializer<'de>,
    T: Deserialize<'de> + Ord + fmt::Display,
{
    #[derive(PartialEq, Eq, PartialOrd, Ord)]
    struct SetName(String);

    impl<'de> Deserialize<'de> for SetName {
        fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
            identifier(deserializer).map(SetName)
        }
    }

    struct Set<T>(Vec<T>);

    impl<'de, T: Deserialize<'de> + Ord + fmt::Display> Deserialize<'de> for Set<T> {
        fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
            canonical_set(deserializer).map(Set)
        }
    }

    let sets = BTreeMap::<SetName, Set<T>>::deserialize(deserializer)?;
    Ok(sets
        .into_iter()
        .map(|(name, set)| (name.0, set.0))
        .collect())
}

/// An ordered pair `[min, max]` with `0 ≤ min ≤ max ≤ limit`, both in `unit`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Pair {
    limit: f64,
    unit: &'static str,
}

impl Pair {
    pub(crate) const fn up_to(limit: f64, unit: &'static str) -> Self {
        Self { limit, unit }
    }
}

impl fmt::Display for Pair {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "[min, max] with 0 ≤ min ≤ max ≤ {}, in {}",
            self.limit, self.unit
        )
    }
}

/// The pair as JSON Schema: two numbers in `[0, limit]` (the order is checked on loading).
impl Transform for &Pair {
    fn transform(&mut self, schema: &mut Schema) {
        schema.insert("minItems".to_owned(), json!(2));
        schema.insert("maxItems".to_owned(), json!(2));
        schema.insert(
            "items".to_owned(),
            json!({ "type": "number", "format": "double", "minimum": 0.0, "maximum": self.limit }),
        );
    }
}

/// A [`Pair`] within `allowed`.
pub(crate) fn ordered_pair<'de, D: Deserializer<'de>>(
    deserializer: D,
    allowed: Pair,
) -> Result<[f64; 2], D::Error> {
    let [min, max] = exactly::<D, 2>(deserializer, &allowed.to_string())?;
    if !(min.is_finite() && max.is_finite() && min >= 0.0 && max <= allowed.limit) {
        return Err(problem("out of range", allowed));
    }
    if min > max {
        return Err(problem("minimum above maximum", allowed));
    }
    Ok([min, max])
}

/// An array of exactly `N` numbers. (serde's own `[f64; N]` ignores extra elements from a
/// TOML array, which would silently drop part of what the user wrote.)
fn exactly<'de, D: Deserializer<'de>, const N: usize>(
    deserializer: D,
    allowed: &str,
) -> Result<[f64; N], D::Error> {
    let values = Vec::<f64>::deserialize(deserializer)?;
    <[f64; N]>::try_from(values).map_err(|values| {
        problem(
            format!("{} numbers where {N} belong", values.len()),
            allowed,
        )
    })
}

/// A path whose extension is one of `extensions`.
pub(crate) fn path_with_extension<'de, D: Deserializer<'de>>(
    deserializer: D,
    extensions: &[&str],
) -> Result<PathBuf, D::Error> {
    let path = PathBuf::deserialize(deserializer)?;
    let extension = path.extension().and_then(|extension| extension.to_str());
    if extension.is_some_and(|extension| extensions.contains(&extension)) {
        Ok(path)
    } else {
        let endings: Vec<String> = extensions
            .iter()
            .map(|extension| format!(".{extension}"))
            .collect();
        Err(problem(
            "unsupported file type",
            format!("a path ending in {}", endings.join(" or ")),
        ))
    }
}

pub(crate) fn row_filter_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
    schemars::json_schema!({
        "type": "object",
        "additionalProperties": { "type": ["string", "integer", "boolean"] }
    })
}

/// `column = value` pairs: a non-empty column name and a string, integer or boolean value
/// (kept as its text, the form the dataset's cells are compared in).
pub(crate) fn row_filter<'de, D: Deserializer<'de>>(
    deserializer: D,
) -> Result<BTreeMap<String, String>, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Value {
        Text(String),
        Integer(i64),
        Flag(bool),
    }

    let allowed = "`column = value` pairs with a string, integer or boolean value, e.g. { source = \"real_robot\" }";
    let pairs = BTreeMap::<String, Value>::deserialize(deserializer)
        .map_err(|_| problem("invalid row filter", allowed))?;
    pairs
        .into_iter()
        .map(|(column, value)| {
            if column.trim().is_empty() {
                return Err(problem("empty column name", allowed));
            }
            let text = match value {
                Value::Text(text) => text,
                Value::Integer(number) => number.to_string(),
                Value::Flag(flag) => flag.to_string(),
            };
            Ok((column, text))
        })
        .collect()
}
