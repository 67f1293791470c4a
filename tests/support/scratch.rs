//! Folders and files of a test binary's own under the system's temporary
//! directory, named after the binary and the process, so that test runs side by
//! side never share one (shared by the binary's tests through `#[path]`).

// Each test binary uses the part it needs.
#![allow(dead_code)]

use std::path::PathBuf;

/// A folder of its own, `bondkit-BINARY-PID-NAME`, created.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "bondkit-{}-{}-{name}",
        env!("CARGO_CRATE_NAME"),
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).expect("temporary directory");
    dir
}

/// A file `name` holding `text`, in the binary's folder of files.
pub fn temp_file(name: &str, text: &str) -> PathBuf {
    let path = scratch("files").join(name);
    std::fs::write(&path, text).expect("written");
    path
}
