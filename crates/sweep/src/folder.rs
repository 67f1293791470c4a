//! A sweep's output folder: `sweep.json` (which sweep and shard it holds),
//! `results.csv` (grown a row at a time while the sweep runs, so that an
//! interrupted run loses nothing it finished) and `results.parquet` (written at
//! the end). The folder is checked before anything is written, so results of
//! another sweep, or files the folder did not make, are never overwritten.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::shard::Shard;
use crate::table::Table;

/// The manifest's file name.
pub const MANIFEST: &str = "sweep.json";
/// The CSV results' file name.
pub const RESULTS_CSV: &str = "results.csv";
/// The Parquet results' file name.
pub const RESULTS_PARQUET: &str = "results.parquet";

/// What a folder holds.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    /// [`crate::Sweep::fingerprint`] of the sweep.
    pub fingerprint: String,
    /// Points of the whole sweep.
    pub points: usize,
    /// The shard, `K/N`.
    pub shard: String,
    /// The results' columns.
    pub columns: Vec<String>,
}

pub(crate) fn read_error(path: &Path, e: impl ToString) -> Error {
    Error::Read {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

pub(crate) fn write_error(path: &Path, e: impl ToString) -> Error {
    Error::Write {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

impl Manifest {
    /// The manifest of `dir`, if it has one.
    ///
    /// # Errors
    /// [`Error::Read`] when it cannot be read; [`Error::Folder`] when it is not a
    /// manifest.
    pub fn read(dir: &Path) -> Result<Option<Manifest>> {
        let path = dir.join(MANIFEST);
        if !path.exists() {
            return Ok(None);
        }
        let text = std::fs::read_to_string(&path).map_err(|e| read_error(&path, e))?;
        serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| Error::Folder {
                dir: dir.to_path_buf(),
                message: format!("has a {MANIFEST} that is not a sweep's: {e}"),
            })
    }

    /// The shard it names.
    ///
    /// # Errors
    /// [`Error::BadShard`] for a manifest edited by hand.
    pub fn shard(&self) -> Result<Shard> {
        self.shard.parse()
    }

    /// Writes it into `dir`.
    ///
    /// # Errors
    /// [`Error::Write`].
    pub fn write(&self, dir: &Path) -> Result<()> {
        let text = serde_json::to_string_pretty(self).expect("a manifest always serialises");
        replace(&dir.join(MANIFEST), format!("{text}\n").as_bytes())
    }
}

/// Makes `dir` ready for `manifest`'s results and returns the rows it already
/// has of them (none for a new folder).
///
/// # Errors
/// [`Error::Folder`] when `dir` holds another sweep's or another shard's results,
/// or a results file that no manifest describes; [`Error::Write`],
/// [`Error::Read`], [`Error::Table`].
pub fn prepare(dir: &Path, manifest: &Manifest) -> Result<Table> {
    let folder = |message: String| Error::Folder {
        dir: dir.to_path_buf(),
        message,
    };
    std::fs::create_dir_all(dir).map_err(|e| write_error(dir, e))?;
    let csv = dir.join(RESULTS_CSV);
    match Manifest::read(dir)? {
        Some(old) if old.fingerprint != manifest.fingerprint || old.columns != manifest.columns => {
            return Err(folder(format!(
                "holds the results of another sweep (its {MANIFEST} has another fingerprint); \
                 give another --out, or remove the folder"
            )));
        }
        Some(old) if old.shard != manifest.shard => {
            return Err(folder(format!(
                "holds shard {} of this sweep, not {}; give each shard its own folder",
                old.shard, manifest.shard
            )));
        }
        Some(_) => {}
        None if csv.exists() => {
            return Err(folder(format!(
                "has a {RESULTS_CSV} that no {MANIFEST} describes; refusing to overwrite it"
            )));
        }
        None => manifest.write(dir)?,
    }
    let mut done = if csv.exists() {
        Table::read(&csv)?
    } else {
        Table::new(manifest.columns.clone())
    };
    if done.columns != manifest.columns {
        return Err(folder(format!(
            "has a {RESULTS_CSV} whose columns are not this sweep's"
        )));
    }
    // Keep one row per point, as a crash between two writes of the same point
    // cannot happen but a hand-edited file can.
    done.sort();
    done.rows.dedup_by_key(|r| Table::point(r));
    Ok(done)
}

/// Writes `bytes` to `path` through a temporary file beside it, so that a reader
/// (or a crash) never sees half a file.
///
/// # Errors
/// [`Error::Write`].
pub fn replace(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".partial");
    let partial = path.with_file_name(name);
    std::fs::write(&partial, bytes).map_err(|e| write_error(&partial, e))?;
    std::fs::rename(&partial, path).map_err(|e| write_error(path, e))
}

/// Writes a table's files into `dir`: `results.csv`, and `results.parquet` with
/// the `parquet` feature. Returns the files written.
///
/// # Errors
/// [`Error::Write`], [`Error::Parquet`].
pub fn write_results(dir: &Path, table: &Table) -> Result<Vec<PathBuf>> {
    let csv = dir.join(RESULTS_CSV);
    replace(&csv, table.to_csv().as_bytes())?;
    #[cfg(feature = "parquet")]
    {
        let parquet = dir.join(RESULTS_PARQUET);
        crate::parquet::write(table, &parquet)?;
        Ok(vec![csv, parquet])
    }
    #[cfg(not(feature = "parquet"))]
    Ok(vec![csv])
}

/// `results.csv` open for rows to be added as points finish.
pub struct Appender {
    file: std::fs::File,
    path: PathBuf,
}

impl Appender {
    /// Opens `dir`'s results for appending, after writing `done` afresh (which
    /// drops a row an interrupted run left half written).
    ///
    /// # Errors
    /// [`Error::Write`].
    pub fn open(dir: &Path, done: &Table) -> Result<Appender> {
        let path = dir.join(RESULTS_CSV);
        replace(&path, done.to_csv().as_bytes())?;
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .map_err(|e| write_error(&path, e))?;
        Ok(Appender { file, path })
    }

    /// Adds one row, whole, and flushes it.
    ///
    /// # Errors
    /// [`Error::Write`] (a full disk).
    pub fn append(&mut self, row: &[String]) -> Result<()> {
        let line = crate::table::csv_line(row);
        self.file
            .write_all(line.as_bytes())
            .and_then(|()| self.file.flush())
            .map_err(|e| write_error(&self.path, e))
    }
}
