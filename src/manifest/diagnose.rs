//! Turns TOML and serde errors into located [`ManifestError`]s.
//!
//! The toml crate reports a byte span and serde's message. From the span this module finds the
//! line, column and key path (by walking the spanned document tree); from the message — which
//! serde words in a fixed dialect ("unknown field `x`, expected one of …", "invalid type: …,
//! expected …", "missing field `x`") or which [`super::checks`] words as `summary` /
//! `allowed: …` — it recovers what was found, what is allowed and a did-you-mean.

use std::fmt;
use std::ops::Range;

use toml::Spanned;
use toml::de::{DeTable, DeValue};

use super::checks::ALLOWED_PREFIX;
use super::error::{Diagnostic, ErrorKind, ManifestError};
use crate::suggest::did_you_mean;

/// The manifest text with the label used in messages.
#[derive(Clone, Copy)]
pub(crate) struct Source<'a> {
    pub label: &'a str,
    pub text: &'a str,
}

/// One step of a key path: a table key or an array index.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) enum Segment {
    Key(String),
    Index(usize),
}

/// A dotted key path such as `simulate.shapes[1]`.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub(crate) struct KeyPath(pub Vec<Segment>);

impl KeyPath {
    pub(crate) fn keys(keys: &[&str]) -> Self {
        KeyPath(
            keys.iter()
                .map(|key| Segment::Key((*key).to_owned()))
                .collect(),
        )
    }

    fn pushed(mut self, segment: Segment) -> Self {
        self.0.push(segment);
        self
    }
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (position, segment) in self.0.iter().enumerate() {
            match segment {
                Segment::Index(index) => write!(f, "[{index}]")?,
                Segment::Key(key) => {
                    if position > 0 {
                        f.write_str(".")?;
                    }
                    let bare = !key.is_empty()
                        && key
                            .chars()
                            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
                    if bare {
                        f.write_str(key)?;
                    } else {
                        write!(f, "{key:?}")?;
                    }
                }
            }
        }
        Ok(())
    }
}

/// A TOML syntax error (the document could not be parsed).
pub(crate) fn syntax_error(source: Source<'_>, error: &toml::de::Error) -> ManifestError {
    let (description, expected) = split_expected(error.message());
    let span = error.span().unwrap_or(0..0);
    let (line, column) = line_column(source.text, span.start);
    ManifestError::new(Diagnostic {
        kind: ErrorKind::Syntax,
        file: source.label.to_owned(),
        line,
        column,
        key: String::new(),
        message: format!("invalid TOML: {}", first_line(description)),
        found: snippet(source.text, &span),
        allowed: expected.map(str::to_owned),
        suggestion: None,
    })
}

/// An error from deserialising the parsed document into the manifest types.
pub(crate) fn deserialize_error(
    source: Source<'_>,
    root: &Spanned<DeTable<'_>>,
    error: &toml::de::Error,
) -> ManifestError {
    let span = error.span().unwrap_or(0..0);
    let path = path_at(root.get_ref(), &span);
    let diagnosis = interpret(error.message());
    let found = match diagnosis.kind {
        ErrorKind::UnknownKey | ErrorKind::UnknownName => diagnosis.name.clone(),
        ErrorKind::MissingKey => None,
        _ => snippet(source.text, &span),
    };
    let path = match (&diagnosis.kind, &diagnosis.name) {
        (ErrorKind::MissingKey, Some(name)) => path.pushed(Segment::Key(name.clone())),
        _ => path,
    };
    let suggestion = diagnosis.name.as_deref().and_then(|name| {
        did_you_mean(name, diagnosis.candidates.iter().map(String::as_str)).map(str::to_owned)
    });
    located(source, span.start, &path, diagnosis.kind, diagnosis.message).with_details(
        found,
        diagnosis.allowed,
        suggestion,
    )
}

/// A problem found after deserialising (a rule across keys), reported at `path` — or at its
/// nearest ancestor written in the file when the key itself was left to its default.
pub(crate) fn consistency_error(
    source: Source<'_>,
    root: &Spanned<DeTable<'_>>,
    path: &KeyPath,
    message: String,
    allowed: String,
    suggestion: Option<String>,
) -> ManifestError {
    let span = locate(root.get_ref(), path).unwrap_or(0..0);
    let found = snippet(source.text, &span);
    located(source, span.start, path, ErrorKind::InvalidValue, message).with_details(
        found,
        Some(allowed),
        suggestion,
    )
}

/// A problem with the data file the value at `path` names, reported at that value: `message`
/// says which file and what it is for, `found` what is wrong in it (with its line).
pub(crate) fn data_file_error(
    source: Source<'_>,
    root: &Spanned<DeTable<'_>>,
    path: &KeyPath,
    message: String,
    found: String,
    allowed: Option<String>,
) -> ManifestError {
    let span = locate(root.get_ref(), path).unwrap_or(0..0);
    located(source, span.start, path, ErrorKind::DataFile, message).with_details(
        Some(found),
        allowed,
        None,
    )
}

