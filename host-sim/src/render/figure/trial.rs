//! One trial's paths under each condition (the paper's Fig. 2).

use super::boxes::legend;
use super::formats::drawn;
use super::*;

/// The start's marker in Fig. 2 (hollow, black).
pub(super) const START_MARK: Marker = Marker::Square;

pub(super) fn draw_trial_panel(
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
pub(super) fn trial_legend(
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
