//! The results table: one row per point, its cells as text.
//!
//! Cells are kept as the text the CSV file holds (numbers in Rust's shortest form
//! that reads back to the same bits, an empty cell for a metric a run does not
//! have), so a table read back from its file is equal to the one written, and
//! shards compare and merge cell by cell. The Parquet writer gives each column
//! its type from this text.

use std::path::Path;

use crate::error::{Error, Result};

/// A table: named columns, rows of text cells, the first column the point.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Table {
    /// Column names.
    pub columns: Vec<String>,
    /// Rows, each as long as `columns`.
    pub rows: Vec<Vec<String>>,
}

/// The name of the first column, the point's number.
pub const POINT: &str = "point";

impl Table {
    /// An empty table with these columns.
    pub fn new(columns: Vec<String>) -> Table {
        Table {
            columns,
            rows: Vec::new(),
        }
    }

    /// The index of a column.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// The point of a row (its first cell).
    pub fn point(row: &[String]) -> Option<usize> {
        row.first()?.parse().ok()
    }

    /// Sorts the rows by point.
    pub fn sort(&mut self) {
        self.rows.sort_by_key(|r| Table::point(r));
    }

    /// The header line, with its newline.
    pub fn header(&self) -> String {
        csv_line(&self.columns)
    }

    /// The whole table as CSV.
    pub fn to_csv(&self) -> String {
        let mut text = self.header();
        for row in &self.rows {
            text.push_str(&csv_line(row));
        }
        text
    }

    /// Reads a table from CSV text (`path` for messages). A last line without
    /// its newline is a row cut off by an interrupted run, and is left out.
    ///
    /// # Errors
    /// [`Error::Table`] for a file without a header, a row of the wrong length or
    /// a bad point number.
    pub fn from_csv(text: &str, path: &Path) -> Result<Table> {
        let bad = |line: usize, message: String| Error::Table {
            path: path.to_path_buf(),
            line,
            message,
        };
        let mut records = records(text);
        if records.is_empty() {
            return Err(bad(1, "no header".to_string()));
        }
        let (_, columns) = records.remove(0);
        if columns.first().map(String::as_str) != Some(POINT) {
            return Err(bad(1, format!("the first column must be `{POINT}`")));
        }
        let mut table = Table::new(columns);
        for (line, row) in records {
            if row.len() != table.columns.len() {
                return Err(bad(
                    line,
                    format!(
                        "{} cells where the header has {}",
                        row.len(),
                        table.columns.len()
                    ),
                ));
            }
            if Table::point(&row).is_none() {
                return Err(bad(line, format!("`{}` is not a point number", row[0])));
            }
            table.rows.push(row);
        }
        Ok(table)
    }

    /// Reads a table from a CSV file.
    ///
    /// # Errors
    /// [`Error::Read`], or as [`Table::from_csv`].
    pub fn read(path: &Path) -> Result<Table> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::Read {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        Table::from_csv(&text, path)
    }
}

/// One CSV line: cells quoted where they hold a comma, quote or line break.
pub fn csv_line(cells: &[String]) -> String {
    let mut line = String::new();
    for (i, cell) in cells.iter().enumerate() {
        if i > 0 {
            line.push(',');
        }
        if cell.contains([',', '"', '\n', '\r']) {
            line.push('"');
            line.push_str(&cell.replace('"', "\"\""));
            line.push('"');
        } else {
            line.push_str(cell);
        }
    }
    line.push('\n');
    line
}

/// The complete records of CSV text with the line each starts on; an unfinished
/// last record (no newline after it, or a quote still open) is dropped.
fn records(text: &str) -> Vec<(usize, Vec<String>)> {
    let mut out = Vec::new();
    let (mut cells, mut cell) = (Vec::new(), String::new());
    let (mut quoted, mut line, mut start) = (false, 1, 1);
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                chars.next();
                cell.push('"');
            }
            (true, '"') => quoted = false,
            (false, '"') if cell.is_empty() => quoted = true,
            (false, ',') => cells.push(std::mem::take(&mut cell)),
            (false, '\n') => {
                cells.push(std::mem::take(&mut cell));
                let row = std::mem::take(&mut cells);
                // A blank line is no record.
                if !(row.len() == 1 && row[0].is_empty()) {
                    out.push((start, row));
                }
                line += 1;
                start = line;
            }
            (false, '\r') if chars.peek() == Some(&'\n') => {}
            (_, c) => {
                if c == '\n' {
                    line += 1;
                }
                cell.push(c);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::Table;
    use std::path::Path;

    fn table(rows: &[&[&str]]) -> Table {
        let text = |r: &[&str]| r.iter().map(|c| c.to_string()).collect::<Vec<_>>();
        Table {
            columns: text(&["point", "friction", "status", "message"]),
            rows: rows.iter().map(|r| text(r)).collect(),
        }
    }

    #[test]
    fn csv_reads_back_to_the_same_cells() {
        let t = table(&[
            &["0", "0.5", "ok", ""],
            &[
                "1",
                "(3.5, 3.5)",
                "solver failure",
                "at t = 2: \"step\" too small,\nstop",
            ],
        ]);
        let csv = t.to_csv();
        assert_eq!(
            csv.lines().nth(2).unwrap(),
            "1,\"(3.5, 3.5)\",solver failure,\"at t = 2: \"\"step\"\" too small,"
        );
        assert_eq!(Table::from_csv(&csv, Path::new("r.csv")).unwrap(), t);
    }

    #[test]
    fn a_cut_off_last_row_is_left_out() {
        let full = table(&[&["0", "0.5", "ok", ""], &["1", "2", "ok", ""]]).to_csv();
        let cut = &full[..full.len() - 4];
        let read = Table::from_csv(cut, Path::new("r.csv")).unwrap();
        assert_eq!(read, table(&[&["0", "0.5", "ok", ""]]));
        // Cut inside a quoted message that spans lines.
        let quoted = table(&[&["0", "0.5", "ok", ""], &["1", "2", "invalid", "a,\nb"]]).to_csv();
        let cut = &quoted[..quoted.len() - 3];
        assert_eq!(Table::from_csv(cut, Path::new("r.csv")).unwrap(), read);
    }

    #[test]
    fn malformed_tables_say_where() {
        let e = Table::from_csv("point,a\n0,1\n1\n", Path::new("r.csv")).unwrap_err();
        assert_eq!(e.to_string(), "r.csv:3: 1 cells where the header has 2");
        let e = Table::from_csv("point,a\nx,1\n", Path::new("r.csv")).unwrap_err();
        assert_eq!(e.to_string(), "r.csv:2: `x` is not a point number");
        let e = Table::from_csv("a,point\n", Path::new("r.csv")).unwrap_err();
        assert!(e.to_string().contains("first column must be `point`"));
    }
}
