//! Quoted numbers: placeholders in hand-written text (the `[evaluate] discussion` file, the
//! README) that are filled from a run's `summary.json` and tables, so the prose cannot quote a
//! number the run did not produce. A stale or unknown reference is a located error, never a
//! silently kept number.
//!
//! Syntax, inside `{{ }}`:
//!
//! - `EXPR|FORMAT` — a number (or text) formatted: `pct0`–`pct3` (a fraction × 100, that many
//!   decimals, no `%` sign), `dec0`–`dec4`, `int` (rounded; five digits and more grouped by
//!   spaces: `190 747`), `text` (a text cell as it is). Without `|FORMAT` a value must be text.
//! - `EXPR` is `TERM`, or terms joined by ` + `, ` - `, ` * `, ` / ` (spaces around the
//!   operator; evaluated left to right). A `TERM` is a number, or
//!   - `summary:a.b.0.c` — a value of `summary.json` (object keys and array indices);
//!   - `table:STEM:COLUMN` — the cell of the table's only row, or
//!     `table:STEM:FILTERS:COLUMN` — of the only row passing `FILTERS` (comma-separated
//!     `column=value`, `!=`, `<`, `<=`, `>`, `>=`; a value `@other` is that row's cell of
//!     column `other`; `<`/`>` compare a text cell by its leading number, so `14 → 13` is 14);
//!     `COLUMN` may be `count`, or `min(c)`, `max(c)`, `sum(c)`, `mean(c)` over the passing
//!     rows. Columns are the CSV names (`tables/STEM.csv`'s header).
//! - `if EXPR OP EXPR` … `{{else}}` … `{{end}}` — the text whose condition holds (`OP` one of
//!   `<`, `<=`, `>`, `>=`, `=`, `!=`), so a sentence that compares two numbers is true by
//!   construction. No nesting.

use std::collections::BTreeMap;
use std::fmt;

use serde_json::Value as Json;

/// What placeholders read: `summary.json` and tables by stem (as CSV).
#[derive(Debug, Clone, Default)]
pub struct Sources {
    pub summary: Json,
    pub tables: BTreeMap<String, CsvTable>,
}

/// A table as its CSV holds it: the header and the fields of every row.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CsvTable {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
}

impl CsvTable {
    /// Parses CSV text (RFC 4180 quoting, as [`super::table::Table::to_csv`] writes it).
    pub fn parse(text: &str) -> CsvTable {
        let mut records: Vec<Vec<String>> = Vec::new();
        let (mut record, mut field) = (Vec::new(), String::new());
        let (mut quoted, mut chars) = (false, text.chars().peekable());
        while let Some(c) = chars.next() {
            match (quoted, c) {
                (true, '"') if chars.peek() == Some(&'"') => {
                    chars.next();
                    field.push('"');
                }
                (true, '"') => quoted = false,
                (true, c) => field.push(c),
                (false, '"') => quoted = true,
                (false, ',') => record.push(std::mem::take(&mut field)),
                (false, '\n') => {
                    record.push(std::mem::take(&mut field));
                    records.push(std::mem::take(&mut record));
                }
                (false, '\r') => {}
                (false, c) => field.push(c),
            }
        }
        if !field.is_empty() || !record.is_empty() {
            record.push(field);
            records.push(record);
        }
        let mut records = records.into_iter();
        CsvTable {
            header: records.next().unwrap_or_default(),
            rows: records.collect(),
        }
    }

    fn column(&self, name: &str) -> Result<usize, Problem> {
        self.header.iter().position(|h| h == name).ok_or_else(|| {
            Problem::new(
                format!("no column `{name}`"),
                format!("use one of: {}", self.header.join(", ")),
            )
        })
    }
}

/// A resolved value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Number(f64),
    Text(String),
}

impl Value {
    fn number(&self) -> Result<f64, Problem> {
        match self {
            Value::Number(x) => Ok(*x),
            Value::Text(text) => leading_number(text).ok_or_else(|| {
                Problem::new(
                    format!("`{text}` is not a number"),
                    "quote a numeric column, or format it with |text".into(),
                )
            }),
        }
    }
}