/// Whether the file itself writes `path` (not only a table above it).
pub(crate) fn is_written(root: &Spanned<DeTable<'_>>, path: &KeyPath) -> bool {
    let (found, complete) = walk(root.get_ref(), path);
    complete && found.is_some()
}

fn located(
    source: Source<'_>,
    offset: usize,
    path: &KeyPath,
    kind: ErrorKind,
    message: String,
) -> Diagnostic {
    let (line, column) = line_column(source.text, offset);
    Diagnostic {
        kind,
        file: source.label.to_owned(),
        line,
        column,
        key: path.to_string(),
        message,
        found: None,
        allowed: None,
        suggestion: None,
    }
}

impl Diagnostic {
    fn with_details(
        mut self,
        found: Option<String>,
        allowed: Option<String>,
        suggestion: Option<String>,
    ) -> ManifestError {
        self.found = found;
        self.allowed = allowed;
        self.suggestion = suggestion;
        ManifestError::new(self)
    }
}

/// What an error message says, taken apart.
#[derive(Debug, PartialEq)]
struct Diagnosis {
    kind: ErrorKind,
    message: String,
    /// The unknown or missing name, for those kinds.
    name: Option<String>,
    allowed: Option<String>,
    /// The names that would have been accepted, for did-you-mean.
    candidates: Vec<String>,
}

fn interpret(message: &str) -> Diagnosis {
    let plain = |kind, summary: &str, allowed: Option<String>| Diagnosis {
        kind,
        message: summary.to_owned(),
        name: None,
        allowed,
        candidates: Vec::new(),
    };
    if let Some((summary, allowed)) = message.split_once(&format!("\n{ALLOWED_PREFIX}")) {
        return plain(ErrorKind::InvalidValue, summary, Some(allowed.to_owned()));
    }
    if let Some(rest) = message.strip_prefix("missing field ") {
        let name = backticked(rest).into_iter().next();
        let shown = name.clone().unwrap_or_default();
        return Diagnosis {
            kind: ErrorKind::MissingKey,
            message: format!("missing required key \"{shown}\""),
            name,
            allowed: Some("a value here; this key has no default".to_owned()),
            candidates: Vec::new(),
        };
    }
    if let Some(rest) = message.strip_prefix("invalid type: ") {
        let (_, expected) = split_expected(rest);
        return plain(
            ErrorKind::WrongType,
            "wrong type",
            expected.map(plain_expectation),
        );
    }
    if let Some(rest) = message.strip_prefix("invalid value: ") {
        let (_, expected) = split_expected(rest);
        return plain(
            ErrorKind::InvalidValue,
            "invalid value",
            expected.map(plain_expectation),
        );
    }
    if let Some(rest) = message.strip_prefix("invalid length ") {
        let (_, expected) = split_expected(rest);
        return plain(
            ErrorKind::InvalidValue,
            "wrong number of entries",
            expected.map(str::to_owned),
        );
    }
    if let Some(rest) = message.strip_prefix("unknown ") {
        return unknown_name(rest).unwrap_or_else(|| plain(ErrorKind::InvalidValue, message, None));
    }
    plain(ErrorKind::InvalidValue, first_line(message), None)
}

/// `field `x`, expected …` (serde's unknown key) or `<kind> `x`, expected …` (an unknown name).
fn unknown_name(rest: &str) -> Option<Diagnosis> {
    let (what, rest) = rest.split_once(" `")?;
    let (name, tail) = rest.split_once('`')?;
    let candidates: Vec<String> = tail
        .strip_prefix(", expected ")
        .map(backticked)
        .unwrap_or_default();
    let allowed = if candidates.is_empty() {
        "nothing here".to_owned()
    } else {
        candidates.join(", ")
    };
    let (kind, message) = match what {
        "field" => (ErrorKind::UnknownKey, format!("unknown key \"{name}\"")),
        "variant" => (ErrorKind::UnknownName, format!("unknown value \"{name}\"")),
        other => (
            ErrorKind::UnknownName,
            format!("unknown {other} \"{name}\""),
        ),
    };
    Some(Diagnosis {
        kind,
        message,
        name: Some(name.to_owned()),
        allowed: Some(allowed),
        candidates,
    })
}

/// Splits `… , expected X` into the description and X.
fn split_expected(message: &str) -> (&str, Option<&str>) {
    match message.split_once(", expected ") {
        Some((description, expected)) => (description, Some(expected)),
        None => (message, None),
    }
}

/// Every `` `quoted` `` name in `text`, in order.
fn backticked(text: &str) -> Vec<String> {
    text.split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_owned)
        .collect()
}

