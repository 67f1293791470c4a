//! The figures of a run, one function each, drawn as SVG or PNG by the file's
//! extension: [`snapshots`] of the formation, the leader's [`paths`], its
//! [`tracking_error`], the [`potential`] field of strategies 2 and 3, and the
//! virtual [`energy`].

use std::path::Path;

use formation::energy::{Energy, groups::Store};
use formation::formation::LeaderControl;
use formation::metrics::Metrics;
use formation::potential::{Field, FieldLine, contour};
use formation::run::Run;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::Result;
use crate::plot::{
    Chart, Drawn, Figure, colour_bar, legend, legend_at, legend_line, plane_chart, render,
    time_chart, time_colour,
};
use crate::scene::{
    Scene, draw_goal, draw_links, draw_obstacle_paths, draw_obstacles, draw_workspace, name_robots,
};

/// Pixel size of the snapshots, paths and tracking error.
const SIZE: (u32, u32) = (900, 760);

/// The formation at six points along the leader's path, each in its own colour
/// of a time colour map (with its colour bar), the robots named in the first and
/// the last; the obstacles (a moving one where it was at each snapshot, and its
/// path), a field's workspace border, and the leader's desired and travelled
/// paths (the paper's figures 11, 13, 16, 19, 21).
///
/// # Errors
/// [`crate::Error::Draw`] when the file cannot be drawn.
pub fn snapshots(run: &Run, path: &Path) -> Result<()> {
    render(&Snapshots(Scene::of(run)?), SIZE, path)
}

/// The leader's desired and travelled paths, with the obstacles at the start and
/// the end and a moving obstacle's path; under a field, its contours and its
/// workspace border (the paper's figures 12b, 14b, 17, 20b).
///
/// # Errors
/// [`crate::Error::Draw`] when the file cannot be drawn.
pub fn paths(run: &Run, path: &Path) -> Result<()> {
    render(&Paths(Scene::of(run)?), SIZE, path)
}

/// |q_d − q| of the leader over time (the paper's figures 12a, 14a, 20a); an
/// empty chart for a run without a desired trajectory.
///
/// # Errors
/// [`crate::Error::Draw`] when the file cannot be drawn.
pub fn tracking_error(run: &Run, metrics: &Metrics, path: &Path) -> Result<()> {
    render(&TrackingError { run, metrics }, SIZE, path)
}

/// The virtual energy of a run: its stored parts and their sum `H` over time
/// above, the balance's residual below on its own axis
/// ([`crate::energy_balance`]).
///
/// # Errors
/// [`crate::Error::Draw`] when the file cannot be drawn.
pub fn energy(run: &Run, energy: &Energy, path: &Path) -> Result<()> {
    let stored = Store::ALL.map(Store::name);
    let series: Vec<(String, Vec<f64>)> = energy
        .columns
        .iter()
        .filter(|(name, _)| name == "H" || stored.contains(&name.as_str()))
        .cloned()
        .collect();
    let title = format!("{}: virtual energy (J)", run.scenario.name);
    let residual = energy.column("energy_residual").unwrap_or_default();
    crate::energy_balance(path, &title, &energy.times, &series, residual)
}

/// The potential `field` of a run as a shaded map (dark = high) with contours and
/// field lines of −∇φ started on a ring of points, the obstacles and the goal (the
/// paper's figures 15 and 18).
///
/// # Errors
/// [`crate::Error::Draw`] when the file cannot be drawn.
pub fn potential(run: &Run, field: &Field, path: &Path) -> Result<()> {
    render(&Potential { run, field }, (820, 800), path)
}

struct Snapshots<'a>(Scene<'a>);

impl Figure for Snapshots<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let scene = &self.0;
        let run = scene.run;
        let (plane, bar) = root.split_horizontally(root.dim_in_pixel().0 - BAR_WIDTH);
        let caption = format!("{}: formation snapshots", run.scenario.name);
        let mut chart = plane_chart(&plane, &caption, scene.bounds)?;
        let picks = snapshot_indices(run, scene.leader);
        // Static obstacles once, in grey; a moving one at every snapshot, in the
        // snapshot's colour, over the path of its centre.
        draw_obstacles(&mut chart, run, 0.0, BLACK.mix(0.45), false)?;
        draw_workspace(&mut chart, run)?;
        draw_obstacle_paths(&mut chart, run)?;
        leader_paths(&mut chart, scene)?;
        let offset = 0.035 * (scene.bounds[0][1] - scene.bounds[0][0]);
        for (k, &i) in picks.iter().enumerate() {
            let t = run.times[i];
            // By rank, not by time: snapshots bunch in time where the leader is fast,
            // and each must stand apart from the next.
            let colour = time_colour(k as f64 / (picks.len().max(2) - 1) as f64);
            draw_obstacles(&mut chart, run, t, colour.mix(0.55), true)?;
            let p = &run.positions[i];
            draw_links(&mut chart, p, &scene.links, colour.stroke_width(2))?;
            chart.draw_series(p.iter().enumerate().map(|(r, q)| {
                let size = if r == scene.leader { 7 } else { 4 };
                Circle::new((q[0], q[1]), size, colour.filled())
            }))?;
            let q = p[scene.leader];
            chart.draw_series(std::iter::once(Circle::new(
                (q[0], q[1]),
                7,
                BLACK.stroke_width(1),
            )))?;
            if k == 0 || k + 1 == picks.len() {
                name_robots(&mut chart, p, &run.robots, offset, colour)?;
            }
        }
        draw_goal(&mut chart, run)?;
        legend_at(&mut chart, SeriesLabelPosition::UpperLeft)?;
        let times: Vec<f64> = picks.iter().map(|&i| run.times[i]).collect();
        colour_bar(&bar, &times, PLANE_MARGINS)
    }
}

