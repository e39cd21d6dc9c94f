//! Figures from in-memory results, rendered with plotters into SVG text or
//! PNG bytes (the caller writes them; see [`crate::io::write_output`]).
//!
//! Text uses DejaVu Sans, embedded in the binary (Bitstream Vera licence,
//! `src/fonts/DejaVuSans-LICENSE.txt`), so no system font is needed.

use crate::error::{Error, Result};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};
use std::sync::Once;

static FONT: &[u8] = include_bytes!("fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn ensure_font() {
    REGISTER.call_once(|| {
        // the embedded file is a valid TTF; failure here is a build defect
        let _ = register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// One line of a chart.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend text; empty: not in the legend (a panel without a labelled
    /// series has no legend; its title says what the line is).
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// Dashed (reference curves) or solid.
    pub dashed: bool,
    /// Draw markers at the points.
    pub markers: bool,
    /// Points only (small dots, no connecting line): measured data.
    pub scatter: bool,
}

/// One chart: axes with units in their labels.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Title above the chart.
    pub title: String,
    /// x-axis label, with unit.
    pub x_label: String,
    /// y-axis label, with unit.
    pub y_label: String,
    /// The lines (with [`Panel::bars`]: one series per group of bars, its
    /// `y` one value per category).
    pub series: Vec<Series>,
    /// Logarithmic y axis (non-positive values are left out).
    pub log_y: bool,
    /// Grouped bar chart over these categories (x is ignored) instead of
    /// lines.
    pub bars: Option<Vec<String>>,
}

/// Output format, from the file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Scalable vector graphics.
    Svg,
    /// Portable network graphics.
    Png,
}

impl Format {
    /// `.svg` or `.png` (case-insensitive), `-` (standard output) SVG; anything else is an error naming the file.
    pub fn from_path(path: &std::path::Path) -> Result<Self> {
        if path.as_os_str() == "-" {
            return Ok(Format::Svg);
        }
        match path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref() {
            Some("svg") => Ok(Format::Svg),
            Some("png") => Ok(Format::Png),
            _ => Err(Error::Input(format!("{}: plot file must end in .svg or .png", path.display()))),
        }
    }
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(0, 0, 0),
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
];

fn range(vals: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-300 {
        return (lo - 0.5, hi + 0.5);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

fn series_color(s: &Series, i: usize) -> RGBColor {
    // reference (dashed) curves in black, the others in the palette
    if s.dashed {
        PALETTE[0]
    } else {
        PALETTE[1 + i % (PALETTE.len() - 1)]
    }
}

fn legend<'a, DB: DrawingBackend + 'a, X: Ranged, Y: Ranged>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    p: &Panel,
    at: SeriesLabelPosition,
) -> std::result::Result<(), String> {
    if p.series.iter().all(|s| s.label.is_empty()) {
        return Ok(());
    }
    chart
        .configure_series_labels()
        .position(at)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(|e| e.to_string())
}

fn draw_bars<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel, cats: &[String]) -> std::result::Result<(), String> {
    let (y0, y1) = range(p.series.iter().flat_map(|s| s.y.iter().copied()).chain([0.0]));
    // headroom for the legend in the upper right
    let y1 = y1 + 0.25 * (y1 - y0);
    let n = cats.len().max(1);
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(0.0..n as f64, y0.min(0.0)..y1)
        .map_err(|e| e.to_string())?;
    let labels = cats.to_vec();
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(n * 2 + 1)
        .x_label_formatter(&move |x: &f64| {
            let i = x.floor() as usize;
            if (x - i as f64 - 0.5).abs() < 0.26 && i < labels.len() {
                labels[i].clone()
            } else {
                String::new()
            }
        })
        .x_desc(&p.x_label)
        .y_desc(&p.y_label)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| e.to_string())?;
    let k = p.series.len().max(1) as f64;
    let width = 0.8 / k;
    for (i, s) in p.series.iter().enumerate() {
        let color = PALETTE[1 + i % (PALETTE.len() - 1)];
        let rects: Vec<Rectangle<(f64, f64)>> = s
            .y
            .iter()
            .enumerate()
            .take(n)
            .map(|(c, &v)| {
                let x = c as f64 + 0.1 + i as f64 * width;
                Rectangle::new([(x, 0.0), (x + width * 0.9, v)], color.filled())
            })
            .collect();
        let anno = chart.draw_series(rects).map_err(|e| e.to_string())?;
        if !s.label.is_empty() {
            anno.label(&s.label).legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], color.filled()));
        }
    }
    legend(&mut chart, p, SeriesLabelPosition::UpperRight)
}

