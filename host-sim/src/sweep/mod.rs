//! Factorial sweeps of a study, the point robots or the arm ([`study`];
//! the paper's future work: "the interactions between various factors"): a
//! grid of values for any configuration keys, every cell run through the
//! one study engine with every scheme on every trial, sliced into shards
//! that run anywhere and merge into the bytes a single run writes. A study
//! report's sensitivity table is such a grid too ([`sensitivity`]).
//!
//! The work is the list of units `(cell, group, trial)` in that order
//! (cells in mixed-radix order, the last factor fastest); shard `K` of `N`
//! runs units `[floor((K-1) U / N), floor(K U / N))`. A trial's
//! randomisation depends only on (seed, group, trial), so a unit gives the
//! same records wherever it runs, and a merge of every shard is the
//! unsharded run.

pub mod grid;
pub mod report;
pub mod run;
pub mod sensitivity;
pub mod shard;
pub mod study;

use crate::analysis::effects::{differences, median_of};
use crate::analysis::runs::RunTable;
use crate::analysis::{GroupStats, analyse_runs, value};
use crate::engine::catalog::{Condition, Group};
use crate::engine::layout::Layout;
use crate::engine::{Record, Study};
use crate::render::figure;
use crate::render::output::{Artifact, records_csv_with};
use crate::sweep::grid::Grid;
use crate::sweep::report::{effects_figure, report_md};
use crate::sweep::run::{CellRecord, studies};
use crate::sweep::study::SweepStudy;
use anyhow::{Result, anyhow, bail};

// ---------------------------------------------------------------- results

/// The statistics of one cell in one space.
#[derive(Debug, Clone)]
struct CellStats {
    cell: usize,
    stats: GroupStats,
}

fn num(x: f64) -> String {
    if x.is_nan() {
        String::new()
    } else {
        ryu::Buffer::new().format(x).to_string()
    }
}

/// Every output of a sweep from its records (in unit order): `cells.csv`,
/// `sweep.json`, `sweep_report.md`, the factor-effect figure and, when
/// asked, `trials.csv`.
pub fn outputs<S: SweepStudy>(
    grid: &Grid,
    records: &[CellRecord],
    trials_csv: bool,
    size: &figure::FigureSize,
) -> Result<Vec<Artifact>> {
    let studies = studies::<S>(grid)?;
    let layout = studies.first().map(Study::layout);
    if studies.is_empty() {
        bail!("the grid has no cells");
    }
    // Each cell's own conditions (a factor may change them); the schemes
    // compared against GRD are every cell's, in order of first appearance.
    let conditions: Vec<Vec<Condition>> = studies.iter().map(Study::conditions).collect();
    let mut compared: Vec<Condition> = Vec::new();
    for &c in conditions.iter().flatten() {
        if c.assisted() && c != Condition::BASELINE && !compared.contains(&c) {
            compared.push(c);
        }
    }
    let by_cell = records_by_cell(grid, records);
    let groups: Vec<Group> = grid.groups();
    let Some(layout) = layout else {
        bail!("the grid has no cells");
    };
    let cell_stats = analyse_cells(&groups, &by_cell, &conditions)?;

    let mut artifacts = vec![
        Artifact {
            name: "cells.csv".into(),
            bytes: cells_csv(grid, layout, &by_cell, &cell_stats, &conditions)?,
        },
        Artifact {
            name: "sweep.json".into(),
            bytes: serde_json::to_vec_pretty(&sweep_json(grid, layout, &studies, &cell_stats))?,
        },
        Artifact {
            name: "sweep_report.md".into(),
            bytes: report_md(grid, layout, &by_cell, &compared, &conditions).into_bytes(),
        },
    ];
    for (name, bytes) in figure::figures(&[effects_figure(grid, &by_cell, &compared)], size)? {
        artifacts.push(Artifact { name, bytes });
    }
    if trials_csv {
        let rows: Vec<(Vec<String>, &Record)> = records
            .iter()
            .map(|r| (grid.columns(r.cell), &r.record))
            .collect();
        artifacts.push(Artifact {
            name: "trials.csv".into(),
            bytes: records_csv_with(layout, &grid.header(), &rows)?,
        });
    }
    Ok(artifacts)
}

/// The statistics of every cell in every group: the per-cell summaries of
/// `cells.csv`, `sweep.json` and a report's sensitivity section.
fn analyse_cells(
    groups: &[Group],
    by_cell: &[Vec<&Record>],
    conditions: &[Vec<Condition>],
) -> Result<Vec<CellStats>> {
    let mut cell_stats = Vec::new();
    for (cell, rs) in by_cell.iter().enumerate() {
        let table = RunTable::from_records(rs.iter().copied(), groups, &conditions[cell])?;
        for stats in analyse_runs(&table) {
            cell_stats.push(CellStats { cell, stats });
        }
    }
    Ok(cell_stats)
}

