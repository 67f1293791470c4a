//! Shared plotting: the charts every figure is drawn on, axis labels that never
//! read `-0.0`, legends, and drawing a figure into its file; [`time_series`], the
//! plot of `bondkit simulate --plot`, and [`energy_balance`], that of
//! `--plot-energy`.

use std::ops::Range;
use std::path::Path;

use plotters::coord::Shift;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::error::{Error, Result};

/// Why drawing failed, as plotters said it (its errors have one type per backend).
#[derive(Debug)]
pub(crate) struct DrawError(pub(crate) String);

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for DrawError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        DrawError(e.to_string())
    }
}

impl DrawError {
    /// The crate's error for a drawing into `path`.
    pub(crate) fn at(self, path: &Path) -> Error {
        Error::Draw {
            path: path.to_path_buf(),
            message: self.0,
        }
    }
}

/// What drawing returns.
pub(crate) type Drawn<T = ()> = std::result::Result<T, DrawError>;

/// A figure: something drawn on a white area of any backend, SVG or bitmap.
pub(crate) trait Figure {
    /// Draws on `root`, which is already white.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn;
}

/// Draws `figure`, `size` pixels, into `path`: SVG or PNG by its extension.
///
/// # Errors
/// [`Error::Draw`] for another extension (before anything is written), and
/// when drawing or writing fails.
pub(crate) fn render(figure: &impl Figure, size: (u32, u32), path: &Path) -> Result<()> {
    let extension = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match extension.as_deref() {
        Some("svg") => svg(figure, size, path),
        Some("png") => draw_on(figure, BitMapBackend::new(path, size).into_drawing_area())
            .map_err(|e| e.at(path)),
        _ => Err(DrawError("a figure's file name ends in .svg or .png".into()).at(path)),
    }
}

/// Draws `figure`, `size` pixels, into `path` as SVG, whatever its extension.
pub(crate) fn svg(figure: &impl Figure, size: (u32, u32), path: &Path) -> Result<()> {
    draw_on(figure, SVGBackend::new(path, size).into_drawing_area()).map_err(|e| e.at(path))
}

fn draw_on<DB: DrawingBackend>(figure: &impl Figure, root: DrawingArea<DB, Shift>) -> Drawn {
    crate::fonts::register()?;
    root.fill(&WHITE)?;
    figure.draw(&root)?;
    root.present()?;
    Ok(())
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

/// `range` as an axis of a chart, checked: plotters searches for tick
/// positions without end on an axis whose ends or width are not finite
/// numbers, or that has no width, so such an axis is an error that says
/// which axis and why (values beyond what a float holds, or none finite).
pub(crate) fn axis(name: &str, range: Range<f64>) -> Drawn<Range<f64>> {
    let width = range.end - range.start;
    if width.is_finite() && width > 0.0 {
        Ok(range)
    } else {
        Err(DrawError(format!(
            "the {name} axis would run from {:e} to {:e}, which no figure can show \
             (values too large for a floating-point axis, or none that are finite)",
            range.start, range.end
        )))
    }
}

/// A chart with two real axes.
pub(crate) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A chart of the plane in metres on `[[x0, x1], [y0, y1]]`, with a caption and
/// labelled axes.
pub(crate) fn plane_chart<'a, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, Shift>,
    caption: &str,
    [x, y]: [[f64; 2]; 2],
) -> Drawn<Chart<'a, DB>> {
    let mut chart = ChartBuilder::on(root)
        .caption(caption, ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(axis("x", x[0]..x[1])?, axis("y", y[0]..y[1])?)?;
    chart
        .configure_mesh()
        .x_label_formatter(&tick_label)
        .y_label_formatter(&tick_label)
        .x_desc("x (m)")
        .y_desc("y (m)")
        .light_line_style(BLACK.mix(0.03))
        .draw()?;
    Ok(chart)
}

