//! Reports of a run: `trajectory.csv`, `summary.json`, and the paper's figures as
//! SVG and PNG (snapshots of the formation, the leader's tracking error, desired
//! and travelled paths).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use serde::Serialize;

use crate::error::{Error, Result};
use crate::formation::LeaderControl;
use crate::metrics::Metrics;
use crate::obstacle::{Obstacle, Shape};
use crate::run::{Run, Timings};
use crate::scenario::Scenario;

/// The document written to `summary.json`.
#[derive(Serialize)]
struct Summary<'a> {
    scenario: &'a str,
    #[serde(flatten)]
    metrics: &'a Metrics,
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
}

fn write_file(path: &Path, contents: &[u8]) -> Result<()> {
    std::fs::write(path, contents).map_err(|e| Error::Write {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// An axis label as plotters writes it, but never `-0.0`: a key point a
/// rounding error below zero is labelled zero.
pub fn tick_label(v: &f64) -> String {
    let label = <RangedCoordf64 as ValueFormatter<f64>>::format(v);
    match label.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => label,
    }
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

/// The summary document as JSON text.
pub fn summary_json(run: &Run, metrics: &Metrics) -> String {
    let s = run.stats;
    let summary = Summary {
        scenario: &run.scenario.name,
        metrics,
        solver: SolverSummary {
            steps: s.steps,
            rejected_steps: s.rejected,
            rhs_evaluations: s.rhs_evals,
            jacobian_evaluations: s.jacobian_evals,
            lu_decompositions: s.lu_decompositions,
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

/// Writes the CSV, the summary and the figures into `dir` (created if needed);
/// returns the files written.
///
/// # Errors
/// [`Error::Write`] when a file cannot be written.
pub fn write(run: &Run, metrics: &Metrics, dir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| Error::Write {
        path: dir.display().to_string(),
        message: e.to_string(),
    })?;
    let mut written = Vec::new();
    for (name, text) in [
        ("trajectory.csv", trajectory_csv(run)),
        ("summary.json", summary_json(run, metrics)),
    ] {
        let path = dir.join(name);
        write_file(&path, text.as_bytes())?;
        written.push(path);
    }
    let figures: [(&str, Figure); 3] = [
        ("snapshots", Figure::Snapshots),
        ("tracking_error", Figure::TrackingError),
        ("paths", Figure::Paths),
    ];
    let gif = dir.join("animation.gif");
    animate(run, &gif).map_err(|message| Error::Write {
        path: gif.display().to_string(),
        message,
    })?;
    written.push(gif);
    if let Some(field) = &run.field {
        for ext in ["svg", "png"] {
            let path = dir.join(format!("potential.{ext}"));
            render_field(&field.field, run, &path)?;
            written.push(path);
        }
    }
    for (name, figure) in figures {
        // Without a desired trajectory there is no tracking error to show.
        if matches!(figure, Figure::TrackingError) && metrics.tracking_error.is_empty() {
            continue;
        }
        for ext in ["svg", "png"] {
            let path = dir.join(format!("{name}.{ext}"));
            render(&figure, run, metrics, &path)?;
            written.push(path);
        }
    }
    Ok(written)
}

/// The figures of a run.
enum Figure {
    /// The formation at a few times, with links and obstacles (figures 11, 13, 16, 19).
    Snapshots,
    /// |q_d − q| of the leader over time (figures 12a, 14a, 20a).
    TrackingError,
    /// Desired and travelled paths of the leader (figures 12b, 14b, 17, 20b).
    Paths,
}

fn render(figure: &Figure, run: &Run, metrics: &Metrics, path: &Path) -> Result<()> {
    let size = (900, 760);
    let result = if path.extension().is_some_and(|e| e == "svg") {
        draw(
            figure,
            run,
            metrics,
            SVGBackend::new(path, size).into_drawing_area(),
        )
    } else {
        draw(
            figure,
            run,
            metrics,
            BitMapBackend::new(path, size).into_drawing_area(),
        )
    };
    result.map_err(|message| Error::Write {
        path: path.display().to_string(),
        message,
    })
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

/// A chart of the plane in metres, with a caption and labelled axes.
type PlaneChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

fn plane_chart<'a, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, Shift>,
    caption: String,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
) -> std::result::Result<PlaneChart<'a, DB>, String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let mut chart = ChartBuilder::on(root)
        .caption(caption, ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(x, y)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_label_formatter(&tick_label)
        .y_label_formatter(&tick_label)
        .x_desc("x (m)")
        .y_desc("y (m)")
        .draw()
        .map_err(err)?;
    Ok(chart)
}

/// The obstacles as they are at time `t`, in black of opacity `alpha`.
fn draw_obstacles<DB: DrawingBackend>(
    chart: &mut PlaneChart<'_, DB>,
    run: &Run,
    t: f64,
    alpha: f64,
) -> std::result::Result<(), String> {
    for o in &run.scenario.obstacles {
        chart
            .draw_series(std::iter::once(Polygon::new(
                obstacle_outline(o, t),
                BLACK.mix(alpha),
            )))
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// The goal, as a cross.
fn draw_goal<DB: DrawingBackend>(
    chart: &mut PlaneChart<'_, DB>,
    run: &Run,
) -> std::result::Result<(), String> {
    let g = run.scenario.goal;
    chart
        .draw_series(std::iter::once(Cross::new(
            (g[0], g[1]),
            8,
            BLACK.stroke_width(2),
        )))
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// The workspace shown: every position, obstacle and the goal, with a margin.
fn bounds(run: &Run) -> ((f64, f64), (f64, f64)) {
    let mut xs: Vec<f64> = run.positions.iter().flatten().map(|p| p[0]).collect();
    let mut ys: Vec<f64> = run.positions.iter().flatten().map(|p| p[1]).collect();
    for o in &run.scenario.obstacles {
        for &t in [0.0, *run.times.last().unwrap_or(&0.0)].iter() {
            let c = o.center_at(t);
            xs.push(c[0]);
            ys.push(c[1]);
        }
    }
    xs.push(run.scenario.goal[0]);
    ys.push(run.scenario.goal[1]);
    let range = |v: &[f64]| {
        let (lo, hi) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        (lo, hi)
    };
    let ((x0, x1), (y0, y1)) = (range(&xs), range(&ys));
    // Equal scales on both axes, so distances look like distances.
    let half = 0.5 * (x1 - x0).max(y1 - y0) + 1.0;
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    ((cx - half, cx + half), (cy - half, cy + half))
}

fn obstacle_outline(o: &Obstacle, t: f64) -> Vec<(f64, f64)> {
    let c = o.center_at(t);
    match o.shape {
        Shape::Square { side } => {
            let h = side / 2.0;
            vec![
                (c[0] - h, c[1] - h),
                (c[0] + h, c[1] - h),
                (c[0] + h, c[1] + h),
                (c[0] - h, c[1] + h),
                (c[0] - h, c[1] - h),
            ]
        }
        Shape::Disc { radius } => (0..=48)
            .map(|k| {
                let a = k as f64 / 48.0 * std::f64::consts::TAU;
                (c[0] + radius * a.cos(), c[1] + radius * a.sin())
            })
            .collect(),
    }
}

fn desired_path(run: &Run) -> Option<Vec<(f64, f64)>> {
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

fn draw<DB: DrawingBackend>(
    figure: &Figure,
    run: &Run,
    metrics: &Metrics,
    root: DrawingArea<DB, Shift>,
) -> std::result::Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let title = &run.scenario.name;
    let leader = run
        .scenario
        .topology()
        .map_err(|e| e.to_string())?
        .leader_index();
    match figure {
        Figure::TrackingError => {
            let e = &metrics.tracking_error;
            let top = e.iter().copied().fold(0.0, f64::max).max(1e-6) * 1.05;
            let mut chart = ChartBuilder::on(&root)
                .caption(
                    format!("{title}: leader tracking error"),
                    ("sans-serif", 24),
                )
                .margin(16)
                .x_label_area_size(40)
                .y_label_area_size(70)
                .build_cartesian_2d(0.0..*run.times.last().unwrap_or(&1.0), 0.0..top)
                .map_err(err)?;
            chart
                .configure_mesh()
                .x_label_formatter(&tick_label)
                .y_label_formatter(&tick_label)
                .x_desc("t (s)")
                .y_desc("|q_d - q| (m)")
                .draw()
                .map_err(err)?;
            chart
                .draw_series(LineSeries::new(
                    run.times.iter().copied().zip(e.iter().copied()),
                    RED.stroke_width(2),
                ))
                .map_err(err)?;
        }
        Figure::Paths | Figure::Snapshots => {
            let ((x0, x1), (y0, y1)) = bounds(run);
            let caption = match figure {
                Figure::Paths => format!("{title}: desired and travelled paths of the leader"),
                _ => format!("{title}: formation snapshots"),
            };
            let mut chart = plane_chart(&root, caption, x0..x1, y0..y1)?;
            let travelled: Vec<(f64, f64)> = run
                .positions
                .iter()
                .map(|p| (p[leader][0], p[leader][1]))
                .collect();
            if let Some(desired) = desired_path(run) {
                chart
                    .draw_series(LineSeries::new(desired, BLUE.mix(0.6).stroke_width(2)))
                    .map_err(err)?
                    .label("desired")
                    .legend(|(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2))
                    });
            }
            chart
                .draw_series(LineSeries::new(travelled, RED.stroke_width(2)))
                .map_err(err)?
                .label("leader")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(2)));
            let times: Vec<usize> = match figure {
                Figure::Snapshots => snapshot_indices(run, leader),
                _ => vec![0, run.times.len() - 1],
            };
            let topo = run.scenario.topology().map_err(|e| e.to_string())?;
            let ends = topo.link_indices().map_err(|e| e.to_string())?;
            for (k, &i) in times.iter().enumerate() {
                let shade = 0.25 + 0.75 * k as f64 / (times.len().max(2) - 1) as f64;
                let t = run.times[i];
                draw_obstacles(&mut chart, run, t, 0.15 + 0.5 * shade)?;
                if matches!(figure, Figure::Snapshots) {
                    let p = &run.positions[i];
                    for &(a, b) in &ends {
                        chart
                            .draw_series(LineSeries::new(
                                [(p[a][0], p[a][1]), (p[b][0], p[b][1])],
                                BLACK.mix(shade),
                            ))
                            .map_err(err)?;
                    }
                    chart
                        .draw_series(
                            p.iter()
                                .map(|q| Circle::new((q[0], q[1]), 4, GREEN.mix(shade).filled())),
                        )
                        .map_err(err)?;
                    let q = p[leader];
                    chart
                        .draw_series(std::iter::once(Circle::new(
                            (q[0], q[1]),
                            6,
                            RED.mix(shade).filled(),
                        )))
                        .map_err(err)?;
                    chart
                        .draw_series(std::iter::once(Text::new(
                            format!("t = {t:.1}"),
                            (q[0] + 0.15, q[1] + 0.15),
                            ("sans-serif", 14),
                        )))
                        .map_err(err)?;
                }
            }
            draw_goal(&mut chart, run)?;
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
                .map_err(err)?;
        }
    }
    root.present().map_err(err)
}

/// The potential as a shaded map (dark = high) with field lines of −∇φ started on
/// a ring of points, the obstacles and the goal (the paper's figures 15 and 18).
fn render_field(field: &crate::potential::Field, run: &Run, path: &Path) -> Result<()> {
    let size = (820, 800);
    let result = if path.extension().is_some_and(|e| e == "svg") {
        draw_field(field, run, SVGBackend::new(path, size).into_drawing_area())
    } else {
        draw_field(
            field,
            run,
            BitMapBackend::new(path, size).into_drawing_area(),
        )
    };
    result.map_err(|message| Error::Write {
        path: path.display().to_string(),
        message,
    })
}

fn draw_field<DB: DrawingBackend>(
    field: &crate::potential::Field,
    run: &Run,
    root: DrawingArea<DB, Shift>,
) -> std::result::Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let l = field.lattice();
    let [[x0, x1], [y0, y1]] = l.bounds();
    let caption = format!("{}: potential and field lines", run.scenario.name);
    let mut chart = plane_chart(&root, caption, x0..x1, y0..y1)?;
    let values = field.values();
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    // A harmonic field is almost flat far from its low values, so shade by
    // log(φ_max − φ): dark where φ is high, and the far field's shape shows.
    let depth: Vec<f64> = values.iter().map(|&v| (hi - v).max(1e-12).ln()).collect();
    let (lo, top) = depth
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let span = (top - lo).max(f64::MIN_POSITIVE);
    let [hx, hy] = l.spacing();
    chart
        .draw_series(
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
        )
        .map_err(err)?;
    for k in 1..10 {
        let level = lo + span * k as f64 / 10.0;
        let segments = crate::potential::contour(l, &depth, level);
        chart
            .draw_series(
                segments.into_iter().map(|[a, b]| {
                    PathElement::new(vec![(a[0], a[1]), (b[0], b[1])], BLACK.mix(0.5))
                }),
            )
            .map_err(err)?;
    }
    // A goal-seeking field (strategy 2) is best seen from a ring across the
    // workspace; an obstacle-only field (strategy 3) from just outside the obstacle.
    let around_obstacle = matches!(
        run.scenario.field.as_ref().map(|f| f.law),
        Some(crate::field_spec::FieldLaw::Energy { .. })
    );
    let (cx, cy, r) = match (around_obstacle, run.scenario.obstacles.first()) {
        (true, Some(o)) => (o.center[0], o.center[1], 0.8),
        _ => (
            (x0 + x1) / 2.0,
            (y0 + y1) / 2.0,
            0.45 * (x1 - x0).min(y1 - y0),
        ),
    };
    let ring: Vec<[f64; 2]> = (0..24)
        .map(|k| {
            let a = k as f64 / 24.0 * std::f64::consts::TAU;
            [cx + r * a.cos(), cy + r * a.sin()]
        })
        .collect();
    let step = 0.5 * hx.min(hy);
    for start in ring {
        if let Ok(line) = field.field_line(start, step, 4.0 * (x1 - x0 + y1 - y0)) {
            chart
                .draw_series(LineSeries::new(
                    line.points.iter().map(|p| (p[0], p[1])),
                    RED.mix(0.8),
                ))
                .map_err(err)?;
        }
    }
    draw_obstacles(&mut chart, run, 0.0, 0.7)?;
    draw_goal(&mut chart, run)?;
    root.present().map_err(err)
}

/// An animated GIF of the run: the formation with its links, the obstacles where
/// they are at that time, the leader's path so far, one frame per half second.
fn animate(run: &Run, path: &Path) -> std::result::Result<(), String> {
    let root = BitMapBackend::gif(path, (480, 480), 100)
        .map_err(|e| e.to_string())?
        .into_drawing_area();
    let ((x0, x1), (y0, y1)) = bounds(run);
    let topo = run.scenario.topology().map_err(|e| e.to_string())?;
    let ends = topo.link_indices().map_err(|e| e.to_string())?;
    let leader = topo.leader_index();
    let dt = run
        .times
        .get(1)
        .map_or(1.0, |t1| t1 - run.times[0])
        .max(1e-9);
    let stride = ((0.5 / dt).round() as usize).max(1);
    let err = |e: DrawingAreaErrorKind<_>| e.to_string();
    for i in (0..run.times.len())
        .step_by(stride)
        .chain(std::iter::once(run.times.len() - 1))
    {
        root.fill(&WHITE).map_err(err)?;
        let t = run.times[i];
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("{}  t = {t:.1} s", run.scenario.name),
                ("sans-serif", 18),
            )
            .margin(10)
            .x_label_area_size(24)
            .y_label_area_size(32)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_label_formatter(&tick_label)
            .y_label_formatter(&tick_label)
            .draw()
            .map_err(err)?;
        for o in &run.scenario.obstacles {
            chart
                .draw_series(std::iter::once(Polygon::new(
                    obstacle_outline(o, t),
                    BLACK.mix(0.6),
                )))
                .map_err(err)?;
        }
        let trail = run.positions[..=i]
            .iter()
            .map(|p| (p[leader][0], p[leader][1]));
        chart
            .draw_series(LineSeries::new(trail, RED.mix(0.5)))
            .map_err(err)?;
        let p = &run.positions[i];
        for &(a, b) in &ends {
            chart
                .draw_series(LineSeries::new(
                    [(p[a][0], p[a][1]), (p[b][0], p[b][1])],
                    BLACK,
                ))
                .map_err(err)?;
        }
        chart
            .draw_series(p.iter().enumerate().map(|(r, q)| {
                let colour = if r == leader { RED } else { GREEN };
                Circle::new((q[0], q[1]), 4, colour.filled())
            }))
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::tick_label;

    #[test]
    fn axis_labels_never_read_minus_zero() {
        assert_eq!(tick_label(&-1e-17), "0.0");
        assert_eq!(tick_label(&-0.0), "0.0");
        assert_eq!(tick_label(&-0.5), "-0.5");
        assert_eq!(tick_label(&-20.0), "-20.0");
        assert_eq!(tick_label(&2.25), "2.25");
    }
}
