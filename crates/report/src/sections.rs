//! The parts of `report.md` that hold our runs against the paper: strategy 2 at
//! the walls of its workspace, one section per figure of the paper that has a
//! counterpart, and the figure-21 study.

use std::fmt::Write as _;

use formation::field_spec::FieldLaw;
use formation::potential::LineEnd;

use crate::figure21::{Case, Outcome, SHAPE_LIMIT};
use crate::figures::field_lines;
use crate::paper::{Entry, Strategy, Variant, entry_of, or_dash};
use crate::paper_figures::distance_band;
use crate::walls::first_crossing;

/// The files of the paper's figures 8 and 10 that the reproduction draws, under
/// the report's folder.
pub const FIGURE_8: &str = "fig08-avoidance";
/// See [`FIGURE_8`].
pub const FIGURE_10: &str = "fig10-scenario";

fn cap(e: &Entry) -> Option<f64> {
    match e.run.scenario.field.as_ref()?.law {
        FieldLaw::Saturated { max_force, .. } => Some(max_force),
        FieldLaw::Energy { .. } => None,
    }
}

/// "## Strategy 2 at the walls": how far its robots leave the workspace, the
/// forces when the first one crosses, and the run with a wall that holds.
pub fn walls(entries: &[Entry]) -> String {
    let mut s = String::new();
    let reference = entry_of(entries, Strategy::GoalField, Variant::Reference);
    let Some(r) = reference else {
        return s;
    };
    let _ = writeln!(s, "\n## Strategy 2 at the walls of its workspace\n");
    let far = r.metrics.max_outside_workspace.unwrap_or(0.0);
    let crossing = first_crossing(&r.run).ok().flatten();
    match &crossing {
        None => {
            let _ = writeln!(
                s,
                "In {} every robot stays inside the workspace, as the paper's section 5.2 says.",
                r.run.scenario.name
            );
        }
        Some(c) => {
            let _ = writeln!(
                s,
                "The paper says that any trajectory started inside the workspace converges to the goal (section 5.2, figure 15-b). \
                 In {name} the leader does reach the goal, but robots leave the workspace through its border, where φ = 1: one ends up \
                 {far:.2} m outside it (the largest distance of any robot outside, column \"farthest outside\" above). The first to cross \
                 is {robot}, at t = {t:.2} s at ({x:.2}, {y:.2}), at {v:.2} m/s. Its links then pull it with a net {pull:.1} N (the \
                 largest link force in the formation is {top:.1} N then, {ever:.1} N over the run), while the field pushes it back \
                 with at most F_max = {cap} N: unsaturated, k_φ·|∇φ| there is {demand:.0} N. Braking from {v:.2} m/s with \
                 {cap} N takes m·v²/(2·F_max) = {stop:.2} m, so it goes through.\n",
                name = r.run.scenario.name,
                robot = c.robot,
                t = c.time,
                x = c.position[0],
                y = c.position[1],
                v = c.speed,
                pull = c.link_force,
                top = c.largest_link_force,
                ever = c.largest_link_force_ever,
                cap = or_dash(c.max_force, 0),
                demand = c.field_demand,
                stop = r.run.scenario.mass * c.speed * c.speed
                    / (2.0 * c.field_force.max(f64::MIN_POSITIVE)),
            );
        }
    }
    let speed = |e: &Entry, b: f64| cap(e).map(|f| f / b);
    let _ = writeln!(
        s,
        "Why they get there: the field drives every robot, agents included (eq. 2), towards the same goal, and an agent's only \
         brake is its friction. At full force an agent of {name} would reach F_max/b_r = {agent} m/s, its leader \
         F_max/b_L = {leader} m/s: the agents outrun the leader, swing past the goal into the corner and are flung out \
         through the walls, which the capped field makes too soft to stop them; the links then pull them back in.\n",
        name = r.run.scenario.name,
        agent = or_dash(speed(r, r.run.scenario.friction), 1),
        leader = or_dash(speed(r, r.run.scenario.leader_damping), 1),
    );
    if let Some(v) = entry_of(entries, Strategy::GoalField, Variant::DampedAgents) {
        let m = &v.metrics;
        let _ = writeln!(
            s,
            "{name} is {reference} with the agents damped like the leader, b_r = {br} N·s/m. The farthest any robot gets \
             outside the workspace is {far:.3} m (against {far_r:.3} m); the leader ends {goal:.1} mm from the goal and the final \
             shape error is {shape:.3} m (against {goal_r:.1} mm and {shape_r:.3} m). The least clearance to the square is \
             {clear} m ({clear_r} m in {reference}){inside}.\n",
            name = v.run.scenario.name,
            reference = r.run.scenario.name,
            br = v.run.scenario.friction,
            far = m.max_outside_workspace.unwrap_or(0.0),
            far_r = far,
            goal = 1e3 * m.final_goal_error,
            shape = m.final_shape_error,
            goal_r = 1e3 * r.metrics.final_goal_error,
            shape_r = r.metrics.final_shape_error,
            clear = or_dash(m.min_clearance, 3),
            clear_r = or_dash(r.metrics.min_clearance, 3),
            inside = if m.min_clearance.unwrap_or(0.0) < 0.0 {
                ": a robot is dragged through the obstacle's corner by its links instead, the same capped field losing to the \
                 same links"
            } else {
                ""
            },
        );
    }
    let _ = writeln!(
        s,
        "The paper's claim is about a point descending −∇φ (figure 15-b). For a formation it needs two things the paper does \
         not state: agents damped enough that the field cannot drive them past their leader, and a field force that the links \
         cannot beat at the walls and the obstacle. A larger cap alone does not do it: it drives the agents faster still \
         (docs/paper-reproduction.md gives the runs)."
    );
    s
}

