//! Writing what a command prints. A closed pipe (`bondkit simulate … | head`) is
//! an ordinary end of the output, and a full disk an ordinary error: neither
//! panics, as `print!` would.

use std::io::{ErrorKind, Write};
use std::path::{Path, PathBuf};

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

/// Refuses a run whose outputs would overwrite one of its inputs or each other
/// (`simulate m.ron --out m.ron`), before anything is written. Paths are
/// compared as the files they name, so `./m.ron` and `m.ron` are one file.
pub fn distinct_files(inputs: &[&Path], outputs: &[(&str, &Path)]) -> Result<(), Failure> {
    let inputs: Vec<(PathBuf, &Path)> = inputs.iter().map(|p| (identity(p), *p)).collect();
    let mut seen: Vec<(PathBuf, &str)> = Vec::with_capacity(outputs.len());
    for &(flag, path) in outputs {
        let id = identity(path);
        if let Some((_, input)) = inputs.iter().find(|(i, _)| *i == id) {
            return Err(Failure::input(format!(
                "{flag} {}: that is the input file `{}`; refusing to overwrite it",
                path.display(),
                input.display()
            )));
        }
        if let Some((_, other)) = seen.iter().find(|(o, _)| *o == id) {
            return Err(Failure::input(format!(
                "{flag} {}: {other} writes that file already; give each output its own",
                path.display()
            )));
        }
        seen.push((id, flag));
    }
    Ok(())
}

/// The file a path names: its canonical form, or for a file not there yet,
/// its folder's canonical form joined with its name.
fn identity(path: &Path) -> PathBuf {
    if let Ok(p) = path.canonicalize() {
        return p;
    }
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    match (folder.canonicalize(), path.file_name()) {
        (Ok(f), Some(name)) => f.join(name),
        _ => path.to_path_buf(),
    }
}

/// The files of folder `dir` that are not among `written`, by name, sorted:
/// what an earlier run left there beside this run's outputs. Subfolders and
/// an unreadable folder count as nothing left.
pub fn left_from_earlier(dir: &Path, written: &[PathBuf]) -> Vec<String> {
    let ours: Vec<PathBuf> = written.iter().map(|p| identity(p)).collect();
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut names: Vec<String> = entries
        .filter_map(Result::ok)
        .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
        .filter(|e| !ours.contains(&identity(&e.path())))
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// Tells on standard error that folder `dir` also holds the files `left` (its
/// own names, as [`left_from_earlier`] gives them), which this run did not write
/// and left alone; nothing when there are none.
pub fn note_left_from_earlier(dir: &Path, left: &[String]) {
    if left.is_empty() {
        return;
    }
    let shown = match left.len() {
        n if n > 5 => format!("{} and {} more", left[..5].join(", "), n - 5),
        _ => left.join(", "),
    };
    stderr(&format!(
        "note: {} also holds {shown}, which this run did not write (from an earlier run?)",
        dir.display()
    ));
}
