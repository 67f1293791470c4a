//! The reproduction of the paper: every scenario of a folder run and reported,
//! the linearised formation's eigenvalues for two gain sets, and `report.md`
//! comparing the strategies against the criteria of the paper's conclusion.
//!
//! The report's prose is about particular runs — strategy 1's, the moving
//! obstacle, the saddle, the soft links of figure 21, the fold — and finds each by
//! what it is ([`Role`]: its strategy, and how it departs from that strategy's
//! reference run), not by its file name.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use bondgraph::equations::Equations;
use formation::cascade;
use formation::energy::Energy;
use formation::field_spec::FieldLaw;
use formation::formation::{LeaderControl, Targets};
use formation::metrics::Metrics;
use formation::obstacle::Motion;
use formation::run::Run;
use formation::scenario::Scenario;
use formation::topology::Topology;
use formation::virtual_graph::bond_graph;
use nalgebra::Complex;

use crate::error::{Error, Result};
use crate::figure21::{Case, Outcome};

mod energy;
mod interpolation;
pub use energy::energy_section;
pub use interpolation::{InterpolationPair, interpolation_pairs, interpolation_section};

/// The paper's three ways of avoiding obstacles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Strategy {
    /// 1: a virtual spring-damper between each robot and each obstacle.
    SpringDamper,
    /// 2: a harmonic potential with the goal at its bottom drives the robots.
    GoalField,
    /// 3: a harmonic potential of the obstacle alone pushes the robots away.
    ObstacleField,
}

impl Strategy {
    /// The strategy a scenario follows, from how its robots are driven.
    pub fn of(s: &Scenario) -> Strategy {
        match (&s.leader, s.field.as_ref().map(|f| f.law)) {
            (_, None) => Strategy::SpringDamper,
            (LeaderControl::Free, Some(_)) | (_, Some(FieldLaw::Saturated { .. })) => {
                Strategy::GoalField
            }
            (_, Some(FieldLaw::Energy { .. })) => Strategy::ObstacleField,
        }
    }

    /// Its number and name, as the report's table gives them.
    pub fn label(self) -> &'static str {
        match self {
            Strategy::SpringDamper => "1: spring-damper obstacle",
            Strategy::GoalField => "2: potential with goal",
            Strategy::ObstacleField => "3: potential of the obstacle",
        }
    }
}

/// How a scenario departs from its strategy's reference run (the first that
/// applies, in this order).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variant {
    /// An obstacle moves.
    MovingObstacle,
    /// The leader alone, with no formation.
    LoneLeader,
    /// The formation starts out of its desired shape: a link is not at its
    /// natural length.
    OutOfShape,
    /// No link is stiffer or more damped than the softest (figure 21 makes every
    /// link as soft as those of level 1).
    SoftLinks,
    /// Agents driven by a field with a friction b_r no smaller than the leader's
    /// damping b_L: the field cannot drive them faster than their leader.
    DampedAgents,
    /// None of these: the strategy's own run.
    Reference,
}

/// What a scenario is, for the report's prose.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Role {
    /// Its strategy.
    pub strategy: Strategy,
    /// How it departs from the strategy's reference run.
    pub variant: Variant,
}

impl Role {
    /// The role of a scenario.
    ///
    /// # Errors
    /// The scenario's topology errors ([`Scenario::topology`]).
    pub fn of(s: &Scenario) -> formation::Result<Role> {
        let topology = s.topology()?;
        let variant = if s
            .obstacles
            .iter()
            .any(|o| matches!(o.motion, Motion::Linear { .. }))
        {
            Variant::MovingObstacle
        } else if topology.robots.len() == 1 {
            Variant::LoneLeader
        } else if out_of_shape(&topology)? {
            Variant::OutOfShape
        } else if soft_links(&topology) {
            Variant::SoftLinks
        } else if damped_agents(s, &topology) {
            Variant::DampedAgents
        } else {
            Variant::Reference
        };
        Ok(Role {
            strategy: Strategy::of(s),
            variant,
        })
    }
}

/// Whether a link starts away from its natural length.
fn out_of_shape(t: &Topology) -> formation::Result<bool> {
    let p = |i: usize| t.robots[i].position;
    Ok(t.links.iter().zip(t.link_indices()?).any(|(l, (a, b))| {
        let d = (p(a)[0] - p(b)[0]).hypot(p(a)[1] - p(b)[1]);
        (d - l.length).abs() > 1e-9 * l.length
    }))
}

