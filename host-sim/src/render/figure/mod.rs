//! Figures: box plots as the paper's Figs 3-6, success-rate bars with Wilson
//! intervals, time-to-goal boxes, and the trajectories of one trial as its
//! Fig 2. One drawing, three formats: plotters draws the SVG; the PDF
//! (svg2pdf) and the PNG (resvg) are converted from that SVG, so all three
//! show the same picture. Every conversion uses only the font embedded in
//! the binary, never the machine's. Colours, markers and dash patterns come
//! from [`Condition::info`] (Okabe and Ito's colour-blind-safe palette).

use crate::analysis::{GroupStats, value};
use crate::engine::Record;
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

/// The options every conversion parses the SVG with: the embedded font as
/// the only font, and as every generic family.
fn usvg_options() -> usvg::Options<'static> {
    let mut opt = usvg::Options {
        font_family: FAMILY.into(),
        ..usvg::Options::default()
    };
    let db = opt.fontdb_mut();
    db.load_font_data(FONT.to_vec());
    db.set_sans_serif_family(FAMILY);
    db.set_serif_family(FAMILY);
    db.set_monospace_family(FAMILY);
    opt
}

/// Gives a plotters SVG its physical size (the canvas becomes the view box),
/// then converts it to PDF and PNG: `[stem.svg, stem.pdf, stem.png]`.
pub fn three_formats(stem: &str, svg: &str, size: &FigureSize) -> Result<Vec<(String, Vec<u8>)>> {
    let (cw, ch) = size.canvas();
    let head = format!("<svg width=\"{cw}\" height=\"{ch}\" viewBox=\"0 0 {cw} {ch}\"");
    ensure!(
        svg.starts_with(&head),
        "{stem}: the drawing does not start with the expected SVG root"
    );
    let svg = svg.replacen(
        &head,
        &format!(
            "<svg width=\"{}mm\" height=\"{}mm\" viewBox=\"0 0 {cw} {ch}\"",
            size.width_mm, size.height_mm
        ),
        1,
    );
    let tree = usvg::Tree::from_str(&svg, &usvg_options())
        .with_context(|| format!("{stem}: parsing its own SVG"))?;
    // usvg measures the root's millimetres at 96 units per inch; svg2pdf
    // told the same gives a page of exactly the requested points.
    let pdf = svg2pdf::to_pdf(
        &tree,
        svg2pdf::ConversionOptions::default(),
        svg2pdf::PageOptions { dpi: 96.0 },
    )
    .map_err(|e| anyhow!("{stem}: PDF: {e}"))?;
    let pdf = sorted_resources(pdf);
    let (pw, ph) = size.png_pixels();
    let mut pixmap =
        tiny_skia::Pixmap::new(pw, ph).ok_or_else(|| anyhow!("{stem}: PNG of {pw}x{ph}"))?;
    pixmap.fill(tiny_skia::Color::WHITE);
    let t = tiny_skia::Transform::from_scale(
        pw as f32 / tree.size().width(),
        ph as f32 / tree.size().height(),
    );
    resvg::render(&tree, t, &mut pixmap.as_mut());
    let png = pixmap
        .encode_png()
        .map_err(|e| anyhow!("{stem}: PNG: {e}"))?;
    Ok(vec![
        (format!("{stem}.svg"), svg.into_bytes()),
        (format!("{stem}.pdf"), pdf),
        (format!("{stem}.png"), png),
    ])
}

