//! Running a sweep (or one shard of it) into its folder, on a pool of threads,
//! skipping the points the folder already has.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use serde_json::Value;

use crate::error::{Error, Result};
use crate::folder::{Appender, Manifest, prepare, write_results};
use crate::outcome::{COLUMNS, Outcome};
use crate::shard::Shard;
use crate::spec::{Sweep, ron_text};
use crate::table::{POINT, Table};

/// How to run a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Options {
    /// The shard to run.
    pub shard: Shard,
    /// Points run at once; all cores when None.
    pub jobs: Option<usize>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            shard: Shard::WHOLE,
            jobs: None,
        }
    }
}

/// What a run of a sweep did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Report {
    /// Points in the shard.
    pub points: usize,
    /// Of those, the ones the folder had already.
    pub skipped: usize,
    /// Rows per status, over the shard's whole table.
    pub statuses: BTreeMap<String, usize>,
    /// The files written.
    pub files: Vec<PathBuf>,
}

/// The table cell of an axis value: a number as Rust writes it, a name as it
/// is, anything else as RON.
pub fn value_cell(value: &Value) -> String {
    match value {
        Value::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) => i.to_string(),
            (None, Some(x)) => x.to_string(),
            (None, None) => n.to_string(),
        },
        Value::String(s) => s.clone(),
        other => ron_text(other),
    }
}

/// The columns of a sweep's results: the point, one per axis, then
/// [`COLUMNS`].
pub fn columns(sweep: &Sweep) -> Vec<String> {
    std::iter::once(POINT.to_string())
        .chain(sweep.axes.iter().map(|a| a.path.to_string()))
        .chain(COLUMNS.iter().map(|c| c.to_string()))
        .collect()
}

/// The manifest of a sweep's shard.
pub fn manifest(sweep: &Sweep, shard: Shard) -> Manifest {
    Manifest {
        fingerprint: sweep.fingerprint(),
        points: sweep.len(),
        shard: shard.to_string(),
        columns: columns(sweep),
    }
}

/// The row of one point: its number, its values, its outcome.
pub fn row(sweep: &Sweep, point: usize) -> Vec<String> {
    let outcome = match sweep.scenario(point) {
        Ok(scenario) => Outcome::of(&scenario),
        Err(e) => Outcome::invalid(e.to_string()),
    };
    std::iter::once(point.to_string())
        .chain(sweep.values(point).into_iter().map(value_cell))
        .chain(outcome.cells())
        .collect()
}

/// Runs the points of `options.shard` that `dir` does not have yet, adding each
/// row to `dir/results.csv` as it finishes and calling `progress(done, todo)`;
/// then writes the shard's whole table, sorted by point, as CSV and Parquet.
///
/// # Errors
/// The folder's errors ([`prepare`]); [`Error::Write`] when a row cannot be
/// written (the rows written before it stay, for a rerun to resume from).
pub fn run(
    sweep: &Sweep,
    dir: &Path,
    options: Options,
    progress: impl Fn(usize, usize) + Sync,
) -> Result<Report> {
    let manifest = manifest(sweep, options.shard);
    let mut table = prepare(dir, &manifest)?;
    let mine: Vec<usize> = options.shard.points(sweep.len()).collect();
    table
        .rows
        .retain(|r| Table::point(r).is_some_and(|p| options.shard.contains(p) && p < sweep.len()));
    let have: std::collections::BTreeSet<usize> =
        table.rows.iter().filter_map(|r| Table::point(r)).collect();
    let todo: Vec<usize> = mine.iter().copied().filter(|p| !have.contains(p)).collect();
    let appender = Mutex::new(Appender::open(dir, &table)?);
    let rows = Mutex::new(Vec::with_capacity(todo.len()));
    let finished = AtomicUsize::new(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs.unwrap_or(0))
        .build()
        .map_err(|e| Error::Write {
            path: dir.to_path_buf(),
            message: format!("cannot start the worker threads: {e}"),
        })?;
    pool.install(|| {
        todo.par_iter().try_for_each(|&point| {
            let row = row(sweep, point);
            appender.lock().expect("no writer panics").append(&row)?;
            rows.lock().expect("no writer panics").push(row);
            progress(finished.fetch_add(1, Ordering::Relaxed) + 1, todo.len());
            Ok::<(), Error>(())
        })
    })?;
    drop(appender);
    table
        .rows
        .extend(rows.into_inner().expect("no writer panics"));
    table.sort();
    let files = write_results(dir, &table)?;
    let status = table.column("status").expect("every table has a status");
    let mut statuses = BTreeMap::new();
    for r in &table.rows {
        *statuses.entry(r[status].clone()).or_insert(0) += 1;
    }
    Ok(Report {
        points: mine.len(),
        skipped: mine.len() - todo.len(),
        statuses,
        files,
    })
}