/// Each cell's records, in unit order.
fn records_by_cell<'a>(grid: &Grid, records: &'a [CellRecord]) -> Vec<Vec<&'a Record>> {
    let mut by_cell: Vec<Vec<&Record>> = vec![Vec::new(); grid.cells()];
    for r in records {
        if let Some(v) = by_cell.get_mut(r.cell) {
            v.push(&r.record);
        }
    }
    by_cell
}

fn cells_csv(
    grid: &Grid,
    layout: &Layout,
    by_cell: &[Vec<&Record>],
    cell_stats: &[CellStats],
    conditions: &[Vec<Condition>],
) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = grid.header();
    header.extend(
        [
            layout.group_column,
            "scheme",
            "metric",
            "n",
            "median",
            "mean",
            "success_rate",
            "effect_vs_grd",
            "p_vs_grd",
        ]
        .map(String::from),
    );
    w.write_record(&header)?;
    for cs in cell_stats {
        let g = &cs.stats;
        let rs: Vec<&Record> = by_cell[cs.cell]
            .iter()
            .copied()
            .filter(|r| r.group == g.group)
            .collect();
        for &c in &conditions[cs.cell] {
            let rate = g
                .success
                .iter()
                .find(|(x, _)| *x == c)
                .map_or(f64::NAN, |(_, s)| s.rate);
            for m in &g.metrics {
                let Some(s) = m.summary_of(c) else { continue };
                let (effect, p) = if c == Condition::BASELINE || !c.assisted() {
                    (f64::NAN, f64::NAN)
                } else {
                    let d = differences(&rs, c, |r| value(m.metric, r));
                    let median = if d.is_empty() {
                        f64::NAN
                    } else {
                        median_of(&d)
                    };
                    (median, m.paired_of(c).map_or(f64::NAN, |p| p.p))
                };
                let mut row = grid.columns(cs.cell);
                row.extend([
                    g.group.name().to_string(),
                    c.name().to_string(),
                    m.metric.name().to_string(),
                    s.n.to_string(),
                    num(s.median),
                    num(s.mean),
                    num(rate),
                    num(effect),
                    num(p),
                ]);
                w.write_record(&row)?;
            }
        }
    }
    w.into_inner().map_err(|e| anyhow!("csv: {e}"))
}

fn sweep_json<S: Study>(
    grid: &Grid,
    layout: &Layout,
    studies: &[S],
    cell_stats: &[CellStats],
) -> serde_json::Value {
    let cells: Vec<serde_json::Value> = (0..grid.cells())
        .map(|cell| {
            let factors: serde_json::Map<String, serde_json::Value> = grid
                .factors
                .iter()
                .zip(grid.levels(cell))
                .map(|(f, l)| {
                    (
                        f.key.clone(),
                        serde_json::to_value(&f.values[l]).unwrap_or_default(),
                    )
                })
                .collect();
            let groups: serde_json::Map<String, serde_json::Value> = cell_stats
                .iter()
                .filter(|c| c.cell == cell)
                .map(|c| {
                    (
                        c.stats.group.name().to_string(),
                        crate::analysis::group_json(&c.stats),
                    )
                })
                .collect();
            let study = &studies[cell];
            let conditions: Vec<&str> = study.conditions().iter().map(|c| c.name()).collect();
            let mut doc = serde_json::json!({
                "cell": cell,
                "factors": factors,
                "conditions": conditions,
                "config": study.config(),
            });
            doc[layout.group_key] = groups.into();
            doc
        })
        .collect();
    let mut doc = crate::render::provenance::json();
    doc["version"] = env!("CARGO_PKG_VERSION").into();
    doc["grid"] = serde_json::to_value(grid).unwrap_or_default();
    doc["cells"] = cells.into();
    doc
}