/// One figure's section: its title, our figures, what the paper shows, what
/// ours shows, and whether they agree.
fn figure(s: &mut String, title: &str, images: &[String], paper: &str, ours: &str, agree: &str) {
    let _ = writeln!(s, "\n### {title}\n");
    for i in images {
        let _ = writeln!(s, "{i}");
    }
    let _ = writeln!(s, "\n- The paper: {paper}");
    let _ = writeln!(s, "- Ours: {ours}");
    let _ = writeln!(s, "- Agreement: {agree}");
}

fn image(stem: &str, name: &str) -> String {
    format!("![{stem} {name}]({stem}/{name}.png)")
}

/// "## Figure by figure": a section per paper figure with a counterpart.
pub fn figure_by_figure(entries: &[Entry], study: &[(Case, Outcome)]) -> String {
    use Strategy::{GoalField, ObstacleField, SpringDamper};
    let find = |strategy, variant| entry_of(entries, strategy, variant);
    let mut s = String::new();
    let _ = writeln!(s, "\n## Figure by figure\n");
    let _ = writeln!(
        s,
        "Each snapshot figure draws six moments of the run, spread evenly along the leader's path, each in its own colour of \
         the time scale beside it; the robots are named in the first and the last."
    );
    let s1 = find(SpringDamper, Variant::Reference);
    if let Some(e) = s1 {
        let spring = e.run.scenario.avoidance;
        let r_f = spring.map(|a| (a.k / a.mu).cbrt());
        let band = distance_band(&e.run);
        figure(
            &mut s,
            "Figure 8: the avoidance function",
            &[format!("![figure 8]({FIGURE_8}.png)")],
            "f(l) = k_o/l³ − μ_F (eq. 11) falls with the distance to the obstacle and turns into a small pull beyond R_F (eq. 12); \
             in δ = R_F − l (eq. 13) it lies in the first and third quadrants.",
            &format!(
                "the same function for k_o = {}, μ_F = {} (R_F = {} m); the robots of {} stay between {} and {} m from the \
                 obstacle's centre (the shaded band), well inside R_F, so the spring only pushes.",
                or_dash(spring.map(|a| a.k), 0),
                or_dash(spring.map(|a| a.mu), 1),
                or_dash(r_f, 2),
                e.run.scenario.name,
                or_dash(band.map(|b| b.0), 2),
                or_dash(band.map(|b| b.1), 2),
            ),
            "yes: it is the paper's function with the paper's constants.",
        );
        figure(
            &mut s,
            "Figure 10: the scenario and the desired trajectory",
            &[format!("![figure 10]({FIGURE_10}.png)")],
            "the desired path from (1, 1) to (9, 9), the square obstacle at (3.5, 3.5), the six robots in three levels; \
             (b) q_d per axis over time.",
            "the same path, obstacle and levels; q_d is our minimum-jerk law (x arrives at 16 s, y at 20 s), so the path \
             bows below the diagonal, and the pyramid starts in its desired shape trailing the leader.",
            "in layout yes; the time law and the start positions are ours (the paper gives no formula for either).",
        );
        let m = &e.metrics;
        figure(
            &mut s,
            "Figures 11–12: strategy 1",
            &["snapshots", "tracking_error", "paths"].map(|n| image(&e.stem, n)),
            "the spring-damper keeps every agent off the square; the tracking error is small and not quite zero at the end \
             (the spring still pushes); desired and travelled paths nearly coincide.",
            &format!(
                "no robot enters the square (least clearance {} m); the tracking error peaks at {} m while passing the \
                 obstacle and ends at {:.1} mm.",
                or_dash(m.min_clearance, 3),
                or_dash(m.max_tracking_error, 3),
                1e3 * m.final_tracking_error.unwrap_or(f64::NAN)
            ),
            "yes.",
        );
    }
    if let Some(e) = find(SpringDamper, Variant::MovingObstacle) {
        let m = &e.metrics;
        figure(
            &mut s,
            "Figures 13–14: strategy 1, moving obstacle",
            &["snapshots", "tracking_error", "paths"].map(|n| image(&e.stem, n)),
            "every agent avoids the obstacle that crosses the leader's way; the tracking error tends to zero with a \
             permanent offset from the obstacle spring.",
            &format!(
                "the square (its path dashed, drawn where it was at each snapshot) stays at least {} m from every robot; \
                 the tracking error peaks at {} m and ends at {:.1} mm.",
                or_dash(m.min_clearance, 3),
                or_dash(m.max_tracking_error, 3),
                1e3 * m.final_tracking_error.unwrap_or(f64::NAN)
            ),
            "yes (our obstacle's motion is our choice; the paper does not give it).",
        );
    }
    let s2 = find(GoalField, Variant::Reference);
    if let Some(e) = s2 {
        if let Some(f) = &e.run.field {
            let lines = field_lines(&e.run, &f.field);
            let to_goal = lines
                .iter()
                .filter(|l| matches!(l.end, LineEnd::Goal { .. }))
                .count();
            figure(
                &mut s,
                "Figure 15: the potential and its field lines",
                &[image(&e.stem, "potential")],
                "φ high on the border and the obstacle and low at the goal; every field line runs to the goal.",
                &format!(
                    "the same field (shaded on a log scale, since it is nearly flat far from the goal); {to_goal} of the \
                     {} field lines started on a ring across the workspace end at the goal.",
                    lines.len()
                ),
                if to_goal == lines.len() {
                    "yes."
                } else {
                    "partly: some field lines end elsewhere (see the figure)."
                },
            );
        }
        let m = &e.metrics;
        figure(
            &mut s,
            "Figures 16–17: strategy 2 and the leader's path",
            &["snapshots", "paths"].map(|n| image(&e.stem, n)),
            "the field drives the formation to the goal, inside the workspace; the leader's path depends on where it starts \
             and ends on the goal.",
            &format!(
                "the leader descends the field (figure 17: its path over the field's contours) and ends {:.1} mm from (9, 9); \
                 but robots leave the workspace, up to {} m beyond its border (the section on the walls above).",
                1e3 * m.final_goal_error,
                or_dash(m.max_outside_workspace, 2)
            ),
            if m.max_outside_workspace.unwrap_or(0.0) > 0.0 {
                "for the leader yes; for the formation no — the paper's robots stay inside."
            } else {
                "yes."
            },
        );
    }
    let s3 = find(ObstacleField, Variant::Reference);
    if let Some(e) = s3 {
        let m = &e.metrics;
        figure(
            &mut s,
            "Figures 18–20: strategy 3",
            &["potential", "snapshots", "tracking_error", "paths"].map(|n| image(&e.stem, n)),
            "φ is 1 on the obstacle and vanishes beyond an area of influence; the obstacle breaks the formation's structure \
             while it passes and the agents recover it; the tracking error ends at zero.",
            &format!(
                "the shape error peaks at {:.3} m while passing and ends at {:.4} m; the leader ends {:.1} mm from the goal.",
                m.max_shape_error,
                m.final_shape_error,
                1e3 * m.final_goal_error
            ),
            "yes.",
        );
    }
    if let Some(e) = find(ObstacleField, Variant::SoftLinks) {
        let m = &e.metrics;
        let lost = study.iter().filter(|(_, o)| o.apart()).count();
        figure(
            &mut s,
            "Figure 21: the soft formation",
            &[image(&e.stem, "snapshots")],
            "with every link as soft as level 1 the robots still avoid the obstacle, but the formation is no longer the \
             desired one.",
            &format!(
                "with the paper's soft gains and our b_r = {} the formation deforms more while passing (largest shape error \
                 {:.3} m) but ends in shape ({:.4} m); of the {} settings of the study below, {lost} end with a shape error \
                 above {SHAPE_LIMIT} m or fail.",
                e.run.scenario.friction,
                m.max_shape_error,
                m.final_shape_error,
                study.len()
            ),
            "no, with our friction; see the study for the settings the paper's figure is consistent with.",
        );
    }
    s
}
