//! Figures: box plots as the paper's Figs 3-5 and a trajectory plot as its
//! Fig 2, each as SVG and PNG. The PNG's text is rasterised from the font
//! embedded in the binary, so it does not depend on the machine's fonts.

use crate::study::{METRICS, MetricStats, TrialRow, metric};
use crate::world::Outcome;
use anyhow::{Result, anyhow};
use intent_core::{Pose, SelectionScheme};
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use std::collections::BTreeMap;
use std::sync::Once;

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register() {
    REGISTER.call_once(|| {
        let _ = register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

const SCHEME_COLOURS: [RGBColor; 4] = [
    RGBColor(0, 0, 0),
    RGBColor(200, 30, 30),
    RGBColor(30, 60, 200),
    RGBColor(20, 140, 40),
];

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

/// The paper's caption for a metric.
pub fn title(m: &str) -> &'static str {
    match m {
        "onset" => "Initial onset of assistance",
        "total_assistance" => "Total amount of assistance",
        _ => "Inference accuracy",
    }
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
            let $area = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            $draw?;
        }
        [
            (format!("{}.svg", $stem), svg.into_bytes()),
            (format!("{}.png", $stem), png_bytes(w, h, buf)?),
        ]
    }};
}

/// One box of a box plot: a scheme's values, and the p-value of its
/// comparison against GRD (drawn as stars).
#[derive(Debug, Clone)]
pub struct BoxData {
    /// Scheme abbreviation (also picks the colour).
    pub scheme: &'static str,
    /// The values.
    pub values: Vec<f64>,
    /// p against GRD, when compared.
    pub p_vs_grd: Option<f64>,
}

/// A labelled group of boxes (one space, or one arm task).
#[derive(Debug, Clone)]
pub struct BoxGroup {
    /// Label under the group.
    pub label: String,
    /// Boxes, in scheme order.
    pub boxes: Vec<BoxData>,
}

fn colour_of(scheme: &str) -> RGBColor {
    let i = SelectionScheme::STUDY
        .iter()
        .position(|s| s.abbreviation() == scheme)
        .unwrap_or(0);
    SCHEME_COLOURS[i]
}

fn draw_boxes<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    caption: &str,
    groups: &[BoxGroup],
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
    let width = groups.iter().map(|g| g.boxes.len()).max().unwrap_or(1) + 1;
    let n = (groups.len() * width) as f64;
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, ("sans-serif", 26))
        .margin(16)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d(-0.5f64..(n - 0.5), -0.1f64..1.12)
        .map_err(|e| anyhow!("{e}"))?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .y_desc("fraction of trial")
        .label_style(("sans-serif", 16))
        .draw()
        .map_err(|e| anyhow!("{e}"))?;
    for (gi, group) in groups.iter().enumerate() {
        let x0 = (gi * width) as f64;
        let centre = x0 + (group.boxes.len() as f64 - 1.0) / 2.0;
        chart
            .draw_series(std::iter::once(Text::new(
                group.label.clone(),
                (centre - 0.3, -0.04),
                ("sans-serif", 18).into_font(),
            )))
            .map_err(|e| anyhow!("{e}"))?;
        for (j, b) in group.boxes.iter().enumerate() {
            if b.values.is_empty() {
                continue;
            }
            let mut v = b.values.clone();
            v.sort_by(f64::total_cmp);
            let s = crate::stats::summarise(&v);
            let iqr = s.q3 - s.q1;
            let lo = v
                .iter()
                .copied()
                .find(|&x| x >= s.q1 - 1.5 * iqr)
                .unwrap_or(s.q1);
            let hi = v
                .iter()
                .rev()
                .copied()
                .find(|&x| x <= s.q3 + 1.5 * iqr)
                .unwrap_or(s.q3);
            let x = x0 + j as f64;
            let style = ShapeStyle::from(&colour_of(b.scheme)).stroke_width(2);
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
                .map_err(|e| anyhow!("{e}"))?;
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x - 0.35, s.q1), (x + 0.35, s.q3)],
                    style,
                )))
                .map_err(|e| anyhow!("{e}"))?;
            if let Some(p) = b.p_vs_grd {
                chart
                    .draw_series(std::iter::once(Text::new(
                        stars(p).to_string(),
                        (x - 0.3, 1.08),
                        ("sans-serif", 18).into_font(),
                    )))
                    .map_err(|e| anyhow!("{e}"))?;
            }
        }
    }
    let mut legend: Vec<&'static str> = Vec::new();
    for b in groups.iter().flat_map(|g| &g.boxes) {
        if !legend.contains(&b.scheme) {
            legend.push(b.scheme);
        }
    }
    for scheme in legend {
        let c = colour_of(scheme);
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(0.0, 0.0), (0.0, 0.0)],
                c.filled(),
            )))
            .map_err(|e| anyhow!("{e}"))?
            .label(scheme)
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], c.filled()));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 16))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| anyhow!("{e}"))?;
    root.present().map_err(|e| anyhow!("{e}"))?;
    Ok(())
}

