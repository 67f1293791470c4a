//! What a subcommand reports when it fails: a message for stderr and an exit code.

use std::path::Path;

use bondgraph::Error;

/// A failed command.
#[derive(Debug)]
pub struct Failure {
    pub message: String,
    pub code: u8,
}

impl Failure {
    /// Bad input: exit code 1.
    pub fn input(message: String) -> Self {
        Failure { message, code: 1 }
    }

    /// An end with nothing to say (a reader that closed the pipe).
    pub fn quiet(code: u8) -> Self {
        Failure {
            message: String::new(),
            code,
        }
    }

    /// A solver failure: exit code 3.
    pub fn solver(message: String) -> Self {
        Failure { message, code: 3 }
    }

    /// A model error, rendered as `file:line:column: message` with the line and a
    /// caret under the column when the error knows its position.
    pub fn model(path: &Path, text: &str, error: Error) -> Self {
        let shown = path.display();
        let (line, column, inner) = match &error {
            Error::Ron {
                line,
                column,
                message,
            } => (*line, *column, message.clone()),
            Error::At {
                line,
                column,
                error,
            } => (*line, *column, error.to_string()),
            other => return Failure::input(format!("{shown}: error: {other}")),
        };
        Failure::at(path, text, line, column, &inner)
    }

    /// Bad input at a place in a file: `file:line:column: message`, the line and
    /// a caret under the column.
    pub fn at(path: &Path, text: &str, line: usize, column: usize, message: &str) -> Self {
        let shown = path.display();
        let source_line = text.lines().nth(line.saturating_sub(1)).unwrap_or("");
        let (excerpt, caret) = excerpt(source_line, column);
        let gutter = line.to_string().len();
        Failure::input(format!(
            "{shown}:{line}:{column}: error: {message}\n{pad} |\n{line} | {excerpt}\n{pad} | {caret}",
            pad = " ".repeat(gutter)
        ))
    }
}

/// Characters of a source line shown on each side of the column: a line of
/// megabytes is shown as a window around the error, not whole.
const WINDOW: usize = 60;

/// The part of `line` shown around the 1-based character `column`, and the
/// caret line under it. The caret's padding repeats the tabs of the shown text
/// so that it lands under the column however a terminal expands them.
fn excerpt(line: &str, column: usize) -> (String, String) {
    let at = column.saturating_sub(1);
    let first = at.saturating_sub(WINDOW);
    let mut shown: String = line.chars().skip(first).take(at - first + WINDOW).collect();
    let cut_before = first > 0;
    let cut_after = line.chars().nth(at + WINDOW).is_some();
    let pad: String = shown
        .chars()
        .chain(std::iter::repeat(' '))
        .take(at - first)
        .map(|c| if c == '\t' { '\t' } else { ' ' })
        .collect();
    let mut caret = format!("{pad}^");
    if cut_before {
        shown.insert_str(0, "...");
        caret.insert_str(0, "   ");
    }
    if cut_after {
        shown.push_str("...");
    }
    (shown, caret)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The character under the caret, read back by the caret's width with tabs
    /// kept as tabs: what a terminal shows in the same column.
    fn under_caret(shown: &str, caret: &str) -> Option<char> {
        shown.chars().nth(caret.chars().count() - 1)
    }

    #[test]
    fn the_caret_is_under_the_column_on_lines_with_tabs() {
        let line = "\t\tkind:\tR(zz),";
        let column = line.chars().position(|c| c == 'z').unwrap() + 1;
        let (shown, caret) = excerpt(line, column);
        assert_eq!(shown, line);
        assert_eq!(caret, "\t\t     \t  ^");
        assert_eq!(under_caret(&shown, &caret), Some('z'));
    }

    #[test]
    fn a_long_line_is_shown_as_a_window_around_the_column() {
        let line = format!("{}@{}", "a".repeat(5_000_000), "b".repeat(5_000_000));
        let (shown, caret) = excerpt(&line, 5_000_001);
        assert!(shown.len() < 3 * WINDOW, "{} bytes shown", shown.len());
        assert!(shown.starts_with("...") && shown.ends_with("..."));
        assert_eq!(under_caret(&shown, &caret), Some('@'));
    }

    #[test]
    fn a_column_past_the_end_points_after_the_last_character() {
        let (shown, caret) = excerpt("ab", 3);
        assert_eq!((shown.as_str(), caret.as_str()), ("ab", "  ^"));
        let (shown, caret) = excerpt("", 4);
        assert_eq!((shown.as_str(), caret.as_str()), ("", "   ^"));
    }
}