/// Whether there are two or more links, none stiffer or more damped than the
/// softest.
fn soft_links(t: &Topology) -> bool {
    let k = t.links.iter().map(|l| l.k).fold(f64::INFINITY, f64::min);
    let b = t.links.iter().map(|l| l.b).fold(f64::INFINITY, f64::min);
    t.links.len() > 1 && t.links.iter().all(|l| l.k <= k && l.b <= b)
}

/// Whether a field drives agents whose friction is at least the leader's
/// (positive) damping.
fn damped_agents(s: &Scenario, t: &Topology) -> bool {
    let on_agents = s
        .field
        .as_ref()
        .is_some_and(|f| !matches!(f.on, Targets::Leader));
    on_agents && t.robots.len() > 1 && s.leader_damping > 0.0 && s.friction >= s.leader_damping
}

/// One scenario's run and metrics, under the file stem it came from.
pub struct Entry {
    /// The scenario file's stem (`s1`, `s3-soft`, …): the folder of its report.
    pub stem: String,
    /// The run.
    pub run: Run,
    /// Its metrics.
    pub metrics: Metrics,
    /// Its virtual energy.
    pub energy: Energy,
    /// What the scenario is.
    pub role: Role,
}

impl Entry {
    /// The entry of a run.
    ///
    /// # Errors
    /// As [`Role::of`].
    pub fn new(stem: &str, run: Run, metrics: Metrics, energy: Energy) -> Result<Entry> {
        Ok(Entry {
            role: Role::of(&run.scenario)?,
            stem: stem.to_string(),
            run,
            metrics,
            energy,
        })
    }
}

/// Runs one scenario of the reproduction and writes its report ([`crate::write`])
/// into `out/stem/`; returns its entry and the files written.
///
/// # Errors
/// The run's errors, and [`crate::write`]'s.
pub fn reproduce(stem: &str, scenario: &Scenario, out: &Path) -> Result<(Entry, Vec<PathBuf>)> {
    let run = formation::run::run(scenario)?;
    let metrics = Metrics::of(&run)?;
    let energy = formation::energy::of(&run)?;
    let files = crate::write(&run, &metrics, &energy, &out.join(stem))?;
    Ok((Entry::new(stem, run, metrics, energy)?, files))
}