/// The number a text cell starts with (`14 → 13` → 14, `5 of 5` → 5).
fn leading_number(text: &str) -> Option<f64> {
    let end = text
        .char_indices()
        .find(|&(i, c)| !(c.is_ascii_digit() || c == '.' || (i == 0 && c == '-')))
        .map_or(text.len(), |(i, _)| i);
    text[..end].parse().ok()
}

/// What went wrong with one placeholder, and how to fix it.
#[derive(Debug, Clone, PartialEq)]
struct Problem {
    problem: String,
    help: String,
}

impl Problem {
    fn new(problem: String, help: String) -> Problem {
        Problem { problem, help }
    }
}

/// A placeholder that cannot be filled, located in its file.
#[derive(Debug, Clone, PartialEq)]
pub struct QuoteError {
    pub file: String,
    pub line: usize,
    pub placeholder: String,
    pub problem: String,
    pub help: String,
}

impl std::error::Error for QuoteError {}

impl fmt::Display for QuoteError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}: {{{{{}}}}}: {}\n  help: {}",
            self.file, self.line, self.placeholder, self.problem, self.help
        )
    }
}

/// Every error of a text, one per line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}", .0.iter().map(ToString::to_string).collect::<Vec<_>>().join("\n"))]
pub struct QuoteErrors(pub Vec<QuoteError>);

fn number_format(name: &str) -> Option<(bool, usize)> {
    let (scale, places) = if let Some(p) = name.strip_prefix("pct") {
        (true, p)
    } else {
        (false, name.strip_prefix("dec")?)
    };
    let places: usize = places.parse().ok()?;
    (places <= 4).then_some((scale, places))
}

/// `value` under `format` (None: text only).
fn format_value(value: &Value, format: Option<&str>) -> Result<String, Problem> {
    let unknown = |name: &str| {
        Problem::new(
            format!("unknown format `{name}`"),
            "use pct0–pct3, dec0–dec4, int or text".into(),
        )
    };
    match (format, value) {
        (None | Some("text"), Value::Text(text)) => Ok(text.clone()),
        (None, Value::Number(x)) => Err(Problem::new(
            format!("the number {x} has no format"),
            "add one: |pct1, |dec3, |int, …".into(),
        )),
        (Some("text"), Value::Number(x)) => Ok(format!("{x}")),
        (Some("int"), value) => Ok(group_digits(value.number()?.round() as i64)),
        (Some(name), value) => {
            let (scale, places) = number_format(name).ok_or_else(|| unknown(name))?;
            let x = value.number()? * if scale { 100.0 } else { 1.0 };
            let text = format!("{x:.places$}");
            // −0.0 and 0.0 read the same in prose.
            Ok(
                if text
                    .trim_start_matches('-')
                    .chars()
                    .all(|c| c == '0' || c == '.')
                {
                    text.trim_start_matches('-').to_owned()
                } else {
                    text
                },
            )
        }
    }
}

/// `190747` → `190 747`; four digits stay together (`3359`), as in SI style.
fn group_digits(n: i64) -> String {
    let digits = n.unsigned_abs().to_string();
    let sign = if n < 0 { "-" } else { "" };
    if digits.len() < 5 {
        return format!("{sign}{digits}");
    }
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(c);
    }
    format!("{sign}{out}")
}

