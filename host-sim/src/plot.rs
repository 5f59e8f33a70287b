//! Figures: box plots as the paper's Figs 3-6, success-rate bars with Wilson
//! intervals, time-to-goal boxes, and a trajectory plot as its Fig 2; each
//! as SVG and PNG. Colours come from [`Condition::info`]. The PNG's text is
//! rasterised from the font embedded in the binary (so it does not depend
//! on the machine's fonts) by [`GlyphBitmap`], which places every glyph at
//! its own bearing.

use crate::analysis::{GroupStats, value};
use crate::catalog::{Condition, Metric};
use crate::engine::Record;
use crate::episode::Outcome;
use crate::report::Layout;
use ab_glyph::{Font, FontRef, ScaleFont, point};
use anyhow::{Result, anyhow};
use intent_core::Pose;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use plotters_backend::{
    BackendColor, BackendCoord, BackendTextStyle, DrawingErrorKind, text_anchor,
};
use std::sync::Once;

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register() {
    REGISTER.call_once(|| {
        let _ = register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

fn colour(c: Condition) -> RGBColor {
    let (r, g, b) = c.info().colour;
    RGBColor(r, g, b)
}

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

/// The bitmap backend with correct glyph placement. plotters' own
/// rasteriser starts every glyph's bitmap at the pen position, ignoring the
/// glyph's left bearing, so letters with a wide bearing sit too far left and
/// the next gap opens ("EN T" for "ENT"). This wrapper lays the text out with
/// ab_glyph (advance, kerning, bearing) and hands plotters the pixels;
/// everything else is the bitmap backend's.
pub struct GlyphBitmap<'a> {
    inner: BitMapBackend<'a>,
    font: FontRef<'static>,
}

impl std::fmt::Debug for GlyphBitmap<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GlyphBitmap").finish_non_exhaustive()
    }
}

impl<'a> GlyphBitmap<'a> {
    /// Draws into an RGB buffer of `size`.
    pub fn with_buffer(buf: &'a mut [u8], size: (u32, u32)) -> Result<Self> {
        Ok(Self {
            inner: BitMapBackend::with_buffer(buf, size),
            font: FontRef::try_from_slice(FONT).map_err(|e| anyhow!("font: {e}"))?,
        })
    }
}

impl<'a> DrawingBackend for GlyphBitmap<'a> {
    type ErrorType = <BitMapBackend<'a> as DrawingBackend>::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }
    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.ensure_prepared()
    }
    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.present()
    }
    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_pixel(point, color)
    }
    fn draw_line<S: plotters_backend::BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_line(from, to, style)
    }
    fn draw_rect<S: plotters_backend::BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }
    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        (iw, ih): (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.blit_bitmap(pos, (iw, ih), src)
    }

    fn draw_text<TStyle: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &TStyle,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let size = style.size() as f32;
        let font = self.font.as_scaled(size);
        // The same box plotters estimates (so layouts match), baseline at
        // half the size from the top as plotters draws it.
        let width: f32 = layout_width(&font, text);
        let height = (f64::from(size) / 1.24) as i32;
        let dx = match style.anchor().h_pos {
            text_anchor::HPos::Left => 0,
            text_anchor::HPos::Right => -(width as i32),
            text_anchor::HPos::Center => -(width as i32) / 2,
        };
        let dy = match style.anchor().v_pos {
            text_anchor::VPos::Top => 0,
            text_anchor::VPos::Center => -height / 2,
            text_anchor::VPos::Bottom => -height,
        };
        let trans = style.transform();
        let (w, h) = self.get_size();
        let mut pen = 0.0f32;
        let mut prev = None;
        let mut pixels = Vec::new();
        for c in text.chars() {
            let id = font.glyph_id(c);
            if let Some(p) = prev {
                pen += font.kern(p, id);
            }
            prev = Some(id);
            let glyph = id.with_scale_and_position(size, point(pen, size / 2.0));
            if let Some(outline) = self.font.outline_glyph(glyph) {
                let b = outline.px_bounds();
                outline.draw(|x, y, cov| {
                    pixels.push((b.min.x as i32 + x as i32, b.min.y as i32 + y as i32, cov));
                });
            }
            pen += font.h_advance(id);
        }
        for (x, y, cov) in pixels {
            let (x, y) = trans.transform(x + dx, y + dy);
            let (x, y) = (pos.0 + x, pos.1 + y);
            if x >= 0 && x < w as i32 && y >= 0 && y < h as i32 {
                let c = BackendColor {
                    alpha: color.alpha * f64::from(cov),
                    rgb: color.rgb,
                };
                self.inner.draw_pixel((x, y), c)?;
            }
        }
        Ok(())
    }
}

fn layout_width<F: Font, S: ScaleFont<F>>(font: &S, text: &str) -> f32 {
    let mut width = 0.0;
    let mut prev = None;
    for c in text.chars() {
        let id = font.glyph_id(c);
        if let Some(p) = prev {
            width += font.kern(p, id);
        }
        prev = Some(id);
        width += font.h_advance(id);
    }
    width
}

