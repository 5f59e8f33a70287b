//! Factorial sweeps of the point-robot study (the paper's future work: "the
//! interactions between various factors"): a grid of values for any
//! configuration keys, every cell run through the one study engine with
//! every scheme on every trial, sliced into shards that run anywhere and
//! merge into the bytes a single run writes.
//!
//! The work is the list of units `(cell, space, trial)` in that order
//! (cells in mixed-radix order, the last factor fastest); shard `K` of `N`
//! runs units `[floor((K-1) U / N), floor(K U / N))`. A trial's
//! randomisation depends only on (seed, space, trial), so a unit gives the
//! same records wherever it runs, and a merge of every shard is the
//! unsharded run.

pub mod report;
pub mod shard;

use crate::analysis::stats::paired_difference;
use crate::analysis::{GroupStats, analyse, value};
use crate::engine::catalog::{Condition, Group};
use crate::engine::config::{Preset, SpaceName, StudyConfig};
use crate::engine::{Record, Study, progress_bar, run_trials};
use crate::render::figure;
use crate::render::output::{Artifact, records_csv_with};
use crate::studies::point::POINT_LAYOUT;
use crate::studies::point::PointStudy;
use crate::sweep::report::{effects_figure, report_md};
use anyhow::{Context, Result, anyhow, bail};
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// Cells a sweep may have unless `--yes` is given.
pub const DEFAULT_MAX_CELLS: usize = 64;

/// Top-level keys a sweep sets for every cell, which are not factors.
const SWEEP_KEYS: [&str; 4] = ["preset", "seed", "trials", "spaces"];

/// The grid file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct GridFile {
    preset: Option<Preset>,
    spaces: Option<Vec<SpaceName>>,
    trials: Option<u32>,
    seed: Option<u64>,
    grid: toml::Table,
}

/// One factor: a configuration key (its dotted path in the TOML that
/// `host-sim config --print-default` prints) and its levels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Factor {
    /// The dotted key.
    pub key: String,
    /// The levels, in the file's order.
    pub values: Vec<toml::Value>,
}

/// A sweep: the base configuration and the factors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    /// The preset every cell starts from.
    pub preset: Preset,
    /// Keys over the preset for every cell (`--config`), before the
    /// factors.
    pub base: Option<toml::Table>,
    /// Spaces every cell runs.
    pub spaces: Vec<SpaceName>,
    /// Trials per space and cell.
    pub trials: u32,
    /// The study seed (the same in every cell: cells differ only by their
    /// factors, on the same trials).
    pub seed: u64,
    /// The factors, in key order.
    pub factors: Vec<Factor>,
}

/// Renders a TOML value as it would be written in the grid file.
pub fn level_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

