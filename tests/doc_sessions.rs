//! Every terminal session shown in the README and in `docs/` is run, and its
//! output must match what the page shows, so the pages cannot drift from the
//! program.
//!
//! A session is a fenced block marked `console`. Each line starting with `$ `
//! is a command (a trailing `# comment` is ignored; `> FILE` sends standard
//! output to a file); the lines after it, up to the next command, are its
//! output: standard output, then standard error. In the shown output, a line
//! `...` stands for any number of lines, `[..]` within a line for any text,
//! and a last line `[exit N]` for a non-zero exit code (without it the command
//! must succeed). Commands run in a fresh folder that sees the repository's
//! `examples/` and `scenarios/`, so the files they write land there.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The pages whose sessions are checked.
const PAGES: [&str; 7] = [
    "README.md",
    "docs/tutorial.md",
    "docs/cli.md",
    "docs/model-format.md",
    "docs/scenario-format.md",
    "docs/paper-reproduction.md",
    "docs/sweeps.md",
];

/// One command of a session and the output shown for it.
struct Step {
    page: &'static str,
    line: usize,
    command: String,
    shown: Vec<String>,
}

fn sessions(page: &'static str, text: &str) -> Vec<Step> {
    let mut steps: Vec<Step> = Vec::new();
    // The indent of the open `console` block (blocks may sit in list items).
    let mut indent: Option<usize> = None;
    for (i, line) in text.lines().enumerate() {
        let trimmed = line.trim_start();
        if trimmed.starts_with("```") {
            indent = match indent {
                None if trimmed.trim_end() == "```console" => Some(line.len() - trimmed.len()),
                _ => None,
            };
            continue;
        }
        let Some(indent) = indent else {
            continue;
        };
        let line = line.get(indent..).unwrap_or("");
        match line.strip_prefix("$ ") {
            Some(command) => steps.push(Step {
                page,
                line: i + 1,
                command: command.to_string(),
                shown: Vec::new(),
            }),
            None => match steps.last_mut() {
                Some(step) => step.shown.push(line.to_string()),
                None => panic!("{page}:{}: a session must start with a command", i + 1),
            },
        }
    }
    steps
}

/// True when `line` matches `pattern`, where `[..]` stands for any text.
fn line_matches(pattern: &str, line: &str) -> bool {
    let mut parts = pattern.split("[..]");
    let first = parts.next().unwrap_or("");
    let Some(mut rest) = line.strip_prefix(first) else {
        return false;
    };
    let parts: Vec<&str> = parts.collect();
    for (k, part) in parts.iter().enumerate() {
        if k + 1 == parts.len() {
            return rest.ends_with(part);
        }
        match rest.find(part) {
            Some(at) => rest = &rest[at + part.len()..],
            None => return false,
        }
    }
    rest.is_empty()
}

/// True when the lines match the shown lines, `...` standing for any run of
/// lines.
fn lines_match(shown: &[String], actual: &[&str]) -> bool {
    match shown.split_first() {
        None => actual.is_empty(),
        Some((first, rest)) if first == "..." => {
            (0..=actual.len()).any(|skip| lines_match(rest, &actual[skip..]))
        }
        Some((first, rest)) => actual
            .split_first()
            .is_some_and(|(line, more)| line_matches(first, line) && lines_match(rest, more)),
    }
}

/// A fresh folder that sees the repository's example models and scenarios.
fn workspace() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::temp_dir().join(format!("bondkit-doc-sessions-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for shared in ["examples", "scenarios"] {
        std::os::unix::fs::symlink(root.join(shared), dir.join(shared)).unwrap();
    }
    dir
}

fn run(step: &Step, dir: &Path) -> Result<(), String> {
    let command = step.command.split(" #").next().unwrap_or("").trim();
    let (command, into) = match command.split_once(" > ") {
        Some((c, file)) => (c.trim(), Some(file.trim())),
        None => (command, None),
    };
    let mut words = command.split_whitespace();
    if words.next() != Some("bondkit") {
        return Err(format!("`{command}` does not run bondkit"));
    }
    let output = Command::new(env!("CARGO_BIN_EXE_bondkit"))
        .args(words)
        .current_dir(dir)
        .output()
        .map_err(|e| format!("cannot run bondkit: {e}"))?;
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    let mut actual = String::new();
    match into {
        Some(file) => std::fs::write(dir.join(file), stdout.as_bytes()).unwrap(),
        None => actual.push_str(&stdout),
    }
    actual.push_str(&stderr);
    let mut lines: Vec<&str> = actual.lines().collect();
    let code = output.status.code().unwrap_or(-1);
    let exit = format!("[exit {code}]");
    if code != 0 {
        lines.push(&exit);
    }
    if lines_match(&step.shown, &lines) {
        Ok(())
    } else {
        Err(format!(
            "the output differs from the page.\n--- shown\n{}\n--- actual\n{}",
            step.shown.join("\n"),
            lines.join("\n")
        ))
    }
}

#[test]
fn every_documented_session_gives_the_output_shown() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = workspace();
    let mut failures = Vec::new();
    let mut count = 0;
    for page in PAGES {
        let text = std::fs::read_to_string(root.join(page)).unwrap();
        for step in sessions(page, &text) {
            count += 1;
            if let Err(why) = run(&step, &dir) {
                failures.push(format!(
                    "{}:{}: `{}`: {why}",
                    step.page, step.line, step.command
                ));
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(count >= 10, "only {count} documented commands found");
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn the_matcher_skips_lines_only_where_the_page_says_so() {
    let shown: Vec<String> = ["a", "...", "c [..] e", "[exit 1]"]
        .map(String::from)
        .to_vec();
    assert!(lines_match(&shown, &["a", "b", "b", "c d e", "[exit 1]"]));
    assert!(lines_match(&shown, &["a", "c  e", "[exit 1]"]));
    assert!(!lines_match(&shown, &["a", "b", "c d e"]), "the exit code");
    assert!(
        !lines_match(&shown, &["x", "c d e", "[exit 1]"]),
        "the first line"
    );
    let exact: Vec<String> = ["a", "b"].map(String::from).to_vec();
    assert!(!lines_match(&exact, &["a", "b", "c"]), "a line left out");
    assert!(!lines_match(&exact, &["a"]), "a line too many");
    assert!(line_matches("t = [..] s", "t = 0.52 s"));
    assert!(!line_matches("t = [..] s", "t = 0.52 ms!"));
}