/// How many trials and cells a record set covers (for the merge's line).
pub fn coverage(records: &[CellRecord]) -> (usize, usize) {
    let cells: std::collections::BTreeSet<usize> = records.iter().map(|r| r.cell).collect();
    let trials: std::collections::BTreeSet<(usize, u64, u32)> = records
        .iter()
        .map(|r| (r.cell, r.record.group.id(), r.record.trial))
        .collect();
    (cells.len(), trials.len())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::studies::point::PointStudy;
    use crate::sweep::grid::parse_shard;
    use crate::sweep::run::run_units;
    use crate::sweep::shard::{read_shards, shard_artifacts};
    use std::path::Path;

    const GRID: &str = r#"
spaces = ["r2"]
trials = 6
[grid]
"controller.selection.horizon_steps" = [5, 10]
"inference.dnf.lambda" = [1.0, 10.0, 20.0]
"#;

    #[test]
    fn cells_are_the_product_in_mixed_radix_order() {
        let g = Grid::parse(GRID, None, None, None, None).unwrap();
        assert_eq!(g.cells(), 6);
        // Keys sort: controller... first, so inference.dnf.lambda is fastest.
        assert_eq!(g.levels(0), vec![0, 0]);
        assert_eq!(g.levels(1), vec![0, 1]);
        assert_eq!(g.levels(5), vec![1, 2]);
        let c = g.config::<PointStudy>(4).unwrap();
        assert_eq!(c.controller.selection.horizon_steps, 10);
        assert_eq!(c.inference.dnf.lambda, 10.0);
        assert_eq!(c.trials, 6);
    }

    #[test]
    fn shards_partition_the_units() {
        let g = Grid::parse(GRID, None, None, None, None).unwrap();
        assert_eq!(g.units(), 36);
        let ranges: Vec<_> = (1..=5).map(|k| g.shard_units(k, 5)).collect();
        assert_eq!(ranges[0].start, 0);
        assert_eq!(ranges[4].end, 36);
        for w in ranges.windows(2) {
            assert_eq!(w[0].end, w[1].start);
        }
    }

    #[test]
    fn bad_grids_are_refused_with_the_reason() {
        let err = |t: &str| format!("{:#}", Grid::parse(t, None, None, None, None).unwrap_err());
        assert!(err("[grid]\n\"controller.nope\" = [1]\n").contains("not a configuration key"));
        assert!(err("[grid]\n\"inference.dnf.lambda\" = []\n").contains("empty list"));
        assert!(err("[grid]\n\"inference.dnf.lambda\" = 3\n").contains("list of values"));
        assert!(err("[grid]\n\"seed\" = [1, 2]\n").contains("whole sweep"));
        assert!(err("[grid]\n").contains("no factor"));
        // An arm grid: the arm's keys, every task, no preset.
        let arm = "study = \"arm\"\n";
        assert!(
            err(&format!("{arm}spaces = [\"r2\"]\n[grid]\nspeed = [0.1]\n")).contains("every task")
        );
        assert!(
            err(&format!("{arm}preset = \"paper\"\n[grid]\nspeed = [0.1]\n")).contains("defaults")
        );
        assert!(
            err(&format!("{arm}[grid]\n\"world.steps\" = [10]\n"))
                .contains("not a configuration key")
        );
        assert!(err(&format!("{arm}[grid]\nsteps = [10, 0]\n")).contains("grid cell 1"));
        assert!(err("study = \"hand\"\n[grid]\nspeed = [0.1]\n").contains("hand"));
        // A value the configuration refuses names its cell.
        assert!(
            err("[grid]\n\"controller.selection.horizon_steps\" = [10, 0]\n")
                .contains("grid cell 1")
        );
    }

    #[test]
    fn shard_spec_parses() {
        assert_eq!(parse_shard("2/3").unwrap(), (2, 3));
        assert!(parse_shard("0/3").is_err());
        assert!(parse_shard("4/3").is_err());
        assert!(parse_shard("3").is_err());
    }

    #[test]
    fn sharded_and_merged_records_equal_the_whole_run() {
        let g = Grid::parse(GRID, None, Some(3), None, None).unwrap();
        let whole = run_units::<PointStudy>(&g, 0..g.units(), true).unwrap();
        let dir = std::env::temp_dir().join(format!("sweep-test-{}", std::process::id()));
        let mut dirs = Vec::new();
        for k in 1..=3 {
            let units = g.shard_units(k, 3);
            let recs = run_units::<PointStudy>(&g, units.clone(), true).unwrap();
            let d = dir.join(format!("s{k}"));
            std::fs::create_dir_all(&d).unwrap();
            for a in shard_artifacts::<PointStudy>(&g, k, 3, units, &recs).unwrap() {
                std::fs::write(d.join(&a.name), &a.bytes).unwrap();
            }
            dirs.push(d);
        }
        let paths: Vec<&Path> = dirs.iter().map(|d| d.as_path()).collect();
        let (g2, merged) = read_shards::<PointStudy>(&paths).unwrap();
        assert_eq!(g2, g);
        let size = figure::FigureSize::default();
        let a = outputs::<PointStudy>(&g, &whole, true, &size).unwrap();
        let b = outputs::<PointStudy>(&g2, &merged, true, &size).unwrap();
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(x.name, y.name);
            assert!(x.bytes == y.bytes, "{} differs", x.name);
        }
        // A missing or repeated shard is refused.
        let two = [paths[0], paths[1]];
        assert!(
            format!("{:#}", read_shards::<PointStudy>(&two).unwrap_err())
                .contains("shard 3/3 is missing")
        );
        let dup = [paths[0], paths[1], paths[1]];
        assert!(
            format!("{:#}", read_shards::<PointStudy>(&dup).unwrap_err()).contains("given 2 times")
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