impl Grid {
    /// Parses a grid file; `trials` and `seed` (the command line's) win over
    /// the file's, which win over `base`'s (a config file's keys over the
    /// preset, for every cell). Every cell's configuration is built and
    /// validated here, so a bad key or value fails before anything runs.
    ///
    /// `max_cells` (`--max-cells`, `None` with `--yes`) is checked first,
    /// on the factors' level counts alone, before any cell is built.
    pub fn parse(
        text: &str,
        base: Option<toml::Table>,
        trials: Option<u32>,
        seed: Option<u64>,
        max_cells: Option<usize>,
    ) -> Result<Grid> {
        let file: GridFile = toml::from_str(text)
            .map_err(|e| anyhow!("{}", crate::engine::config::toml_error(&e)))?;
        let preset = file.preset.unwrap_or(Preset::Paper);
        if base.as_ref().is_some_and(|b| b.contains_key("preset")) {
            bail!("--config: set `preset` in the grid file, not in the base configuration");
        }
        let start = StudyConfig::preset(preset);
        let base_config = match &base {
            Some(t) => crate::engine::config::overlay(&start, t.clone())
                .and_then(|c: StudyConfig| c.validate().map(|()| c))
                .context("--config")?,
            None => start,
        };
        let base_table = toml::Table::try_from(&base_config).map_err(|e| anyhow!("{e}"))?;
        if file.grid.is_empty() {
            bail!("[grid] names no factor");
        }
        let mut factors = Vec::new();
        for (key, values) in file.grid {
            if SWEEP_KEYS.contains(&key.as_str()) {
                bail!(
                    "grid key `{key}` is set for the whole sweep (top-level `{key} = ...`), not per cell"
                );
            }
            if lookup(&base_table, &key).is_none() {
                bail!(
                    "grid key `{key}` is not a configuration key (see `host-sim config --print-default`)"
                );
            }
            let toml::Value::Array(values) = values else {
                bail!("grid key `{key}` needs a list of values");
            };
            if values.is_empty() {
                bail!("grid key `{key}` has an empty list of values");
            }
            factors.push(Factor { key, values });
        }
        // Keys sort, so a key inside a table follows the table's key.
        for w in factors.windows(2) {
            if w[1].key.starts_with(&format!("{}.", w[0].key)) {
                bail!(
                    "grid keys `{}` and `{}` overlap (one is inside the other): vary one of them",
                    w[0].key,
                    w[1].key
                );
            }
        }
        let count = factors
            .iter()
            .try_fold(1usize, |n, f| n.checked_mul(f.values.len()));
        match (count, max_cells) {
            (None, _) => bail!(
                "the grid has more cells than can be counted ({} factors)",
                factors.len()
            ),
            (Some(n), Some(max)) if n > max => {
                bail!("the grid has {n} cells, more than --max-cells {max} (pass --yes to run it)")
            }
            _ => {}
        }
        let grid = Grid {
            preset,
            spaces: file.spaces.unwrap_or_else(|| base_config.spaces.clone()),
            trials: trials.or(file.trials).unwrap_or(base_config.trials),
            seed: seed.or(file.seed).unwrap_or(base_config.seed),
            base,
            factors,
        };
        if grid.spaces.is_empty() {
            bail!("`spaces` is empty");
        }
        crate::engine::config::validate_trials(grid.trials).map_err(|e| anyhow!("trials: {e}"))?;
        if grid.count_units().is_none() {
            bail!("the grid's units (cells x spaces x trials) overflow a 64-bit count");
        }
        for cell in 0..grid.cells() {
            grid.config(cell)?;
        }
        Ok(grid)
    }

    /// Number of cells (the product of the factors' level counts), or
    /// `None` if it overflows.
    pub fn count_cells(&self) -> Option<usize> {
        self.factors
            .iter()
            .try_fold(1usize, |n, f| n.checked_mul(f.values.len()))
    }

    /// [`Grid::count_cells`] of a grid that has been checked (by
    /// [`Grid::parse`] or a shard's reader): never overflows.
    pub fn cells(&self) -> usize {
        self.count_cells().unwrap_or(0)
    }

    /// Work units, `cells x spaces x trials`, or `None` on overflow.
    pub fn count_units(&self) -> Option<u64> {
        u64::try_from(self.count_cells()?)
            .ok()?
            .checked_mul(self.spaces.len() as u64)?
            .checked_mul(u64::from(self.trials))
    }

    /// The level index of every factor in `cell` (the last factor fastest).
    pub fn levels(&self, cell: usize) -> Vec<usize> {
        let mut rest = cell;
        let mut out = vec![0; self.factors.len()];
        for (slot, f) in out.iter_mut().zip(&self.factors).rev() {
            *slot = rest % f.values.len();
            rest /= f.values.len();
        }
        out
    }

    /// The leading columns of a cell's rows: `cell` and each factor's
    /// value (see [`Grid::header`]).
    pub fn columns(&self, cell: usize) -> Vec<String> {
        let mut out = vec![cell.to_string()];
        out.extend(
            self.factors
                .iter()
                .zip(self.levels(cell))
                .map(|(f, l)| level_text(&f.values[l])),
        );
        out
    }

    /// The names of [`Grid::columns`]: `cell` and the factors' keys.
    pub fn header(&self) -> Vec<String> {
        let mut out = vec!["cell".to_string()];
        out.extend(self.factors.iter().map(|f| f.key.clone()));
        out
    }

