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

use crate::analysis::{GroupStats, analyse, value};
use crate::catalog::{Condition, Group};
use crate::config::{Preset, SpaceName, StudyConfig};
use crate::engine::{Record, Study, progress_bar, run_trials};
use crate::episode::Outcome;
use crate::output::{Artifact, records_csv_with};
use crate::plot::{self, BoxData, BoxGroup, Figure, Kind};
use crate::point::PointStudy;
use crate::report::POINT_LAYOUT;
use crate::stats::paired_difference;
use anyhow::{Context, Result, anyhow, bail};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::ops::Range;
use std::path::Path;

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
    pub fn parse(
        text: &str,
        base: Option<toml::Table>,
        trials: Option<u32>,
        seed: Option<u64>,
    ) -> Result<Grid> {
        let file: GridFile = toml::from_str(text)
            .map_err(|e| anyhow!("{}", crate::config::one_line(&e.to_string())))?;
        let preset = file.preset.unwrap_or(Preset::Paper);
        if base.as_ref().is_some_and(|b| b.contains_key("preset")) {
            bail!("--config: set `preset` in the grid file, not in the base configuration");
        }
        let start = StudyConfig::preset(preset);
        let base_config = match &base {
            Some(t) => crate::config::overlay(&start, t.clone())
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
        crate::config::validate_trials(grid.trials).map_err(|e| anyhow!("trials: {e}"))?;
        for cell in 0..grid.cells() {
            grid.config(cell)?;
        }
        Ok(grid)
    }

    /// Number of cells (the product of the factors' level counts).
    pub fn cells(&self) -> usize {
        self.factors.iter().map(|f| f.values.len()).product()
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
            base = crate::config::overlay(&base, t.clone())?;
        }
        base.seed = self.seed;
        base.trials = self.trials;
        base.spaces = self.spaces.clone();
        let mut over = toml::Table::new();
        for (f, l) in self.factors.iter().zip(self.levels(cell)) {
            insert(&mut over, &f.key, f.values[l].clone());
        }
        let c = crate::config::overlay(&base, over)
            .and_then(|c: StudyConfig| c.validate().map(|()| c))
            .with_context(|| format!("grid cell {cell} ({})", self.describe(cell)))?;
        Ok(c)
    }

    /// Work units: `cells x spaces x trials`.
    pub fn units(&self) -> u64 {
        self.cells() as u64 * self.spaces.len() as u64 * u64::from(self.trials)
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
fn studies(grid: &Grid) -> Result<Vec<PointStudy>> {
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

// ---------------------------------------------------------------- shards

/// What a shard directory's `shard.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardInfo {
    /// Always `host-sim sweep shard`.
    pub format: String,
    /// The host-sim version that ran it.
    pub version: String,
    /// The grid, seed and trials.
    pub grid: Grid,
    /// `K` (1-based).
    pub shard: u32,
    /// `N`.
    pub of: u32,
    /// The units it ran.
    pub units: [u64; 2],
    /// Records in `records.bin`.
    pub records: u64,
}

const SHARD_FORMAT: &str = "host-sim sweep shard";
/// The shard description file.
pub const SHARD_INFO: &str = "shard.json";
/// The shard's records (postcard, exact bits).
pub const SHARD_RECORDS: &str = "records.bin";

/// A record as a shard stores it: enough to rebuild the [`Record`] (its
/// trial description is drawn again from the seed, its step limit and
/// period come from the cell's configuration).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct StoredRecord {
    cell: u32,
    space: u8,
    trial: u32,
    condition: u8,
    steps: u32,
    reached: bool,
    onset_step: Option<u32>,
    assisted_steps: u32,
    correct_steps: u32,
    mode_switches: u32,
    stalled: bool,
}

