//! Heat maps of a sweep: one metric coloured over two axes (`bondkit sweep
//! plot`), SVG or PNG by the file's extension.
//!
//! Cells are evenly sized whatever the axis values (a log range of frictions
//! gets as much room per value as a linear one), labelled with the values. A
//! run whose formation came apart is crossed out; a cell whose run gave no
//! value (a solver failure, an invalid point) is grey; a cell the sweep has
//! no point for is left white. The colour bar on the right gives the scale,
//! linear or logarithmic.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use sweep::grid::Grid;

use crate::error::Result;
use crate::plot::{Drawn, Figure, axis, render};

/// How to draw a heat map.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// The caption.
    pub title: String,
    /// Colour by log₁₀ of the metric (cells with values ≤ 0 are then grey).
    pub log: bool,
}

/// Draws `grid` into `path`.
///
/// # Errors
/// [`crate::Error::Draw`] when the file cannot be drawn.
pub fn heatmap(grid: &Grid, options: &Options, path: &Path) -> Result<()> {
    let width = 420 + 36 * grid.xs.len().clamp(6, 30) as u32;
    let height = 260 + 30 * grid.ys.len().clamp(6, 30) as u32;
    render(&HeatMap { grid, options }, (width, height), path)
}

struct HeatMap<'a> {
    grid: &'a Grid,
    options: &'a Options,
}

/// Viridis at five evenly spaced points; colours between are interpolated.
const VIRIDIS: [(u8, u8, u8); 5] = [
    (68, 1, 84),
    (59, 82, 139),
    (33, 145, 140),
    (94, 201, 98),
    (253, 231, 37),
];

/// The colour of `f` in [0, 1] on the viridis scale.
pub fn colour(f: f64) -> RGBColor {
    let f = f.clamp(0.0, 1.0) * (VIRIDIS.len() - 1) as f64;
    let i = (f.floor() as usize).min(VIRIDIS.len() - 2);
    let t = f - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |x: u8, y: u8| (f64::from(x) + t * (f64::from(y) - f64::from(x))).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The grey of a cell without a value.
const NO_VALUE: RGBColor = RGBColor(190, 190, 190);

/// An axis value as a short label: numbers to three significant digits.
fn short(label: &str) -> String {
    let Ok(x) = label.parse::<f64>() else {
        return label.to_string();
    };
    if !x.is_normal() {
        return label.to_string();
    }
    let decimals = (2 - x.abs().log10().floor() as i32).max(0) as usize;
    let text = format!("{x:.decimals$}");
    if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    }
}

/// The label of the cell centred on `v`, if `v` is a cell's centre.
fn label_at(labels: &[String], v: f64) -> String {
    let i = v.round();
    if (v - i).abs() > 1e-6 || i < 0.0 {
        return String::new();
    }
    labels.get(i as usize).map(|l| short(l)).unwrap_or_default()
}