/// The PDF with the entries of its resource dictionaries in name order.
/// svg2pdf writes them from a hash map, so their order (not their content)
/// changes from one conversion to the next; sorting the lines of each
/// dictionary in place keeps every byte count, so the cross-reference
/// table stays valid, and makes the file the same on every run. A
/// dictionary whose entries are not one per line is left as it is.
pub fn sorted_resources(mut pdf: Vec<u8>) -> Vec<u8> {
    fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
        hay.windows(needle.len()).position(|w| w == needle)
    }
    for key in [
        &b"/ExtGState <<\n"[..],
        b"/XObject <<\n",
        b"/Pattern <<\n",
        b"/Shading <<\n",
        b"/ColorSpace <<\n",
        b"/Font <<\n",
    ] {
        let mut from = 0;
        while let Some(i) = find(&pdf[from..], key) {
            let start = from + i + key.len();
            let Some(j) = find(&pdf[start..], b">>") else {
                break;
            };
            let end = start + j;
            from = end;
            // Entry lines, then the closing line's indentation.
            let Some(last_nl) = pdf[start..end].iter().rposition(|&b| b == b'\n') else {
                continue;
            };
            let body = &pdf[start..start + last_nl];
            let mut lines: Vec<&[u8]> = body.split(|&b| b == b'\n').collect();
            let one_per_line = lines.iter().all(|l| {
                let t = l.trim_ascii_start();
                t.first() == Some(&b'/') && find(t, b"<<").is_none() && t.len() < 200
            });
            if !one_per_line {
                continue;
            }
            lines.sort();
            let sorted = lines.join(&b'\n');
            pdf[start..start + last_nl].copy_from_slice(&sorted);
        }
    }
    pdf
}

/// Draws with `draw` on an SVG canvas of `size`, then [`three_formats`].
fn drawn(
    stem: &str,
    size: &FigureSize,
    draw: impl FnOnce(DrawingArea<SVGBackend<'_>, Shift>) -> Result<()>,
) -> Result<Vec<(String, Vec<u8>)>> {
    register();
    size.validate()?;
    let mut svg = String::new();
    {
        let area = SVGBackend::with_string(&mut svg, size.canvas()).into_drawing_area();
        draw(area)?;
    }
    three_formats(stem, &svg, size)
}

/// One box of a box plot, or one bar: a condition's values, and the p-value
/// of its comparison against GRD (drawn as stars).
#[derive(Debug, Clone)]
pub struct BoxData {
    /// The condition (picks the colour, the marker and the legend entry).
    pub condition: Condition,
    /// The values (a box), or `[rate, low, high]` (a bar).
    pub values: Vec<f64>,
    /// p against GRD, when compared.
    pub p_vs_grd: Option<f64>,
}

/// A labelled group of boxes (one space, or one arm task).
#[derive(Debug, Clone)]
pub struct BoxGroup {
    /// Label under the group.
    pub label: String,
    /// Boxes, in condition order.
    pub boxes: Vec<BoxData>,
}

/// How a figure draws its groups.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// Median, quartiles, 1.5 IQR whiskers, the values beyond them.
    Boxes,
    /// A bar to the first value, an interval from the second to the third.
    Bars,
}

/// One figure: stem, caption, axes, groups, and the note under the axes.
#[derive(Debug, Clone)]
pub struct Figure {
    /// File stem.
    pub stem: String,
    /// Caption.
    pub caption: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label, with its unit.
    pub y_label: String,
    /// Bottom of the y axis (`None`: a little below zero).
    pub y_min: Option<f64>,
    /// Top of the y axis.
    pub y_max: f64,
    /// Boxes or bars.
    pub kind: Kind,
    /// The groups.
    pub groups: Vec<BoxGroup>,
    /// Lines under the axes: what the marks and the stars mean.
    pub note: Vec<String>,
}

/// The five numbers a box is drawn from, and the values beyond its
/// whiskers (each distinct value once).
#[derive(Debug, Clone, PartialEq)]
pub struct BoxShape {
    /// Lower whisker: the smallest value within 1.5 IQR of the box.
    pub low: f64,
    /// First quartile.
    pub q1: f64,
    /// Median.
    pub median: f64,
    /// Third quartile.
    pub q3: f64,
    /// Upper whisker: the largest value within 1.5 IQR of the box.
    pub high: f64,
    /// The distinct values outside the whiskers, ascending.
    pub outliers: Vec<f64>,
}

/// The box of `values` (quartiles as [`crate::analysis::stats::summarise`] gives
/// them, Tukey's 1.5 IQR whiskers).
pub fn box_shape(values: &[f64]) -> BoxShape {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let s = crate::analysis::stats::summarise(&v);
    let iqr = s.q3 - s.q1;
    let (lo_fence, hi_fence) = (s.q1 - 1.5 * iqr, s.q3 + 1.5 * iqr);
    let low = v.iter().copied().find(|&x| x >= lo_fence).unwrap_or(s.q1);
    let high = v
        .iter()
        .rev()
        .copied()
        .find(|&x| x <= hi_fence)
        .unwrap_or(s.q3);
    let mut outliers: Vec<f64> = v
        .iter()
        .copied()
        .filter(|&x| x < lo_fence || x > hi_fence)
        .collect();
    outliers.dedup();
    BoxShape {
        low,
        q1: s.q1,
        median: s.median,
        q3: s.q3,
        high,
        outliers,
    }
}

