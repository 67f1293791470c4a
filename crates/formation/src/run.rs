//! Running a scenario: build the virtual bond graph, derive it, integrate it.

use std::sync::Arc;
use std::time::{Duration, Instant};

use bondgraph::equations::Equations;

use crate::error::Result;
use crate::potential::{Field, SolveReport};
use crate::scenario::Scenario;
use crate::virtual_graph::bond_graph;

/// Wall-clock time of each stage.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Timings {
    /// Solving the potential field (zero without one).
    pub field: f64,
    /// Building the bond graph.
    pub build: f64,
    /// Causality and derivation.
    pub derive: f64,
    /// Compiling the equations to tapes.
    pub compile: f64,
    /// Integration.
    pub simulate: f64,
}

/// The result of one run: robot states at every output time.
#[derive(Debug, Clone)]
pub struct Run {
    /// The scenario that was run.
    pub scenario: Scenario,
    /// Robot names, in topology order.
    pub robots: Vec<String>,
    /// Output times.
    pub times: Vec<f64>,
    /// Positions, per time then per robot.
    pub positions: Vec<Vec<[f64; 2]>>,
    /// Velocities, per time then per robot.
    pub velocities: Vec<Vec<[f64; 2]>>,
    /// Solver statistics.
    pub stats: solver::Stats,
    /// Stage timings (seconds).
    pub timings: Timings,
    /// Number of states of the derived equations.
    pub states: usize,
    /// The potential field, when the scenario has one.
    pub field: Option<FieldRun>,
    /// Every state of the derived equations at the end (for linearisation).
    pub final_state: Vec<f64>,
}

/// A scenario's solved potential field.
#[derive(Debug, Clone)]
pub struct FieldRun {
    /// The field.
    pub field: Arc<Field>,
    /// The solver used.
    pub solver: String,
    /// Grid nodes along x and y.
    pub nodes: [usize; 2],
    /// Sweeps, cycles or iterations.
    pub iterations: usize,
    /// Final largest scaled residual.
    pub residual: f64,
}

/// How far a run has got, for a display of its progress.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Progress {
    /// The potential field's solve, after a sweep, cycle or iteration: how many
    /// so far and the residual reached.
    Field(SolveReport),
    /// The integration, after a step: the simulated time reached.
    Time(f64),
}

fn seconds(d: Duration) -> f64 {
    d.as_secs_f64()
}

/// Runs a scenario: solves its field if it has one, builds and derives the
/// virtual bond graph, integrates it.
///
/// # Errors
/// The scenario's and the formation's errors, the field's, and
/// [`crate::Error::BondGraph`] holding `bondgraph::Error::Simulation` when the
/// integration fails (with the time).
pub fn run(scenario: &Scenario) -> Result<Run> {
    run_with_progress(scenario, |_| {})
}

/// As [`run`], calling `progress` after every iteration of the field's solve
/// and every step of the integration.
pub fn run_with_progress(scenario: &Scenario, mut progress: impl FnMut(Progress)) -> Result<Run> {
    let clock = Instant::now();
    let (formation, solved) =
        scenario.formation_with_field_progress(|r| progress(Progress::Field(r)))?;
    let times = scenario.output_times()?;
    let field = solved
        .zip(scenario.field.as_ref())
        .map(|(solved, spec)| FieldRun {
            field: solved.field,
            solver: format!("{:?}", spec.solver),
            nodes: spec.nodes,
            iterations: solved.report.iterations,
            residual: solved.report.residual,
        });
    let field_time = seconds(clock.elapsed());
    let clock = Instant::now();
    let graph = bond_graph(&formation)?;
    let build = seconds(clock.elapsed());
    let clock = Instant::now();
    let mut eq = Equations::derive(&graph)?;
    let derive = seconds(clock.elapsed());
    let trajectory = eq
        .simulate(scenario.horizon)
        .options(scenario.solver.options())
        .at(times)
        .run_with_progress(|t| progress(Progress::Time(t)))?;
    let [compile, simulate] = trajectory.timings().map(seconds);
    let robots: Vec<String> = formation
        .topology
        .robots
        .iter()
        .map(|r| r.name.clone())
        .collect();
    // The sensors' outputs are the robots' positions and velocities.
    let column = |r: &str, what: &str| {
        trajectory
            .output(&format!("{r}_{what}"))
            .expect("every robot has its four sensors")
    };
    let columns: Vec<[&[f64]; 4]> = robots
        .iter()
        .map(|r| {
            [
                column(r, "x"),
                column(r, "y"),
                column(r, "vx"),
                column(r, "vy"),
            ]
        })
        .collect();
    let at = |k: usize, c: &[&[f64]; 4], from: usize| [c[from][k], c[from + 1][k]];
    let positions = (0..trajectory.len())
        .map(|k| columns.iter().map(|c| at(k, c, 0)).collect())
        .collect();
    let velocities = (0..trajectory.len())
        .map(|k| columns.iter().map(|c| at(k, c, 2)).collect())
        .collect();
    Ok(Run {
        scenario: scenario.clone(),
        robots,
        times: trajectory.t().to_vec(),
        positions,
        velocities,
        stats: trajectory.stats(),
        timings: Timings {
            field: field_time,
            build,
            derive,
            compile,
            simulate,
        },
        states: eq.states.len(),
        field,
        final_state: trajectory.final_state().to_vec(),
    })
}
