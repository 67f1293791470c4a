//! Writing what a command prints. A closed pipe (`bondkit simulate … | head`) is
//! an ordinary end of the output, and a full disk an ordinary error: neither
//! panics, as `print!` would.

use std::io::{ErrorKind, Write};

use crate::failure::Failure;

/// The exit code of a program whose reader went away, as other Unix tools give
/// it (128 + SIGPIPE).
pub const CLOSED_PIPE: u8 = 141;

/// Writes `text` to standard output. A reader that closed the pipe ends the
/// program quietly with [`CLOSED_PIPE`]; any other write error is a failure
/// (exit 1) with its message.
pub fn stdout(text: &str) -> Result<(), Failure> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == ErrorKind::BrokenPipe => Err(Failure::quiet(CLOSED_PIPE)),
        Err(e) => Err(Failure::input(format!(
            "cannot write to standard output: {e}"
        ))),
    }
}

/// Writes `text` and a newline to standard error, where messages go. When even
/// that fails there is nobody left to tell, so the error is dropped.
pub fn stderr(text: &str) {
    let mut err = std::io::stderr().lock();
    let _ = writeln!(err, "{text}");
}