/// A chart of values over time: `t` and `y` the axes' ranges, `t_desc` and
/// `y_desc` their descriptions.
pub(crate) fn time_chart<'a, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, Shift>,
    caption: &str,
    t: Range<f64>,
    y: Range<f64>,
    t_desc: &str,
    y_desc: Option<&str>,
) -> Drawn<Chart<'a, DB>> {
    let mut chart = ChartBuilder::on(root)
        .caption(caption, ("sans-serif", 24))
        .margin(16)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(axis(t_desc, t)?, axis(y_desc.unwrap_or("value"), y)?)?;
    let mut mesh = chart.configure_mesh();
    mesh.x_label_formatter(&tick_label)
        .y_label_formatter(&tick_label)
        .x_desc(t_desc);
    if let Some(desc) = y_desc {
        mesh.y_desc(desc);
    }
    mesh.draw()?;
    Ok(chart)
}

/// A legend entry's sample: a short line in `style`, at a point in pixels.
pub(crate) fn legend_line(style: ShapeStyle) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style)
}

/// The colour of a moment `s` in [0, 1] of a run (0 the start, 1 the end): the
/// viridis map (dark purple, blue, green, yellow: its lightness grows steadily,
/// so the order reads even in grey), stopped before its last, yellow tenth,
/// which white hides.
pub(crate) fn time_colour(s: f64) -> RGBColor {
    // Viridis at 0, 1/4, 1/2, 3/4 and 1, interpolated linearly between.
    const STOPS: [[f64; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let x = 0.9 * s.clamp(0.0, 1.0) * 4.0;
    let k = (x.floor() as usize).min(3);
    let f = x - k as f64;
    let c = |i: usize| (STOPS[k][i] + f * (STOPS[k + 1][i] - STOPS[k][i])).round() as u8;
    RGBColor(c(0), c(1), c(2))
}

/// A vertical colour bar on `area`: one block per moment of `times` (s), in
/// [`time_colour`] of its rank, labelled with its time; `top` and `bottom` are
/// the pixels left free, to line it up with the chart beside it.
pub(crate) fn colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    times: &[f64],
    (top, bottom): (u32, u32),
) -> Drawn {
    let n = times.len().max(1);
    let mut bar = ChartBuilder::on(area)
        .margin_top(top)
        .margin_bottom(bottom)
        .margin_left(6)
        .margin_right(4)
        .build_cartesian_2d(0.0..2.6, 0.0..n as f64)?;
    let label =
        TextStyle::from(("sans-serif", 15).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    for (k, &t) in times.iter().enumerate() {
        let y = k as f64;
        let colour = time_colour(k as f64 / (n.max(2) - 1) as f64);
        bar.draw_series(std::iter::once(Rectangle::new(
            [(0.0, y + 0.05), (0.8, y + 0.95)],
            colour.filled(),
        )))?;
        bar.draw_series(std::iter::once(Text::new(
            format!("{t:.1} s"),
            (0.95, y + 0.5),
            label.clone(),
        )))?;
    }
    Ok(())
}

/// The legend of every labelled series, on a light background with a border.
pub(crate) fn legend<'a, DB: DrawingBackend + 'a>(chart: &mut Chart<'a, DB>) -> Drawn {
    legend_at(chart, SeriesLabelPosition::UpperRight)
}

/// As [`legend`], at `position`.
pub(crate) fn legend_at<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    position: SeriesLabelPosition,
) -> Drawn {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    Ok(())
}

/// Draws every series against `t` into an SVG file, with a legend; the value axis
/// spans the finite values with a margin.
///
/// # Errors
/// [`Error::Draw`] when the file cannot be written.
pub fn time_series(
    path: &Path,
    title: &str,
    t: &[f64],
    series: &[(String, Vec<f64>)],
) -> Result<()> {
    svg(&TimeSeries { title, t, series }, (960, 600), path)
}

/// The energy balance of a run into `path` (SVG or, by its extension, PNG):
/// `series` (the stored energy and the powers) above, the balance's
/// `residual` below on an axis of its own, since it is many orders smaller
/// (in units of a power of ten that its axis labels can show).
///
/// # Errors
/// [`Error::Draw`] when the file cannot be written.
pub fn energy_balance(
    path: &Path,
    title: &str,
    t: &[f64],
    series: &[(String, Vec<f64>)],
    residual: &[f64],
) -> Result<()> {
    // The axis labels have a fixed number of decimals: a residual of 1e-9
    // would read 0.0 at every tick, so it is drawn in units of 10^e.
    let size = residual
        .iter()
        .filter(|r| r.is_finite())
        .fold(0.0f64, |m, r| m.max(r.abs()));
    let e = if size > 0.0 && size < 1e-2 {
        size.log10().floor() as i32
    } else {
        0
    };
    let (name, unit) = match e {
        0 => ("energy_residual".to_string(), 1.0),
        e => (format!("energy_residual (×1e{e})"), 10f64.powi(-e)),
    };
    let residual = [(name, residual.iter().map(|r| r * unit).collect())];
    let figure = EnergyBalance {
        top: TimeSeries { title, t, series },
        bottom: TimeSeries {
            title: "balance residual H(t) − H(0) − ∫(P_sources − P_dissipated) dt",
            t,
            series: &residual,
        },
    };
    render(&figure, (960, 800), path)
}

struct EnergyBalance<'a> {
    top: TimeSeries<'a>,
    bottom: TimeSeries<'a>,
}

