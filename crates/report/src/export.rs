//! A run's data as text: the trajectory and the virtual energy as CSV, the
//! summary (metrics, energy, solver statistics, field solve, timings, the
//! scenario) as JSON.

use std::fmt::Write as _;

use formation::energy::{self, Energy};
use formation::metrics::Metrics;
use formation::run::{Run, Timings};
use formation::scenario::Scenario;
use serde::Serialize;

/// The document written to `summary.json`.
#[derive(Serialize)]
struct Summary<'a> {
    scenario: &'a str,
    #[serde(flatten)]
    metrics: &'a Metrics,
    energy: &'a energy::Summary,
    solver: SolverSummary,
    field: Option<FieldSummary<'a>>,
    timings: Timings,
    states: usize,
    parameters: &'a Scenario,
}

#[derive(Serialize)]
struct FieldSummary<'a> {
    solver: &'a str,
    nodes: [usize; 2],
    iterations: usize,
    residual: f64,
}

#[derive(Serialize)]
struct SolverSummary {
    steps: usize,
    rejected_steps: usize,
    rhs_evaluations: usize,
    jacobian_evaluations: usize,
    lu_decompositions: usize,
    lu_entries: usize,
}

/// The trajectory as CSV: `t`, then `NAME_x, NAME_y, NAME_vx, NAME_vy` per robot.
pub fn trajectory_csv(run: &Run) -> String {
    let mut s = String::from("t");
    for r in &run.robots {
        let _ = write!(s, ",{r}_x,{r}_y,{r}_vx,{r}_vy");
    }
    s.push('\n');
    for ((t, p), v) in run.times.iter().zip(&run.positions).zip(&run.velocities) {
        let _ = write!(s, "{t}");
        for (p, v) in p.iter().zip(v) {
            let _ = write!(s, ",{},{},{},{}", p[0], p[1], v[0], v[1]);
        }
        s.push('\n');
    }
    s
}

/// The virtual energy as CSV: `t`, then the columns of [`Energy::columns`]
/// (stored parts, `H`, powers, `energy_residual`), at the trajectory's times.
pub fn energy_csv(energy: &Energy) -> String {
    let mut s = String::from("t");
    for (name, _) in &energy.columns {
        let _ = write!(s, ",{name}");
    }
    s.push('\n');
    for (k, t) in energy.times.iter().enumerate() {
        let _ = write!(s, "{t}");
        for (_, column) in &energy.columns {
            let _ = write!(s, ",{}", column[k]);
        }
        s.push('\n');
    }
    s
}

/// The summary document as JSON text (its fields are listed in
/// `docs/scenario-format.md`, the energy's in `docs/cli.md`).
pub fn summary_json(run: &Run, metrics: &Metrics, energy: &Energy) -> String {
    let s = run.stats;
    let summary = Summary {
        scenario: &run.scenario.name,
        metrics,
        energy: &energy.summary,
        solver: SolverSummary {
            steps: s.steps,
            rejected_steps: s.rejected,
            rhs_evaluations: s.rhs_evals,
            jacobian_evaluations: s.jacobian_evals,
            lu_decompositions: s.lu_decompositions,
            lu_entries: s.lu_entries,
        },
        field: run.field.as_ref().map(|f| FieldSummary {
            solver: &f.solver,
            nodes: f.nodes,
            iterations: f.iterations,
            residual: f.residual,
        }),
        timings: run.timings,
        states: run.states,
        parameters: &run.scenario,
    };
    serde_json::to_string_pretty(&summary).expect("plain data serialises") + "\n"
}