/// The colour of desired paths: apart from the snapshots' colour map.
pub(crate) const DESIRED: RGBColor = RGBColor(230, 120, 0);

/// Pixels beside the snapshots for their colour bar.
const BAR_WIDTH: u32 = 110;
/// Pixels above and below a plane chart's axes (caption and margin; x labels and
/// margin), so that a colour bar beside it spans the same height.
const PLANE_MARGINS: (u32, u32) = (16 + 30, 16 + 40);

struct Paths<'a>(Scene<'a>);

impl Figure for Paths<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let scene = &self.0;
        let run = scene.run;
        let caption = format!(
            "{}: desired and travelled paths of the leader",
            run.scenario.name
        );
        let mut chart = plane_chart(root, &caption, scene.bounds)?;
        // Under a field the leader's path is the field's doing (figure 17): show
        // its contours and where it ends.
        if let Some(f) = &run.field {
            draw_contours(&mut chart, &f.field, BLUE.mix(0.25))?;
        }
        draw_workspace(&mut chart, run)?;
        draw_obstacle_paths(&mut chart, run)?;
        leader_paths(&mut chart, scene)?;
        let ends = [0, run.times.len() - 1];
        for (k, &i) in ends.iter().enumerate() {
            draw_obstacles(
                &mut chart,
                run,
                run.times[i],
                BLACK.mix(0.15 + 0.5 * shade(k, 2)),
                false,
            )?;
        }
        draw_goal(&mut chart, run)?;
        legend(&mut chart)
    }
}

/// How dark the `k`-th of `count` moments is drawn: faint early, full at the end.
fn shade(k: usize, count: usize) -> f64 {
    0.25 + 0.75 * k as f64 / (count.max(2) - 1) as f64
}

/// The leader's desired path (when it tracks one) and travelled path, labelled.
fn leader_paths<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, scene: &Scene<'_>) -> Drawn {
    let run = scene.run;
    if let Some(desired) = desired_path(run) {
        chart
            .draw_series(DashedLineSeries::new(
                desired,
                10,
                6,
                DESIRED.stroke_width(2),
            ))?
            .label("desired")
            .legend(legend_line(DESIRED.stroke_width(2)));
    }
    let travelled = run
        .positions
        .iter()
        .map(|p| (p[scene.leader][0], p[scene.leader][1]));
    chart
        .draw_series(LineSeries::new(travelled, RED.stroke_width(2)))?
        .label("leader")
        .legend(legend_line(RED.stroke_width(2)));
    Ok(())
}

/// The leader's desired position at every output time, when it tracks a path.
pub(crate) fn desired_path(run: &Run) -> Option<Vec<(f64, f64)>> {
    match &run.scenario.leader {
        LeaderControl::Tracking { trajectory, .. } => {
            let mut d = trajectory.compile().ok()?;
            Some(
                run.times
                    .iter()
                    .map(|&t| {
                        let p = d.at(t).position;
                        (p[0], p[1])
                    })
                    .collect(),
            )
        }
        LeaderControl::Free => None,
    }
}

/// Output indices at which snapshots are drawn: six, spread evenly along the
/// leader's travelled path (evenly in time they would pile up at the goal).
fn snapshot_indices(run: &Run, leader: usize) -> Vec<usize> {
    let mut along = vec![0.0];
    for w in run.positions.windows(2) {
        let (a, b) = (w[0][leader], w[1][leader]);
        along.push(along.last().expect("non-empty") + (b[0] - a[0]).hypot(b[1] - a[1]));
    }
    let total = *along.last().expect("non-empty");
    let mut picks: Vec<usize> = (0..6)
        .map(|k| {
            let target = total * k as f64 / 5.0;
            along
                .iter()
                .position(|&d| d >= target - 1e-12)
                .unwrap_or(along.len() - 1)
        })
        .collect();
    picks.dedup();
    picks
}

