//! Figures from in-memory results, rendered with plotters into SVG text or
//! PNG bytes (the caller writes them; see [`crate::io::write_atomic`]).
//!
//! Text uses DejaVu Sans, embedded in the binary (Bitstream Vera licence,
//! `src/fonts/DejaVuSans-LICENSE.txt`), so no system font is needed.

use crate::error::{Error, Result};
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
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// Dashed (reference curves) or solid.
    pub dashed: bool,
    /// Draw markers at the points.
    pub markers: bool,
}

/// One chart: axes with units in their labels.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Title above the chart.
    pub title: String,
    /// x-axis label, with unit.
    pub x_label: String,
    /// y-axis label, with unit.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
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
    /// `.svg` or `.png` (case-insensitive); anything else is an error naming the file.
    pub fn from_path(path: &std::path::Path) -> Result<Self> {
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

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> std::result::Result<(), String> {
    let (x0, x1) = range(p.series.iter().flat_map(|s| s.x.iter().copied()));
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
    for (i, s) in p.series.iter().enumerate() {
        // reference (dashed) curves in black, the others in the palette
        let color = if s.dashed { PALETTE[0] } else { PALETTE[1 + i % (PALETTE.len() - 1)] };
        let pts: Vec<(f64, f64)> = s.x.iter().copied().zip(s.y.iter().copied()).collect();
        let style = ShapeStyle { color: color.to_rgba(), filled: false, stroke_width: 2 };
        let anno = if s.dashed {
            chart.draw_series(DashedLineSeries::new(pts.clone(), 8, 5, style)).map_err(|e| e.to_string())?
        } else {
            chart.draw_series(LineSeries::new(pts.clone(), style)).map_err(|e| e.to_string())?
        };
        anno.label(&s.label).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
        if s.markers {
            chart
                .draw_series(pts.iter().map(|&(x, y)| Circle::new((x, y), 3, color.filled())))
                .map_err(|e| e.to_string())?;
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(())
}

fn draw_all<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, panels: &[Panel]) -> std::result::Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((1, panels.len().max(1)));
    for (a, p) in areas.iter().zip(panels) {
        draw_panel(a, p)?;
    }
    root.present().map_err(|e| e.to_string())
}

/// Render panels side by side; `name` only labels errors.
pub fn render(panels: &[Panel], format: Format, width: u32, height: u32, name: &str) -> Result<Vec<u8>> {
    ensure_font();
    let err = |msg: String| Error::Plot { path: name.to_string(), msg };
    match format {
        Format::Svg => {
            let mut s = String::new();
            {
                let root = SVGBackend::with_string(&mut s, (width, height)).into_drawing_area();
                draw_all(root, panels).map_err(err)?;
            }
            Ok(s.into_bytes())
        }
        Format::Png => {
            let mut buf = vec![0u8; (width * height * 3) as usize];
            {
                let root = BitMapBackend::with_buffer(&mut buf, (width, height)).into_drawing_area();
                draw_all(root, panels).map_err(err)?;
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
            series: vec![Series { label: "a".into(), x: vec![0.0, 1.0], y: vec![0.0, 2.0], dashed: true, markers: true }],
        }
    }

    #[test]
    fn svg_contains_axis_labels() {
        let svg = String::from_utf8(render(&[panel()], Format::Svg, 400, 300, "t.svg").unwrap()).unwrap();
        assert!(svg.contains("x (mm)") && svg.contains("y (J)"));
    }

    #[test]
    fn png_has_signature() {
        let png = render(&[panel(), panel()], Format::Png, 400, 300, "t.png").unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    }
}