/// The artifacts of shard `k` of `n`.
pub fn shard_artifacts(
    grid: &Grid,
    k: u32,
    n: u32,
    units: Range<u64>,
    records: &[CellRecord],
) -> Result<Vec<Artifact>> {
    let conditions = PointStudy::new(grid.config(0)?).conditions();
    let stored: Vec<StoredRecord> = records
        .iter()
        .map(|r| {
            let o = &r.record.outcome;
            let Group::Space(space) = r.record.group else {
                bail!("a sweep runs point-robot spaces only");
            };
            Ok(StoredRecord {
                cell: r.cell as u32,
                space: grid
                    .spaces
                    .iter()
                    .position(|s| s.space() == space)
                    .unwrap_or(0) as u8,
                trial: r.record.trial,
                condition: conditions
                    .iter()
                    .position(|c| *c == r.record.condition)
                    .unwrap_or(0) as u8,
                steps: o.steps,
                reached: o.reached,
                onset_step: o.onset_step,
                assisted_steps: o.assisted_steps,
                correct_steps: o.correct_steps,
                mode_switches: o.mode_switches,
                stalled: o.stalled,
            })
        })
        .collect::<Result<_>>()?;
    let info = ShardInfo {
        format: SHARD_FORMAT.into(),
        version: env!("CARGO_PKG_VERSION").into(),
        grid: grid.clone(),
        shard: k,
        of: n,
        units: [units.start, units.end],
        records: stored.len() as u64,
    };
    Ok(vec![
        Artifact {
            name: SHARD_INFO.into(),
            bytes: serde_json::to_vec_pretty(&info)?,
        },
        Artifact {
            name: SHARD_RECORDS.into(),
            bytes: postcard::to_allocvec(&stored).map_err(|e| anyhow!("shard records: {e}"))?,
        },
    ])
}

/// Reads shard directories, checks that they are every shard of one sweep
/// exactly once, and returns the grid and the records in unit order.
pub fn read_shards(dirs: &[&Path]) -> Result<(Grid, Vec<CellRecord>)> {
    let mut shards: Vec<(ShardInfo, Vec<StoredRecord>, &Path)> = Vec::new();
    for dir in dirs {
        let info_path = dir.join(SHARD_INFO);
        let text = std::fs::read_to_string(&info_path).with_context(|| {
            format!(
                "{} is not a shard directory (no {SHARD_INFO})",
                dir.display()
            )
        })?;
        let info: ShardInfo = serde_json::from_str(&text)
            .with_context(|| format!("{}: not a sweep shard description", info_path.display()))?;
        if info.format != SHARD_FORMAT {
            bail!("{}: not a sweep shard description", info_path.display());
        }
        let bytes = std::fs::read(dir.join(SHARD_RECORDS))
            .with_context(|| format!("{}: cannot read {SHARD_RECORDS}", dir.display()))?;
        let stored: Vec<StoredRecord> = postcard::from_bytes(&bytes)
            .map_err(|e| anyhow!("{}: {SHARD_RECORDS} is damaged: {e}", dir.display()))?;
        if stored.len() as u64 != info.records {
            bail!(
                "{}: {SHARD_RECORDS} holds {} records, {SHARD_INFO} says {}",
                dir.display(),
                stored.len(),
                info.records
            );
        }
        shards.push((info, stored, dir));
    }
    let Some((first, _, first_dir)) = shards.first() else {
        bail!("no shard directories given");
    };
    let (grid, n, version) = (first.grid.clone(), first.of, first.version.clone());
    for (info, _, dir) in &shards {
        if info.version != version {
            bail!(
                "{} was made by host-sim {}, {} by {}: shards must come from one version",
                dir.display(),
                info.version,
                first_dir.display(),
                version
            );
        }
        if info.grid != grid {
            bail!(
                "{} and {} come from different sweeps (grid, seed or trials differ)",
                dir.display(),
                first_dir.display()
            );
        }
        if info.of != n {
            bail!(
                "{} is shard {}/{} but {} is shard {}/{}",
                dir.display(),
                info.shard,
                info.of,
                first_dir.display(),
                first.shard,
                n
            );
        }
        if info.units != {
            let r = grid.shard_units(info.shard, n);
            [r.start, r.end]
        } {
            bail!(
                "{}: its units do not match shard {}/{n}",
                dir.display(),
                info.shard
            );
        }
    }
    for k in 1..=n {
        let count = shards.iter().filter(|(i, _, _)| i.shard == k).count();
        if count == 0 {
            bail!("shard {k}/{n} is missing");
        }
        if count > 1 {
            bail!("shard {k}/{n} is given {count} times");
        }
    }
    shards.sort_by_key(|(i, _, _)| i.shard);
    let studies = studies(&grid)?;
    let mut out = Vec::new();
    for (_, stored, _) in shards {
        for s in stored {
            out.push(rebuild(&grid, &studies, &s)?);
        }
    }
    Ok((grid, out))
}