impl Sources {
    /// The sources of a run: its summary and its tables (by stem, as their CSV holds them).
    pub fn of<'a>(
        summary: &impl serde::Serialize,
        tables: impl IntoIterator<Item = &'a super::table::Table>,
    ) -> serde_json::Result<Sources> {
        Ok(Sources {
            summary: serde_json::to_value(summary)?,
            tables: tables
                .into_iter()
                .map(|t| (t.stem.clone(), CsvTable::parse(&t.to_csv())))
                .collect(),
        })
    }

    /// The sources of a published run directory: `summary.json` and `tables/*.csv`.
    pub fn read(dir: &std::path::Path) -> std::io::Result<Sources> {
        let summary = std::fs::read_to_string(dir.join("summary.json"))?;
        let mut tables = BTreeMap::new();
        for entry in std::fs::read_dir(dir.join("tables"))? {
            let path = entry?.path();
            if path.extension().is_some_and(|e| e == "csv") {
                let stem = path.file_stem().unwrap_or_default().to_string_lossy();
                tables.insert(
                    stem.into_owned(),
                    CsvTable::parse(&std::fs::read_to_string(&path)?),
                );
            }
        }
        Ok(Sources {
            summary: serde_json::from_str(&summary)
                .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidData, e))?,
            tables,
        })
    }

    /// One term: a number literal, `summary:…` or `table:…`.
    fn term(&self, term: &str) -> Result<Value, Problem> {
        let term = term.trim();
        if let Ok(x) = term.parse::<f64>() {
            return Ok(Value::Number(x));
        }
        if let Some(path) = term.strip_prefix("summary:") {
            return self.summary_value(path);
        }
        if let Some(reference) = term.strip_prefix("table:") {
            return self.table_value(reference);
        }
        Err(Problem::new(
            format!("`{term}` is neither a number, summary:… nor table:…"),
            "write summary:PATH or table:STEM[:FILTERS]:COLUMN".into(),
        ))
    }

    fn summary_value(&self, path: &str) -> Result<Value, Problem> {
        let mut at = &self.summary;
        let mut walked = Vec::new();
        for key in path.split('.') {
            let parent = at;
            let next = match parent {
                Json::Object(map) => map.get(key),
                Json::Array(items) => key.parse::<usize>().ok().and_then(|i| items.get(i)),
                _ => None,
            };
            at = next.ok_or_else(|| {
                let here = if walked.is_empty() {
                    "summary.json".to_owned()
                } else {
                    format!("summary:{}", walked.join("."))
                };
                let help = match parent {
                    Json::Object(map) => format!(
                        "{here} has: {}",
                        map.keys().cloned().collect::<Vec<_>>().join(", ")
                    ),
                    Json::Array(items) => format!("{here} has indices 0..{}", items.len()),
                    other => format!("{here} is {other}, with nothing inside"),
                };
                Problem::new(format!("summary.json has no `{path}`"), help)
            })?;
            walked.push(key);
        }
        match at {
            Json::Number(n) => Ok(Value::Number(n.as_f64().unwrap_or(f64::NAN))),
            Json::String(s) => Ok(Value::Text(s.clone())),
            Json::Bool(b) => Ok(Value::Text(b.to_string())),
            Json::Null => Err(Problem::new(
                format!("summary:{path} is null in this run"),
                "quote a value the run has, or drop the sentence".into(),
            )),
            _ => Err(Problem::new(
                format!("summary:{path} is an object or a list, not a value"),
                "name one of its fields".into(),
            )),
        }
    }

    fn table_value(&self, reference: &str) -> Result<Value, Problem> {
        // The stem ends at the first colon and the column starts after the last, so a filter
        // value may hold colons (`stage=select: of which …`).
        let split = reference
            .split_once(':')
            .map(|(stem, rest)| match rest.rsplit_once(':') {
                Some((filters, column)) => (stem, filters, column),
                None => (stem, "", rest),
            });
        let Some((stem, filters, column)) = split else {
            return Err(Problem::new(
                format!("`table:{reference}` names no column"),
                "write table:STEM:COLUMN or table:STEM:FILTERS:COLUMN".into(),
            ));
        };
        let table = self.tables.get(stem).ok_or_else(|| {
            Problem::new(
                format!("no table `{stem}` in this run"),
                format!(
                    "use one of: {}",
                    self.tables.keys().cloned().collect::<Vec<_>>().join(", ")
                ),
            )
        })?;
        let mut rows: Vec<&Vec<String>> = table.rows.iter().collect();
        for filter in filters.split(',').filter(|f| !f.trim().is_empty()) {
            let (name, op, wanted) = split_comparison(filter, false).ok_or_else(|| {
                Problem::new(
                    format!("filter `{filter}` has no comparison"),
                    "write column=value (or !=, <, <=, >, >=)".into(),
                )
            })?;
            let index = table.column(name.trim())?;
            let other = match wanted.strip_prefix('@') {
                Some(other) => Some(table.column(other)?),
                None => None,
            };
            let mut kept = Vec::new();
            for row in rows {
                let cell = Value::Text(row[index].clone());
                let wanted = Value::Text(other.map_or(wanted.to_owned(), |o| row[o].clone()));
                if compare(&cell, op, &wanted)? {
                    kept.push(row);
                }
            }
            rows = kept;
        }
        let aggregate = ["min", "max", "sum", "mean"].iter().find_map(|f| {
            column
                .strip_prefix(f)
                .and_then(|rest| rest.strip_prefix('('))
                .and_then(|rest| rest.strip_suffix(')'))
                .map(|inner| (*f, inner))
        });
        if column == "count" {
            return Ok(Value::Number(rows.len() as f64));
        }
        if let Some((function, inner)) = aggregate {
            let index = table.column(inner)?;
            let values: Vec<f64> = rows
                .iter()
                .map(|row| Value::Text(row[index].clone()).number())
                .collect::<Result<_, _>>()?;
            if values.is_empty() {
                return Err(Problem::new(
                    format!("no row of `{stem}` passes `{filters}`"),
                    "loosen the filters".into(),
                ));
            }
            let sum: f64 = values.iter().sum();
            return Ok(Value::Number(match function {
                "min" => values.iter().copied().fold(f64::INFINITY, f64::min),
                "max" => values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                "sum" => sum,
                _ => sum / values.len() as f64,
            }));
        }
        let index = table.column(column)?;
        match rows.as_slice() {
            [row] => {
                let cell = &row[index];
                Ok(match cell.parse::<f64>() {
                    Ok(x) => Value::Number(x),
                    Err(_) => Value::Text(cell.clone()),
                })
            }
            _ => Err(Problem::new(
                format!("{} rows of `{stem}` pass `{filters}`, not one", rows.len()),
                format!(
                    "filter on a column that tells rows apart ({})",
                    table.header.join(", ")
                ),
            )),
        }
    }

    /// `a op b op c …`, left to right.
    fn expression(&self, expression: &str) -> Result<Value, Problem> {
        let mut rest = expression;
        let mut value: Option<Value> = None;
        let mut pending: Option<char> = None;
        loop {
            let next = [" + ", " - ", " * ", " / "]
                .iter()
                .filter_map(|op| rest.find(op).map(|at| (at, op.as_bytes()[1] as char)))
                .min_by_key(|(at, _)| *at);
            let (term, after) = match next {
                Some((at, _)) => (&rest[..at], Some(&rest[at + 3..])),
                None => (rest, None),
            };
            let term = self.term(term)?;
            value = Some(match (value, pending) {
                (None, _) => term,
                (Some(left), Some(op)) => {
                    let (a, b) = (left.number()?, term.number()?);
                    Value::Number(match op {
                        '+' => a + b,
                        '-' => a - b,
                        '*' => a * b,
                        _ => a / b,
                    })
                }
                (Some(_), None) => unreachable!("every later term follows an operator"),
            });
            match (next, after) {
                (Some((_, op)), Some(after)) => {
                    pending = Some(op);
                    rest = after;
                }
                _ => break,
            }
        }
        Ok(value.expect("the loop reads at least one term"))
    }

    /// `EXPR|FORMAT` as text.
    fn fill(&self, placeholder: &str) -> Result<String, Problem> {
        let (expression, format) = match placeholder.rsplit_once('|') {
            Some((expression, format)) => (expression, Some(format.trim())),
            None => (placeholder, None),
        };
        format_value(&self.expression(expression.trim())?, format)
    }

    /// `if A op B`'s truth.
    fn condition(&self, condition: &str) -> Result<bool, Problem> {
        let (left, op, right) = split_comparison(condition, true).ok_or_else(|| {
            Problem::new(
                format!("`if {condition}` compares nothing"),
                "write {{if A < B}} (or <=, >, >=, =, !=, spaces around it)".into(),
            )
        })?;
        compare(&self.expression(left)?, op, &self.expression(right)?)
    }

    /// The text with every placeholder filled and every conditional resolved; `file` names
    /// the text in errors.
    pub fn render(&self, file: &str, text: &str) -> Result<String, QuoteErrors> {
        self.render_from(file, text, 1)
    }

    /// As [`Sources::render`], for a text that starts at line `first_line` of `file`.
    pub fn render_from(
        &self,
        file: &str,
        text: &str,
        first_line: usize,
    ) -> Result<String, QuoteErrors> {
        let mut out = String::new();
        let mut errors = Vec::new();
        // (condition held, in the else branch) of the open `if`.
        let mut open: Option<(bool, bool)> = None;
        let mut rest = text;
        let line_of =
            |rest: &str| text[..text.len() - rest.len()].matches('\n').count() + first_line;
        let mut error = |rest: &str, placeholder: &str, p: Problem| {
            errors.push(QuoteError {
                file: file.to_owned(),
                line: line_of(rest),
                placeholder: placeholder.to_owned(),
                problem: p.problem,
                help: p.help,
            });
        };
        while let Some(start) = rest.find("{{") {
            let shown = open.is_none_or(|(held, in_else)| held != in_else);
            if shown {
                out.push_str(&rest[..start]);
            }
            let Some(length) = rest[start..].find("}}") else {
                error(
                    &rest[start..],
                    rest[start + 2..].lines().next().unwrap_or_default(),
                    Problem::new("`{{` is never closed".into(), "add `}}`".into()),
                );
                rest = "";
                break;
            };
            let placeholder = &rest[start + 2..start + length];
            let at = &rest[start..];
            let inner = placeholder.trim();
            if let Some(condition) = inner.strip_prefix("if ") {
                if open.is_some() {
                    error(
                        at,
                        placeholder,
                        Problem::new(
                            "an `if` inside an `if`".into(),
                            "close the first with {{end}}".into(),
                        ),
                    );
                }
                match self.condition(condition) {
                    Ok(held) => open = Some((held, false)),
                    Err(p) => {
                        error(at, placeholder, p);
                        open = Some((true, false));
                    }
                }
            } else if inner == "else" || inner == "end" {
                match (open, inner) {
                    (Some((held, false)), "else") => open = Some((held, true)),
                    (Some(_), "end") => open = None,
                    _ => error(
                        at,
                        placeholder,
                        Problem::new(
                            format!("`{inner}` without its `if`"),
                            "open it with {{if A < B}}, or remove it".into(),
                        ),
                    ),
                }
            } else {
                match self.fill(inner) {
                    Ok(filled) if shown => out.push_str(&filled),
                    Ok(_) => {}
                    Err(p) => error(at, placeholder, p),
                }
            }
            rest = &rest[start + length + 2..];
        }
        if open.is_some() {
            error(
                rest,
                "if",
                Problem::new("an `if` is never closed".into(), "add {{end}}".into()),
            );
        }
        out.push_str(rest);
        if errors.is_empty() {
            Ok(out)
        } else {
            Err(QuoteErrors(errors))
        }
    }
}

