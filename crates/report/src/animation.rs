//! The animation of a run: an animated GIF of the formation moving.

use std::path::Path;

use formation::run::Run;
use plotters::prelude::*;

use crate::error::Result;
use crate::plot::{DrawError, Drawn, axis, tick_label};
use crate::scene::{Scene, draw_links, draw_obstacles};

/// An animated GIF of the run: the formation with its links, the obstacles where
/// they are at that time, the leader's path so far, one frame per half second of
/// the run (and the last), shown 100 ms each.
///
/// # Errors
/// [`crate::Error::Draw`] when the file cannot be created or encoded.
pub fn animate(run: &Run, path: &Path) -> Result<()> {
    frames(&Scene::of(run)?, path).map_err(|e| e.at(path))
}

fn frames(scene: &Scene<'_>, path: &Path) -> Drawn {
    let run = scene.run;
    crate::fonts::register()?;
    let root = BitMapBackend::gif(path, (480, 480), 100)
        .map_err(|e| DrawError(e.to_string()))?
        .into_drawing_area();
    let [x, y] = scene.bounds;
    let dt = run
        .times
        .get(1)
        .map_or(1.0, |t1| t1 - run.times[0])
        .max(1e-9);
    let stride = ((0.5 / dt).round() as usize).max(1);
    for i in (0..run.times.len())
        .step_by(stride)
        .chain(std::iter::once(run.times.len() - 1))
    {
        root.fill(&WHITE)?;
        let t = run.times[i];
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("{}  t = {t:.1} s", run.scenario.name),
                ("sans-serif", 18),
            )
            .margin(10)
            .x_label_area_size(24)
            .y_label_area_size(32)
            .build_cartesian_2d(axis("x", x[0]..x[1])?, axis("y", y[0]..y[1])?)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_label_formatter(&tick_label)
            .y_label_formatter(&tick_label)
            .draw()?;
        draw_obstacles(&mut chart, run, t, BLACK.mix(0.6), false)?;
        let trail = run.positions[..=i]
            .iter()
            .map(|p| (p[scene.leader][0], p[scene.leader][1]));
        chart.draw_series(LineSeries::new(trail, RED.mix(0.5)))?;
        let p = &run.positions[i];
        draw_links(&mut chart, p, &scene.links, BLACK)?;
        chart.draw_series(p.iter().enumerate().map(|(r, q)| {
            let colour = if r == scene.leader { RED } else { GREEN };
            Circle::new((q[0], q[1]), 4, colour.filled())
        }))?;
        root.present()?;
    }
    Ok(())
}
