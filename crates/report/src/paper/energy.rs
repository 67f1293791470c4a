//! The report's section on the virtual energy: per strategy, a table of each
//! run's stored energy, the work of its powers and the residual of its
//! balance, and what the numbers say about the passivity argument (stored
//! energy grows only by what the desired path or a moving obstacle feeds in).

use std::fmt::Write as _;

use formation::energy::Summary;

use super::{Entry, Strategy};

/// The section, for the strategies the entries have.
pub fn energy_section(entries: &[Entry]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "\n## Virtual energy\n");
    let _ = writeln!(
        s,
        "Each run's folder has `energy.csv` and `energy.png`: the robots' virtual kinetic energy, the energy of the link, \
         tracking (K_P of eq. 21) and obstacle springs (eq. 14, counted from R_F, where its force vanishes), their sum H, \
         the powers fed in by the desired path (eq. 21), the unidirectional links, moving obstacles (eq. 22) and force \
         laws or fields, the power the dampers and friction take, and the balance residual \
         H(t) − H(0) − ∫(P_in − P_dissipated) dt. The energy comes from a second integration with the powers' integrals \
         as extra states (the run itself keeps its numbers); \"gap\" is the farthest its robots ever are from the run's. \
         \"Excess\" is the largest H(t) − H(0) − ∫(P_path + P_obstacles) dt: at most the residual if the stored energy \
         grew only by what the path and a moving obstacle fed in.\n"
    );
    for strategy in [
        Strategy::SpringDamper,
        Strategy::GoalField,
        Strategy::ObstacleField,
    ] {
        let runs: Vec<&Entry> = entries
            .iter()
            .filter(|e| e.role.strategy == strategy)
            .collect();
        if runs.is_empty() {
            continue;
        }
        let _ = writeln!(s, "### Strategy {}\n", strategy.label());
        let _ = writeln!(
            s,
            "| scenario | H(0) (J) | max H (J) | final H (J) | path (J) | unidirectional (J) | obstacles (J) | forces (J) | dissipated (J) | excess (J) | max residual (J, relative) | gap (m) |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|---|");
        for e in &runs {
            let m = &e.energy.summary;
            let w = |part: &str| m.work.get(part).map_or("–".to_string(), |v| joules(*v));
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.1e} ({:.1e}) | {:.1e} |",
                e.run.scenario.name,
                joules(m.initial),
                joules(m.largest),
                joules(m.last),
                w("path"),
                w("unidirectional"),
                w("obstacles"),
                w("forces"),
                w("dissipated"),
                joules(m.passivity_excess),
                m.largest_residual,
                m.relative_residual,
                m.trajectory_gap
            );
        }
        s.push('\n');
        for e in &runs {
            let _ = writeln!(s, "- {}", reading(&e.run.scenario.name, &e.energy.summary));
        }
        let passive = runs.iter().filter(|e| passive(&e.energy.summary)).count();
        let _ = writeln!(
            s,
            "\nThe stored energy grows only by what the path and a moving obstacle feed in, within the residual, in \
             {passive} of these {} runs.\n",
            runs.len()
        );
    }
    s
}

/// An energy in the table: three significant figures at most.
fn joules(v: f64) -> String {
    if v.abs() >= 1e4 || (v != 0.0 && v.abs() < 1e-3) {
        format!("{v:.2e}")
    } else {
        format!("{v:.3}")
    }
}

/// True when the stored energy never exceeded its start plus what the path
/// and moving obstacles fed in, within the residual (or a millionth of the
/// energies).
fn passive(m: &Summary) -> bool {
    m.passivity_excess <= m.largest_residual.max(1e-6 * m.largest.abs())
}

/// What one run's energy does, in a sentence or two made from its numbers.
fn reading(name: &str, m: &Summary) -> String {
    let work = |part: &str| m.work.get(part).copied().unwrap_or(0.0);
    let fed = [
        ("the desired path", work("path")),
        ("the unidirectional links", work("unidirectional")),
        ("the moving obstacle", work("obstacles")),
        ("the field or force laws", work("forces")),
    ];
    let sources: Vec<String> = fed
        .iter()
        .filter(|(_, w)| *w != 0.0)
        .map(|(what, w)| format!("{what} {} J", joules(*w)))
        .collect();
    let mut s = format!(
        "{name}: H goes from {} J to at most {} J and ends at {} J; net energy in: {}; the dampers and friction take {} J.",
        joules(m.initial),
        joules(m.largest),
        joules(m.last),
        if sources.is_empty() {
            "none".to_string()
        } else {
            sources.join(", ")
        },
        joules(work("dissipated"))
    );
    if passive(m) {
        let _ = write!(
            s,
            " The stored energy never exceeds its start plus what the path and the obstacle fed in (excess {} J): \
             the passivity argument holds here.",
            joules(m.passivity_excess)
        );
    } else {
        let through = match (work("unidirectional") > 0.0, work("forces") > 0.0) {
            (true, true) => "the unidirectional links and the field or force laws",
            (false, true) => "the field or force laws",
            _ => {
                "the unidirectional links, whose partner does not feel the link, so that its \
                 motion does work on it"
            }
        };
        let _ = write!(
            s,
            " The stored energy exceeds its start plus what the path and the obstacle fed in by \
             up to {} J, which came in through {through}.",
            joules(m.passivity_excess)
        );
    }
    s
}