/// Draws one figure twice, once on each backend, and returns
/// `(stem.svg, stem.png)` artifacts. A macro because the drawing functions
/// are generic over the backend, which a closure cannot be.
macro_rules! svg_and_png {
    ($stem:expr, ($w:expr, $h:expr), |$area:ident| $draw:expr) => {{
        let (w, h): (u32, u32) = ($w, $h);
        let mut svg = String::new();
        {
            let $area = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
            $draw?;
        }
        let mut buf = vec![0u8; (w * h * 3) as usize];
        {
            let $area = GlyphBitmap::with_buffer(&mut buf, (w, h))?.into_drawing_area();
            $draw?;
        }
        [
            (format!("{}.svg", $stem), svg.into_bytes()),
            (format!("{}.png", $stem), png_bytes(w, h, buf)?),
        ]
    }};
}

/// One box of a box plot, or one bar: a condition's values, and the p-value
/// of its comparison against GRD (drawn as stars).
#[derive(Debug, Clone)]
pub struct BoxData {
    /// The condition (picks the colour and the legend entry).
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
    /// Median, quartiles, 1.5 IQR whiskers.
    Boxes,
    /// A bar to the first value, an interval from the second to the third.
    Bars,
}

/// One figure: stem, caption, y axis, groups.
#[derive(Debug, Clone)]
pub struct Figure {
    /// File stem.
    pub stem: String,
    /// Caption.
    pub caption: String,
    /// y axis label.
    pub y_label: &'static str,
    /// Bottom of the y axis (`None`: a little below zero).
    pub y_min: Option<f64>,
    /// Top of the y axis.
    pub y_max: f64,
    /// Boxes or bars.
    pub kind: Kind,
    /// The groups.
    pub groups: Vec<BoxGroup>,
}

fn draw_groups<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    fig: &Figure,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("{e}");
    root.fill(&WHITE).map_err(e)?;
    let width = fig.groups.iter().map(|g| g.boxes.len()).max().unwrap_or(1) + 1;
    let n = (fig.groups.len() * width) as f64;
    let top = fig.y_max * 1.12;
    let mut chart = ChartBuilder::on(&root)
        .caption(&fig.caption, ("sans-serif", 26))
        .margin(16)
        .x_label_area_size(40)
        .y_label_area_size(56)
        // Two spare slots on the right keep the legend off the data.
        .build_cartesian_2d(
            -0.5f64..(n + 1.5),
            fig.y_min.map_or(-0.1 * fig.y_max, |m| m * 1.12)..top,
        )
        .map_err(e)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .y_desc(fig.y_label)
        .label_style(("sans-serif", 16))
        .draw()
        .map_err(e)?;
    for (gi, group) in fig.groups.iter().enumerate() {
        let x0 = (gi * width) as f64;
        let centre = x0 + (group.boxes.len() as f64 - 1.0) / 2.0;
        chart
            .draw_series(std::iter::once(Text::new(
                group.label.clone(),
                (
                    centre - 0.3 * group.boxes.len() as f64 / 2.0,
                    // Under the axis' zero, or at the foot of a signed axis.
                    fig.y_min.map_or(-0.04 * fig.y_max, |m| m * 1.08),
                ),
                ("sans-serif", 16).into_font(),
            )))
            .map_err(e)?;
        for (j, b) in group.boxes.iter().enumerate() {
            if b.values.is_empty() {
                continue;
            }
            let x = x0 + j as f64;
            let style = ShapeStyle::from(&colour(b.condition)).stroke_width(2);
            match fig.kind {
                Kind::Boxes => {
                    let mut v = b.values.clone();
                    v.sort_by(f64::total_cmp);
                    let s = crate::stats::summarise(&v);
                    let iqr = s.q3 - s.q1;
                    let lo = v.iter().copied().find(|&x| x >= s.q1 - 1.5 * iqr);
                    let hi = v.iter().rev().copied().find(|&x| x <= s.q3 + 1.5 * iqr);
                    let (lo, hi) = (lo.unwrap_or(s.q1), hi.unwrap_or(s.q3));
                    chart
                        .draw_series([
                            PathElement::new(vec![(x, lo), (x, s.q1)], style),
                            PathElement::new(vec![(x, s.q3), (x, hi)], style),
                            PathElement::new(vec![(x - 0.2, lo), (x + 0.2, lo)], style),
                            PathElement::new(vec![(x - 0.2, hi), (x + 0.2, hi)], style),
                            PathElement::new(
                                vec![(x - 0.35, s.median), (x + 0.35, s.median)],
                                style.stroke_width(3),
                            ),
                        ])
                        .map_err(e)?;
                    chart
                        .draw_series(std::iter::once(Rectangle::new(
                            [(x - 0.35, s.q1), (x + 0.35, s.q3)],
                            style,
                        )))
                        .map_err(e)?;
                }
                Kind::Bars => {
                    let (rate, lo, hi) = (b.values[0], b.values[1], b.values[2]);
                    chart
                        .draw_series(std::iter::once(Rectangle::new(
                            [(x - 0.35, 0.0), (x + 0.35, rate)],
                            colour(b.condition).mix(0.6).filled(),
                        )))
                        .map_err(e)?;
                    chart
                        .draw_series([
                            PathElement::new(vec![(x, lo), (x, hi)], style),
                            PathElement::new(vec![(x - 0.15, lo), (x + 0.15, lo)], style),
                            PathElement::new(vec![(x - 0.15, hi), (x + 0.15, hi)], style),
                        ])
                        .map_err(e)?;
                }
            }
            if let Some(p) = b.p_vs_grd {
                chart
                    .draw_series(std::iter::once(Text::new(
                        stars(p).to_string(),
                        (x - 0.3, fig.y_max * 1.07),
                        ("sans-serif", 18).into_font(),
                    )))
                    .map_err(e)?;
            }
        }
    }
    let mut legend: Vec<Condition> = Vec::new();
    for b in fig.groups.iter().flat_map(|g| &g.boxes) {
        if !legend.contains(&b.condition) {
            legend.push(b.condition);
        }
    }
    for c in legend {
        let col = colour(c);
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(0.0, 0.0), (0.0, 0.0)],
                col.filled(),
            )))
            .map_err(e)?
            .label(c.name())
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], col.filled()));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}

