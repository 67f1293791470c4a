//! Figure 21's question: what makes the paper's three-level pyramid lose its
//! shape under strategy 3? The soft gains alone do not (S3-soft keeps it), so
//! this runs strategy 3 with every link alike over two planes of settings — the
//! agents' friction b_r against the links' damping b, and the links' stiffness k
//! against the obstacle gain k_φ — and judges each run by its final shape error.

use std::fmt::Write as _;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use formation::field_spec::FieldLaw;
use formation::metrics::Metrics;
use formation::scenario::{FormationSpec, Scenario};

/// A final shape error above this (m) counts as a lost shape.
pub const SHAPE_LIMIT: f64 = 0.5;

/// One setting of the study: every link `k`, `b`; the agents' friction; k_φ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Case {
    /// b_r of every agent (N·s/m).
    pub friction: f64,
    /// Stiffness of every link (N/m).
    pub k: f64,
    /// Damping of every link (N·s/m).
    pub b: f64,
    /// The obstacle field's gain k_φ (N·m).
    pub gain: f64,
}

/// How a run of one case ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// It ran to the horizon.
    Ran {
        /// Largest |l − l₀| at the end (m).
        final_shape_error: f64,
        /// Largest |l − l₀| over the run (m).
        max_shape_error: f64,
        /// Closest approach of two robots over the run (m).
        closest: f64,
    },
    /// The run failed (the integrator's message, with the time).
    Failed(String),
}

impl Outcome {
    /// Whether the formation came apart: the run failed or its final shape error
    /// exceeds [`SHAPE_LIMIT`].
    pub fn apart(&self) -> bool {
        match self {
            Outcome::Ran {
                final_shape_error, ..
            } => *final_shape_error > SHAPE_LIMIT,
            Outcome::Failed(_) => true,
        }
    }
}

/// The agents' friction values of the first plane.
pub const FRICTIONS: [f64; 4] = [1.0, 0.3, 0.1, 0.0];
/// The link damping values of the first plane (9 is the paper's soft b).
pub const DAMPINGS: [f64; 4] = [9.0, 3.0, 1.0, 0.0];
/// The link stiffness values of the second plane (20 is the paper's soft k).
pub const STIFFNESSES: [f64; 4] = [20.0, 10.0, 5.0, 2.0];
/// The obstacle gains of the second plane (1000 is the scenario's).
pub const GAINS: [f64; 3] = [1e3, 1e4, 1e5];

/// Every case: b_r × b at k = 20, k_φ = 1000, then k × k_φ at b_r = 1, b = 9
/// (the paper's soft links otherwise).
pub fn cases() -> Vec<Case> {
    let first = FRICTIONS.iter().flat_map(|&friction| {
        DAMPINGS.iter().map(move |&b| Case {
            friction,
            k: 20.0,
            b,
            gain: 1e3,
        })
    });
    let second = STIFFNESSES.iter().flat_map(|&k| {
        GAINS.iter().map(move |&gain| Case {
            friction: 1.0,
            k,
            b: 9.0,
            gain,
        })
    });
    first.chain(second).collect()
}

/// `base` (strategy 3 with a pyramid) with the settings of `case`; none when
/// `base` has no pyramid or no energy field to change.
pub fn scenario_of(base: &Scenario, case: Case) -> Option<Scenario> {
    let mut s = base.clone();
    s.friction = case.friction;
    let FormationSpec::Pyramid { gains, .. } = &mut s.formation else {
        return None;
    };
    for g in gains.iter_mut() {
        g.k = case.k;
        g.b = case.b;
    }
    let field = s.field.as_mut()?;
    let FieldLaw::Energy { gain } = &mut field.law else {
        return None;
    };
    *gain = case.gain;
    Some(s)
}

