//! Where each record of a CSV file starts, as an editor counts lines (from 1, the header on
//! line 1): messages about a supplied table can then name the line to go to, which differs
//! from the row number when a quoted cell spans lines or blank lines are skipped.

use std::path::Path;

/// The line each data record (after the header) starts on, in order; `None` for a file that is
/// not a readable CSV. Blank lines hold no record (the CSV reader skips them); a newline inside
/// double quotes belongs to the cell.
pub fn record_lines(path: &Path) -> Option<Vec<usize>> {
    if path.extension().and_then(|e| e.to_str()) != Some("csv") {
        return None;
    }
    let bytes = std::fs::read(path).ok()?;
    let mut starts = Vec::new();
    let mut line = 1;
    let mut quoted = false;
    let mut at_line_start = true;
    for &byte in &bytes {
        if at_line_start && !quoted && byte != b'\n' && byte != b'\r' {
            starts.push(line);
            at_line_start = false;
        }
        match byte {
            b'"' => quoted = !quoted,
            b'\n' => {
                line += 1;
                if !quoted {
                    at_line_start = true;
                }
            }
            _ => {}
        }
    }
    // The first record is the header.
    Some(starts.into_iter().skip(1).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn records_start_where_an_editor_shows_them() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.csv");
        std::fs::write(&path, "a,b\n1,2\n\n3,\"x\ny\"\r\n4,5\n").unwrap();
        assert_eq!(record_lines(&path).unwrap(), [2, 4, 6]);
        assert_eq!(record_lines(&dir.path().join("t.parquet")), None);
    }
}
