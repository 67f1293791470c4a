//! Joining the folders of a sweep's shards into the folder of the whole sweep,
//! the same files an unsharded run writes.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::folder::{Manifest, RESULTS_CSV, prepare, write_results};
use crate::shard::Shard;
use crate::table::Table;

/// What a merge did.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Merged {
    /// Points of the sweep (every one of them is in the result).
    pub points: usize,
    /// The files written.
    pub files: Vec<PathBuf>,
}

/// The most missing points a message lists.
const LISTED: usize = 10;

/// Merges the results of `dirs` into `out`.
///
/// # Errors
/// [`Error::Folder`] for a folder without a manifest, or `out` among `dirs`;
/// [`Error::Merge`] when the folders hold different sweeps, disagree on a
/// point, or leave points out (all listed up to ten); the folders' read and
/// write errors.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Merged> {
    let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    let mut first: Option<(Manifest, &Path)> = None;
    let mut rows: BTreeMap<usize, (Vec<String>, &Path)> = BTreeMap::new();
    for dir in dirs {
        if same(dir, out) {
            return Err(Error::Folder {
                dir: out.to_path_buf(),
                message: "is one of the folders to merge; give the merge a folder of its own"
                    .to_string(),
            });
        }
        let manifest = Manifest::read(dir)?.ok_or_else(|| Error::Folder {
            dir: dir.clone(),
            message: "has no sweep.json: it is not the folder of a sweep".to_string(),
        })?;
        if let Some((m, d)) = &first
            && (m.fingerprint != manifest.fingerprint || m.columns != manifest.columns)
        {
            return Err(Error::Merge {
                message: format!(
                    "`{}` and `{}` hold different sweeps (their fingerprints differ)",
                    d.display(),
                    dir.display()
                ),
            });
        }
        for row in Table::read(&dir.join(RESULTS_CSV))?.rows {
            let point = Table::point(&row).expect("a read table has point numbers");
            match rows.get(&point) {
                Some((other, there)) if *other != row => {
                    return Err(Error::Merge {
                        message: format!(
                            "point {point} differs between `{}` and `{}`",
                            there.display(),
                            dir.display()
                        ),
                    });
                }
                Some(_) => {}
                None => {
                    rows.insert(point, (row, dir));
                }
            }
        }
        first.get_or_insert((manifest, dir));
    }
    let Some((manifest, _)) = first else {
        return Err(Error::Merge {
            message: "no folders to merge".to_string(),
        });
    };
    let mut table = Table::new(manifest.columns.clone());
    table.rows = rows.into_values().map(|(row, _)| row).collect();
    let have: std::collections::BTreeSet<usize> =
        table.rows.iter().filter_map(|r| Table::point(r)).collect();
    let missing: Vec<usize> = (0..manifest.points).filter(|p| !have.contains(p)).collect();
    if !missing.is_empty() {
        let listed: Vec<String> = missing.iter().take(LISTED).map(|p| p.to_string()).collect();
        return Err(Error::Merge {
            message: format!(
                "{} of the sweep's {} points are in none of the folders: {}{} \
                 (rerun their shards: a rerun resumes)",
                missing.len(),
                manifest.points,
                listed.join(", "),
                if missing.len() > LISTED { ", …" } else { "" }
            ),
        });
    }
    let whole = Manifest {
        shard: Shard::WHOLE.to_string(),
        ..manifest
    };
    // The merged folder is checked as a run's would be: another sweep's results
    // there are not overwritten.
    prepare(out, &whole)?;
    let files = write_results(out, &table)?;
    Ok(Merged {
        points: whole.points,
        files,
    })
}
