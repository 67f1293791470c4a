//! The plane as the figures and the animation show it: the area around a run,
//! its obstacles (and the paths of those that move), its goal, a field's
//! workspace border, the formation's links and its robots' names.

use formation::obstacle::{Motion, Obstacle, Shape};
use formation::run::Run;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::plot::{Chart, Drawn, legend_line};

/// What a picture of the plane is drawn from.
pub(crate) struct Scene<'a> {
    /// The run.
    pub(crate) run: &'a Run,
    /// The leader's robot index.
    pub(crate) leader: usize,
    /// The (follower, partner) robot indices of every link.
    pub(crate) links: Vec<(usize, usize)>,
    /// The workspace shown, `[[x0, x1], [y0, y1]]`.
    pub(crate) bounds: [[f64; 2]; 2],
}

impl<'a> Scene<'a> {
    /// The scene of a run.
    ///
    /// # Errors
    /// The topology's errors (none for a scenario that ran).
    pub(crate) fn of(run: &'a Run) -> formation::Result<Self> {
        let topology = run.scenario.topology()?;
        Ok(Scene {
            run,
            leader: topology.leader_index(),
            links: topology.link_indices()?,
            bounds: bounds(run),
        })
    }
}

/// The workspace shown: every position, obstacle and the goal, with a margin.
fn bounds(run: &Run) -> [[f64; 2]; 2] {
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
        v.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            })
    };
    let ((x0, x1), (y0, y1)) = (range(&xs), range(&ys));
    // Equal scales on both axes, so distances look like distances.
    let half = 0.5 * (x1 - x0).max(y1 - y0) + 1.0;
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    [[cx - half, cx + half], [cy - half, cy + half]]
}

/// An obstacle's outline at time `t`, closed.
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

/// The obstacles as they are at time `t`, filled with `colour`; only those that
/// move when `moving_only`.
pub(crate) fn draw_obstacles<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    run: &Run,
    t: f64,
    colour: RGBAColor,
    moving_only: bool,
) -> Drawn {
    for o in &run.scenario.obstacles {
        if moving_only && !moves(o) {
            continue;
        }
        chart.draw_series(std::iter::once(Polygon::new(
            obstacle_outline(o, t),
            colour,
        )))?;
    }
    Ok(())
}

fn moves(o: &Obstacle) -> bool {
    !matches!(o.motion, Motion::Static)
}

/// The path of every moving obstacle's centre over the run, dashed, labelled
/// for the legend.
pub(crate) fn draw_obstacle_paths<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    run: &Run,
) -> Drawn {
    let end = *run.times.last().unwrap_or(&0.0);
    for (k, o) in run
        .scenario
        .obstacles
        .iter()
        .filter(|o| moves(o))
        .enumerate()
    {
        let centre = |t: f64| {
            let c = o.center_at(t);
            (c[0], c[1])
        };
        let path = (0..=60).map(|s| centre(end * f64::from(s) / 60.0));
        let style = BLACK.mix(0.7).stroke_width(2);
        let series = chart.draw_series(DashedLineSeries::new(path, 8, 6, style))?;
        if k == 0 {
            series
                .label("obstacle's path")
                .legend(legend_line(BLACK.mix(0.7).stroke_width(2)));
        }
    }
    Ok(())
}

/// The field's workspace as a rectangle, for runs with a field: its border is
/// where the field is fixed and beyond which it is not defined.
pub(crate) fn draw_workspace<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, run: &Run) -> Drawn {
    if let Some(f) = &run.scenario.field {
        let [[x0, x1], [y0, y1]] = f.workspace;
        let style = RGBColor(120, 60, 0).stroke_width(2);
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)],
                style,
            )))?
            .label("workspace border")
            .legend(legend_line(style));
    }
    Ok(())
}

/// The robots' names beside them, each pushed away from the formation's centre
/// by `offset` metres so that no link (they all lie inside) crosses a name.
pub(crate) fn name_robots<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    positions: &[[f64; 2]],
    names: &[String],
    offset: f64,
    colour: RGBColor,
) -> Drawn {
    let n = positions.len() as f64;
    let c = positions
        .iter()
        .fold([0.0, 0.0], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n]);
    let style = ("sans-serif", 15)
        .into_font()
        .color(&colour)
        .pos(Pos::new(HPos::Center, VPos::Center));
    chart.draw_series(positions.iter().zip(names).map(|(p, name)| {
        let d = [p[0] - c[0], p[1] - c[1]];
        let r = d[0].hypot(d[1]);
        // A lone robot (or one at the centre) gets its name above it.
        let u = if r > 1e-9 {
            [d[0] / r, d[1] / r]
        } else {
            [0.0, 1.0]
        };
        Text::new(
            name.clone(),
            (p[0] + offset * u[0], p[1] + offset * u[1]),
            style.clone(),
        )
    }))?;
    Ok(())
}

/// The goal, as a cross.
pub(crate) fn draw_goal<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, run: &Run) -> Drawn {
    let g = run.scenario.goal;
    chart.draw_series(std::iter::once(Cross::new(
        (g[0], g[1]),
        8,
        BLACK.stroke_width(2),
    )))?;
    Ok(())
}

/// Every link as a line between its robots at `positions`.
pub(crate) fn draw_links<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    positions: &[[f64; 2]],
    links: &[(usize, usize)],
    style: impl Into<ShapeStyle>,
) -> Drawn {
    let style = style.into();
    let p = positions;
    for &(a, b) in links {
        chart.draw_series(LineSeries::new(
            [(p[a][0], p[a][1]), (p[b][0], p[b][1])],
            style,
        ))?;
    }
    Ok(())
}
