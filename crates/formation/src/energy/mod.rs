//! The virtual energy of a run, part by part: the robots' kinetic energy, the
//! link, tracking and obstacle springs, the power the desired path and the
//! other sources feed in, the power the dampers and friction take, and the
//! residual of the balance, as `simulate --energy` has it:
//! `H(t) − H(0) − ∫(P_supplied − P_dissipated) dt`.
//!
//! The energy is integrated in a second pass over the run's scenario, with the
//! integrals of the powers as extra states under the same error control: added
//! to the run itself they would move its step sizes and so its numbers. The
//! second pass follows the run to within the solver's tolerance
//! ([`Summary::trajectory_gap`] says how closely).

pub mod groups;

use std::collections::BTreeMap;
use std::time::Instant;

use bondgraph::equations::Equations;

use crate::error::Result;
use crate::run::Run;
use crate::virtual_graph::bond_graph;
use groups::Flow;

/// A run's energy columns at its output times.
#[derive(Debug, Clone, PartialEq)]
pub struct Energy {
    /// The output times (those of the run).
    pub times: Vec<f64>,
    /// The columns in order: the stored parts the formation has
    /// ([`groups::Store::name`]), `H` (their sum), the powers it has ([`groups::Flow::name`]),
    /// `energy_residual`.
    pub columns: Vec<(String, Vec<f64>)>,
    /// What the columns come to.
    pub summary: Summary,
}

/// The numbers of a run's energy (in `summary.json` as `energy`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Summary {
    /// Stored virtual energy H at t = 0 (J).
    pub initial: f64,
    /// The largest H over the output times.
    pub largest: f64,
    /// H at the end.
    #[serde(rename = "final")]
    pub last: f64,
    /// The largest |energy_residual|.
    pub largest_residual: f64,
    /// `largest_residual` over the largest of H and of the energies the
    /// powers carried (|∫P dt| at any output time).
    pub relative_residual: f64,
    /// ∫P dt over the run, per power (`path`, `unidirectional`, `obstacles`,
    /// `forces`, `dissipated`; those the formation has).
    pub work: BTreeMap<String, f64>,
    /// The largest `H(t) − H(0) − ∫(P_path + P_obstacles) dt`: at most the
    /// residual when the stored energy grew only by what the desired path and
    /// moving obstacles fed in (the passivity argument), positive when the
    /// unidirectional links or force laws fed in more than the dampers took.
    pub passivity_excess: f64,
    /// The largest distance between a robot's position in this pass and in
    /// the run (m).
    pub trajectory_gap: f64,
    /// Wall-clock time of the pass: derivation, compilation, integration (s).
    pub seconds: f64,
}

/// The integral's column name of a power.
fn work_name(flow: Flow) -> &'static str {
    match flow {
        Flow::Path => "path",
        Flow::Unidirectional => "unidirectional",
        Flow::Obstacles => "obstacles",
        Flow::Forces => "forces",
        Flow::Dissipated => "dissipated",
    }
}

/// The energy of a run: its scenario integrated again with the energy
/// bookkeeping, at the run's output times.
///
/// # Errors
/// The scenario's and the field's errors, [`groups::parts`]' and the
/// integration's (as [`crate::run::run`]).
pub fn of(run: &Run) -> Result<Energy> {
    let clock = Instant::now();
    let scenario = &run.scenario;
    let mut formation = scenario.formation()?;
    if let (Some(spec), Some(field)) = (&scenario.field, &run.field) {
        formation.fields.push(spec.force(field.field.clone())?);
    }
    let mut eq = Equations::derive(&bond_graph(&formation)?)?;
    let parts = groups::parts(&formation, &mut eq)?;
    let stored: Vec<_> = parts.stores.iter().map(|&(_, h)| h).collect();
    let h = eq.arena.sum(&stored);
    let mut simulation = eq
        .simulate(scenario.horizon)
        .options(scenario.solver.options())
        .at(run.times.clone());
    for &(part, h) in &parts.stores {
        simulation = simulation.record(part.name(), h);
    }
    simulation = simulation.record("H", h);
    for &(part, p) in &parts.flows {
        simulation = simulation.record(part.name(), p);
    }
    for &(part, p) in &parts.flows {
        simulation = simulation.accumulate(work_name(part), p);
    }
    let trajectory = simulation.run()?;
    let column = |name: &str| trajectory.energy(name).unwrap_or_default().to_vec();
    let h = column("H");
    let works: Vec<(Flow, Vec<f64>)> = parts
        .flows
        .iter()
        .map(|&(part, _)| (part, column(work_name(part))))
        .collect();
    // What came in by the sources up to each time, less what the resistors took.
    let net = |k: usize, which: &dyn Fn(Flow) -> bool| -> f64 {
        works
            .iter()
            .filter(|(part, _)| which(*part))
            .map(|(part, w)| match part {
                Flow::Dissipated => -w[k],
                _ => w[k],
            })
            .sum()
    };
    let h0 = h.first().copied().unwrap_or(0.0);
    let residual: Vec<f64> = (0..h.len())
        .map(|k| h[k] - h0 - net(k, &|_| true))
        .collect();
    let external = |part: Flow| matches!(part, Flow::Path | Flow::Obstacles);
    let passivity_excess = (0..h.len())
        .map(|k| h[k] - h0 - net(k, &external))
        .fold(f64::NEG_INFINITY, f64::max);
    let largest_residual = largest(residual.iter().map(|r| r.abs()));
    let scale = largest(
        h.iter()
            .chain(works.iter().flat_map(|(_, w)| w))
            .map(|v| v.abs()),
    );
    let mut gap: f64 = 0.0;
    for (i, r) in run.robots.iter().enumerate() {
        let (x, y) = (
            trajectory.output(&format!("{r}_x")).unwrap_or_default(),
            trajectory.output(&format!("{r}_y")).unwrap_or_default(),
        );
        for ((x, y), p) in x.iter().zip(y).zip(&run.positions) {
            gap = gap.max((x - p[i][0]).hypot(y - p[i][1]));
        }
    }
    let summary = Summary {
        initial: h0,
        largest: largest(h.iter().copied()),
        last: h.last().copied().unwrap_or(0.0),
        largest_residual,
        relative_residual: if scale > 0.0 {
            largest_residual / scale
        } else {
            0.0
        },
        work: works
            .iter()
            .map(|(part, w)| {
                (
                    work_name(*part).to_string(),
                    w.last().copied().unwrap_or(0.0),
                )
            })
            .collect(),
        passivity_excess,
        trajectory_gap: gap,
        seconds: clock.elapsed().as_secs_f64(),
    };
    let mut columns: Vec<(String, Vec<f64>)> = parts
        .stores
        .iter()
        .map(|(part, _)| (part.name().to_string(), column(part.name())))
        .collect();
    columns.push(("H".to_string(), h));
    for (part, _) in &parts.flows {
        columns.push((part.name().to_string(), column(part.name())));
    }
    columns.push(("energy_residual".to_string(), residual));
    Ok(Energy {
        times: trajectory.t().to_vec(),
        columns,
        summary,
    })
}

/// The largest of some numbers (−∞ for none).
fn largest(values: impl Iterator<Item = f64>) -> f64 {
    values.fold(f64::NEG_INFINITY, f64::max)
}

impl Energy {
    /// The column `name`, if the run has it.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, c)| c.as_slice())
    }
}