/// The lines (dashed, solid, points only, with markers) of a panel, on a
/// linear or logarithmic y axis; points whose y fails `keep` are left out.
fn draw_series<'a, DB: DrawingBackend + 'a, Y: Ranged<ValueType = f64>>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>,
    p: &Panel,
    keep: impl Fn(f64) -> bool,
) -> std::result::Result<(), String> {
    for (i, s) in p.series.iter().enumerate() {
        let color = series_color(s, i);
        let pts: Vec<(f64, f64)> = s.x.iter().copied().zip(s.y.iter().copied()).filter(|(_, y)| keep(*y)).collect();
        let style = ShapeStyle { color: color.to_rgba(), filled: false, stroke_width: 2 };
        let anno = if s.dashed {
            chart.draw_series(DashedLineSeries::new(pts.clone(), 8, 5, style)).map_err(|e| e.to_string())?
        } else if s.scatter || (s.markers && s.x.len() < 2) {
            chart
                .draw_series(pts.iter().map(|&(x, y)| Circle::new((x, y), 1, color.filled())))
                .map_err(|e| e.to_string())?
        } else {
            // points less than 2 pixels from the last one drawn add nothing
            // but a stair of sub-pixel segments, which a 2-pixel stroke
            // renders ragged (a densely sampled loop)
            let mut last: Option<(i32, i32)> = None;
            let line: Vec<(f64, f64)> = pts
                .iter()
                .copied()
                .enumerate()
                .filter(|&(i, p)| {
                    let px = chart.backend_coord(&p);
                    let far = last.is_none_or(|l| (px.0 - l.0).abs().max((px.1 - l.1).abs()) >= 2);
                    if far || i + 1 == pts.len() {
                        last = Some(px);
                    }
                    far || i + 1 == pts.len()
                })
                .map(|(_, p)| p)
                .collect();
            chart.draw_series(LineSeries::new(line, style)).map_err(|e| e.to_string())?
        };
        // the swatch draws as the series does: dashed, solid, or points
        let (a, b, r) = if s.dashed {
            ((0, 8), (13, 21), 0)
        } else if s.scatter {
            ((12, 12), (12, 12), 3)
        } else {
            ((0, 12), (12, 24), if s.markers { 3 } else { 0 })
        };
        let dot = color.filled();
        if !s.label.is_empty() {
            anno.label(&s.label).legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(a.0, 0), (a.1, 0)], style)
                    + PathElement::new(vec![(b.0, 0), (b.1, 0)], style)
                    + Circle::new((12, 0), r, dot)
            });
        }
        if s.markers {
            chart
                .draw_series(pts.iter().map(|&(x, y)| Circle::new((x, y), 3, color.filled())))
                .map_err(|e| e.to_string())?;
        }
    }
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> std::result::Result<(), String> {
    if let Some(cats) = &p.bars {
        return draw_bars(area, p, cats);
    }
    let (x0, x1) = range(p.series.iter().flat_map(|s| s.x.iter().copied()));
    if p.log_y {
        let pos = p.series.iter().flat_map(|s| s.y.iter().copied()).filter(|v| *v > 0.0 && v.is_finite());
        let (lo, hi) = pos.fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
        let (lo, hi) = if lo.is_finite() && hi > lo { (lo / 2.0, hi * 2.0) } else { (1e-3, 1.0) };
        let mut chart = ChartBuilder::on(area)
            .caption(&p.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(80)
            .build_cartesian_2d(x0..x1, (lo..hi).log_scale())
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(&p.x_label)
            .y_desc(&p.y_label)
            .y_label_formatter(&|v: &f64| format!("{v:.0e}"))
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| e.to_string())?;
        draw_series(&mut chart, p, |y| y > 0.0 && y.is_finite())?;
        // spectra fall with frequency: the upper right is free
        return legend(&mut chart, p, SeriesLabelPosition::UpperRight);
    }
    let (y0, y1) = range(p.series.iter().flat_map(|s| s.y.iter().copied()));
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(&p.x_label)
        .y_desc(&p.y_label)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| e.to_string())?;
    draw_series(&mut chart, p, |_| true)?;
    let at = emptiest_corner(p, (x0, x1), (y0, y1));
    legend(&mut chart, p, at)
}

