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
        let gutter = line.to_string().len();
        let caret = format!("{}^", " ".repeat(column.saturating_sub(1)));
        Failure::input(format!(
            "{shown}:{line}:{column}: error: {message}\n{pad} |\n{line} | {source_line}\n{pad} | {caret}",
            pad = " ".repeat(gutter)
        ))
    }
}
