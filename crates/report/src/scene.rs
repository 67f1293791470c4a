//! The plane as the figures and the animation show it: the workspace around a
//! run, its obstacles, its goal and the formation's links.

use formation::obstacle::{Obstacle, Shape};
use formation::run::Run;
use plotters::prelude::*;

use crate::plot::{Chart, Drawn};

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

/// The obstacles as they are at time `t`, in black of opacity `alpha`.
pub(crate) fn draw_obstacles<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    run: &Run,
    t: f64,
    alpha: f64,
) -> Drawn {
    for o in &run.scenario.obstacles {
        chart.draw_series(std::iter::once(Polygon::new(
            obstacle_outline(o, t),
            BLACK.mix(alpha),
        )))?;
    }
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