impl HeatMap<'_> {
    /// The scale's value of a metric value: itself, or its log₁₀.
    fn scaled(&self, v: f64) -> Option<f64> {
        match self.options.log {
            true if v > 0.0 => Some(v.log10()),
            true => None,
            false => Some(v).filter(|v| v.is_finite()),
        }
    }

    /// The lowest and highest scaled values.
    fn range(&self) -> (f64, f64) {
        let (lo, hi) = self
            .grid
            .values
            .iter()
            .flatten()
            .filter_map(|&v| self.scaled(v))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        if lo > hi {
            (0.0, 1.0)
        } else if hi - lo < f64::EPSILON * lo.abs().max(1.0) {
            // One value: a scale around it.
            (lo - 0.5, hi + 0.5)
        } else {
            (lo, hi)
        }
    }

    fn cells<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Drawn {
        let g = self.grid;
        let (nx, ny) = (g.xs.len() as f64, g.ys.len() as f64);
        let mut chart = ChartBuilder::on(area)
            .caption(&self.options.title, ("sans-serif", 22))
            .margin(16)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(-0.5..nx - 0.5, -0.5..ny - 0.5)?;
        let x_label = |v: &f64| label_at(&g.xs, *v);
        let y_label = |v: &f64| label_at(&g.ys, *v);
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(g.xs.len().min(12))
            .y_labels(g.ys.len().min(16))
            .x_label_formatter(&x_label)
            .y_label_formatter(&y_label)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .x_desc(&g.x)
            .y_desc(&g.y)
            .draw()?;
        let (lo, hi) = self.range();
        let at = |i: usize, j: usize| j * g.xs.len() + i;
        let corners = |i: usize, j: usize| {
            let (x, y) = (i as f64, j as f64);
            [(x - 0.5, y - 0.5), (x + 0.5, y + 0.5)]
        };
        let cells = (0..g.ys.len()).flat_map(|j| (0..g.xs.len()).map(move |i| (i, j)));
        chart.draw_series(cells.clone().filter_map(|(i, j)| {
            g.statuses[at(i, j)].as_ref()?;
            let fill = match g.values[at(i, j)].and_then(|v| self.scaled(v)) {
                Some(v) => colour((v - lo) / (hi - lo)),
                None => NO_VALUE,
            };
            Some(Rectangle::new(corners(i, j), fill.filled()))
        }))?;
        // A cross over each run that came apart.
        let crossed = cells.filter(|&(i, j)| g.statuses[at(i, j)].as_deref() == Some("came apart"));
        for (i, j) in crossed {
            let [(x0, y0), (x1, y1)] = corners(i, j);
            let (dx, dy) = (0.2 * (x1 - x0), 0.2 * (y1 - y0));
            let style = WHITE.stroke_width(2);
            chart.draw_series([
                PathElement::new(vec![(x0 + dx, y0 + dy), (x1 - dx, y1 - dy)], style),
                PathElement::new(vec![(x0 + dx, y1 - dy), (x1 - dx, y0 + dy)], style),
            ])?;
        }
        Ok(())
    }

    fn colour_bar<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Drawn {
        let (lo, hi) = self.range();
        let log = self.options.log;
        let mut chart = ChartBuilder::on(area)
            .margin_top(56)
            .margin_bottom(66)
            .margin_right(10)
            .y_label_area_size(60)
            .caption(
                if log {
                    format!("log₁₀ {}", self.grid.metric)
                } else {
                    self.grid.metric.clone()
                },
                ("sans-serif", 14),
            )
            .build_cartesian_2d(0.0..1.0, axis("colour", lo..hi)?)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_labels(8)
            .y_label_formatter(&crate::plot::tick_label)
            .label_style(("sans-serif", 13))
            .draw()?;
        const STRIPS: usize = 100;
        chart.draw_series((0..STRIPS).map(|k| {
            let (a, b) = (k as f64 / STRIPS as f64, (k + 1) as f64 / STRIPS as f64);
            let y = |f: f64| lo + f * (hi - lo);
            Rectangle::new([(0.0, y(a)), (1.0, y(b))], colour(a).filled())
        }))?;
        area.draw(&Text::new(
            "× came apart",
            (8, area.dim_in_pixel().1 as i32 - 50),
            ("sans-serif", 13),
        ))?;
        area.draw(&Text::new(
            "grey: no value",
            (8, area.dim_in_pixel().1 as i32 - 32),
            ("sans-serif", 13),
        ))?;
        Ok(())
    }
}

impl Figure for HeatMap<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let width = root.dim_in_pixel().0;
        let (cells, bar) = root.split_horizontally(width.saturating_sub(170));
        self.cells(&cells)?;
        self.colour_bar(&bar)
    }
}

#[cfg(test)]
mod tests {
    use super::{colour, short};
    use plotters::style::RGBColor;

    #[test]
    fn the_scale_runs_through_viridis() {
        assert_eq!(colour(0.0), RGBColor(68, 1, 84));
        assert_eq!(colour(1.0), RGBColor(253, 231, 37));
        assert_eq!(colour(0.5), RGBColor(33, 145, 140));
        // Halfway between the first two anchors.
        assert_eq!(colour(0.125), RGBColor(64, 42, 112));
    }

    #[test]
    fn labels_keep_three_significant_digits() {
        assert_eq!(short("0.5"), "0.5");
        assert_eq!(short("12.3456"), "12.3");
        assert_eq!(short("40"), "40");
        assert_eq!(short("0.012345"), "0.0123");
        assert_eq!(short("Rodas4"), "Rodas4");
    }
}