/// Opens a quoted number in a text that is not generated (the README):
/// `<!-- quote {{EXPR|FORMAT}} -->VALUE<!-- /quote -->`; VALUE is what readers see.
pub const QUOTE_OPEN: &str = "<!-- quote {{";
/// Closes it.
pub const QUOTE_CLOSE: &str = "<!-- /quote -->";

/// A quoted number that differs from the run.
#[derive(Debug, Clone, PartialEq)]
pub struct Stale {
    pub line: usize,
    pub placeholder: String,
    pub quoted: String,
    pub run: String,
}

impl Sources {
    /// `text` with every quoted value (see [`QUOTE_OPEN`]) replaced by the run's, and the
    /// quotes that differed; a quote the run cannot fill is an error.
    pub fn requote(&self, file: &str, text: &str) -> Result<(String, Vec<Stale>), QuoteErrors> {
        let (mut out, mut stale, mut errors) = (String::new(), Vec::new(), Vec::new());
        let mut rest = text;
        while let Some(start) = rest.find(QUOTE_OPEN) {
            let line = text[..text.len() - rest.len() + start]
                .matches('\n')
                .count()
                + 1;
            let after = &rest[start + QUOTE_OPEN.len() - 2..];
            let parsed = after.find("}} -->").and_then(|end| {
                let value_start = end + "}} -->".len();
                after[value_start..]
                    .find(QUOTE_CLOSE)
                    .map(|length| (end, value_start, value_start + length))
            });
            let Some((end, value_start, value_end)) = parsed else {
                errors.push(QuoteError {
                    file: file.to_owned(),
                    line,
                    placeholder: after.lines().next().unwrap_or_default().to_owned(),
                    problem: "a quote without `}} -->` or `<!-- /quote -->`".into(),
                    help: "write <!-- quote {{EXPR|FORMAT}} -->VALUE<!-- /quote -->".into(),
                });
                break;
            };
            let placeholder = &after[2..end];
            let quoted = &after[value_start..value_end];
            out.push_str(&rest[..start + QUOTE_OPEN.len() - 2 + value_start]);
            match self.render_from(file, &format!("{{{{{placeholder}}}}}"), line) {
                Ok(run) => {
                    if run != quoted {
                        stale.push(Stale {
                            line,
                            placeholder: placeholder.to_owned(),
                            quoted: quoted.to_owned(),
                            run: run.clone(),
                        });
                    }
                    out.push_str(&run);
                }
                Err(QuoteErrors(mut found)) => {
                    errors.append(&mut found);
                    out.push_str(quoted);
                }
            }
            rest = &after[value_end..];
        }
        out.push_str(rest);
        if errors.is_empty() {
            Ok((out, stale))
        } else {
            Err(QuoteErrors(errors))
        }
    }
}