/// Draws figures as SVG and PNG artifacts.
pub fn figures(figs: &[Figure]) -> Result<Vec<(String, Vec<u8>)>> {
    register();
    let mut out = Vec::new();
    for f in figs {
        out.extend(svg_and_png!(&f.stem, (1000, 520), |area| draw_groups(
            area, f
        )));
    }
    Ok(out)
}

/// Encodes an RGB buffer as PNG in memory.
fn png_bytes(w: u32, h: u32, buf: Vec<u8>) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut wr = enc.write_header().map_err(|e| anyhow!("png: {e}"))?;
        wr.write_image_data(&buf).map_err(|e| anyhow!("png: {e}"))?;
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
) -> Result<Vec<(String, Vec<u8>)>> {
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
            y_label: "fraction of trial",
            y_min: None,
            y_max: 1.0,
            kind: Kind::Boxes,
            groups: boxes(m, &assisted),
        })
        .collect();
    let duration = records
        .first()
        .map_or(1.0, |r| f64::from(r.outcome.max_steps) * r.outcome.dt);
    figs.push(Figure {
        stem: layout.time_figure.to_string(),
        caption: Metric::TimeToGoal.title().to_string(),
        y_label: "seconds",
        y_min: None,
        y_max: duration,
        kind: Kind::Boxes,
        groups: boxes(Metric::TimeToGoal, conditions),
    });
    figs.push(Figure {
        stem: layout.success_figure.to_string(),
        caption: "Success rate (95 % Wilson interval)".into(),
        y_label: "fraction of trials reaching the goal",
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
    });
    figures(&figs)
}

fn draw_trial<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    goals: &[Pose<f64>],
    intended: usize,
    runs: &[(Condition, Outcome)],
    half: f64,
    caption: &str,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow!("{e}");
    root.fill(&WHITE).map_err(e)?;
    let lim = half * 1.1;
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, ("sans-serif", 20))
        .margin(14)
        .x_label_area_size(36)
        .y_label_area_size(48)
        .build_cartesian_2d(-lim..lim, -lim..lim)
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(e)?;
    for (c, o) in runs {
        let col = colour(*c);
        chart
            .draw_series(LineSeries::new(
                o.path.iter().map(|p| (p[0], p[1])),
                col.stroke_width(2),
            ))
            .map_err(e)?
            .label(c.name())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], col.stroke_width(2)));
    }
    for (i, g) in goals.iter().enumerate() {
        let p = g.position3();
        let col = if i == intended { MAGENTA } else { BLACK };
        chart
            .draw_series(std::iter::once(Circle::new((p[0], p[1]), 7, col.filled())))
            .map_err(e)?;
    }
    if let Some(start) = runs.first().and_then(|(_, o)| o.path.first()) {
        chart
            .draw_series(std::iter::once(Circle::new(
                (start[0], start[1]),
                7,
                RED.filled(),
            )))
            .map_err(e)?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}

/// The trajectory figure (SVG and PNG) of one trial.
pub fn trial_plot(
    goals: &[Pose<f64>],
    intended: usize,
    runs: &[(Condition, Outcome)],
    half: f64,
    caption: &str,
) -> Result<Vec<(String, Vec<u8>)>> {
    register();
    Ok(svg_and_png!("fig2_trial", (640, 640), |area| draw_trial(
        area, goals, intended, runs, half, caption
    ))
    .into())
}