    /// `key = value` of every factor in `cell`.
    pub fn describe(&self, cell: usize) -> String {
        self.factors
            .iter()
            .zip(self.levels(cell))
            .map(|(f, l)| format!("{} = {}", f.key, level_text(&f.values[l])))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The configuration of `cell`: the preset, the base keys, the sweep's
    /// seed, trials and spaces, and the cell's values over them.
    pub fn config(&self, cell: usize) -> Result<StudyConfig> {
        let mut base = StudyConfig::preset(self.preset);
        if let Some(t) = &self.base {
            base = crate::engine::config::overlay(&base, t.clone())?;
        }
        base.seed = self.seed;
        base.trials = self.trials;
        base.spaces = self.spaces.clone();
        let mut over = toml::Table::new();
        for (f, l) in self.factors.iter().zip(self.levels(cell)) {
            insert(&mut over, &f.key, f.values[l].clone());
        }
        let c = crate::engine::config::overlay(&base, over)
            .and_then(|c: StudyConfig| c.validate().map(|()| c))
            .with_context(|| format!("grid cell {cell} ({})", self.describe(cell)))?;
        Ok(c)
    }

    /// Work units: `cells x spaces x trials` (of a checked grid).
    pub fn units(&self) -> u64 {
        self.count_units().unwrap_or(0)
    }

    /// The units of shard `k` (1-based) of `n`.
    pub fn shard_units(&self, k: u32, n: u32) -> Range<u64> {
        let u = u128::from(self.units());
        let lo = u * u128::from(k - 1) / u128::from(n);
        let hi = u * u128::from(k) / u128::from(n);
        lo as u64..hi as u64
    }
}

/// The value at dotted `key` in `t`.
fn lookup<'a>(t: &'a toml::Table, key: &str) -> Option<&'a toml::Value> {
    let mut parts = key.split('.');
    let mut v = t.get(parts.next()?)?;
    for p in parts {
        v = v.as_table()?.get(p)?;
    }
    Some(v)
}

/// Sets dotted `key` to `v` in `t`, making the tables on the way.
fn insert(t: &mut toml::Table, key: &str, v: toml::Value) {
    match key.split_once('.') {
        None => {
            t.insert(key.to_string(), v);
        }
        Some((head, rest)) => {
            let entry = t
                .entry(head.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()));
            if let toml::Value::Table(inner) = entry {
                insert(inner, rest, v);
            }
        }
    }
}

