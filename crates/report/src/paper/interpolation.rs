//! Strategy 2 under both interpolations of its field: each goal-field run of the
//! reproduction again with the other interpolant, and the report's table of the
//! two side by side (steps, and the outcomes that must not change).

use std::fmt::Write as _;

use formation::metrics::Metrics;
use formation::potential::Interpolation;
use formation::run::Run;

use super::{Entry, Strategy};
use crate::error::Result;

/// One goal-field scenario run with each interpolation.
pub struct InterpolationPair {
    /// The scenario's name.
    pub name: String,
    /// The run of the scenario file and the run with the other interpolant, in the
    /// order bilinear, Hermite.
    pub runs: [(Run, Metrics); 2],
}

/// The interpolation of a run's field (bilinear without one).
fn interpolation_of(run: &Run) -> Interpolation {
    run.scenario
        .field
        .as_ref()
        .map_or(Interpolation::Bilinear, |f| f.interpolation)
}

/// Runs every strategy-2 entry again with the other interpolation of its field.
///
/// # Errors
/// The run's errors.
pub fn interpolation_pairs(entries: &[Entry]) -> Result<Vec<InterpolationPair>> {
    entries
        .iter()
        .filter(|e| e.role.strategy == Strategy::GoalField)
        .map(|e| {
            let mut other = e.run.scenario.clone();
            let field = other.field.as_mut().expect("a goal-field run has a field");
            field.interpolation = match field.interpolation {
                Interpolation::Bilinear => Interpolation::Hermite,
                Interpolation::Hermite => Interpolation::Bilinear,
            };
            let run = formation::run::run(&other)?;
            let metrics = Metrics::of(&run)?;
            let theirs = (e.run.clone(), e.metrics.clone());
            let ours = (run, metrics);
            let runs = match interpolation_of(&e.run) {
                Interpolation::Bilinear => [theirs, ours],
                Interpolation::Hermite => [ours, theirs],
            };
            Ok(InterpolationPair {
                name: e.run.scenario.name.clone(),
                runs,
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
        "\n## Strategy 2: bilinear against C¹ (Hermite) interpolation of the field\n"
    );
    let _ = writeln!(
        s,
        "The same runs with the field read between its nodes bilinearly (kinks at every cell edge) and by bicubic Hermite \
         interpolation (continuous first derivatives, `docs/scenario-format.md`). The outcomes agree. Most steps of either are \
         taken at rest on the goal node, where the unsaturated force is a very stiff spring (k_φ times the curvature of φ) \
         that Dormand–Prince follows only with steps of about a millisecond: the interpolant changes the steps along the \
         way, not those.\n"
    );
    let _ = writeln!(
        s,
        "| scenario | interpolation | steps (rejected) | final goal error (m) | least clearance (m) | leader at rest at the saddle |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for pair in pairs {
        for (run, m) in &pair.runs {
            let stall = saddle_stall(run).map_or("no".to_string(), |(t, p)| {
                format!("t = {t:.2} s at ({:.3}, {:.3})", p[0], p[1])
            });
            let _ = writeln!(
                s,
                "| {} | {:?} | {} ({}) | {:.4} | {} | {stall} |",
                pair.name,
                interpolation_of(run),
                run.stats.steps,
                run.stats.rejected,
                m.final_goal_error,
                m.min_clearance
                    .map_or("–".to_string(), |c| format!("{c:.3}")),
            );
        }
    }
    s
}