/// The legend strip: each condition's marker and line, and its name.
fn legend(area: &DrawingArea<SVGBackend<'_>, Shift>, entries: &[Condition]) -> Result<()> {
    let x0 = pt(4.0) as i32;
    let mut y = pt(18.0) as i32;
    for &c in entries {
        let col = colour(c);
        let style = col.stroke_width(upt(1.2));
        let (a, b) = ((x0, y), (x0 + pt(16.0) as i32, y));
        match c.info().dash {
            None => area
                .draw(&PathElement::new(vec![a, b], style))
                .map_err(err)?,
            Some((d, g)) => area
                .draw(&DashedPathElement::new(
                    vec![a, b],
                    upt(f64::from(d)),
                    upt(f64::from(g)),
                    style,
                ))
                .map_err(err)?,
        }
        area.draw(&marker(
            c.info().marker,
            (x0 + pt(8.0) as i32, y),
            5.0,
            col,
            true,
        ))
        .map_err(err)?;
        area.draw(&Text::new(
            c.name(),
            (x0 + pt(20.0) as i32, y),
            font(8.0).pos(Pos::new(HPos::Left, VPos::Center)),
        ))
        .map_err(err)?;
        y += pt(12.0) as i32;
    }
    Ok(())
}

/// The note under the axes, one line each.
fn note(area: &DrawingArea<SVGBackend<'_>, Shift>, lines: &[String]) -> Result<()> {
    for (i, line) in lines.iter().enumerate() {
        area.draw(&Text::new(
            line.clone(),
            (pt(6.0) as i32, (pt(2.0) + pt(9.0) * i as f64) as i32),
            font(7.0).pos(Pos::new(HPos::Left, VPos::Top)),
        ))
        .map_err(err)?;
    }
    Ok(())
}

