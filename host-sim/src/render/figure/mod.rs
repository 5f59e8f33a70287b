//! Figures: box plots as the paper's Figs 3-6, success-rate bars with Wilson
//! intervals, time-to-goal boxes, and the trajectories of one trial as its
//! Fig 2. One drawing, three formats: plotters draws the SVG; the PDF
//! (svg2pdf) and the PNG (resvg) are converted from that SVG, so all three
//! show the same picture. Every conversion uses only the font embedded in
//! the binary, never the machine's. Colours, markers and dash patterns come
//! from [`Condition::info`] (Okabe and Ito's colour-blind-safe palette).

use crate::analysis::GroupStats;
use crate::analysis::runs::RunTable;
use crate::engine::catalog::{Condition, Marker, Metric};
use crate::engine::layout::Layout;
use crate::engine::outcome::Outcome;
use anyhow::{Context, Result, anyhow, ensure};
use intent_core::Pose;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::element::{ComposedElement, DashedPathElement};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{FontStyle, register_font};
use resvg::{tiny_skia, usvg};
use std::sync::Once;

mod boxes;
mod formats;
#[cfg(test)]
mod tests;
mod trial;

pub use boxes::{BoxData, BoxGroup, BoxShape, Figure, Kind, box_shape, figures, study_figures};
pub use formats::{sorted_resources, three_formats};
pub use trial::trial_plot;

/// A point on the drawing canvas (drawing units).
type BackendCoord = (i32, i32);

static FONT: &[u8] = include_bytes!("../../../assets/DejaVuSans.ttf");
/// The embedded font's family name, which the SVG's text asks for.
const FAMILY: &str = "DejaVu Sans";
static REGISTER: Once = Once::new();

fn register() {
    REGISTER.call_once(|| {
        let _ = register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

/// Drawing units per inch of the SVG canvas (twice CSS's 96, so that
/// markers and dashes placed on its integer grid are fine enough at print
/// resolution). The SVG's root gives the physical size in millimetres.
pub const UNITS_PER_INCH: f64 = 192.0;

/// `x` points in drawing units.
fn pt(x: f64) -> f64 {
    x * UNITS_PER_INCH / 72.0
}

/// A whole number of drawing units for `x` points (line widths, radii).
fn upt(x: f64) -> u32 {
    pt(x).round().max(1.0) as u32
}

/// The font at `x` points. plotters writes a text's `font-size` as its size
/// divided by 1.24, so the size handed to it is multiplied back.
fn font(x: f64) -> TextStyle<'static> {
    (FAMILY, pt(x) * 1.24).into_font().color(&BLACK)
}

/// A figure's size on paper and the PNG's resolution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FigureSize {
    /// Width (mm).
    pub width_mm: f64,
    /// Height (mm).
    pub height_mm: f64,
    /// Resolution of the PNG (dots per inch).
    pub dpi: f64,
}

impl Default for FigureSize {
    /// 160 mm x 100 mm (a full text width), PNG at 300 dpi.
    fn default() -> Self {
        Self {
            width_mm: 160.0,
            height_mm: 100.0,
            dpi: 300.0,
        }
    }
}

impl FigureSize {
    /// Checks the size (60 to 1000 mm a side) and the resolution (50 to
    /// 1200 dpi).
    pub fn validate(&self) -> Result<()> {
        for (flag, v) in [
            ("--figure-width", self.width_mm),
            ("--figure-height", self.height_mm),
        ] {
            ensure!(
                v.is_finite() && (60.0..=1000.0).contains(&v),
                "{flag} must be between 60 and 1000 mm, got {v}"
            );
        }
        ensure!(
            self.dpi.is_finite() && (50.0..=1200.0).contains(&self.dpi),
            "--dpi must be between 50 and 1200, got {}",
            self.dpi
        );
        Ok(())
    }

    /// The drawing canvas (drawing units).
    pub fn canvas(&self) -> (u32, u32) {
        let u = |mm: f64| (mm / 25.4 * UNITS_PER_INCH).round() as u32;
        (u(self.width_mm), u(self.height_mm))
    }

    /// The PNG's pixels: millimetres / 25.4 x dpi, rounded.
    pub fn png_pixels(&self) -> (u32, u32) {
        let p = |mm: f64| (mm / 25.4 * self.dpi).round() as u32;
        (p(self.width_mm), p(self.height_mm))
    }

    /// The PDF page (points: millimetres / 25.4 x 72).
    pub fn pdf_points(&self) -> (f64, f64) {
        (self.width_mm / 25.4 * 72.0, self.height_mm / 25.4 * 72.0)
    }
}

fn colour(c: Condition) -> RGBColor {
    let (r, g, b) = c.info().colour;
    RGBColor(r, g, b)
}

/// Stars for a p-value; what they mean is written under every figure that
/// draws them ([`STARS_NOTE`]).
fn stars(p: f64) -> &'static str {
    if p < 0.001 {
        "***"
    } else if p < 0.01 {
        "**"
    } else if p < 0.05 {
        "*"
    } else {
        ""
    }
}

