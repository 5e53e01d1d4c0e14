//! canopy-plot: line and scatter charts written as PNG and SVG.
//!
//! PNG text is drawn with the Ubuntu Light typeface compiled into the binary (from the
//! `epaint_default_fonts` crate), so figures render on a machine with no fonts installed; SVG
//! text names a generic sans-serif family for the viewer to draw.

use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::Path;
use std::sync::Once;
use thiserror::Error;

/// A failure to draw or write a figure.
#[derive(Debug, Error)]
#[error("{path}: {message}")]
pub struct PlotError {
    /// File being written.
    pub path: String,
    /// What went wrong.
    pub message: String,
}

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    /// A connected line.
    Line,
    /// Unconnected points.
    Points,
}

/// One data series.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates (NaN values break the line).
    pub y: Vec<f64>,
    /// Drawing style.
    pub style: Style,
}

impl Series {
    /// A line series.
    pub fn line(label: &str, x: Vec<f64>, y: Vec<f64>) -> Self {
        Series { label: label.into(), x, y, style: Style::Line }
    }
}

/// A chart: title, axis labels with units, series.
#[derive(Clone, Debug, Default)]
pub struct Chart {
    /// Title.
    pub title: String,
    /// X-axis label, with unit.
    pub x_label: String,
    /// Y-axis label, with unit.
    pub y_label: String,
    /// Series, drawn in order.
    pub series: Vec<Series>,
    /// Fixed x range (default: the data's).
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range (default: the data's, padded).
    pub y_range: Option<(f64, f64)>,
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
    RGBColor(127, 127, 127),
];

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        let font = epaint_default_fonts::UBUNTU_LIGHT;
        for style in [FontStyle::Normal, FontStyle::Bold, FontStyle::Italic, FontStyle::Oblique] {
            // registering a valid embedded TTF cannot fail; a failure would show as missing text
            let _ = plotters::style::register_font("sans-serif", style, font);
        }
    });
}

fn data_range(chart: &Chart) -> ((f64, f64), (f64, f64)) {
    let mut xr = (f64::INFINITY, f64::NEG_INFINITY);
    let mut yr = (f64::INFINITY, f64::NEG_INFINITY);
    for s in &chart.series {
        for (x, y) in s.x.iter().zip(&s.y) {
            if x.is_finite() && y.is_finite() {
                if let Some((a, b)) = chart.x_range
                    && (*x < a || *x > b)
                {
                    continue;
                }
                xr = (xr.0.min(*x), xr.1.max(*x));
                yr = (yr.0.min(*y), yr.1.max(*y));
            }
        }
    }
    let fix = |r: (f64, f64)| {
        if !r.0.is_finite() {
            (0.0, 1.0)
        } else if r.1 - r.0 <= 0.0 {
            (r.0 - 1.0, r.1 + 1.0)
        } else {
            r
        }
    };
    let xr = chart.x_range.unwrap_or(fix(xr));
    let yr = chart.y_range.unwrap_or_else(|| {
        let (a, b) = fix(yr);
        let pad = 0.05 * (b - a);
        (a - pad, b + pad)
    });
    (xr, yr)
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, plotters::coord::Shift>, chart: &Chart) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let ((x0, x1), (y0, y1)) = data_range(chart);
    let mut c = ChartBuilder::on(&root)
        .caption(&chart.title, ("sans-serif", 26))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    c.configure_mesh()
        .x_desc(&chart.x_label)
        .y_desc(&chart.y_label)
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| e.to_string())?;
    for (i, s) in chart.series.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let in_range = |x: &f64| chart.x_range.is_none_or(|(a, b)| *x >= a && *x <= b);
        match s.style {
            Style::Line => {
                // split at NaN so absent stretches are gaps, not straight jumps
                let mut first = true;
                let mut seg: Vec<(f64, f64)> = Vec::new();
                let pts = s.x.iter().zip(&s.y).map(|(x, y)| (*x, *y));
                let mut flush = |seg: &mut Vec<(f64, f64)>, first: &mut bool| -> Result<(), String> {
                    if seg.is_empty() {
                        return Ok(());
                    }
                    let series = c.draw_series(LineSeries::new(seg.drain(..), color.stroke_width(2))).map_err(|e| e.to_string())?;
                    if *first {
                        series.label(s.label.clone()).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
                        *first = false;
                    }
                    Ok(())
                };
                for (x, y) in pts {
                    if x.is_finite() && y.is_finite() && in_range(&x) {
                        seg.push((x, y));
                    } else {
                        flush(&mut seg, &mut first)?;
                    }
                }
                flush(&mut seg, &mut first)?;
            }
            Style::Points => {
                let pts: Vec<(f64, f64)> = s.x.iter().zip(&s.y).filter(|(x, y)| x.is_finite() && y.is_finite() && in_range(x)).map(|(x, y)| (*x, *y)).collect();
                c.draw_series(pts.into_iter().map(|p| Circle::new(p, 2, color.filled())))
                    .map_err(|e| e.to_string())?
                    .label(s.label.clone())
                    .legend(move |(x, y)| Circle::new((x + 10, y), 3, color.filled()));
            }
        }
    }
    if chart.series.len() > 1 || chart.series.iter().any(|s| !s.label.is_empty()) {
        c.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 16))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}

/// Writes `chart` as `<stem>.png` (1000 x 640) and `<stem>.svg` in `dir`.
pub fn write_chart(chart: &Chart, dir: &Path, stem: &str) -> Result<(), PlotError> {
    register_font();
    let png = dir.join(format!("{stem}.png"));
    let svg = dir.join(format!("{stem}.svg"));
    let size = (1000, 640);
    draw(BitMapBackend::new(&png, size).into_drawing_area(), chart).map_err(|message| PlotError { path: png.display().to_string(), message })?;
    draw(SVGBackend::new(&svg, size).into_drawing_area(), chart).map_err(|message| PlotError { path: svg.display().to_string(), message })?;
    Ok(())
}