fn draw_groups(root: DrawingArea<SVGBackend<'_>, Shift>, fig: &Figure) -> Result<()> {
    root.fill(&WHITE).map_err(err)?;
    let (w, h) = root.dim_in_pixel();
    let note_h = (pt(3.0) + pt(9.0) * fig.note.len() as f64) as u32;
    let (upper, lower) = root.split_vertically(h.saturating_sub(note_h));
    let (plot_area, legend_area) = upper.split_horizontally(w.saturating_sub(pt(52.0) as u32));
    let width = fig.groups.iter().map(|g| g.boxes.len()).max().unwrap_or(1) + 1;
    let n = (fig.groups.len() * width) as f64 - 1.0;
    let top = fig.y_max * 1.12;
    let bottom = fig.y_min.map_or(-0.03 * fig.y_max, |m| m * 1.05);
    let mut chart = ChartBuilder::on(&plot_area)
        .caption(&fig.caption, font(10.0))
        .margin(pt(4.0) as u32)
        .x_label_area_size(pt(26.0) as u32)
        .y_label_area_size(pt(34.0) as u32)
        .build_cartesian_2d(-0.6f64..(n - 0.4), bottom..top)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .y_labels(6)
        .y_label_formatter(&|v| tick_label(*v))
        .x_desc(fig.x_label.as_str())
        .y_desc(fig.y_label.as_str())
        .label_style(font(8.0))
        .axis_desc_style(font(8.5))
        .light_line_style(WHITE)
        .bold_line_style(RGBColor(225, 225, 225))
        .draw()
        .map_err(err)?;
    let mut shown: Vec<Condition> = Vec::new();
    for (gi, group) in fig.groups.iter().enumerate() {
        let x0 = (gi * width) as f64;
        let centre = x0 + (group.boxes.len() as f64 - 1.0) / 2.0;
        let (px, py) = chart.backend_coord(&(centre, bottom));
        plot_area
            .draw(&Text::new(
                group.label.clone(),
                (px, py + pt(3.0) as i32),
                font(8.0).pos(Pos::new(HPos::Center, VPos::Top)),
            ))
            .map_err(err)?;
        for (j, b) in group.boxes.iter().enumerate() {
            if b.values.is_empty() {
                continue;
            }
            if !shown.contains(&b.condition) {
                shown.push(b.condition);
            }
            let x = x0 + j as f64;
            let col = colour(b.condition);
            let m = b.condition.info().marker;
            let line = ShapeStyle::from(&col).stroke_width(upt(0.9));
            match fig.kind {
                Kind::Boxes => {
                    let s = box_shape(&b.values);
                    chart
                        .draw_series(std::iter::once(Rectangle::new(
                            [(x - 0.35, s.q1), (x + 0.35, s.q3)],
                            col.mix(0.18).filled(),
                        )))
                        .map_err(err)?;
                    chart
                        .draw_series([
                            PathElement::new(vec![(x, s.low), (x, s.q1)], line),
                            PathElement::new(vec![(x, s.q3), (x, s.high)], line),
                            PathElement::new(vec![(x - 0.18, s.low), (x + 0.18, s.low)], line),
                            PathElement::new(vec![(x - 0.18, s.high), (x + 0.18, s.high)], line),
                            PathElement::new(
                                vec![
                                    (x - 0.35, s.q1),
                                    (x + 0.35, s.q1),
                                    (x + 0.35, s.q3),
                                    (x - 0.35, s.q3),
                                    (x - 0.35, s.q1),
                                ],
                                line,
                            ),
                            PathElement::new(
                                vec![(x - 0.35, s.median), (x + 0.35, s.median)],
                                line.stroke_width(upt(1.8)),
                            ),
                        ])
                        .map_err(err)?;
                    chart
                        .draw_series(
                            s.outliers
                                .iter()
                                .map(|&o| marker(m, (x, o), 3.2, col, false)),
                        )
                        .map_err(err)?;
                    chart
                        .draw_series(std::iter::once(marker(m, (x, s.median), 4.5, col, true)))
                        .map_err(err)?;
                }
                Kind::Bars => {
                    let (rate, lo, hi) = (b.values[0], b.values[1], b.values[2]);
                    chart
                        .draw_series(std::iter::once(Rectangle::new(
                            [(x - 0.35, 0.0), (x + 0.35, rate)],
                            col.mix(0.35).filled(),
                        )))
                        .map_err(err)?;
                    chart
                        .draw_series([
                            PathElement::new(
                                vec![
                                    (x - 0.35, 0.0),
                                    (x - 0.35, rate),
                                    (x + 0.35, rate),
                                    (x + 0.35, 0.0),
                                ],
                                line,
                            ),
                            PathElement::new(vec![(x, lo), (x, hi)], line),
                            PathElement::new(vec![(x - 0.15, lo), (x + 0.15, lo)], line),
                            PathElement::new(vec![(x - 0.15, hi), (x + 0.15, hi)], line),
                        ])
                        .map_err(err)?;
                    chart
                        .draw_series(std::iter::once(marker(m, (x, rate), 4.5, col, true)))
                        .map_err(err)?;
                }
            }
            if let Some(p) = b.p_vs_grd {
                let (sx, sy) = chart.backend_coord(&(x, fig.y_max * 1.04));
                plot_area
                    .draw(&Text::new(
                        stars(p),
                        (sx, sy),
                        font(8.0).pos(Pos::new(HPos::Center, VPos::Bottom)),
                    ))
                    .map_err(err)?;
            }
        }
    }
    legend(&legend_area, &shown)?;
    note(&lower, &fig.note)?;
    root.present().map_err(err)?;
    Ok(())
}

/// Draws figures, each as SVG, PDF and PNG of `size`.
pub fn figures(figs: &[Figure], size: &FigureSize) -> Result<Vec<(String, Vec<u8>)>> {
    let mut out = Vec::new();
    for f in figs {
        out.extend(drawn(&f.stem, size, |area| draw_groups(area, f))?);
    }
    Ok(out)
}

