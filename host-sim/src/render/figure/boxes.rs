//! Box plots and bars of a metric per group and condition, with stars for
//! the comparison against GRD: the paper's figures and the study's own.

use super::formats::drawn;
use super::*;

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
pub(super) fn legend(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    entries: &[Condition],
) -> Result<()> {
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
pub(super) fn note(area: &DrawingArea<SVGBackend<'_>, Shift>, lines: &[String]) -> Result<()> {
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

pub(super) fn draw_groups(root: DrawingArea<SVGBackend<'_>, Shift>, fig: &Figure) -> Result<()> {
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
                // One column of stars over each bar (a row of three would
                // run into its neighbours' when a group has many bars).
                let (sx, sy) = chart.backend_coord(&(x, fig.y_max * 1.04));
                let step = (pt(8.0) * 1.24 * 0.5).round() as i32;
                for k in 0..stars(p).len() as i32 {
                    plot_area
                        .draw(&Text::new(
                            "*",
                            (sx, sy - k * step),
                            font(8.0).pos(Pos::new(HPos::Center, VPos::Bottom)),
                        ))
                        .map_err(err)?;
                }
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
    runs: &RunTable,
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
        let mut v = runs.runs(g.group, c).values(m);
        v.retain(|x| x.is_finite());
        v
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
    // Each box figure holds every value it draws: drawn one at a time, so
    // that no more than one figure's values are held at once.
    let mut out = Vec::new();
    for (&m, stem) in Metric::PAPER.iter().zip(layout.paper_figures) {
        out.extend(figures(
            &[Figure {
                stem: stem.to_string(),
                caption: m.title().to_string(),
                x_label: x_label.clone(),
                y_label: "fraction of the trial's control periods".into(),
                y_min: None,
                y_max: 1.0,
                kind: Kind::Boxes,
                groups: boxes(m, &assisted),
                note: box_note(paired),
            }],
            size,
        )?);
    }
    out.extend(figures(
        &[Figure {
            stem: layout.time_figure.to_string(),
            caption: Metric::TimeToGoal.title().to_string(),
            x_label: x_label.clone(),
            y_label: "time to goal (s)".into(),
            y_min: None,
            y_max: runs.duration().unwrap_or(1.0),
            kind: Kind::Boxes,
            groups: boxes(Metric::TimeToGoal, conditions),
            note: box_note(paired),
        }],
        size,
    )?);
    let success = Figure {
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
                        p_vs_grd: g.mcnemar.iter().find(|m| m.a == *c).map(|m| m.p_holm),
                    })
                    .collect(),
            })
            .collect(),
        note: vec![
            "Bar: fraction of trials that reached the goal, whiskers: its 95 % Wilson interval."
                .to_string(),
            format!(
                "Stars: {STARS_NOTE}, exact McNemar test against GRD on the same trials, Holm-adjusted."
            ),
        ],
    };
    out.extend(figures(&[success], size)?);
    Ok(out)
}
