//! The chart shapes the reports draw, as SVG (no fonts needed).

use plotters::prelude::*;
use recorder::error::{Error, Result};
use std::path::Path;

/// One named line of points.
#[derive(Debug, Clone)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    /// Also mark each point.
    pub markers: bool,
}

const COLOURS: [RGBColor; 6] = [
    RGBColor(200, 30, 30),
    RGBColor(30, 90, 200),
    RGBColor(20, 150, 60),
    RGBColor(150, 60, 170),
    RGBColor(230, 140, 20),
    RGBColor(60, 60, 60),
];

fn bounds(series: &[Series]) -> ((f64, f64), (f64, f64)) {
    let pts = series.iter().flat_map(|s| s.points.iter()).filter(|(x, y)| x.is_finite() && y.is_finite());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in pts {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x0 > x1 {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    let pad = |a: f64, b: f64| if (b - a).abs() < 1e-9 { (a - 1.0, b + 1.0) } else { (a, b) };
    (pad(x0, x1), pad(y0, y1))
}

/// A line chart of several series; `y` fixes the y range when given.
pub fn lines(
    path: &Path,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    series: &[Series],
    y: Option<(f64, f64)>,
) -> Result<()> {
    lines_with_spread(path, title, x_desc, y_desc, series, &[], y)
}

/// [`lines`] with a vertical bar at each point of series `i` from
/// `spread[i]`'s `(x, low, high)` (the spread over seeds, say), each
/// series' bars nudged sideways so that they do not hide one another.
pub fn lines_with_spread(
    path: &Path,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    series: &[Series],
    spread: &[Vec<(f64, f64, f64)>],
    y: Option<(f64, f64)>,
) -> Result<()> {
    let err = |e: &dyn std::fmt::Display| Error::Figure { path: path.to_path_buf(), reason: e.to_string() };
    let root = SVGBackend::new(path, (720, 440)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let ((x0, x1), (y0, y1)) = bounds(series);
    let (y0, y1) = y.unwrap_or((y0, y1));
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(52)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| err(&e))?;
    chart.configure_mesh().x_desc(x_desc).y_desc(y_desc).draw().map_err(|e| err(&e))?;
    for (i, s) in series.iter().enumerate() {
        let colour = COLOURS[i % COLOURS.len()];
        let pts: Vec<(f64, f64)> = s.points.iter().copied().filter(|(x, y)| x.is_finite() && y.is_finite()).collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))
            .map_err(|e| err(&e))?
            .label(s.name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2)));
        if s.markers {
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled()))).map_err(|e| err(&e))?;
        }
        let nudge = (x1 - x0) * 0.006 * (i as f64 - (series.len() as f64 - 1.0) / 2.0);
        let bars =
            spread.get(i).into_iter().flatten().filter(|(x, lo, hi)| x.is_finite() && lo.is_finite() && hi.is_finite());
        chart
            .draw_series(bars.map(|&(x, lo, hi)| {
                let (lo, hi) = (lo.clamp(y0, y1), hi.clamp(y0, y1));
                PathElement::new(vec![(x + nudge, lo), (x + nudge, hi)], colour.mix(0.6).stroke_width(1))
            }))
            .map_err(|e| err(&e))?;
    }
    if series.len() > 1 || series.first().is_some_and(|s| !s.name.is_empty()) {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

/// One band of a raster: a population's rows `lo..hi` and its name.
#[derive(Debug, Clone)]
pub struct Band {
    pub name: String,
    pub lo: f64,
    pub hi: f64,
}

/// A spike raster: one dot per spike at (time, row), coloured by its
/// band; `marks` are vertical lines with a label (tick boundaries, events).
pub fn raster(
    path: &Path,
    title: &str,
    x_desc: &str,
    spikes: &[(f64, f64, usize)],
    bands: &[Band],
    marks: &[(f64, String)],
    x: (f64, f64),
) -> Result<()> {
    let err = |e: &dyn std::fmt::Display| Error::Figure { path: path.to_path_buf(), reason: e.to_string() };
    let root = SVGBackend::new(path, (900, 480)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let y1 = bands.iter().map(|b| b.hi).fold(1.0, f64::max);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(52)
        .build_cartesian_2d(x.0..x.1, 0.0..y1)
        .map_err(|e| err(&e))?;
    chart.configure_mesh().x_desc(x_desc).y_desc("neuron").disable_y_mesh().draw().map_err(|e| err(&e))?;
    for (x, label) in marks {
        let line = vec![(*x, 0.0), (*x, y1)];
        chart.draw_series(LineSeries::new(line, BLACK.mix(0.35).stroke_width(1))).map_err(|e| err(&e))?;
        chart
            .draw_series(std::iter::once(Text::new(label.clone(), (*x, y1 * 0.985), ("sans-serif", 11))))
            .map_err(|e| err(&e))?;
    }
    for (i, b) in bands.iter().enumerate() {
        let colour = COLOURS[i % COLOURS.len()];
        chart
            .draw_series(
                spikes.iter().filter(|s| s.2 == i).map(|&(t, row, _)| Circle::new((t, row), 1, colour.filled())),
            )
            .map_err(|e| err(&e))?
            .label(b.name.clone())
            .legend(move |(x, y)| Circle::new((x + 8, y), 3, colour.filled()));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))?;
    Ok(())
}