/// The corner of a linear chart over x ∈ [x0, x1], y ∈ [y0, y1] with the
/// fewest points under a legend (taken as 45 % of the width, 40 % of the
/// height): upper left first on a tie (loops and growing curves run from
/// lower left to upper right), then upper right, lower right, lower left.
fn emptiest_corner(p: &Panel, (x0, x1): (f64, f64), (y0, y1): (f64, f64)) -> SeriesLabelPosition {
    let (w, h) = (0.45 * (x1 - x0), 0.4 * (y1 - y0));
    let corners = [(x0, y1 - h), (x1 - w, y1 - h), (x1 - w, y0), (x0, y0)];
    let count = |(cx, cy): (f64, f64)| {
        p.series
            .iter()
            .flat_map(|s| s.x.iter().zip(&s.y))
            .filter(|(x, y)| **x >= cx && **x <= cx + w && **y >= cy && **y <= cy + h)
            .count()
    };
    let counts = corners.map(count);
    let best = (0..4).min_by_key(|&i| (counts[i], i)).unwrap_or(0);
    [SeriesLabelPosition::UpperLeft, SeriesLabelPosition::UpperRight, SeriesLabelPosition::LowerRight, SeriesLabelPosition::LowerLeft]
        [best]
        .clone()
}

fn draw_all<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: Option<&str>,
    panels: &[Panel],
    cols: usize,
) -> std::result::Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = match title {
        Some(t) => root.titled(t, ("sans-serif", 24)).map_err(|e| e.to_string())?,
        None => root,
    };
    let cols = cols.clamp(1, panels.len().max(1));
    let rows = panels.len().div_ceil(cols).max(1);
    let areas = root.split_evenly((rows, cols));
    for (a, p) in areas.iter().zip(panels) {
        draw_panel(a, p)?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Render panels side by side; `name` only labels errors.
pub fn render(panels: &[Panel], format: Format, width: u32, height: u32, name: &str) -> Result<Vec<u8>> {
    render_grid(panels, panels.len(), format, width, height, name)
}

/// Render panels in a grid of `cols` columns (rows as needed), filled row by
/// row; `name` only labels errors.
pub fn render_grid(panels: &[Panel], cols: usize, format: Format, width: u32, height: u32, name: &str) -> Result<Vec<u8>> {
    render_titled(None, panels, cols, format, width, height, name)
}

/// A figure of a report: panels in a grid under an optional title, with the
/// file stem it is written under and its caption.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File name without extension (`fig05_energy`).
    pub stem: String,
    /// Caption in the report (`Fig. 5: …`).
    pub caption: String,
    /// Title drawn above the panels; none: the panels' own titles only.
    pub title: Option<String>,
    /// The panels, filled row by row.
    pub panels: Vec<Panel>,
    /// Columns of the grid.
    pub cols: usize,
    /// Width and height (pixels).
    pub size: (u32, u32),
}

impl Figure {
    /// The figure as PNG or SVG bytes.
    pub fn render(&self, format: Format) -> Result<Vec<u8>> {
        let ext = if format == Format::Png { "png" } else { "svg" };
        let name = format!("{}.{ext}", self.stem);
        render_titled(self.title.as_deref(), &self.panels, self.cols, format, self.size.0, self.size.1, &name)
    }
}