/// Draws box-plot figures, one per `(file stem, caption, groups)`, as SVG and
/// PNG artifacts.
pub fn box_figures(figures: &[(String, String, Vec<BoxGroup>)]) -> Result<Vec<(String, Vec<u8>)>> {
    register();
    let mut out = Vec::new();
    for (stem, caption, groups) in figures {
        out.extend(svg_and_png!(stem, (1000, 520), |area| draw_boxes(
            area, caption, groups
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

/// The paper's Figs 3-5 for the point-robot study.
pub fn box_plots(
    rows: &[TrialRow],
    stats: &BTreeMap<&'static str, BTreeMap<&'static str, MetricStats>>,
) -> Result<Vec<(String, Vec<u8>)>> {
    let mut figures = Vec::new();
    for (i, m) in METRICS.iter().enumerate() {
        let groups = ["r2", "r3", "se2", "se3"]
            .iter()
            .filter(|sp| stats.contains_key(*sp))
            .map(|sp| BoxGroup {
                label: space_label(sp).to_string(),
                boxes: SelectionScheme::STUDY
                    .iter()
                    .map(|sc| {
                        let name = sc.abbreviation();
                        BoxData {
                            scheme: name,
                            values: rows
                                .iter()
                                .filter(|r| r.space == *sp && r.scheme == name)
                                .map(|r| metric(r, m))
                                .collect(),
                            p_vs_grd: stats
                                .get(sp)
                                .and_then(|ms| ms.get(m))
                                .and_then(|ms| {
                                    ms.posthoc.iter().find(|p| p.a == "GRD" && p.b == name)
                                })
                                .map(|p| p.p),
                        }
                    })
                    .collect(),
            })
            .collect();
        figures.push((format!("fig{}_{}", i + 3, m), title(m).to_string(), groups));
    }
    box_figures(&figures)
}

fn space_label(s: &str) -> &'static str {
    match s {
        "r2" => "R2",
        "r3" => "R3",
        "se2" => "SE(2)",
        _ => "SE(3)",
    }
}

fn draw_trial<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    goals: &[Pose<f64>],
    intended: usize,
    outcomes: &[Outcome],
    half: f64,
    caption: &str,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
    let lim = half * 1.1;
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, ("sans-serif", 20))
        .margin(14)
        .x_label_area_size(36)
        .y_label_area_size(48)
        .build_cartesian_2d(-lim..lim, -lim..lim)
        .map_err(|e| anyhow!("{e}"))?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| anyhow!("{e}"))?;
    for (j, o) in outcomes.iter().enumerate() {
        let c = SCHEME_COLOURS[j % 4];
        chart
            .draw_series(LineSeries::new(
                o.path.iter().map(|p| (p[0], p[1])),
                c.stroke_width(2),
            ))
            .map_err(|e| anyhow!("{e}"))?
            .label(o.scheme.abbreviation())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
    }
    for (i, g) in goals.iter().enumerate() {
        let p = g.position3();
        let colour = if i == intended { MAGENTA } else { BLACK };
        chart
            .draw_series(std::iter::once(Circle::new(
                (p[0], p[1]),
                7,
                colour.filled(),
            )))
            .map_err(|e| anyhow!("{e}"))?;
    }
    if let Some(start) = outcomes.first().and_then(|o| o.path.first()) {
        chart
            .draw_series(std::iter::once(Circle::new(
                (start[0], start[1]),
                7,
                RED.filled(),
            )))
            .map_err(|e| anyhow!("{e}"))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(|e| anyhow!("{e}"))?;
    root.present().map_err(|e| anyhow!("{e}"))?;
    Ok(())
}

/// The trajectory figure (SVG and PNG) of one trial.
pub fn trial_plot(
    goals: &[Pose<f64>],
    intended: usize,
    outcomes: &[Outcome],
    half: f64,
    caption: &str,
) -> Result<Vec<(String, Vec<u8>)>> {
    register();
    Ok(svg_and_png!("fig2_trial", (640, 640), |area| draw_trial(
        area, goals, intended, outcomes, half, caption
    ))
    .into())
}