/// `left op right`; with `spaced` the operator must have spaces around it (conditions, whose
/// operands contain filters), otherwise not (filters).
fn split_comparison(text: &str, spaced: bool) -> Option<(&str, &str, &str)> {
    // Two-character operators first, so `<=` is not read as `<`.
    for op in ["<=", ">=", "!=", "<", ">", "="] {
        let needle = if spaced {
            format!(" {op} ")
        } else {
            op.to_owned()
        };
        if let Some(at) = text.find(&needle) {
            return Some((&text[..at], op, &text[at + needle.len()..]));
        }
    }
    None
}

fn compare(left: &Value, op: &str, right: &Value) -> Result<bool, Problem> {
    if matches!(op, "=" | "!=") {
        let equal = match (left, right) {
            (Value::Text(a), Value::Text(b)) => {
                a == b || matches!((a.parse::<f64>(), b.parse::<f64>()), (Ok(x), Ok(y)) if x == y)
            }
            _ => left.number()? == right.number()?,
        };
        return Ok(equal == (op == "="));
    }
    let (a, b) = (left.number()?, right.number()?);
    Ok(match op {
        "<" => a < b,
        "<=" => a <= b,
        ">" => a > b,
        _ => a >= b,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sources() -> Sources {
        let mut tables = BTreeMap::new();
        tables.insert(
            "margins".to_owned(),
            CsvTable::parse(
                "run,groups,margin,repeats_auc_sd\nWith rangefinders,14 → 13,0.0006,0.0005\nWith rangefinders,13 → 12,0.0001,0.0005\n\"a, b\",4 → 3,0.002,0.0006\n",
            ),
        );
        tables.insert(
            "timings".to_owned(),
            CsvTable::parse("stage,s\nselect,1920\nselect: of which seeds 1–4,1223.4\n"),
        );
        Sources {
            summary: serde_json::json!({
                "attempts": { "simulated": 190747, "analysed": 126331 },
                "reduced": { "all_groups": { "accuracy": { "mean": 0.95870, "sd": 0.00099 } } },
                "confusion": [[{ "mean": 0.8854 }]],
                "external": null,
            }),
            tables,
        }
    }

    #[test]
    fn fills_summary_values_tables_and_arithmetic() {
        let s = sources();
        let text = "{{summary:attempts.simulated|int}} attempts, {{summary:attempts.analysed|int}} recorded ({{summary:attempts.analysed / summary:attempts.simulated|pct1}} %); {{summary:reduced.all_groups.accuracy.mean|pct1}} ± {{summary:reduced.all_groups.accuracy.sd|pct1}} %; good {{summary:confusion.0.0.mean|pct1}} %.";
        assert_eq!(
            s.render("d.md", text).unwrap(),
            "190 747 attempts, 126 331 recorded (66.2 %); 95.9 ± 0.1 %; good 88.5 %."
        );
        assert_eq!(
            s.render("d.md", "{{table:margins:groups=14 → 13:margin|dec4}}")
                .unwrap(),
            "0.0006"
        );
        assert_eq!(
            s.render(
                "d.md",
                "{{table:margins:groups>5,margin>@repeats_auc_sd:count|int}} of {{table:margins:groups>5:count|int}}; max {{table:margins:max(margin)|dec3}}; {{table:margins:groups<5:run}}; {{table:timings:stage=select: of which seeds 1–4:s|dec0}}"
            )
            .unwrap(),
            "1 of 2; max 0.002; a, b; 1223"
        );
    }

    #[test]
    fn conditionals_keep_the_true_branch() {
        let s = sources();
        let text = "Margins {{if table:margins:groups>5,margin>@repeats_auc_sd:count = 0}}all below{{else}}not all below{{end}} the sd; {{if 2 < 1}}no{{end}}yes.";
        assert_eq!(
            s.render("d.md", text).unwrap(),
            "Margins not all below the sd; yes."
        );
    }

    #[test]
    fn unknown_references_are_located_errors_with_a_fix() {
        let s = sources();
        let text = "ok\n{{summary:attempts.simulatd|int}} and {{table:margin:count|int}}\n{{summary:external.rows|int}} {{summary:attempts.simulated}} {{if 1 < 2}}";
        let errors = s.render("experiments/x.md", text).unwrap_err().0;
        assert_eq!(errors.len(), 5, "{errors:?}");
        assert_eq!(errors[0].line, 2);
        assert!(errors[0].to_string().starts_with(
            "experiments/x.md:2: {{summary:attempts.simulatd|int}}: summary.json has no `attempts.simulatd`"
        ));
        assert!(
            errors[0].help.contains("analysed, simulated"),
            "{}",
            errors[0].help
        );
        assert!(errors[1].help.contains("margins"));
        assert_eq!(errors[2].line, 3);
        assert!(
            errors[2].help.contains("summary:external is null"),
            "{}",
            errors[2].help
        );
        assert!(errors[3].problem.contains("no format"));
        assert!(errors[4].problem.contains("never closed"));
        assert!(
            s.render("x", "{{table:margins:run=With rangefinders:margin|dec4}}")
                .unwrap_err()
                .0[0]
                .problem
                .contains("2 rows")
        );
    }

    #[test]
    fn quotes_are_checked_and_refreshed_in_place() {
        let s = sources();
        let text = "Ran <!-- quote {{summary:attempts.simulated|int}} -->135 000<!-- /quote --> attempts, `<!-- quote … -->` markers,\nkept <!-- quote {{summary:attempts.analysed|int}} -->126 331<!-- /quote -->.";
        let (fresh, stale) = s.requote("README.md", text).unwrap();
        assert_eq!(
            fresh,
            "Ran <!-- quote {{summary:attempts.simulated|int}} -->190 747<!-- /quote --> attempts, `<!-- quote … -->` markers,\nkept <!-- quote {{summary:attempts.analysed|int}} -->126 331<!-- /quote -->."
        );
        assert_eq!(stale.len(), 1);
        assert_eq!((stale[0].line, stale[0].quoted.as_str()), (1, "135 000"));
        assert_eq!(s.requote("README.md", &fresh).unwrap().1, vec![]);
        let errors = s
            .requote(
                "README.md",
                "a\n<!-- quote {{summary:nope|int}} -->1<!-- /quote -->",
            )
            .unwrap_err();
        assert_eq!(errors.0[0].line, 2);
    }

    #[test]
    fn digits_group_from_five_and_zero_loses_its_sign() {
        assert_eq!(group_digits(3359), "3359");
        assert_eq!(group_digits(67500), "67 500");
        assert_eq!(group_digits(1234567), "1 234 567");
        assert_eq!(
            format_value(&Value::Number(-0.00001), Some("pct1")).unwrap(),
            "0.0"
        );
    }

    #[test]
    fn csv_round_trips_quotes_and_commas() {
        let t = CsvTable::parse("a,b\n\"x, \"\"y\"\"\",2\n");
        assert_eq!(t.header, ["a", "b"]);
        assert_eq!(t.rows, vec![vec!["x, \"y\"".to_owned(), "2".to_owned()]]);
    }
}