/// A study's figures: the paper's three metrics as box plots (the assisted
/// conditions; stars from the Holm-adjusted signed-rank test against GRD),
/// success rates with Wilson intervals and time to goal (every condition,
/// the control included).
pub fn study_figures(
    layout: &Layout,
    conditions: &[Condition],
    records: &[&Record],
    stats: &[GroupStats],
    size: &FigureSize,
) -> Result<Vec<(String, Vec<u8>)>> {
    let x_label = match layout.group_column {
        "space" => "space (point robot)".to_string(),
        "task" => "task (MICO arm)".to_string(),
        other => other.to_string(),
    };
    let box_note = |test: &str| {
        vec![
            "Box: quartiles, bar: median, whiskers: 1.5 IQR, hollow marks: values beyond them (each distinct value once).".to_string(),
            format!("Stars: {STARS_NOTE}, {test}"),
            "(Holm-adjusted across schemes; the test the report decides the claims on).".to_string(),
        ]
    };
    let paired = "Wilcoxon signed-rank test against GRD on the same trials";
    let assisted: Vec<Condition> = conditions
        .iter()
        .copied()
        .filter(|c| c.assisted())
        .collect();
    let values = |g: &GroupStats, c: Condition, m: Metric| -> Vec<f64> {
        records
            .iter()
            .filter(|r| r.group == g.group && r.condition == c)
            .map(|r| value(m, r))
            .filter(|v| v.is_finite())
            .collect()
    };
    let boxes = |m: Metric, conds: &[Condition]| -> Vec<BoxGroup> {
        stats
            .iter()
            .map(|g| BoxGroup {
                label: g.group.title().to_string(),
                boxes: conds
                    .iter()
                    .map(|&c| BoxData {
                        condition: c,
                        values: values(g, c, m),
                        p_vs_grd: g.metric(m).and_then(|ms| ms.paired_of(c)).map(|p| p.p_holm),
                    })
                    .collect(),
            })
            .collect()
    };
    let mut figs: Vec<Figure> = Metric::PAPER
        .iter()
        .zip(layout.paper_figures)
        .map(|(&m, stem)| Figure {
            stem: stem.to_string(),
            caption: m.title().to_string(),
            x_label: x_label.clone(),
            y_label: "fraction of the trial's control periods".into(),
            y_min: None,
            y_max: 1.0,
            kind: Kind::Boxes,
            groups: boxes(m, &assisted),
            note: box_note(paired),
        })
        .collect();
    let duration = records
        .first()
        .map_or(1.0, |r| f64::from(r.outcome.max_steps) * r.outcome.dt);
    figs.push(Figure {
        stem: layout.time_figure.to_string(),
        caption: Metric::TimeToGoal.title().to_string(),
        x_label: x_label.clone(),
        y_label: "time to goal (s)".into(),
        y_min: None,
        y_max: duration,
        kind: Kind::Boxes,
        groups: boxes(Metric::TimeToGoal, conditions),
        note: box_note(paired),
    });
    figs.push(Figure {
        stem: layout.success_figure.to_string(),
        caption: "Success rate (95 % Wilson interval)".into(),
        x_label,
        y_label: "fraction of trials reaching the goal".into(),
        y_min: None,
        y_max: 1.0,
        kind: Kind::Bars,
        groups: stats
            .iter()
            .map(|g| BoxGroup {
                label: g.group.title().to_string(),
                boxes: g
                    .success
                    .iter()
                    .map(|(c, s)| BoxData {
                        condition: *c,
                        values: vec![s.rate, s.wilson_95[0], s.wilson_95[1]],
                        p_vs_grd: g.mcnemar.iter().find(|m| m.a == c.name()).map(|m| m.p_holm),
                    })
                    .collect(),
            })
            .collect(),
        note: vec![
            "Bar: fraction of trials that reached the goal, whiskers: its 95 % Wilson interval.".to_string(),
            format!("Stars: {STARS_NOTE}, exact McNemar test against GRD on the same trials, Holm-adjusted."),
        ],
    });
    figures(&figs, size)
}

/// The start's marker in Fig. 2 (hollow, black).
const START_MARK: Marker = Marker::Square;

