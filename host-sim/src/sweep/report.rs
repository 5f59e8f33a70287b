//! A sweep's report and figure: each factor level's marginal effect on
//! success against GRD, and the two-factor interactions that matter most.

use crate::analysis::effects::{differences, mean_ci, success};
use crate::engine::Record;
use crate::engine::catalog::Condition;
use crate::engine::layout::Layout;
use crate::render::figure::{BoxData, BoxGroup, Figure, Kind};
use crate::sweep::grid::{Grid, level_text};
use std::fmt::Write as _;

/// Per factor level and scheme: the paired success difference against GRD
/// (mean and 95 % interval) over every cell at that level.
fn marginal(
    grid: &Grid,
    by_cell: &[Vec<&Record>],
    factor: usize,
    level: usize,
    c: Condition,
) -> (f64, f64, f64, usize) {
    let mut d = Vec::new();
    for (cell, rs) in by_cell.iter().enumerate() {
        if grid.levels(cell)[factor] == level {
            d.extend(differences(rs, c, success));
        }
    }
    let (m, lo, hi) = mean_ci(&d);
    (m, lo, hi, d.len())
}

pub(crate) fn report_md(
    grid: &Grid,
    layout: &Layout,
    by_cell: &[Vec<&Record>],
    compared: &[Condition],
    conditions: &[Vec<Condition>],
) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Sweep report\n");
    let start = match grid.preset {
        Some(p) => format!("Preset `{p:?}`"),
        None => "The arm study's defaults".to_string(),
    };
    let group = layout.group_column;
    let _ = writeln!(
        s,
        "{start}, seed {}, {} trials per {group} and cell, {} {}; {} cells, every condition on every trial (the same trials in every cell). Effects are paired, trial by trial: a scheme's success (1 reached, 0 not) minus GRD's on the same trial; mean with a normal 95 % interval.\n",
        grid.seed,
        grid.trials,
        layout.group_key,
        grid.groups()
            .iter()
            .map(|g| g.name())
            .collect::<Vec<_>>()
            .join(", "),
        grid.cells()
    );
    let names = |cs: &[Condition]| cs.iter().map(|c| c.name()).collect::<Vec<_>>().join(", ");
    if conditions.windows(2).all(|w| w[0] == w[1]) {
        let _ = writeln!(s, "Every cell runs {}.\n", names(&conditions[0]));
    } else {
        let _ = writeln!(
            s,
            "The cells run different conditions (a factor sets them); a scheme's marginal effects are over the cells that run it.\n\n| cell | factors | conditions |\n|---:|---|---|"
        );
        for (cell, cs) in conditions.iter().enumerate() {
            let _ = writeln!(s, "| {cell} | {} | {} |", grid.describe(cell), names(cs));
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(s, "## Marginal effects on success against GRD\n");
    for (fi, f) in grid.factors.iter().enumerate() {
        let _ = writeln!(s, "### `{}`\n", f.key);
        let mut head = String::from("| level |");
        let mut rule = String::from("|---|");
        for c in compared {
            let _ = write!(head, " {} - GRD |", c.name());
            rule.push_str("---:|");
        }
        let _ = writeln!(s, "{head}\n{rule}");
        for (li, v) in f.values.iter().enumerate() {
            let mut row = format!("| {} |", level_text(v));
            for &c in compared {
                let (m, lo, hi, _) = marginal(grid, by_cell, fi, li, c);
                let _ = write!(row, " {m:+.3} [{lo:+.3}, {hi:+.3}] |");
            }
            let _ = writeln!(s, "{row}");
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(s, "## Two-factor interactions\n");
    let inter = interactions(grid, by_cell, compared);
    if inter.is_empty() {
        let _ = writeln!(s, "One factor: no interactions.\n");
    } else {
        let _ = writeln!(
            s,
            "For factors A and B and a scheme, `I = max |d(a,b) - d(a) - d(b) + d|` over the level pairs, where `d` is the mean paired success difference against GRD (`d(a,b)` over the cells at levels a and b, `d(a)` and `d(b)` the marginals, `d` the whole sweep): zero when the two factors' effects add. The largest, at most five:\n"
        );
        let _ = writeln!(
            s,
            "| A | B | scheme | I | at (a, b) |\n|---|---|---|---:|---|"
        );
        for i in inter.iter().take(5) {
            let _ = writeln!(
                s,
                "| `{}` | `{}` | {} | {:.3} | ({}, {}) |",
                grid.factors[i.a].key,
                grid.factors[i.b].key,
                i.condition.name(),
                i.size,
                level_text(&grid.factors[i.a].values[i.at.0]),
                level_text(&grid.factors[i.b].values[i.at.1]),
            );
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(
        s,
        "Per-cell numbers (every metric, median, mean, success rate, paired effect and signed-rank p against GRD) are in `cells.csv`; the figure `sweep_effects.svg` draws the marginal effects."
    );
    s
}

/// One two-factor interaction.
#[derive(Debug, Clone)]
struct Interaction {
    a: usize,
    b: usize,
    condition: Condition,
    size: f64,
    at: (usize, usize),
}

fn interactions(grid: &Grid, by_cell: &[Vec<&Record>], compared: &[Condition]) -> Vec<Interaction> {
    let mut out = Vec::new();
    let nf = grid.factors.len();
    for &c in compared {
        // Per cell: sum and count of the paired differences.
        let per_cell: Vec<(f64, usize)> = by_cell
            .iter()
            .map(|rs| {
                let d = differences(rs, c, success);
                (d.iter().sum(), d.len())
            })
            .collect();
        let mean_where = |pred: &dyn Fn(&[usize]) -> bool| {
            let (mut s, mut n) = (0.0, 0usize);
            for (cell, &(cs, cn)) in per_cell.iter().enumerate() {
                if pred(&grid.levels(cell)) {
                    s += cs;
                    n += cn;
                }
            }
            if n == 0 { f64::NAN } else { s / n as f64 }
        };
        let all = mean_where(&|_| true);
        for a in 0..nf {
            for b in (a + 1)..nf {
                let mut best: Option<(f64, (usize, usize))> = None;
                for la in 0..grid.factors[a].values.len() {
                    let da = mean_where(&|l| l[a] == la);
                    for lb in 0..grid.factors[b].values.len() {
                        let db = mean_where(&|l| l[b] == lb);
                        let dab = mean_where(&|l| l[a] == la && l[b] == lb);
                        let i = (dab - da - db + all).abs();
                        if i.is_finite() && best.is_none_or(|(x, _)| i > x) {
                            best = Some((i, (la, lb)));
                        }
                    }
                }
                if let Some((size, at)) = best {
                    out.push(Interaction {
                        a,
                        b,
                        condition: c,
                        size,
                        at,
                    });
                }
            }
        }
    }
    out.sort_by(|x, y| y.size.total_cmp(&x.size));
    out
}

pub(crate) fn effects_figure(
    grid: &Grid,
    by_cell: &[Vec<&Record>],
    compared: &[Condition],
) -> Figure {
    let mut groups = Vec::new();
    let mut extreme: f64 = 0.05;
    for (fi, f) in grid.factors.iter().enumerate() {
        let short = f.key.rsplit('.').next().unwrap_or(&f.key);
        for (li, v) in f.values.iter().enumerate() {
            let boxes = compared
                .iter()
                .map(|&c| {
                    let (m, lo, hi, _) = marginal(grid, by_cell, fi, li, c);
                    extreme = extreme.max(lo.abs()).max(hi.abs());
                    BoxData {
                        condition: c,
                        values: vec![m, lo, hi],
                        p_vs_grd: None,
                    }
                })
                .collect();
            groups.push(BoxGroup {
                label: format!("{short}={}", level_text(v)),
                boxes,
            });
        }
    }
    Figure {
        stem: "sweep_effects".into(),
        caption: "Success minus GRD's, per factor level (paired, 95 % interval)".into(),
        x_label: "factor level".into(),
        y_label: "success rate minus GRD's".into(),
        y_min: Some(-extreme),
        y_max: extreme,
        kind: Kind::Bars,
        groups,
        note: vec![
            "Bar: mean paired difference in success rate against GRD, whiskers: its 95 % interval."
                .into(),
        ],
    }
}