struct TrackingError<'a> {
    run: &'a Run,
    metrics: &'a Metrics,
}

impl Figure for TrackingError<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let (run, e) = (self.run, &self.metrics.tracking_error);
        let top = e.iter().copied().fold(0.0, f64::max).max(1e-6) * 1.05;
        let mut chart = time_chart(
            root,
            &format!("{}: leader tracking error", run.scenario.name),
            0.0..*run.times.last().unwrap_or(&1.0),
            0.0..top,
            "t (s)",
            Some("|q_d - q| (m)"),
        )?;
        chart.draw_series(LineSeries::new(
            run.times.iter().copied().zip(e.iter().copied()),
            RED.stroke_width(2),
        ))?;
        Ok(())
    }
}

/// log(φ_max − φ) at every node with its least value and its span: a harmonic
/// field is almost flat far from its low values, and on this scale the far
/// field's shape shows (dark where φ is high).
fn log_depth(field: &Field) -> (Vec<f64>, f64, f64) {
    let values = field.values();
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let depth: Vec<f64> = values.iter().map(|&v| (hi - v).max(1e-12).ln()).collect();
    let (lo, top) = depth
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    (depth, lo, (top - lo).max(f64::MIN_POSITIVE))
}

/// Nine contours of the field, evenly spaced on the scale of [`log_depth`].
fn draw_contours<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    field: &Field,
    colour: RGBAColor,
) -> Drawn {
    let (depth, lo, span) = log_depth(field);
    for k in 1..10 {
        let level = lo + span * f64::from(k) / 10.0;
        chart.draw_series(
            contour(field.lattice(), &depth, level)
                .into_iter()
                .map(|[a, b]| PathElement::new(vec![(a[0], a[1]), (b[0], b[1])], colour)),
        )?;
    }
    Ok(())
}

/// The field lines of −∇φ that [`potential`] draws: from 24 points on a ring
/// across the workspace for a goal-seeking field (strategy 2), just outside the
/// obstacle for an obstacle-only one (strategy 3); starts where no line can be
/// traced are left out.
pub fn field_lines(run: &Run, field: &Field) -> Vec<FieldLine> {
    let l = field.lattice();
    let [[x0, x1], [y0, y1]] = l.bounds();
    let [hx, hy] = l.spacing();
    let around_obstacle = matches!(
        run.scenario.field.as_ref().map(|f| f.law),
        Some(formation::field_spec::FieldLaw::Energy { .. })
    );
    let (cx, cy, r) = match (around_obstacle, run.scenario.obstacles.first()) {
        (true, Some(o)) => (o.center[0], o.center[1], 0.8),
        _ => (
            (x0 + x1) / 2.0,
            (y0 + y1) / 2.0,
            0.45 * (x1 - x0).min(y1 - y0),
        ),
    };
    let step = 0.5 * hx.min(hy);
    (0..24)
        .filter_map(|k| {
            let a = f64::from(k) / 24.0 * std::f64::consts::TAU;
            let start = [cx + r * a.cos(), cy + r * a.sin()];
            field
                .field_line(start, step, 4.0 * (x1 - x0 + y1 - y0))
                .ok()
        })
        .collect()
}

struct Potential<'a> {
    run: &'a Run,
    field: &'a Field,
}

impl Figure for Potential<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let (run, field) = (self.run, self.field);
        let l = field.lattice();
        let caption = format!("{}: potential and field lines", run.scenario.name);
        let mut chart = plane_chart(root, &caption, l.bounds())?;
        let [hx, hy] = l.spacing();
        let (depth, lo, span) = log_depth(field);
        chart.draw_series(
            (0..l.nx())
                .flat_map(|i| (0..l.ny()).map(move |j| (i, j)))
                .map(|(i, j)| {
                    let [x, y] = l.node(i, j);
                    let v = ((depth[l.index(i, j)] - lo) / span).clamp(0.0, 1.0);
                    let grey = (255.0 * (0.2 + 0.8 * v)) as u8;
                    Rectangle::new(
                        [(x - hx / 2.0, y - hy / 2.0), (x + hx / 2.0, y + hy / 2.0)],
                        RGBColor(grey, grey, 255).filled(),
                    )
                }),
        )?;
        draw_contours(&mut chart, field, BLACK.mix(0.5))?;
        for line in field_lines(run, field) {
            chart.draw_series(LineSeries::new(
                line.points.iter().map(|p| (p[0], p[1])),
                RED.mix(0.8),
            ))?;
        }
        draw_obstacles(&mut chart, run, 0.0, BLACK.mix(0.7), false)?;
        draw_goal(&mut chart, run)
    }
}