fn draw_trial_panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    goals: &[Pose<f64>],
    intended: usize,
    runs: &[(Condition, Outcome)],
    me: usize,
    half: f64,
) -> Result<()> {
    let (c, o) = &runs[me];
    let lim = half * 1.1;
    let title = match o.time_to_goal() {
        Some(t) => format!("{}: reached in {} s", c.name(), tick_label(t)),
        None => format!(
            "{}: not reached in {} s",
            c.name(),
            tick_label(f64::from(o.steps) * o.dt)
        ),
    };
    let mut chart = ChartBuilder::on(area)
        .caption(title, font(8.0))
        .margin(pt(3.0) as u32)
        .x_label_area_size(pt(20.0) as u32)
        .y_label_area_size(pt(24.0) as u32)
        .build_cartesian_2d(-lim..lim, -lim..lim)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_labels(5)
        .y_labels(5)
        .x_label_formatter(&|v| tick_label(*v))
        .y_label_formatter(&|v| tick_label(*v))
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style(font(6.5))
        .axis_desc_style(font(7.0))
        .light_line_style(WHITE)
        .bold_line_style(RGBColor(230, 230, 230))
        .draw()
        .map_err(err)?;
    // The other schemes faintly, for comparison; this one on top.
    for (i, (_, other)) in runs.iter().enumerate() {
        if i != me {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    other.path.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>(),
                    RGBColor(190, 190, 190).stroke_width(upt(0.6)),
                )))
                .map_err(err)?;
        }
    }
    let col = colour(*c);
    let pts: Vec<(f64, f64)> = o.path.iter().map(|p| (p[0], p[1])).collect();
    series_line(&mut chart, pts.clone(), *c, 1.2, col.to_rgba())?;
    let every = (pts.len() / 8).max(1);
    chart
        .draw_series(
            pts.iter()
                .enumerate()
                .filter(|(i, _)| *i > 0 && (i % every == 0 || *i + 1 == pts.len()))
                .map(|(_, &p)| marker(c.info().marker, p, 3.5, col, true)),
        )
        .map_err(err)?;
    for (i, g) in goals.iter().enumerate() {
        let p = g.position3();
        let at = (p[0], p[1]);
        if i == intended {
            chart
                .draw_series([
                    marker(Marker::Circle, at, 9.0, BLACK, false),
                    marker(Marker::Circle, at, 4.0, BLACK, true),
                ])
                .map_err(err)?;
        } else {
            chart
                .draw_series(std::iter::once(marker(
                    Marker::Circle,
                    at,
                    6.0,
                    BLACK,
                    false,
                )))
                .map_err(err)?;
        }
    }
    if let Some(s) = o.path.first() {
        chart
            .draw_series(std::iter::once(marker(
                START_MARK,
                (s[0], s[1]),
                6.0,
                BLACK,
                false,
            )))
            .map_err(err)?;
    }
    Ok(())
}

/// The legend cell of Fig. 2: every scheme, then start, goals and the
/// intended goal.
fn trial_legend(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    runs: &[(Condition, Outcome)],
) -> Result<()> {
    let conds: Vec<Condition> = runs.iter().map(|(c, _)| *c).collect();
    legend(area, &conds)?;
    let x0 = pt(4.0) as i32;
    let mut y = (pt(18.0) + pt(12.0) * conds.len() as f64) as i32;
    for (i, label) in ["start", "goal", "intended goal"].into_iter().enumerate() {
        let at = (x0 + pt(8.0) as i32, y);
        match i {
            0 => area.draw(&marker(START_MARK, at, 6.0, BLACK, false)),
            1 => area.draw(&marker(Marker::Circle, at, 6.0, BLACK, false)),
            _ => area
                .draw(&marker(Marker::Circle, at, 9.0, BLACK, false))
                .and_then(|()| area.draw(&marker(Marker::Circle, at, 4.0, BLACK, true))),
        }
        .map_err(err)?;
        area.draw(&Text::new(
            label,
            (x0 + pt(20.0) as i32, y),
            font(8.0).pos(Pos::new(HPos::Left, VPos::Center)),
        ))
        .map_err(err)?;
        y += pt(12.0) as i32;
    }
    area.draw(&Text::new(
        "grey: the other schemes' paths",
        (x0, y),
        font(7.0).pos(Pos::new(HPos::Left, VPos::Center)),
    ))
    .map_err(err)?;
    Ok(())
}