impl Figure for EnergyBalance<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let (top, bottom) = root.split_vertically(520);
        self.top.draw(&top)?;
        self.bottom.draw(&bottom)
    }
}

struct TimeSeries<'a> {
    title: &'a str,
    t: &'a [f64],
    series: &'a [(String, Vec<f64>)],
}

impl Figure for TimeSeries<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let t = self.t;
        let (t0, t1) = (
            t.first().copied().unwrap_or(0.0),
            t.last().copied().unwrap_or(1.0),
        );
        let values = self
            .series
            .iter()
            .flat_map(|(_, v)| v.iter().copied())
            .filter(|v| v.is_finite());
        let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
        let (lo, hi) = if lo < hi {
            (lo, hi)
        } else {
            (lo - 1.0, lo + 1.0)
        };
        let pad = 0.05 * (hi - lo);
        let mut chart = time_chart(
            root,
            self.title,
            t0..t1.max(t0 + f64::EPSILON),
            (lo - pad)..(hi + pad),
            "t",
            None,
        )?;
        for (i, (name, v)) in self.series.iter().enumerate() {
            let style = Palette99::pick(i).to_rgba().stroke_width(2);
            chart
                .draw_series(LineSeries::new(
                    t.iter().copied().zip(v.iter().copied()),
                    style,
                ))?
                .label(name.as_str())
                .legend(legend_line(style));
        }
        legend(&mut chart)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_series_beyond_what_an_axis_can_hold_is_refused_not_drawn_forever() {
        let dir = std::env::temp_dir().join(format!("bondkit-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("wide.svg");
        let t = [0.0, 1.0, 2.0];
        for values in [
            vec![-1e308, 0.0, 1e308],
            vec![f64::NAN, f64::INFINITY, f64::NAN],
        ] {
            let series = [("x".to_string(), values)];
            let e = time_series(&path, "too wide", &t, &series).unwrap_err();
            assert!(
                e.to_string().contains("the value axis would run from"),
                "{e}"
            );
        }
        // A range that is wide but holds is drawn.
        let series = [("x".to_string(), vec![-1e300, 0.0, 1e300])];
        time_series(&path, "wide", &t, &series).unwrap();
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn axis_labels_never_read_minus_zero() {
        assert_eq!(tick_label(&-1e-17), "0.0");
        assert_eq!(tick_label(&-0.0), "0.0");
        assert_eq!(tick_label(&-0.5), "-0.5");
        assert_eq!(tick_label(&-20.0), "-20.0");
        assert_eq!(tick_label(&2.25), "2.25");
    }
}