/// Runs every case on `base` on `workers` threads; cases `base` cannot take
/// ([`scenario_of`]) are left out.
pub fn study(base: &Scenario, workers: usize) -> Vec<(Case, Outcome)> {
    let all: Vec<(Case, Scenario)> = cases()
        .into_iter()
        .filter_map(|c| scenario_of(base, c).map(|s| (c, s)))
        .collect();
    let next = AtomicUsize::new(0);
    let done = Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..workers.clamp(1, all.len().max(1)) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some((case, s)) = all.get(i) else { break };
                    let outcome = judge(s);
                    done.lock()
                        .unwrap_or_else(std::sync::PoisonError::into_inner)
                        .push((i, *case, outcome));
                }
            });
        }
    });
    let mut done = done
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    // The order of `cases`, whichever thread finished first.
    done.sort_by_key(|(i, _, _)| *i);
    done.into_iter().map(|(_, c, o)| (c, o)).collect()
}

fn judge(s: &Scenario) -> Outcome {
    match formation::run::run(s).and_then(|r| Metrics::of(&r)) {
        Ok(m) => Outcome::Ran {
            final_shape_error: m.final_shape_error,
            max_shape_error: m.max_shape_error,
            closest: m.min_pair_distance.unwrap_or(f64::INFINITY),
        },
        Err(e) => Outcome::Failed(e.to_string()),
    }
}

/// A table cell: the final shape error, bold when the shape is lost.
fn cell(outcome: Option<&Outcome>) -> String {
    match outcome {
        None => "–".into(),
        Some(Outcome::Failed(_)) => "**failed**".into(),
        Some(
            o @ Outcome::Ran {
                final_shape_error, ..
            },
        ) => {
            if o.apart() {
                format!("**{final_shape_error:.2}**")
            } else {
                format!("{final_shape_error:.3}")
            }
        }
    }
}