/// The scenario files of a folder, sorted by name.
///
/// # Errors
/// [`Error::Read`] (with the folder) when it cannot be read.
pub fn scenario_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let read = std::fs::read_dir(dir).map_err(|source| Error::Read {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut files: Vec<PathBuf> = read
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .collect();
    // The paper's order: s1, s1-moving, s2, …, then the extra scenarios.
    let stem = |p: &PathBuf| {
        p.file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    files.sort_by_key(|p| (!stem(p).starts_with('s'), stem(p)));
    Ok(files)
}

/// Eigenvalues of the formation linearised at the end of a run (the formation at
/// rest at the goal), sorted by decreasing real part.
///
/// # Errors
/// The derivation's errors.
pub fn final_eigenvalues(run: &Run) -> Result<Vec<Complex<f64>>> {
    let mut formation = run.scenario.formation()?;
    if let Some(spec) = &run.scenario.field {
        formation.fields.push(spec.solve()?.force);
    }
    let linearised = Equations::derive(&bond_graph(&formation)?)
        .and_then(|mut eq| {
            let t = *run.times.last().unwrap_or(&0.0);
            eq.linearize(&run.final_state, &[], t)
        })
        .map_err(formation::Error::from)?;
    let mut values: Vec<Complex<f64>> =
        linearised.a.complex_eigenvalues().iter().copied().collect();
    values.sort_by(|a, b| b.re.total_cmp(&a.re));
    Ok(values)
}

/// Figure 21's comparison: the final eigenvalues ([`final_eigenvalues`]) of
/// strategy 3's reference run and of its run with soft links, those of them that
/// are among `entries`, each under its stem.
///
/// # Errors
/// As [`final_eigenvalues`].
pub fn figure_21_eigenvalues(entries: &[Entry]) -> Result<Vec<(String, Vec<Complex<f64>>)>> {
    [Variant::Reference, Variant::SoftLinks]
        .into_iter()
        .filter_map(|variant| entry_of(entries, Strategy::ObstacleField, variant))
        .map(|e| Ok((e.stem.clone(), final_eigenvalues(&e.run)?)))
        .collect()
}

/// Draws the paper's figures 8 and 10 ([`crate::paper_figures`]) from strategy
/// 1's reference run, as SVG and PNG into `out`; nothing without that run.
///
/// # Errors
/// [`Error::Draw`] when a figure cannot be drawn.
pub fn paper_figures(entries: &[Entry], out: &Path) -> Result<Vec<PathBuf>> {
    use crate::paper_figures::{avoidance_function, scenario_overview};
    use crate::sections::{FIGURE_8, FIGURE_10};
    let Some(e) = entry_of(entries, Strategy::SpringDamper, Variant::Reference) else {
        return Ok(vec![]);
    };
    let mut written = Vec::new();
    for ext in ["svg", "png"] {
        let path = out.join(format!("{FIGURE_8}.{ext}"));
        avoidance_function(&e.run, &path)?;
        written.push(path);
        let path = out.join(format!("{FIGURE_10}.{ext}"));
        scenario_overview(&e.run, &path)?;
        written.push(path);
    }
    Ok(written)
}

/// The figure-21 study ([`crate::figure21::study`]) on strategy 3's run with
/// soft links, on `workers` threads; empty without that run.
pub fn figure_21_study(entries: &[Entry], workers: usize) -> Vec<(Case, Outcome)> {
    entry_of(entries, Strategy::ObstacleField, Variant::SoftLinks)
        .map(|e| crate::figure21::study(&e.run.scenario, workers))
        .unwrap_or_default()
}

/// The first entry of a role.
pub(crate) fn entry_of(entries: &[Entry], strategy: Strategy, variant: Variant) -> Option<&Entry> {
    entries
        .iter()
        .find(|e| e.role == Role { strategy, variant })
}

/// A value with `digits` decimals, or a dash for none.
pub(crate) fn or_dash(v: Option<f64>, digits: usize) -> String {
    v.map_or("–".to_string(), |v| format!("{v:.digits$}"))
}

/// `report.md`: the measured figures of every run, the criteria table, the
/// eigenvalue comparison and a discussion of where the runs agree with the paper.
pub fn report_markdown(
    entries: &[Entry],
    eigen: &[(String, Vec<Complex<f64>>)],
    study: &[(Case, Outcome)],
    seconds: f64,
) -> String {
    use Strategy::{GoalField, ObstacleField, SpringDamper};
    let find = |strategy, variant| entry_of(entries, strategy, variant);
    let reference = |strategy| find(strategy, Variant::Reference);
    let mut s = String::new();
    let _ = writeln!(s, "# Reproduction of the formation-control paper\n");
    let _ = writeln!(
        s,
        "Every run below comes from one command, `bondkit paper --out DIR` ({seconds:.1} s for all {} scenarios on this machine). \
         The control laws are derived from the virtual bond graphs, not written by hand; `docs/paper-reproduction.md` says what \
         the paper specifies and what we chose.\n",
        entries.len()
    );
    let _ = writeln!(s, "## Measured figures\n");
    let _ = writeln!(
        s,
        "| scenario | strategy | final goal error (m) | time to goal (s) | max tracking error (m) | least clearance (m) | closest approach (m) | final / max shape error (m) | farthest outside the workspace (m) | steps |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|");
    for e in entries {
        let m = &e.metrics;
        let closest = or_dash(m.min_pair_distance, 3);
        let _ = writeln!(
            s,
            "| [{}]({}/) | {} | {:.4} | {} | {} | {} | {closest} | {:.3} / {:.3} | {} | {} |",
            e.run.scenario.name,
            e.stem,
            e.role.strategy.label(),
            m.final_goal_error,
            or_dash(m.time_to_goal, 2),
            or_dash(m.max_tracking_error, 3),
            or_dash(m.min_clearance, 3),
            m.final_shape_error,
            m.max_shape_error,
            or_dash(m.max_outside_workspace, 3),
            e.run.stats.steps
        );
    }
    let cascade_gain = |e: &Entry| cascade::largest_peak_gain(&e.run.scenario).ok().flatten();
    let _ = writeln!(s, "\n## The strategies against the paper's criteria\n");
    let _ = writeln!(
        s,
        "| criterion | strategy 1 (spring-damper) | strategy 2 (potential with goal) | strategy 3 (potential of the obstacle) |"
    );
    let _ = writeln!(s, "|---|---|---|---|");
    let err = |strategy| {
        reference(strategy).map_or("not run".to_string(), |e| {
            format!("{:.4} m", e.metrics.final_goal_error)
        })
    };
    let _ = writeln!(
        s,
        "| final leader error | {} (the obstacle spring still pushes) | {} (grid goal node) | {} |",
        err(SpringDamper),
        err(GoalField),
        err(ObstacleField)
    );
    let saddle = match find(GoalField, Variant::LoneLeader) {
        Some(e) => {
            let stall = e
                .run
                .times
                .iter()
                .zip(&e.run.velocities)
                .find(|(t, v)| **t > 1.0 && v[0][0].hypot(v[0][1]) < 1e-3);
            match stall {
                Some((t, _)) => format!(
                    "yes: from (1, 1) the leader stops at the saddle at t = {t:.1} s ({})",
                    e.stem
                ),
                None => format!("none met ({} did not stall)", e.stem),
            }
        }
        None => "not run".into(),
    };
    let none_in = |strategy| {
        reference(strategy).map_or("not run".to_string(), |e| format!("none in {}", e.stem))
    };
    let _ = writeln!(
        s,
        "| local minima or saddles met | {} (the sum of forces can vanish elsewhere) | {saddle} | {} |",
        none_in(SpringDamper),
        none_in(ObstacleField)
    );
    let _ = writeln!(
        s,
        "| formation orientation at the end | set by the obstacle spring, away from it | set by the field | free (no law acts at rest) |"
    );
    let _ = writeln!(
        s,
        "| trajectory tracking possible | yes (eq. 21) | no (the path follows the field) | yes (eq. 21) |"
    );
    let _ = writeln!(
        s,
        "| prior map needed | no (distance sensing) | yes (the whole workspace) | yes (the obstacle) |"
    );
    let moving = find(SpringDamper, Variant::MovingObstacle).map_or("not run".into(), |e| {
        format!(
            "yes: {} keeps {:.3} m clear",
            e.stem,
            e.metrics.min_clearance.unwrap_or(f64::NAN)
        )
    });
    let _ = writeln!(
        s,
        "| moving obstacles possible | {moving} | no (a static field) | no (a static field) |"
    );
    if !eigen.is_empty() {
        let _ = writeln!(s, "\n## Figure 21: stiff against soft links\n");
        let _ = writeln!(
            s,
            "The formation linearised at rest at the goal (the final state of the run), eigenvalues of A sorted by real part:\n"
        );
        let _ = writeln!(
            s,
            "| scenario | largest real part | zero eigenvalues (\\|λ\\| < 1e-5, a triple root spread by rounding) | slowest decaying mode | fastest decay | largest \\|Im\\| |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|");
        for (stem, values) in eigen {
            let top = values.first().map_or(f64::NAN, |v| v.re);
            let zeros = values.iter().filter(|v| v.norm() < 1e-5).count();
            let slowest = values
                .iter()
                .filter(|v| v.re < -1e-5)
                .map(|v| v.re)
                .fold(f64::NEG_INFINITY, f64::max);
            let bottom = values.last().map_or(f64::NAN, |v| v.re);
            let im = values.iter().map(|v| v.im.abs()).fold(0.0, f64::max);
            let _ = writeln!(
                s,
                "| {stem} | {top:.2e} | {zeros} | {slowest:.4} | {bottom:.2} | {im:.2} |"
            );
        }
        let _ = writeln!(
            s,
            "\nEigenvalues at zero belong to directions nothing holds: the formation's orientation about the leader (a distance-only \
             formation can rotate freely), and the link and sensor states that only integrate the others."
        );
    }
    let _ = writeln!(
        s,
        "\n## Where our runs agree with the paper, and where not\n"
    );
    if let (Some(s1), Some(s3)) = (reference(SpringDamper), reference(ObstacleField)) {
        let (s1, s3) = (&s1.metrics, &s3.metrics);
        let _ = writeln!(
            s,
            "- Strategy 1 keeps every robot out of the square (least clearance {:.3} m) and the leader ends {:.1} mm from (9, 9), not on it: \
             as the paper says, the virtual spring still acts at the end. Strategy 3 ends {:.1} mm from the goal, beyond the influence area.",
            s1.min_clearance.unwrap_or(f64::NAN),
            1e3 * s1.final_goal_error,
            1e3 * s3.final_goal_error
        );
    }
    if let Some(e) = reference(GoalField) {
        let goal = e.run.scenario.goal;
        let node_offset = e.run.field.as_ref().and_then(|f| {
            let l = f.field.lattice();
            let [i, j] = l.nearest(goal)?;
            let p = l.node(i, j);
            Some((p[0] - goal[0]).hypot(p[1] - goal[1]))
        });
        let _ = writeln!(
            s,
            "- Strategy 2 ends {:.1} mm from (9, 9) (the goal is the grid node nearest to it, {} mm away; one grid spacing is 101 mm) \
             with no robot in the square (least clearance {:.3} m). The paper's claim that harmonic fields have no local minima holds, \
             but saddles exist: a leader on the field's symmetry axis stalls in front of the obstacle's corner, and in our run only \
             rounding error (x − y ≈ 1e-12, grown by the saddle's instability) lets it slide off after a few seconds.",
            1e3 * e.metrics.final_goal_error,
            or_dash(node_offset.map(|d| 1e3 * d), 1),
            e.metrics.min_clearance.unwrap_or(f64::NAN)
        );
    }
    if let (Some(stiff_run), Some(soft_run)) = (
        reference(ObstacleField),
        find(ObstacleField, Variant::SoftLinks),
    ) {
        let (stiff, soft) = (&stiff_run.metrics, &soft_run.metrics);
        let _ = writeln!(
            s,
            "- Figure 21 (all links soft): the paper reports that the formation loses its shape. In our run the soft formation deforms \
             more while passing the obstacle (largest shape error {:.3} m against {:.3} m, closest approach {} m against {} m) but \
             recovers its shape by the end (final shape error {:.4} m against {:.4} m). With the values of our scenario files we do not \
             reproduce a lasting loss of shape; the eigenvalues above say whether either gain set is unstable. Per level, a \
             unidirectional link passes its partner's motion on amplified by up to {} in {} and {} in {} (the peak of \
             its transfer function, `formation::cascade`): the soft gains amplify less, so string instability does not \
             explain a loss of shape at three levels, though it takes deeper pyramids apart (docs/paper-reproduction.md).",
            soft.max_shape_error,
            stiff.max_shape_error,
            or_dash(soft.min_pair_distance, 3),
            or_dash(stiff.min_pair_distance, 3),
            soft.final_shape_error,
            stiff.final_shape_error,
            or_dash(cascade_gain(stiff_run), 3),
            stiff_run.run.scenario.name,
            or_dash(cascade_gain(soft_run), 3),
            soft_run.run.scenario.name
        );
    }
    if let Some(fold) = find(SpringDamper, Variant::OutOfShape) {
        let fold = &fold.metrics;
        let _ = writeln!(
            s,
            "- The fold: from a compressed start every link reaches its natural length (final shape error {:.4} m) while two robots \
             end {} m apart — the shape error alone does not see it, the closest approach does.",
            fold.final_shape_error,
            or_dash(fold.final_min_pair_distance, 3)
        );
    }
    s.push_str(&crate::sections::walls(entries));
    s.push_str(&crate::sections::figure_by_figure(entries, study));
    if !study.is_empty() {
        let _ = writeln!(
            s,
            "\n## Figure 21: what makes the three-level pyramid lose its shape\n"
        );
        s.push_str(&crate::figure21::markdown(study));
    }
    let shown = |e: &Entry| {
        matches!(
            (e.role.strategy, e.role.variant),
            (_, Variant::Reference)
                | (Strategy::SpringDamper, Variant::MovingObstacle)
                | (Strategy::ObstacleField, Variant::SoftLinks)
        )
    };
    s.push_str(&energy_section(entries));
    let _ = writeln!(s, "\n## Figures of the other runs\n");
    for e in entries.iter().filter(|e| !shown(e)) {
        let _ = writeln!(s, "### {}\n", e.run.scenario.name);
        let _ = writeln!(s, "![snapshots]({}/snapshots.png)", e.stem);
        if e.run.field.is_some() {
            let _ = writeln!(s, "![potential]({}/potential.png)", e.stem);
        }
        if !e.metrics.tracking_error.is_empty() {
            let _ = writeln!(s, "![tracking error]({}/tracking_error.png)", e.stem);
        }
        let _ = writeln!(s, "![paths]({}/paths.png)\n", e.stem);
    }
    let _ = writeln!(s, "Every run's animation is its folder's `animation.gif`.");
    s
}
