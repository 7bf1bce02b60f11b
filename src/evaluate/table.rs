//! A small table model rendered two ways: Markdown for people (numbers rounded, `mean ± sd`)
//! and CSV for programs (full precision, a mean and an sd column per summary).

use std::fmt::Write as _;

use crate::stats::MeanSd;

/// How a number is shown in Markdown (CSV always gets full precision).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Format {
    /// A fraction in [0, 1] shown as a percentage with one decimal: `96.2 %`.
    Percent,
    /// A plain number with this many decimals.
    Decimals(usize),
}

impl Format {
    fn show(self, value: f64) -> String {
        match self {
            Format::Percent => format!("{:.1} %", value * 100.0),
            Format::Decimals(places) => format!("{value:.places$}"),
        }
    }

    fn show_mean_sd(self, value: MeanSd) -> String {
        match self {
            Format::Percent => format!("{:.1} ± {:.1} %", value.mean * 100.0, value.sd * 100.0),
            Format::Decimals(places) => format!("{:.places$} ± {:.places$}", value.mean, value.sd),
        }
    }
}

/// One cell.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    Text(String),
    Integer(u64),
    Number(f64, Format),
    Summary(MeanSd, Format),
    /// No value (e.g. the paper gives none for this row).
    Empty,
}

impl Cell {
    pub fn text(text: impl Into<String>) -> Cell {
        Cell::Text(text.into())
    }

    /// A summary, or an empty cell when there were no values.
    pub fn summary(value: Option<MeanSd>, format: Format) -> Cell {
        value.map_or(Cell::Empty, |value| Cell::Summary(value, format))
    }

    /// The cell as Markdown text.
    pub fn markdown(&self) -> String {
        match self {
            Cell::Text(text) => text.replace('|', "\\|"),
            Cell::Integer(value) => value.to_string(),
            Cell::Number(value, format) => format.show(*value),
            Cell::Summary(value, format) => format.show_mean_sd(*value),
            Cell::Empty => "–".to_owned(),
        }
    }

    /// CSV fields: a summary column takes two (mean, sd), so a single value there gets an
    /// empty sd and the columns stay aligned.
    fn csv(&self, summary_column: bool) -> Vec<String> {
        let number = |value: f64| format!("{value}");
        let mut fields = match self {
            Cell::Text(text) => vec![csv_quote(text)],
            Cell::Integer(value) => vec![value.to_string()],
            Cell::Number(value, _) => vec![number(*value)],
            Cell::Summary(value, _) => vec![number(value.mean), number(value.sd)],
            Cell::Empty => vec![String::new()],
        };
        if summary_column && fields.len() == 1 {
            fields.push(String::new());
        }
        fields
    }
}

fn csv_quote(text: &str) -> String {
    if text.contains([',', '"', '\n']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_owned()
    }
}

/// A column: its Markdown heading and its CSV name (snake_case; a summary column becomes
/// `<name>_mean`, `<name>_sd`).
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    pub heading: String,
    pub csv_name: String,
    pub summary: bool,
}

impl Column {
    pub fn new(heading: &str, csv_name: &str) -> Column {
        Column {
            heading: heading.to_owned(),
            csv_name: csv_name.to_owned(),
            summary: false,
        }
    }

    /// A column of `mean ± sd` cells.
    pub fn summary(heading: &str, csv_name: &str) -> Column {
        Column {
            summary: true,
            ..Column::new(heading, csv_name)
        }
    }
}

/// A titled table; `stem` names its files (`tables/<stem>.md`, `tables/<stem>.csv`).
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub stem: String,
    pub title: String,
    /// Shown under the table in Markdown (what the numbers are, how they were chosen).
    pub note: String,
    pub columns: Vec<Column>,
    pub rows: Vec<Vec<Cell>>,
}

impl Table {
    /// The table as a Markdown section body: title in bold, the table, the note.
    pub fn to_markdown(&self) -> String {
        let mut out = format!("**{}**\n\n", self.title);
        let headings: Vec<&str> = self.columns.iter().map(|c| c.heading.as_str()).collect();
        let _ = writeln!(out, "| {} |", headings.join(" | "));
        let _ = writeln!(out, "|{}", "---|".repeat(self.columns.len()));
        for row in &self.rows {
            let cells: Vec<String> = row.iter().map(Cell::markdown).collect();
            let _ = writeln!(out, "| {} |", cells.join(" | "));
        }
        if !self.note.is_empty() {
            let _ = write!(out, "\n{}\n", self.note);
        }
        out
    }

    /// The table as CSV with a header line.
    pub fn to_csv(&self) -> String {
        let header: Vec<String> = self
            .columns
            .iter()
            .flat_map(|c| {
                if c.summary {
                    vec![format!("{}_mean", c.csv_name), format!("{}_sd", c.csv_name)]
                } else {
                    vec![c.csv_name.clone()]
                }
            })
            .collect();
        let mut out = header.join(",") + "\n";
        for row in &self.rows {
            let fields: Vec<String> = row
                .iter()
                .zip(&self.columns)
                .flat_map(|(cell, column)| cell.csv(column.summary))
                .collect();
            out += &fields.join(",");
            out.push('\n');
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example() -> Table {
        Table {
            stem: "example".into(),
            title: "Example".into(),
            note: "A note.".into(),
            columns: vec![
                Column::new("Groups", "groups"),
                Column::summary("Accuracy", "accuracy"),
                Column::new("Paper", "paper"),
            ],
            rows: vec![
                vec![
                    Cell::text("obj_pos, obj_size"),
                    Cell::summary(MeanSd::of([0.96, 0.97]), Format::Percent),
                    Cell::Number(0.962, Format::Percent),
                ],
                vec![Cell::text("a|b"), Cell::Empty, Cell::Empty],
            ],
        }
    }

    #[test]
    fn markdown_rounds_and_escapes() {
        let markdown = example().to_markdown();
        assert!(
            markdown.contains("| obj_pos, obj_size | 96.5 ± 0.7 % | 96.2 % |"),
            "{markdown}"
        );
        assert!(markdown.contains("| a\\|b | – | – |"), "{markdown}");
        assert!(
            markdown.starts_with("**Example**\n\n| Groups | Accuracy | Paper |\n|---|---|---|\n")
        );
    }

    #[test]
    fn csv_splits_summaries_and_quotes_commas() {
        let csv = example().to_csv();
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], "groups,accuracy_mean,accuracy_sd,paper");
        assert!(
            lines[1].starts_with("\"obj_pos, obj_size\",0.965,"),
            "{csv}"
        );
        assert!(lines[1].ends_with(",0.962"), "{csv}");
        assert_eq!(lines[2], "a|b,,,");
        // A single number in a summary column keeps the later columns in place.
        let mut single = example();
        single.rows[1][1] = Cell::Number(0.24, Format::Percent);
        assert_eq!(single.to_csv().lines().nth(2), Some("a|b,0.24,,"));
    }
}
