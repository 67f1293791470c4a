//! Figures of the paper that are not one run's report: figure 8 (the avoidance
//! function of the obstacle spring) and figure 10 (the scenario and the desired
//! trajectory). Figure 17, the leader's path in strategy 2, is that run's
//! [`crate::figures::paths`].

use std::path::Path;

use formation::obstacle::SpringDamper;
use formation::run::Run;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::{Error, Result};
use crate::figures::{DESIRED, desired_path};
use crate::plot::{Drawn, Figure, legend, legend_line, plane_chart, render, time_chart};
use crate::scene::{Scene, draw_goal, draw_links, draw_obstacles, name_robots};

/// Figure 8: (a) the obstacle spring's force f(l) = k_o/l³ − μ_F (eq. 11) against
/// the distance l to the obstacle's centre, with R_F (eq. 12) and the band of
/// distances the robots of `run` met; (b) the same against δ = R_F − l (eq. 13).
///
/// # Errors
/// [`Error::Draw`] when the file cannot be drawn, or the run has no obstacle
/// spring or no obstacle (there is no function to draw).
pub fn avoidance_function(run: &Run, path: &Path) -> Result<()> {
    let (Some(spring), Some(_)) = (run.scenario.avoidance, run.scenario.obstacles.first()) else {
        return Err(Error::Draw {
            path: path.to_path_buf(),
            message: format!("{} has no obstacle spring to draw", run.scenario.name),
        });
    };
    let met = distance_band(run).unwrap_or_default();
    render(&Avoidance { run, spring, met }, (1100, 520), path)
}

/// The least and the largest distance of any robot to the first obstacle's
/// centre over a run (l of eq. 10); none without an obstacle.
pub fn distance_band(run: &Run) -> Option<(f64, f64)> {
    let o = run.scenario.obstacles.first()?;
    let distances = run.times.iter().zip(&run.positions).flat_map(|(&t, p)| {
        let c = o.center_at(t);
        p.iter().map(move |q| (q[0] - c[0]).hypot(q[1] - c[1]))
    });
    Some(distances.fold((f64::INFINITY, 0.0_f64), |(a, b), l| (a.min(l), b.max(l))))
}

/// Figure 10: (a) the scenario — the desired path, the obstacle, the goal and the
/// robots where they start, coloured by level (leader red, level 1 blue, level 2
/// green) and named; (b) the desired trajectory q_d per axis over time.
///
/// # Errors
/// [`Error::Draw`] when the file cannot be drawn, or the run's leader tracks no
/// path.
pub fn scenario_overview(run: &Run, path: &Path) -> Result<()> {
    let Some(desired) = desired_path(run) else {
        return Err(Error::Draw {
            path: path.to_path_buf(),
            message: format!("{}: the leader tracks no path", run.scenario.name),
        });
    };
    render(
        &Overview {
            scene: Scene::of(run)?,
            desired,
        },
        (1200, 560),
        path,
    )
}

struct Avoidance<'a> {
    run: &'a Run,
    spring: SpringDamper,
    /// The least and largest distance to the obstacle's centre over the run.
    met: (f64, f64),
}

/// The vertical range shown: f(l) grows without bound near the obstacle, and its
/// pull beyond R_F is only μ_F, so the axis is cut to show both.
fn force_range(mu: f64) -> std::ops::Range<f64> {
    -4.0 * mu..30.0 * mu
}