fn render_titled(
    title: Option<&str>,
    panels: &[Panel],
    cols: usize,
    format: Format,
    width: u32,
    height: u32,
    name: &str,
) -> Result<Vec<u8>> {
    ensure_font();
    let err = |msg: String| Error::Plot { path: name.to_string(), msg };
    match format {
        Format::Svg => {
            let mut s = String::new();
            {
                let root = SVGBackend::with_string(&mut s, (width, height)).into_drawing_area();
                draw_all(root, title, panels, cols).map_err(err)?;
            }
            Ok(s.into_bytes())
        }
        Format::Png => {
            let mut buf = vec![0u8; (width * height * 3) as usize];
            {
                let root = BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
                draw_all(root, title, panels, cols).map_err(err)?;
            }
            let img = image::RgbImage::from_raw(width, height, buf).ok_or_else(|| err("bad buffer".into()))?;
            let mut out = std::io::Cursor::new(Vec::new());
            img.write_to(&mut out, image::ImageOutputFormat::Png).map_err(|e| err(e.to_string()))?;
            Ok(out.into_inner())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn panel() -> Panel {
        Panel {
            title: "t".into(),
            x_label: "x (mm)".into(),
            y_label: "y (J)".into(),
            series: vec![Series { label: "a".into(), x: vec![0.0, 1.0], y: vec![0.0, 2.0], dashed: true, markers: true, scatter: false }],
            ..Default::default()
        }
    }

    #[test]
    fn bars_and_log_axes_render() {
        let bars = Panel {
            title: "bars".into(),
            x_label: "channel".into(),
            y_label: "σ (mm)".into(),
            series: vec![Series { label: "bw".into(), y: vec![1.0, 2.0], ..Default::default() }],
            bars: Some(vec!["y_C".into(), "y_1".into()]),
            ..Default::default()
        };
        let log = Panel { log_y: true, ..panel() };
        let svg = String::from_utf8(render_grid(&[bars, log, panel()], 2, Format::Svg, 800, 600, "t.svg").unwrap()).unwrap();
        assert!(svg.contains("y_C") && svg.contains("σ (mm)"));
    }

    #[test]
    fn svg_contains_axis_labels() {
        let svg = String::from_utf8(render(&[panel()], Format::Svg, 400, 300, "t.svg").unwrap()).unwrap();
        assert!(svg.contains("x (mm)") && svg.contains("y (J)"));
    }

    #[test]
    fn a_titled_figure_shows_its_title_and_unlabelled_series_no_legend() {
        let mut p = panel();
        p.series[0].label = String::new();
        p.series.push(Series { label: String::new(), x: vec![0.0, 1.0], y: vec![1.0, 0.0], ..Default::default() });
        let f = Figure { stem: "f".into(), caption: "c".into(), title: Some("Bouc-Wen loops".into()), panels: vec![p.clone()], cols: 1, size: (400, 300) };
        let svg = String::from_utf8(f.render(Format::Svg).unwrap()).unwrap();
        assert!(svg.contains("Bouc-Wen loops") && svg.contains("x (mm)"));
        // a legend draws a box with a grey border; none here
        assert!(!svg.contains("#A0A0A0"), "a legend was drawn");
        let texts = svg.matches("<text").count();
        p.series[1].label = "b".into();
        let f = Figure { panels: vec![p], title: None, ..f };
        let svg = String::from_utf8(f.render(Format::Svg).unwrap()).unwrap();
        // the legend's box, and one label more than the title less
        assert!(svg.contains("#A0A0A0"), "the labelled series has no legend");
        assert_eq!(svg.matches("<text").count(), texts, "{svg}");
        assert_eq!(&f.render(Format::Png).unwrap()[..4], b"\x89PNG");
    }

    #[test]
    fn the_legend_goes_to_the_emptiest_corner() {
        let mut p = panel();
        // a relative error rising from −100 % to 0 and staying there: the lower right is free
        p.series[0].x = (0..50).map(|i| i as f64).collect();
        p.series[0].y = p.series[0].x.iter().map(|x| (10.0 * x - 100.0).min(0.0)).collect();
        assert!(matches!(emptiest_corner(&p, (0.0, 49.0), (-100.0, 0.0)), SeriesLabelPosition::LowerRight));
        p.series[0].y = p.series[0].x.clone();
        assert!(matches!(emptiest_corner(&p, (0.0, 49.0), (0.0, 49.0)), SeriesLabelPosition::UpperLeft));
    }

    #[test]
    fn png_has_signature() {
        let png = render(&[panel(), panel()], Format::Png, 400, 300, "t.png").unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    }
}