/// The two planes as markdown tables of the final shape error (bold where the
/// shape is lost), then the failures' messages.
pub fn markdown(results: &[(Case, Outcome)]) -> String {
    // The results come in the order of `cases`: plane by plane, row by row.
    let complete = results.len() == cases().len();
    let at = |i: usize| complete.then(|| &results[i].1);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Final shape error (m) at 30 s, every link k = 20 N/m, k_φ = 1000 N·m; rows the agents' friction b_r, columns the links' damping b (N·s/m):\n"
    );
    let _ = write!(s, "| b_r \\ b |");
    for b in DAMPINGS {
        let _ = write!(s, " {b} |");
    }
    let _ = writeln!(s, "\n|---|{}", "---|".repeat(DAMPINGS.len()));
    for (i, br) in FRICTIONS.iter().enumerate() {
        let _ = write!(s, "| {br} |");
        for j in 0..DAMPINGS.len() {
            let _ = write!(s, " {} |", cell(at(i * DAMPINGS.len() + j)));
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(
        s,
        "\nFinal shape error (m) at 30 s, b_r = 1 and every link b = 9 N·s/m; rows the links' stiffness k (N/m), columns the obstacle gain k_φ (N·m):\n"
    );
    let _ = write!(s, "| k \\ k_φ |");
    for g in GAINS {
        let _ = write!(s, " {g:.0e} |");
    }
    let _ = writeln!(s, "\n|---|{}", "---|".repeat(GAINS.len()));
    let first = FRICTIONS.len() * DAMPINGS.len();
    for (i, k) in STIFFNESSES.iter().enumerate() {
        let _ = write!(s, "| {k} |");
        for j in 0..GAINS.len() {
            let _ = write!(s, " {} |", cell(at(first + i * GAINS.len() + j)));
        }
        let _ = writeln!(s);
    }
    if complete {
        let _ = writeln!(s, "\n{}", conclusion(results));
    }
    for (c, o) in results {
        if let Outcome::Failed(why) = o {
            let _ = writeln!(
                s,
                "\n- b_r = {}, k = {}, b = {}, k_φ = {:e}: {why}",
                c.friction, c.k, c.b, c.gain
            );
        }
    }
    s
}

/// What the two planes say, from where the shape is lost.
fn conclusion(results: &[(Case, Outcome)]) -> String {
    let first = FRICTIONS.len() * DAMPINGS.len();
    let (a, b) = results.split_at(first.min(results.len()));
    let lost = |r: &[(Case, Outcome)]| -> Vec<Case> {
        r.iter()
            .filter(|(_, o)| o.apart())
            .map(|(c, _)| *c)
            .collect()
    };
    let (lost_a, lost_b) = (lost(a), lost(b));
    let most_friction = lost_a
        .iter()
        .map(|c| c.friction)
        .fold(f64::NEG_INFINITY, f64::max);
    let paper_friction = a.first().map_or(1.0, |(c, _)| c.friction);
    let at_paper_friction = lost_a
        .iter()
        .filter(|c| c.friction >= paper_friction)
        .count();
    let mut s = format!(
        "The shape is lost in {} of the {} runs of the first plane",
        lost_a.len(),
        a.len()
    );
    if lost_a.is_empty() {
        s.push('.');
    } else {
        s.push_str(&format!(
            ", all with b_r ≤ {most_friction}; at b_r = {paper_friction} {} of them.",
            if at_paper_friction == 0 {
                "none".to_string()
            } else {
                at_paper_friction.to_string()
            }
        ));
    }
    s.push_str(&format!(
        " In the second plane (b_r = 1) it is lost in {} of {}: softer links and a stronger obstacle field deform the \
         pyramid more while it passes, but the agents' friction damps it back into shape. ",
        lost_b.len(),
        b.len()
    ));
    s.push_str(if lost_a.is_empty() {
        "None of the settings reproduces the paper's figure 21."
    } else {
        "The paper's figure 21 (the soft links, the shape lost after the obstacle) is consistent with agents that have little \
         or no friction — the b_r its eq. (3) and (9) name but never give — and not with the soft stiffness or the obstacle \
         gain alone."
    });
    s
}

#[cfg(test)]
mod tests {
    use super::{Case, Outcome, cases, markdown};

    /// Made-up outcomes: the shape is lost exactly when b_r = 0 or k = 2.
    fn outcome(c: &Case) -> Outcome {
        let lost = c.friction <= 0.0 || c.k < 3.0;
        Outcome::Ran {
            final_shape_error: if lost { 0.75 } else { 0.01 },
            max_shape_error: 1.0,
            closest: 1.5,
        }
    }

    #[test]
    fn the_tables_mark_lost_shapes_and_the_conclusion_finds_them() {
        let results: Vec<(Case, Outcome)> = cases().iter().map(|c| (*c, outcome(c))).collect();
        let md = markdown(&results);
        // The first plane's last row (b_r = 0) is lost in every column.
        assert!(
            md.contains("| 0 | **0.75** | **0.75** | **0.75** | **0.75** |"),
            "{md}"
        );
        assert!(md.contains("| 1 | 0.010 | 0.010 | 0.010 | 0.010 |"), "{md}");
        // The second plane's last row (k = 2) likewise.
        assert!(
            md.contains("| 2 | **0.75** | **0.75** | **0.75** |"),
            "{md}"
        );
        assert!(
            md.contains("lost in 4 of the 16 runs of the first plane, all with b_r ≤ 0;"),
            "{md}"
        );
        assert!(md.contains("lost in 3 of 12"), "{md}");
    }

    #[test]
    fn a_failed_run_counts_as_apart_and_is_listed() {
        let mut results: Vec<(Case, Outcome)> = cases().iter().map(|c| (*c, outcome(c))).collect();
        results[0].1 = Outcome::Failed("integration failed at t = 3".into());
        assert!(results[0].1.apart());
        let md = markdown(&results);
        assert!(md.contains("| 1 | **failed** | 0.010 |"), "{md}");
        assert!(md.contains("integration failed at t = 3"), "{md}");
    }
}
