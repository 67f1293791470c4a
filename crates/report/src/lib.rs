//! Reports of formation runs: the data as CSV and JSON, the paper's figures as
//! SVG and PNG, an animation as GIF, time-series plots, and the paper's whole
//! reproduction as a markdown report.
//!
//! The `formation` crate runs scenarios and measures them ([`formation::run()`],
//! [`formation::metrics`]); this crate turns a run into files. It is the part of
//! bondkit that needs a plotting library and image encoders, kept apart so that
//! checking a control law does not compile them.
//!
//! [`write()`] writes everything about one run into a folder, as
//! `bondkit formation run` does; the functions it calls draw or export one thing
//! each and can be called alone.
//!
//! ```
//! use formation::metrics::Metrics;
//! use formation::scenario::Scenario;
//!
//! // The paper's strategy 1, shortened to 2 s.
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/paper/s1.ron");
//! let mut scenario = Scenario::from_ron(&std::fs::read_to_string(path).unwrap())?;
//! scenario.horizon = 2.0;
//! let run = formation::run::run(&scenario)?;
//! let metrics = Metrics::of(&run)?;
//! let energy = formation::energy::of(&run)?;
//!
//! // One row per output time, four columns per robot.
//! let csv = report::trajectory_csv(&run);
//! assert!(csv.starts_with("t,R0_x,R0_y,R0_vx,R0_vy,R1_x"));
//!
//! // Every file of the run; or one figure alone.
//! let dir = std::env::temp_dir().join(format!("report-doc-{}", std::process::id()));
//! let files = report::write(&run, &metrics, &energy, &dir)?;
//! assert!(files.contains(&dir.join("snapshots.svg")));
//! report::figures::paths(&run, &dir.join("leader.png"))?;
//! # std::fs::remove_dir_all(&dir).unwrap();
//! # Ok::<(), report::Error>(())
//! ```
//!
//! # Modules
//!
//! - [`export`]: the trajectory and the virtual energy as CSV, the summary
//!   (metrics, energy, solver statistics, field solve, timings, the scenario)
//!   as JSON.
//! - [`figures`]: one function per figure of a run — snapshots of the formation,
//!   the leader's paths, its tracking error, the potential field.
//! - [`paper_figures`]: the paper's figures 8 (the obstacle spring's avoidance
//!   function) and 10 (the scenario and the desired trajectory).
//! - [`animation`]: the run as an animated GIF.
//! - [`heatmap`]: a metric of a parameter sweep coloured over two of its axes.
//! - [`plot`]: what every figure shares (charts, axis labels that never read
//!   `-0.0`, legends, SVG or PNG by the file's extension), and [`time_series`],
//!   the plot of `bondkit simulate --plot`.
//! - [`paper`]: the reproduction of the paper — its scenarios run and reported, the
//!   eigenvalues of figure 21, `report.md`.
//! - [`figure21`]: what makes the three-level pyramid lose its shape under
//!   strategy 3 (friction, link damping and stiffness, obstacle gain).
//! - [`sections`]: the parts of `report.md` that hold the runs against the
//!   paper: strategy 2 at the walls, a section per figure, the figure-21 study.
//! - [`walls`]: where a field scenario's robots first leave its workspace, and
//!   the link and field forces on them then.
//! - [`error`]: the crate's [`Error`].

pub mod animation;
pub mod error;
pub mod export;
pub mod figure21;
pub mod figures;
mod fonts;
pub mod heatmap;
pub mod paper;
pub mod paper_figures;
pub mod plot;
mod scene;
pub mod sections;
pub mod walls;

use std::path::{Path, PathBuf};

use formation::energy::Energy;
use formation::metrics::Metrics;
use formation::run::Run;

pub use animation::animate;
pub use error::{Error, Result};
pub use export::{energy_csv, summary_json, trajectory_csv};
pub use plot::{energy_balance, tick_label, time_series};

/// Writes the report of a run into `dir` (created if needed): `trajectory.csv`,
/// `summary.json`, `energy.csv` (of `energy`, [`formation::energy::of`] the
/// run), `animation.gif`, and as SVG and PNG the `potential` (for runs with a
/// field), `snapshots`, `tracking_error` (for runs with a desired trajectory),
/// `paths` and `energy`; returns the files written, in that order.
///
/// # Errors
/// [`Error::Write`] when a file or the folder cannot be written, [`Error::Draw`]
/// when a figure cannot be drawn.
pub fn write(run: &Run, metrics: &Metrics, energy: &Energy, dir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|source| Error::Write {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut written = Vec::new();
    for (name, text) in [
        ("trajectory.csv", trajectory_csv(run)),
        ("summary.json", summary_json(run, metrics, energy)),
        ("energy.csv", energy_csv(energy)),
    ] {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(|source| Error::Write {
            path: path.clone(),
            source,
        })?;
        written.push(path);
    }
    let gif = dir.join("animation.gif");
    animate(run, &gif)?;
    written.push(gif);
    let mut both = |name: &str, draw: &dyn Fn(&Path) -> Result<()>| {
        for ext in ["svg", "png"] {
            let path = dir.join(format!("{name}.{ext}"));
            draw(&path)?;
            written.push(path);
        }
        Ok::<(), Error>(())
    };
    if let Some(field) = &run.field {
        both("potential", &|p| figures::potential(run, &field.field, p))?;
    }
    both("snapshots", &|p| figures::snapshots(run, p))?;
    // Without a desired trajectory there is no tracking error to show.
    if !metrics.tracking_error.is_empty() {
        both("tracking_error", &|p| {
            figures::tracking_error(run, metrics, p)
        })?;
    }
    both("paths", &|p| figures::paths(run, p))?;
    both("energy", &|p| figures::energy(run, energy, p))?;
    Ok(written)
}
