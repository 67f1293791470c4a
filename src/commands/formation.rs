//! `bondkit formation run SCENARIO --out DIR`: run a formation scenario and write
//! its trajectory, summary and figures. `bondkit formation model SCENARIO`: write
//! the scenario's virtual bond graph as a model file, for `derive`, `check`,
//! `dot` and `simulate`. `bondkit formation laws SCENARIO`: each robot's control
//! law in what it senses ([`laws`]); `bondkit formation controller SCENARIO
//! --robot NAME`: that law as C or Rust source ([`controller`]).

mod controller;
mod laws;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use formation::metrics::{COME_APART, Metrics};
use formation::run::Progress;
use formation::scenario::Scenario;
use indicatif::{ProgressBar, ProgressStyle};

use crate::failure::Failure;

#[derive(clap::Subcommand)]
pub enum Command {
    /// Run one scenario file: DIR/trajectory.csv, DIR/summary.json, figures.
    Run {
        /// The scenario file (RON).
        scenario: PathBuf,
        /// Output folder (created if needed).
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
    /// Write the scenario's virtual bond graph as a model file (RON).
    Model {
        /// The scenario file (RON).
        scenario: PathBuf,
        /// The model file to write; standard output when absent.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Print each robot's derived control force in the quantities it senses,
    /// term by term with the paper's equation numbers.
    Laws(laws::Args),
    /// Write one robot's control law as a C or Rust source file: a function
    /// from what it senses to its force (u_x, u_y).
    Controller(controller::Args),
}

pub fn run(command: &Command) -> Result<(), Failure> {
    match command {
        Command::Run { scenario, out } => run_one(scenario, out),
        Command::Model { scenario, out } => write_model(scenario, out.as_deref()),
        Command::Laws(args) => laws::run(args),
        Command::Controller(args) => controller::run(args),
    }
}

fn write_model(path: &Path, out: Option<&Path>) -> Result<(), Failure> {
    let outputs: Vec<(&str, &Path)> = out.map(|o| ("--out", o)).into_iter().collect();
    crate::output::distinct_files(&[path], &outputs)?;
    let scenario = load(path)?;
    let input = |e: formation::Error| Failure::input(format!("{}: {e}", path.display()));
    let formation = scenario.formation().map_err(input)?;
    if scenario.field.is_some() {
        // The field's force is a function registered in code, which a model
        // file has no way to carry.
        return Err(Failure::input(format!(
            "{}: the potential field's force is computed in code and cannot be written to a model file; remove `field` to write the rest",
            path.display()
        )));
    }
    let graph = formation::virtual_graph::bond_graph(&formation).map_err(input)?;
    let text = graph.to_ron();
    match out {
        Some(file) => std::fs::write(file, text)
            .map_err(|e| Failure::input(format!("{}: cannot write: {e}", file.display()))),
        None => crate::output::stdout(&text),
    }
}

/// Reads a scenario file, with `file:line:column` on errors.
pub fn load(path: &Path) -> Result<Scenario, Failure> {
    let text = super::read_text(path)?;
    let scenario = Scenario::from_ron(&text).map_err(|e| match e {
        formation::Error::Ron {
            line,
            column,
            message,
        } => Failure::at(path, &text, line, column, &message),
        other => Failure::input(format!("{}: {other}", path.display())),
    })?;
    // Bad values and names are reported at their place in the file, before any
    // work is done.
    scenario
        .check()
        .map_err(|e| match formation::source::locate(&text, &e) {
            Some((line, column)) => Failure::at(path, &text, line, column, &e.to_string()),
            None => Failure::input(format!("{}: error: {e}", path.display())),
        })?;
    Ok(scenario)
}

/// A distance for the report: fixed-point, or scientific when it is huge.
fn metres(x: f64) -> String {
    if x.abs() < 1e4 {
        format!("{x:.4} m")
    } else {
        format!("{x:.3e} m")
    }
}

/// An energy for the report: four decimals, or scientific when tiny or huge.
fn joules(x: f64) -> String {
    if x != 0.0 && (x.abs() >= 1e4 || x.abs() < 1e-2) {
        format!("{x:.3e}")
    } else {
        format!("{x:.4}")
    }
}

fn run_one(path: &Path, out: &Path) -> Result<(), Failure> {
    let scenario = load(path)?;
    // Drawn only when standard error is a terminal (indicatif hides it otherwise).
    let bar = ProgressBar::new(1000);
    bar.set_style(
        ProgressStyle::with_template("{prefix} {bar:40} {msg}").expect("a valid template"),
    );
    bar.set_prefix(scenario.name.clone());
    let horizon = scenario.horizon;
    let field = scenario.field.as_ref().map_or(String::new(), |f| {
        format!("field {:?}, to reach {:.0e}", f.solver, f.tolerance)
    });
    // A sweep of a small field takes microseconds: a new message every tenth of
    // a second costs the solve nothing.
    let mut shown = Instant::now();
    let result = formation::run::run_with_progress(&scenario, |p| match p {
        Progress::Field(r) => {
            if shown.elapsed() > Duration::from_millis(100) {
                shown = Instant::now();
                bar.set_message(format!(
                    "{field}: residual {:.1e} after {} iterations",
                    r.residual, r.iterations
                ));
            }
        }
        Progress::Time(t) => {
            bar.set_position((1000.0 * t / horizon) as u64);
            bar.set_message(format!("t = {t:.2}"));
        }
    });
    bar.finish_and_clear();
    let run = result.map_err(|e| match e {
        formation::Error::BondGraph(s @ bondgraph::Error::Simulation { .. }) => {
            Failure::solver(format!("{}: {s}", path.display()))
        }
        other => Failure::input(format!("{}: {other}", path.display())),
    })?;
    let metrics = Metrics::of(&run).map_err(|e| Failure::input(e.to_string()))?;
    let energy = formation::energy::of(&run).map_err(|e| match e {
        formation::Error::BondGraph(s @ bondgraph::Error::Simulation { .. }) => {
            Failure::solver(format!("{}: the energy pass: {s}", path.display()))
        }
        other => Failure::input(format!("{}: the energy pass: {other}", path.display())),
    })?;
    let files =
        report::write(&run, &metrics, &energy, out).map_err(|e| Failure::input(e.to_string()))?;
    let mut summary = format!(
        "{}: {} robots, {} states, {} steps\n",
        scenario.name,
        run.robots.len(),
        run.states,
        run.stats.steps
    );
    let mut line = |what: &str, value: Option<f64>| {
        if let Some(v) = value {
            let _ = writeln!(summary, "  {what:<21} {}", metres(v));
        }
    };
    line("final goal error", Some(metrics.final_goal_error));
    line("max tracking error", metrics.max_tracking_error);
    line("least clearance", metrics.min_clearance);
    line("final shape error", Some(metrics.final_shape_error));
    line("closest approach", metrics.min_pair_distance);
    let e = &energy.summary;
    let _ = writeln!(
        summary,
        "  {:<21} {} J at the start, {} J at most, {} J at the end",
        "virtual energy",
        joules(e.initial),
        joules(e.largest),
        joules(e.last)
    );
    let _ = writeln!(
        summary,
        "  {:<21} {:.1e} J ({:.1e} of the largest energy)",
        "energy residual", e.largest_residual, e.relative_residual
    );
    for f in &files {
        let _ = writeln!(summary, "  wrote {}", f.display());
    }
    crate::output::stdout(&summary)?;
    crate::output::note_left_from_earlier(out, &crate::output::left_from_earlier(out, &files));
    let came_apart = run
        .scenario
        .topology()
        .is_ok_and(|t| metrics.came_apart(&t));
    if came_apart {
        crate::output::stderr(&format!(
            "warning: {}: the formation came apart (a link stretched by {}, over {COME_APART} times \
             the longest natural length): its links are too soft, or a deep cascade of unidirectional \
             links amplifies motion level by level (see docs/paper-reproduction.md)",
            path.display(),
            metres(metrics.max_shape_error)
        ));
    }
    Ok(())
}