/// The record a stored one came from (its trial drawn again for the
/// description).
fn rebuild(grid: &Grid, studies: &[PointStudy], s: &StoredRecord) -> Result<CellRecord> {
    let cell = s.cell as usize;
    let study = studies
        .get(cell)
        .ok_or_else(|| anyhow!("a shard record names cell {cell}, which the grid does not have"))?;
    let space = grid
        .spaces
        .get(usize::from(s.space))
        .ok_or_else(|| anyhow!("a shard record names an unknown space"))?
        .space();
    let condition = *study
        .conditions()
        .get(usize::from(s.condition))
        .ok_or_else(|| anyhow!("a shard record names an unknown condition"))?;
    let group = Group::Space(space);
    let trial = study.draw(group, s.trial)?;
    Ok(CellRecord {
        cell,
        record: Record {
            group,
            trial: s.trial,
            condition,
            info: study.info(&trial),
            outcome: Outcome {
                steps: s.steps,
                // The protocol's, as every run of the cell has them.
                max_steps: study.config.world.steps,
                dt: study.config.controller.dt,
                reached: s.reached,
                onset_step: s.onset_step,
                assisted_steps: s.assisted_steps,
                correct_steps: s.correct_steps,
                mode_switches: s.mode_switches,
                stalled: s.stalled,
                path: Vec::new(),
            },
        },
    })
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
fn differences(records: &[&Record], c: Condition, f: impl Fn(&Record) -> f64) -> Vec<f64> {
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

fn success(r: &Record) -> f64 {
    if r.outcome.reached { 1.0 } else { 0.0 }
}

/// Mean and normal-approximation 95 % interval.
fn mean_ci(x: &[f64]) -> (f64, f64, f64) {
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
pub fn outputs(grid: &Grid, records: &[CellRecord], trials_csv: bool) -> Result<Vec<Artifact>> {
    let studies = studies(grid)?;
    let conditions = studies
        .first()
        .map(|s| s.conditions())
        .ok_or_else(|| anyhow!("the grid has no cells"))?;
    let compared: Vec<Condition> = conditions
        .iter()
        .copied()
        .filter(|c| c.assisted() && *c != Condition::BASELINE)
        .collect();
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
        for stats in analyse(&owned, &groups, &conditions) {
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
            bytes: serde_json::to_vec_pretty(&sweep_json(grid, &cell_stats))?,
        },
        Artifact {
            name: "sweep_report.md".into(),
            bytes: report_md(grid, &by_cell, &compared).into_bytes(),
        },
    ];
    for (name, bytes) in plot::figures(
        &[effects_figure(grid, &by_cell, &compared)],
        &plot::FigureSize::default(),
    )? {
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
    conditions: &[Condition],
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
        for &c in conditions {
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

fn sweep_json(grid: &Grid, cell_stats: &[CellStats]) -> serde_json::Value {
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
            serde_json::json!({"cell": cell, "factors": factors, "spaces": spaces})
        })
        .collect();
    serde_json::json!({
        "version": env!("CARGO_PKG_VERSION"),
        "grid": grid,
        "cells": cells,
    })
}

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

fn report_md(grid: &Grid, by_cell: &[Vec<&Record>], compared: &[Condition]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Sweep report\n");
    let _ = writeln!(
        s,
        "Preset `{:?}`, seed {}, {} trials per space and cell, spaces {}; {} cells, every condition on every trial (the same trials in every cell). Effects are paired, trial by trial: a scheme's success (1 reached, 0 not) minus GRD's on the same trial; mean with a normal 95 % interval.\n",
        grid.preset,
        grid.seed,
        grid.trials,
        grid.spaces
            .iter()
            .map(|s| s.space().name())
            .collect::<Vec<_>>()
            .join(", "),
        grid.cells()
    );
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

fn effects_figure(grid: &Grid, by_cell: &[Vec<&Record>], compared: &[Condition]) -> Figure {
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

    const GRID: &str = r#"
spaces = ["r2"]
trials = 6
[grid]
"controller.selection.horizon_steps" = [5, 10]
"inference.dnf.lambda" = [1.0, 10.0, 20.0]
"#;

    #[test]
    fn cells_are_the_product_in_mixed_radix_order() {
        let g = Grid::parse(GRID, None, None, None).unwrap();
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
        let g = Grid::parse(GRID, None, None, None).unwrap();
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
        let err = |t: &str| format!("{:#}", Grid::parse(t, None, None, None).unwrap_err());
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
        let g = Grid::parse(GRID, None, Some(3), None).unwrap();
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
        let a = outputs(&g, &whole, true).unwrap();
        let b = outputs(&g2, &merged, true).unwrap();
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