/// serde's expectation in words a manifest author uses (TOML, not Rust, types).
fn plain_expectation(expected: &str) -> String {
    let words = match expected {
        "f32" | "f64" => "a number",
        "u8" | "u16" | "u32" | "u64" | "u128" | "usize" => "a non-negative integer",
        "i8" | "i16" | "i32" | "i64" | "i128" | "isize" => "an integer",
        "a boolean" => "true or false",
        "a sequence" => "an array",
        "a map" => "a table",
        other if other.starts_with("struct ") => "a table",
        other => return other.to_owned(),
    };
    words.to_owned()
}

fn first_line(text: &str) -> &str {
    text.lines().next().unwrap_or(text)
}

/// The source text under `span`, on one line and shortened, or `None` if the span is empty.
fn snippet(text: &str, span: &Range<usize>) -> Option<String> {
    const MAX_CHARS: usize = 60;
    let raw = text.get(span.clone())?;
    let line = first_line(raw).trim();
    if line.is_empty() {
        return None;
    }
    let mut shown: String = line.chars().take(MAX_CHARS).collect();
    if line.chars().count() > MAX_CHARS || raw.trim_end().len() > line.len() {
        shown.push('…');
    }
    Some(shown)
}

/// 1-based line and character column of a byte offset.
pub(crate) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |newline| newline + 1);
    let column = before[line_start..].chars().count() + 1;
    (line, column)
}

fn contains(outer: &Range<usize>, inner: &Range<usize>) -> bool {
    outer.start <= inner.start && inner.end <= outer.end && outer.start < outer.end
}

/// The deepest key path whose key or value covers `span`.
/// An empty span is the document itself (toml gives the root an empty span).
fn path_at(table: &DeTable<'_>, span: &Range<usize>) -> KeyPath {
    let mut path = KeyPath::default();
    if !span.is_empty() {
        descend_table(table, span, &mut path);
    }
    path
}

fn descend_table(table: &DeTable<'_>, span: &Range<usize>, path: &mut KeyPath) -> bool {
    for (key, value) in table {
        path.0.push(Segment::Key(key.get_ref().to_string()));
        if contains(&key.span(), span) || descend_value(value, span, path) {
            return true;
        }
        path.0.pop();
    }
    false
}

fn descend_value(value: &Spanned<DeValue<'_>>, span: &Range<usize>, path: &mut KeyPath) -> bool {
    let inside_child = match value.get_ref() {
        DeValue::Table(table) => descend_table(table, span, path),
        DeValue::Array(array) => array.iter().enumerate().any(|(index, element)| {
            path.0.push(Segment::Index(index));
            let found = descend_value(element, span, path);
            if !found {
                path.0.pop();
            }
            found
        }),
        _ => false,
    };
    inside_child || contains(&value.span(), span)
}

/// The span of the value at `path`, or of the deepest part of it that the file spells out.
fn locate(table: &DeTable<'_>, path: &KeyPath) -> Option<Range<usize>> {
    walk(table, path).0.map(Spanned::span)
}

/// The deepest value of `path` the file writes, and whether that is the whole path.
fn walk<'t, 'a>(
    table: &'t DeTable<'a>,
    path: &KeyPath,
) -> (Option<&'t Spanned<DeValue<'a>>>, bool) {
    let mut current: Option<&Spanned<DeValue<'_>>> = None;
    for segment in &path.0 {
        let next = match (segment, current.map(Spanned::get_ref)) {
            (Segment::Key(key), None) => table.get(key.as_str()),
            (Segment::Key(key), Some(DeValue::Table(inner))) => inner.get(key.as_str()),
            (Segment::Index(index), Some(DeValue::Array(array))) => array.get(*index),
            _ => None,
        };
        match next {
            Some(value) => current = Some(value),
            None => return (current, false),
        }
    }
    (current, true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_column_counts_characters_from_one() {
        let text = "a = 1\nbé = \"x\"\n";
        assert_eq!(line_column(text, 0), (1, 1));
        assert_eq!(line_column(text, 6), (2, 1));
        // "bé = " is 6 bytes but 5 characters.
        assert_eq!(line_column(text, 7 + 5), (2, 6));
    }

    #[test]
    fn unknown_field_lists_allowed_keys_in_any_serde_form() {
        let one = interpret("unknown field `sed`, expected `name`");
        let two = interpret("unknown field `sed`, expected `name` or `seed`");
        let many = interpret("unknown field `sed`, expected one of `name`, `seed`, `output`");
        assert_eq!(one.candidates, ["name"]);
        assert_eq!(two.candidates, ["name", "seed"]);
        assert_eq!(many.candidates, ["name", "seed", "output"]);
        assert_eq!(many.kind, ErrorKind::UnknownKey);
        assert_eq!(many.message, "unknown key \"sed\"");
    }

    #[test]
    fn key_paths_quote_keys_that_are_not_bare() {
        let path = KeyPath(vec![
            Segment::Key("noise".into()),
            Segment::Key("feature_sets".into()),
            Segment::Key("my set".into()),
            Segment::Index(2),
        ]);
        assert_eq!(path.to_string(), "noise.feature_sets.\"my set\"[2]");
    }
}