/// The meaning of the stars.
const STARS_NOTE: &str = "* p < 0.05, ** p < 0.01, *** p < 0.001";

/// A tick label: at most three decimals, trailing zeros dropped, and no
/// negative zero ("-0.0" is "0").
pub fn tick_label(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" || s.is_empty() {
        "0".into()
    } else {
        s.to_string()
    }
}

/// The outline of `m` centred on the origin, `r` drawing units across half
/// its size.
fn marker_points(m: Marker, r: f64) -> Vec<(i32, i32)> {
    let p = |x: f64, y: f64| ((x * r).round() as i32, (y * r).round() as i32);
    match m {
        Marker::Circle => (0..16)
            .map(|i| {
                let a = f64::from(i) * std::f64::consts::TAU / 16.0;
                p(a.cos(), a.sin())
            })
            .collect(),
        Marker::Triangle => vec![p(0.0, -1.15), p(1.1, 0.8), p(-1.1, 0.8)],
        Marker::TriangleDown => vec![p(0.0, 1.15), p(1.1, -0.8), p(-1.1, -0.8)],
        Marker::Square => vec![
            p(-0.85, -0.85),
            p(0.85, -0.85),
            p(0.85, 0.85),
            p(-0.85, 0.85),
        ],
        Marker::Diamond => vec![p(0.0, -1.2), p(1.0, 0.0), p(0.0, 1.2), p(-1.0, 0.0)],
        Marker::Plus => {
            let (a, b) = (0.35, 1.1);
            vec![
                p(-a, -b),
                p(a, -b),
                p(a, -a),
                p(b, -a),
                p(b, a),
                p(a, a),
                p(a, b),
                p(-a, b),
                p(-a, a),
                p(-b, a),
                p(-b, -a),
                p(-a, -a),
            ]
        }
        Marker::Cross => {
            let (a, b) = (0.3, 1.0);
            vec![
                p(0.0, -a * 1.41),
                p(b - a, -b),
                p(b, -(b - a)),
                p(a * 1.41, 0.0),
                p(b, b - a),
                p(b - a, b),
                p(0.0, a * 1.41),
                p(-(b - a), b),
                p(-b, b - a),
                p(-a * 1.41, 0.0),
                p(-b, -(b - a)),
                p(-(b - a), -b),
            ]
        }
    }
}

/// A marker at `at`: filled in `col`, or hollow (white, outlined in
/// `col`) when `filled` is false.
fn marker<DB: DrawingBackend, C>(
    m: Marker,
    at: C,
    size_pt: f64,
    col: RGBColor,
    filled: bool,
) -> ComposedElement<C, DB, Polygon<BackendCoord>, PathElement<BackendCoord>> {
    let pts = marker_points(m, pt(size_pt) / 2.0);
    let mut closed = pts.clone();
    closed.push(pts[0]);
    let fill = if filled { col.filled() } else { WHITE.filled() };
    let edge = col.stroke_width(if filled { 1 } else { upt(0.7) });
    EmptyElement::at(at) + Polygon::new(pts, fill) + PathElement::new(closed, edge)
}

/// A chart of two f64 axes on the SVG canvas.
type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

fn err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("drawing: {e}")
}

/// A line through `points` in condition `c`'s dash pattern, `width` points
/// wide, in `col`.
fn series_line(
    chart: &mut Chart<'_, '_>,
    points: Vec<(f64, f64)>,
    c: Condition,
    width: f64,
    col: RGBAColor,
) -> Result<()> {
    let style = ShapeStyle::from(&col).stroke_width(upt(width));
    match c.info().dash {
        None => chart
            .draw_series(std::iter::once(PathElement::new(points, style)))
            .map(|_| ())
            .map_err(err),
        Some((d, g)) => chart
            .draw_series(DashedLineSeries::new(
                points,
                upt(f64::from(d)),
                upt(f64::from(g)),
                style,
            ))
            .map(|_| ())
            .map_err(err),
    }
}