/// `K/N` of `--shard`.
pub fn parse_shard(s: &str) -> Result<(u32, u32)> {
    let bad = || anyhow!("--shard {s:?}: expected K/N with 1 <= K <= N (e.g. 2/3)");
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (k, n): (u32, u32) = (
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || k == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

/// One run of a sweep: a record and the cell it belongs to.
#[derive(Debug, Clone)]
pub struct CellRecord {
    /// The cell.
    pub cell: usize,
    /// The record.
    pub record: Record,
}

/// The study of every cell, built once.
pub(crate) fn studies(grid: &Grid) -> Result<Vec<PointStudy>> {
    (0..grid.cells())
        .map(|c| grid.config(c).map(PointStudy::new))
        .collect()
}

/// Runs `units` of the sweep (every condition of each unit's trial), in
/// unit order.
pub fn run_units(grid: &Grid, units: Range<u64>, quiet: bool) -> Result<Vec<CellRecord>> {
    let studies = studies(grid)?;
    let bar = progress_bar(units.end - units.start, quiet)?;
    let t = u64::from(grid.trials);
    let s = grid.spaces.len() as u64;
    let mut out = Vec::new();
    for (cell, study) in studies.iter().enumerate() {
        for (si, space) in grid.spaces.iter().enumerate() {
            let start = (cell as u64 * s + si as u64) * t;
            let lo = units.start.max(start);
            let hi = units.end.min(start + t);
            if lo >= hi {
                continue;
            }
            let range = (lo - start) as u32..(hi - start) as u32;
            let records = run_trials(study, Group::Space(space.space()), range, &bar)?;
            out.extend(
                records
                    .into_iter()
                    .map(|record| CellRecord { cell, record }),
            );
        }
    }
    bar.finish_and_clear();
    Ok(out)
}

// ---------------------------------------------------------------- results

/// The statistics of one cell in one space.
#[derive(Debug, Clone)]
struct CellStats {
    cell: usize,
    stats: GroupStats,
}

/// Paired differences (scheme minus GRD) of one metric over a set of
/// records, trial by trial.
pub(crate) fn differences(
    records: &[&Record],
    c: Condition,
    f: impl Fn(&Record) -> f64,
) -> Vec<f64> {
    let base: std::collections::HashMap<(Group, u32), f64> = records
        .iter()
        .filter(|r| r.condition == Condition::BASELINE)
        .map(|r| ((r.group, r.trial), f(r)))
        .collect();
    records
        .iter()
        .filter(|r| r.condition == c)
        .filter_map(|r| {
            base.get(&(r.group, r.trial))
                .map(|&b| paired_difference(f(r), b))
        })
        .collect()
}

pub(crate) fn success(r: &Record) -> f64 {
    if r.outcome.reached { 1.0 } else { 0.0 }
}

/// Mean and normal-approximation 95 % interval.
pub(crate) fn mean_ci(x: &[f64]) -> (f64, f64, f64) {
    let n = x.len() as f64;
    if x.is_empty() {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let m = x.iter().sum::<f64>() / n;
    let var = if x.len() > 1 {
        x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    let h = 1.959_963_984_540_054 * (var / n).sqrt();
    (m, m - h, m + h)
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
pub fn outputs(
    grid: &Grid,
    records: &[CellRecord],
    trials_csv: bool,
    size: &figure::FigureSize,
) -> Result<Vec<Artifact>> {
    let studies = studies(grid)?;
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
    let mut by_cell: Vec<Vec<&Record>> = vec![Vec::new(); grid.cells()];
    for r in records {
        if let Some(v) = by_cell.get_mut(r.cell) {
            v.push(&r.record);
        }
    }
    let groups: Vec<Group> = grid
        .spaces
        .iter()
        .map(|s| Group::Space(s.space()))
        .collect();
    let mut cell_stats = Vec::new();
    for (cell, rs) in by_cell.iter().enumerate() {
        let owned: Vec<Record> = rs.iter().map(|r| (*r).clone()).collect();
        for stats in analyse(&owned, &groups, &conditions[cell]) {
            cell_stats.push(CellStats { cell, stats });
        }
    }

    let mut artifacts = vec![
        Artifact {
            name: "cells.csv".into(),
            bytes: cells_csv(grid, &by_cell, &cell_stats, &conditions)?,
        },
        Artifact {
            name: "sweep.json".into(),
            bytes: serde_json::to_vec_pretty(&sweep_json(grid, &studies, &cell_stats))?,
        },
        Artifact {
            name: "sweep_report.md".into(),
            bytes: report_md(grid, &by_cell, &compared, &conditions).into_bytes(),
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
            bytes: records_csv_with(&POINT_LAYOUT, &grid.header(), &rows)?,
        });
    }
    Ok(artifacts)
}

fn cells_csv(
    grid: &Grid,
    by_cell: &[Vec<&Record>],
    cell_stats: &[CellStats],
    conditions: &[Vec<Condition>],
) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = grid.header();
    header.extend(
        [
            "space",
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

/// Median with infinities allowed (sorted by total order).
fn median_of(x: &[f64]) -> f64 {
    let mut v = x.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    // Equal middle values (two infinities among them) need no mean.
    if n % 2 == 1 || v[n / 2 - 1] == v[n / 2] {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

fn sweep_json(grid: &Grid, studies: &[PointStudy], cell_stats: &[CellStats]) -> serde_json::Value {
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
            let spaces: serde_json::Map<String, serde_json::Value> = cell_stats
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
            serde_json::json!({
                "cell": cell,
                "factors": factors,
                "conditions": conditions,
                "config": study.config,
                "spaces": spaces,
            })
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
        let c = g.config(4).unwrap();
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
        let whole = run_units(&g, 0..g.units(), true).unwrap();
        let dir = std::env::temp_dir().join(format!("sweep-test-{}", std::process::id()));
        let mut dirs = Vec::new();
        for k in 1..=3 {
            let units = g.shard_units(k, 3);
            let recs = run_units(&g, units.clone(), true).unwrap();
            let d = dir.join(format!("s{k}"));
            std::fs::create_dir_all(&d).unwrap();
            for a in shard_artifacts(&g, k, 3, units, &recs).unwrap() {
                std::fs::write(d.join(&a.name), &a.bytes).unwrap();
            }
            dirs.push(d);
        }
        let paths: Vec<&Path> = dirs.iter().map(|d| d.as_path()).collect();
        let (g2, merged) = read_shards(&paths).unwrap();
        assert_eq!(g2, g);
        let size = figure::FigureSize::default();
        let a = outputs(&g, &whole, true, &size).unwrap();
        let b = outputs(&g2, &merged, true, &size).unwrap();
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(x.name, y.name);
            assert!(x.bytes == y.bytes, "{} differs", x.name);
        }
        // A missing or repeated shard is refused.
        let two = [paths[0], paths[1]];
        assert!(format!("{:#}", read_shards(&two).unwrap_err()).contains("shard 3/3 is missing"));
        let dup = [paths[0], paths[1], paths[1]];
        assert!(format!("{:#}", read_shards(&dup).unwrap_err()).contains("given 2 times"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