/// The trajectory figure of one trial (the paper's Fig. 2), as SVG, PDF
/// and PNG: one panel per scheme (so paths that coincide are all seen),
/// each with the others' paths in grey, the start, the goals and the
/// intended goal; the legend in the last cell. Positions are drawn in the
/// x-y plane.
pub fn trial_plot(
    goals: &[Pose<f64>],
    intended: usize,
    runs: &[(Condition, Outcome)],
    half: f64,
    caption: &str,
    size: &FigureSize,
) -> Result<Vec<(String, Vec<u8>)>> {
    ensure!(!runs.is_empty(), "a trial plot needs at least one run");
    drawn("fig2_trial", size, |root| {
        root.fill(&WHITE).map_err(err)?;
        let body = root.titled(caption, font(9.0)).map_err(err)?;
        let cells = runs.len() + 1;
        let cols = 3.min(cells);
        let rows = cells.div_ceil(cols);
        let areas = body.split_evenly((rows, cols));
        for (i, area) in areas.iter().enumerate().take(runs.len()) {
            draw_trial_panel(area, goals, intended, runs, i, half)?;
        }
        trial_legend(&areas[runs.len()], runs)?;
        root.present().map_err(err)?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use intent_core::SelectionScheme;

    fn small_figure() -> Figure {
        let c = |s| Condition::Scheme(s);
        Figure {
            stem: "t".into(),
            caption: "A test".into(),
            x_label: "space".into(),
            y_label: "fraction".into(),
            y_min: None,
            y_max: 1.0,
            kind: Kind::Boxes,
            groups: vec![BoxGroup {
                label: "R2".into(),
                boxes: vec![
                    BoxData {
                        condition: c(SelectionScheme::Greedy),
                        values: vec![0.1, 0.2, 0.3, 0.4, 0.9],
                        p_vs_grd: None,
                    },
                    BoxData {
                        condition: c(SelectionScheme::Kl),
                        values: vec![0.2, 0.3, 0.3, 0.4],
                        p_vs_grd: Some(0.004),
                    },
                ],
            }],
            note: vec![format!("Stars: {STARS_NOTE}")],
        }
    }

    fn png_size(png: &[u8]) -> (u32, u32) {
        // The IHDR chunk: width and height, big-endian, at bytes 16..24.
        let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
        (be(&png[16..20]), be(&png[20..24]))
    }

    #[test]
    fn three_formats_have_the_requested_size() {
        // 120 mm x 80 mm at 150 dpi: 120 / 25.4 * 150 = 708.66 -> 709 px,
        // 80 / 25.4 * 150 = 472.44 -> 472 px; the PDF page is
        // 120 / 25.4 * 72 = 340.157 pt by 226.772 pt.
        let size = FigureSize {
            width_mm: 120.0,
            height_mm: 80.0,
            dpi: 150.0,
        };
        assert_eq!(size.png_pixels(), (709, 472));
        let files = figures(&[small_figure()], &size).unwrap();
        let names: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["t.svg", "t.pdf", "t.png"]);
        let svg = std::str::from_utf8(&files[0].1).unwrap();
        assert!(
            svg.starts_with("<svg width=\"120mm\" height=\"80mm\""),
            "{}",
            &svg[..80]
        );
        let pdf = &files[1].1;
        assert!(pdf.starts_with(b"%PDF-"));
        let text = String::from_utf8_lossy(pdf);
        let mediabox = text
            .split("/MediaBox [")
            .nth(1)
            .and_then(|s| s.split(']').next())
            .expect("a MediaBox");
        let nums: Vec<f64> = mediabox
            .split_whitespace()
            .map(|x| x.parse().unwrap())
            .collect();
        assert_eq!(nums.len(), 4);
        assert!((nums[2] - nums[0] - 340.157).abs() < 0.01, "{mediabox}");
        assert!((nums[3] - nums[1] - 226.772).abs() < 0.01, "{mediabox}");
        // The embedded font made it into the PDF (subset, named after it).
        assert!(text.contains("DejaVuSans"), "the PDF embeds the font");
        let png = &files[2].1;
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        assert_eq!(png_size(png), (709, 472));
    }

    #[test]
    fn every_format_is_the_same_on_every_run() {
        // svg2pdf's resource dictionaries come from a hash map, whose order
        // changes between conversions even in one process; the sorted
        // output must not.
        let size = FigureSize::default();
        let a = figures(&[small_figure()], &size).unwrap();
        for _ in 0..3 {
            let b = figures(&[small_figure()], &size).unwrap();
            for (x, y) in a.iter().zip(&b) {
                assert!(x.1 == y.1, "{} differs", x.0);
            }
        }
    }

    #[test]
    fn text_is_drawn_in_the_png() {
        // The caption's glyphs must come out as dark pixels: with no font
        // (a fontdb that failed to load) the top band would be white.
        let size = FigureSize {
            width_mm: 100.0,
            height_mm: 60.0,
            dpi: 100.0,
        };
        let files = figures(&[small_figure()], &size).unwrap();
        let tree = usvg::Tree::from_data(&files[0].1, &usvg_options()).unwrap();
        let mut text_nodes = 0;
        fn count(g: &usvg::Group, n: &mut usize) {
            for c in g.children() {
                match c {
                    usvg::Node::Text(_) => *n += 1,
                    usvg::Node::Group(g) => count(g, n),
                    _ => {}
                }
            }
        }
        count(tree.root(), &mut text_nodes);
        assert!(text_nodes > 5, "{text_nodes} text nodes");
        // usvg turns text into outlines when it finds the font; the
        // rendered caption band then has dark pixels.
        let png = &files[2].1;
        let pix = tiny_skia::Pixmap::decode_png(png).unwrap();
        let dark = pix
            .pixels()
            .iter()
            .take(pix.width() as usize * 30)
            .filter(|p| p.red() < 100)
            .count();
        assert!(dark > 20, "{dark} dark pixels in the caption band");
    }

    #[test]
    fn sizes_out_of_range_are_refused_by_flag() {
        let bad = FigureSize {
            width_mm: 5.0,
            ..FigureSize::default()
        };
        let e = bad.validate().unwrap_err().to_string();
        assert!(e.contains("--figure-width"), "{e}");
        let bad = FigureSize {
            dpi: 0.0,
            ..FigureSize::default()
        };
        assert!(bad.validate().unwrap_err().to_string().contains("--dpi"));
        assert!(FigureSize::default().validate().is_ok());
    }

    #[test]
    fn the_palette_tells_every_scheme_apart() {
        // GRD, ENT, KL, HEU, ADA (the default study) and the others: each
        // has its own colour, marker and dash pattern.
        let all = [
            SelectionScheme::Greedy,
            SelectionScheme::Entropy,
            SelectionScheme::EntropyArgmax,
            SelectionScheme::Kl,
            SelectionScheme::Heuristic,
            SelectionScheme::Adaptive,
        ]
        .map(Condition::Scheme);
        let mut conds = all.to_vec();
        conds.push(Condition::Unassisted);
        for (i, a) in conds.iter().enumerate() {
            for b in &conds[i + 1..] {
                let (x, y) = (a.info(), b.info());
                assert_ne!(x.colour, y.colour, "{} and {}", x.name, y.name);
                assert_ne!(x.marker, y.marker, "{} and {}", x.name, y.name);
                assert_ne!(x.dash, y.dash, "{} and {}", x.name, y.name);
            }
        }
        // The five of the default study are Okabe-Ito colours.
        let okabe_ito = [
            (0, 0, 0),
            (230, 159, 0),
            (86, 180, 233),
            (0, 158, 115),
            (240, 228, 66),
            (0, 114, 178),
            (213, 94, 0),
            (204, 121, 167),
        ];
        for c in conds {
            assert!(okabe_ito.contains(&c.info().colour), "{}", c.name());
        }
    }

    #[test]
    fn boxes_keep_their_outliers_and_ticks_have_no_negative_zero() {
        // 1..=9 and 100: quartiles 3.25 and 7.75 (linear interpolation),
        // IQR 4.5, upper fence 14.5: 100 is the one outlier, the upper
        // whisker ends at 9.
        let mut v: Vec<f64> = (1..=9).map(f64::from).collect();
        v.push(100.0);
        let b = box_shape(&v);
        assert_eq!(b.outliers, vec![100.0]);
        assert_eq!(b.high, 9.0);
        assert_eq!(b.low, 1.0);
        assert_eq!(tick_label(-0.0), "0");
        assert_eq!(tick_label(-1e-12), "0");
        assert_eq!(tick_label(0.25), "0.25");
        assert_eq!(tick_label(-0.5), "-0.5");
        assert_eq!(tick_label(2.0), "2");
    }
}