impl Figure for Avoidance<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let SpringDamper { k, mu, .. } = self.spring;
        let r_f = (k / mu).cbrt();
        let f = |l: f64| k / l.powi(3) - mu;
        let (left, right) = root.split_horizontally(root.dim_in_pixel().0 / 2);
        let samples = |a: f64, b: f64| (0..=400).map(move |s| a + (b - a) * f64::from(s) / 400.0);
        let y = force_range(mu);
        // (a) against l.
        let l_max = 1.4 * r_f;
        let mut chart = time_chart(
            &left,
            &format!("(a) f(l) = k_o/l^3 - mu_F, {}", self.run.scenario.name),
            0.0..l_max,
            y.clone(),
            "l: distance to the obstacle's centre (m)",
            Some("f (N)"),
        )?;
        let (near, far) = self.met;
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(near, y.start), (far, y.end)],
                GREEN.mix(0.15).filled(),
            )))?
            .label("distances met in the run")
            .legend(|(x, y)| {
                Rectangle::new([(x, y - 5), (x + 20, y + 5)], GREEN.mix(0.3).filled())
            });
        chart.draw_series(LineSeries::new([(0.0, 0.0), (l_max, 0.0)], BLACK.mix(0.5)))?;
        chart
            .draw_series(LineSeries::new(
                samples(k.cbrt() / (30.0 * mu + mu).cbrt(), l_max).map(|l| (l, f(l))),
                RED.stroke_width(2),
            ))?
            .label("f(l)")
            .legend(legend_line(RED.stroke_width(2)));
        chart
            .draw_series(DashedLineSeries::new(
                [(r_f, y.start), (r_f, y.end)],
                6,
                4,
                BLUE.stroke_width(2),
            ))?
            .label(format!("R_F = {r_f:.2} m"))
            .legend(legend_line(BLUE.stroke_width(2)));
        legend(&mut chart)?;
        // (b) against δ = R_F − l: the spring's own coordinate, in the first and
        // third quadrants.
        let d_min = r_f - l_max;
        let d_max = r_f - k.cbrt() / (31.0 * mu).cbrt();
        let mut chart = time_chart(
            &right,
            "(b) f(delta), delta = R_F - l",
            d_min..r_f,
            y,
            "delta (m)",
            Some("f (N)"),
        )?;
        chart.draw_series(LineSeries::new([(d_min, 0.0), (r_f, 0.0)], BLACK.mix(0.5)))?;
        chart.draw_series(LineSeries::new(
            [(0.0, -4.0 * mu), (0.0, 30.0 * mu)],
            BLACK.mix(0.5),
        ))?;
        chart.draw_series(LineSeries::new(
            samples(d_min, d_max).map(|d| (d, f(r_f - d))),
            RED.stroke_width(2),
        ))?;
        Ok(())
    }
}

struct Overview<'a> {
    scene: Scene<'a>,
    desired: Vec<(f64, f64)>,
}

/// The colour of a hierarchy level, as the paper's figure 10 has them.
fn level_colour(level: u32) -> RGBColor {
    match level {
        0 => RED,
        1 => BLUE,
        _ => RGBColor(0, 150, 0),
    }
}

impl Figure for Overview<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let run = self.scene.run;
        let (left, right) = root.split_horizontally(560);
        let bounds = self.scene.bounds;
        let mut chart = plane_chart(
            &left,
            &format!("(a) {}: the scenario", run.scenario.name),
            bounds,
        )?;
        draw_obstacles(&mut chart, run, 0.0, BLACK.mix(0.6), false)?;
        let style = DESIRED.stroke_width(2);
        chart
            .draw_series(DashedLineSeries::new(
                self.desired.iter().copied(),
                10,
                6,
                style,
            ))?
            .label("desired path")
            .legend(legend_line(style));
        let start = &run.positions[0];
        draw_links(&mut chart, start, &self.scene.links, BLACK.mix(0.4))?;
        let levels: Vec<u32> = run
            .scenario
            .topology()
            .map_err(|e| crate::plot::DrawError(e.to_string()))?
            .robots
            .iter()
            .map(|r| r.level)
            .collect();
        for level in 0..=levels.iter().copied().max().unwrap_or(0) {
            let colour = level_colour(level);
            chart
                .draw_series(
                    start
                        .iter()
                        .zip(&levels)
                        .filter(|(_, l)| **l == level)
                        .map(|(q, _)| Circle::new((q[0], q[1]), 6, colour.filled())),
                )?
                .label(format!("level {level}"))
                .legend(move |(x, y)| Circle::new((x + 10, y), 5, colour.filled()));
        }
        let offset = 0.04 * (bounds[0][1] - bounds[0][0]);
        name_robots(&mut chart, start, &run.robots, offset, BLACK)?;
        draw_goal(&mut chart, run)?;
        legend(&mut chart)?;
        let end = *run.times.last().unwrap_or(&1.0);
        let (lo, hi) = self
            .desired
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.0.min(p.1)), b.max(p.0.max(p.1)))
            });
        let mut chart = time_chart(
            &right,
            "(b) desired trajectory q_d",
            0.0..end,
            (lo - 0.5)..(hi + 0.5),
            "t (s)",
            Some("q_d (m)"),
        )?;
        for (axis, colour, name) in [(0, BLUE, "q_dx"), (1, RED, "q_dy")] {
            let pick = |p: &(f64, f64)| if axis == 0 { p.0 } else { p.1 };
            chart
                .draw_series(LineSeries::new(
                    run.times.iter().copied().zip(self.desired.iter().map(pick)),
                    colour.stroke_width(2),
                ))?
                .label(name)
                .legend(legend_line(colour.stroke_width(2)));
        }
        legend(&mut chart)
    }
}
