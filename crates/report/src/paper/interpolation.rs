//! Strategy 2 integrated three ways: each goal-field run of the reproduction
//! again with the field read bilinearly and by bicubic Hermite interpolation,
//! both by Dormand–Prince at the paper runs' tight tolerance, beside the
//! scenario file's own run (Hermite, Rodas4), and the report's table of them
//! side by side (steps, and the outcomes that must not change).

use std::fmt::Write as _;

use formation::metrics::Metrics;
use formation::potential::Interpolation;
use formation::run::Run;
use formation::scenario::{MethodSpec, Scenario};

use super::{Entry, Strategy};
use crate::error::Result;

/// One goal-field scenario integrated each way.
pub struct InterpolationPair {
    /// The scenario's name.
    pub name: String,
    /// Bilinear and Hermite by Dormand–Prince at rtol = atol = 1e-9, then the
    /// scenario file's own run.
    pub runs: [(Run, Metrics); 3],
}

/// The tolerance of the Dormand–Prince comparison runs: the other paper runs'.
const TIGHT: f64 = 1e-9;

/// The interpolation of a run's field (bilinear without one).
fn interpolation_of(run: &Run) -> Interpolation {
    run.scenario
        .field
        .as_ref()
        .map_or(Interpolation::Bilinear, |f| f.interpolation)
}

/// The scenario by Dormand–Prince at [`TIGHT`] with its field read as asked.
fn explicit_with(scenario: &Scenario, interpolation: Interpolation) -> Scenario {
    let mut s = scenario.clone();
    if let Some(field) = s.field.as_mut() {
        field.interpolation = interpolation;
    }
    s.solver.method = MethodSpec::Dopri5;
    (s.solver.rtol, s.solver.atol) = (TIGHT, TIGHT);
    s
}

/// Runs every strategy-2 entry again with both interpolations by Dormand–Prince.
///
/// # Errors
/// The run's errors.
pub fn interpolation_pairs(entries: &[Entry]) -> Result<Vec<InterpolationPair>> {
    entries
        .iter()
        .filter(|e| e.role.strategy == Strategy::GoalField)
        .map(|e| {
            let again = |interpolation| -> Result<(Run, Metrics)> {
                let run = formation::run::run(&explicit_with(&e.run.scenario, interpolation))?;
                let metrics = Metrics::of(&run)?;
                Ok((run, metrics))
            };
            Ok(InterpolationPair {
                name: e.run.scenario.name.clone(),
                runs: [
                    again(Interpolation::Bilinear)?,
                    again(Interpolation::Hermite)?,
                    (e.run.clone(), e.metrics.clone()),
                ],
            })
        })
        .collect()
}

/// The first time after 1 s at which the leader is at rest (below 1 mm/s) on the
/// field's diagonal symmetry axis short of the obstacle's corner (3, 3): where a
/// descent along the axis meets the saddle, with the leader's position.
fn saddle_stall(run: &Run) -> Option<(f64, [f64; 2])> {
    run.times
        .iter()
        .zip(&run.positions)
        .zip(&run.velocities)
        .find(|((t, p), v)| {
            **t > 1.0
                && v[0][0].hypot(v[0][1]) < 1e-3
                && p[0][0] < 3.0
                && (p[0][0] - p[0][1]).abs() < 1e-6
        })
        .map(|((t, p), _)| (*t, p[0]))
}

/// The report's section: one row per run, the two interpolants of a scenario on
/// consecutive rows.
pub fn interpolation_section(pairs: &[InterpolationPair]) -> String {
    let mut s = String::new();
    if pairs.is_empty() {
        return s;
    }
    let _ = writeln!(
        s,
        "\n## Strategy 2: the field's interpolation and the integrator\n"
    );
    let _ = writeln!(
        s,
        "Each goal-field run three ways: the field read between its nodes bilinearly (kinks at every cell edge) and by \
         bicubic Hermite interpolation (continuous first derivatives, `docs/scenario-format.md`), both by Dormand–Prince \
         at rtol = atol = 1e-9 like the other paper runs, and the scenario file's own run (the last row of each). \
         The outcomes agree. Most explicit steps are taken at rest on the goal node, where the unsaturated force is a very \
         stiff, barely damped spring (k_φ times the curvature of φ, about 2.7·10⁶ N/m against b_L = 10 N·s/m) that \
         Dormand–Prince follows only with steps of about a millisecond, whatever the interpolant; the stiff method steps \
         over it.\n"
    );
    let _ = writeln!(
        s,
        "| scenario | interpolation | integrator | steps (rejected) | final goal error (m) | least clearance (m) | farthest outside (m) | final shape error (m) | leader at rest at the saddle |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|");
    for pair in pairs {
        for (run, m) in &pair.runs {
            let stall = saddle_stall(run).map_or("no".to_string(), |(t, p)| {
                format!("t = {t:.2} s at ({:.3}, {:.3})", p[0], p[1])
            });
            let solver = &run.scenario.solver;
            let _ = writeln!(
                s,
                "| {} | {:?} | {:?}, rtol {:e}, atol {:e} | {} ({}) | {:.4} | {} | {} | {:.3} | {stall} |",
                pair.name,
                interpolation_of(run),
                solver.method,
                solver.rtol,
                solver.atol,
                run.stats.steps,
                run.stats.rejected,
                m.final_goal_error,
                m.min_clearance
                    .map_or("–".to_string(), |c| format!("{c:.3}")),
                m.max_outside_workspace
                    .map_or("–".to_string(), |d| format!("{d:.3}")),
                m.final_shape_error,
            );
        }
    }
    s
}
