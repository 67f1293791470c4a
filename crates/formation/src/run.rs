//! Running a scenario: build the virtual bond graph, derive it, integrate it.

use std::collections::HashMap;
use std::sync::Arc;
use std::time::{Duration, Instant};

use bondgraph::equations::Equations;
use bondgraph::simulation::ModelSystem;
use solver::Integrator;

use crate::error::{Error, Result};
use crate::potential::Field;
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

fn seconds(d: Duration) -> f64 {
    d.as_secs_f64()
}

/// Runs a scenario: solves its field if it has one, builds and derives the
/// virtual bond graph, integrates it.
///
/// # Errors
/// The scenario's and the formation's errors, the field's, and [`Error::Solver`]
/// when the integration fails (with the time).
pub fn run(scenario: &Scenario) -> Result<Run> {
    run_with_progress(scenario, |_| {})
}

/// As [`run`], calling `progress` with the simulated time after every step.
pub fn run_with_progress(scenario: &Scenario, progress: impl FnMut(f64)) -> Result<Run> {
    let clock = Instant::now();
    let mut formation = scenario.formation()?;
    let times = scenario.output_times()?;
    let field = match &scenario.field {
        Some(spec) => {
            let solved = spec.solve()?;
            formation.fields.push(solved.force);
            Some(FieldRun {
                field: solved.field,
                solver: format!("{:?}", spec.solver),
                nodes: spec.nodes,
                iterations: solved.report.iterations,
                residual: solved.report.residual,
            })
        }
        None => None,
    };
    let field_time = seconds(clock.elapsed());
    let clock = Instant::now();
    let graph = bond_graph(&formation)?;
    let build = seconds(clock.elapsed());
    let clock = Instant::now();
    let mut eq = Equations::derive(&graph)?;
    let derive = seconds(clock.elapsed());
    let clock = Instant::now();
    let stiff = scenario.solver.method == crate::scenario::MethodSpec::Rodas4;
    let sys = ModelSystem::new(&mut eq, &HashMap::new(), stiff)?;
    let compile = seconds(clock.elapsed());
    let clock = Instant::now();
    let x0 = eq.initial_state();
    let integrator = Integrator::new(&sys, 0.0, &x0, scenario.horizon, scenario.solver.options())?;
    let solution = integrator
        .solve_at_with_progress(&times, progress)
        .map_err(|e| match sys.take_failure() {
            Some(cause) => Error::BondGraph(cause),
            None => Error::Solver(e),
        })?;
    let simulate = seconds(clock.elapsed());
    // The sensors' outputs are the robots' positions and velocities.
    let index: HashMap<&str, usize> = eq
        .outputs
        .iter()
        .enumerate()
        .map(|(i, o)| (o.name.as_str(), i))
        .collect();
    let robots: Vec<String> = formation
        .topology
        .robots
        .iter()
        .map(|r| r.name.clone())
        .collect();
    let slot = |r: &str, what: &str| index[format!("{r}_{what}").as_str()];
    let slots: Vec<[usize; 4]> = robots
        .iter()
        .map(|r| [slot(r, "x"), slot(r, "y"), slot(r, "vx"), slot(r, "vy")])
        .collect();
    let mut y = vec![0.0; sys.output_count()];
    let (mut positions, mut velocities) = (Vec::new(), Vec::new());
    for (t, x) in solution.t.iter().zip(&solution.x) {
        sys.outputs(*t, x, &mut y)?;
        positions.push(slots.iter().map(|s| [y[s[0]], y[s[1]]]).collect());
        velocities.push(slots.iter().map(|s| [y[s[2]], y[s[3]]]).collect());
    }
    Ok(Run {
        scenario: scenario.clone(),
        robots,
        times: solution.t,
        positions,
        velocities,
        stats: solution.stats,
        timings: Timings {
            field: field_time,
            build,
            derive,
            compile,
            simulate,
        },
        states: eq.states.len(),
        field,
        final_state: solution.x.last().cloned().unwrap_or_default(),
    })
}
