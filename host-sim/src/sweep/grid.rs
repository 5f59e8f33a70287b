//! A sweep's grid: the factors and levels a grid file names, its cells in
//! mixed-radix order, each cell's configuration, and the units shards
//! split.

use crate::engine::catalog::{Group, Task};
use crate::studies::arm::ArmStudy;
use crate::studies::point::PointStudy;
use crate::studies::point::config::{Preset, SpaceName};
use crate::sweep::study::{StudyName, SweepStudy};
use anyhow::{Context, Result, anyhow, bail};
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// Cells a sweep may have unless `--yes` is given.
pub const DEFAULT_MAX_CELLS: usize = 64;

/// Top-level keys a point-robot sweep sets for every cell, which are not
/// factors.
const SWEEP_KEYS: [&str; 4] = ["preset", "seed", "trials", "spaces"];
/// Those of an arm sweep.
const ARM_SWEEP_KEYS: [&str; 2] = ["seed", "trials"];

/// The grid file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct GridFile {
    #[serde(default)]
    study: StudyName,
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

/// A sweep: the study, its base configuration and the factors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    /// The study every cell runs (not written for the point-robot study).
    #[serde(default, skip_serializing_if = "StudyName::is_point")]
    pub study: StudyName,
    /// The preset every cell starts from (the point-robot study's only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<Preset>,
    /// Keys over the preset (the defaults) for every cell (`--config`),
    /// before the factors.
    pub base: Option<toml::Table>,
    /// Spaces every cell runs (the point-robot study's; an arm cell runs
    /// every task).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub spaces: Vec<SpaceName>,
    /// Trials per group (space or task) and cell.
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
    /// preset or the arm's defaults, for every cell). Every cell's
    /// configuration is built and validated here, so a bad key or value
    /// fails before anything runs.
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
        match file.study {
            StudyName::Point => parse_as::<PointStudy>(file, base, trials, seed, max_cells),
            StudyName::Arm => parse_as::<ArmStudy>(file, base, trials, seed, max_cells),
        }
    }

    /// Checks a grid (its groups, trials and unit count) and builds and
    /// validates every cell's configuration.
    pub fn check<S: SweepStudy>(&self) -> Result<()> {
        if self.study != S::NAME {
            bail!(
                "a {} grid cannot run the {} study",
                self.study.as_str(),
                S::NAME.as_str()
            );
        }
        if self.study.is_point() && self.spaces.is_empty() {
            bail!("`spaces` is empty");
        }
        crate::engine::config::validate_trials(self.trials).map_err(|e| anyhow!("trials: {e}"))?;
        if self.count_units().is_none() {
            bail!("the grid's units (cells x groups x trials) overflow a 64-bit count");
        }
        for cell in 0..self.cells() {
            self.config::<S>(cell)?;
        }
        Ok(())
    }

    /// The groups every cell runs: the spaces of a point-robot grid, every
    /// task of an arm grid.
    pub fn groups(&self) -> Vec<Group> {
        match self.study {
            StudyName::Point => self
                .spaces
                .iter()
                .map(|s| Group::Space(s.space()))
                .collect(),
            StudyName::Arm => Task::ALL.iter().map(|&t| Group::Task(t)).collect(),
        }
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

    /// Work units, `cells x groups x trials`, or `None` on overflow.
    pub fn count_units(&self) -> Option<u64> {
        u64::try_from(self.count_cells()?)
            .ok()?
            .checked_mul(self.groups().len() as u64)?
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

    /// The configuration of `cell`: the preset (or the arm's defaults), the
    /// base keys, the sweep's seed, trials and spaces, and the cell's values
    /// over them.
    pub fn config<S: SweepStudy>(&self, cell: usize) -> Result<S::Config> {
        let mut base = S::start(self.preset);
        if let Some(t) = &self.base {
            base = crate::engine::config::overlay(&base, t.clone())?;
        }
        S::set_run(&mut base, self);
        let mut over = toml::Table::new();
        for (f, l) in self.factors.iter().zip(self.levels(cell)) {
            insert(&mut over, &f.key, f.values[l].clone());
        }
        let c = crate::engine::config::overlay(&base, over)
            .and_then(|c: S::Config| S::validate(&c).map(|()| c))
            .with_context(|| format!("grid cell {cell} ({})", self.describe(cell)))?;
        Ok(c)
    }

    /// Work units: `cells x groups x trials` (of a checked grid).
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

/// [`Grid::parse`] of a grid file of study `S`.
fn parse_as<S: SweepStudy>(
    file: GridFile,
    base: Option<toml::Table>,
    trials: Option<u32>,
    seed: Option<u64>,
    max_cells: Option<usize>,
) -> Result<Grid> {
    let point = S::NAME.is_point();
    if !point && file.preset.is_some() {
        bail!(
            "`preset` is the point-robot study's: an arm grid starts from `host-sim arm`'s defaults"
        );
    }
    if !point && file.spaces.is_some() {
        bail!("`spaces` is the point-robot study's: an arm grid runs every task");
    }
    let preset = point.then(|| file.preset.unwrap_or(Preset::Paper));
    if base.as_ref().is_some_and(|b| b.contains_key("preset")) {
        bail!("--config: set `preset` in the grid file, not in the base configuration");
    }
    let start = S::start(preset);
    let base_config = match &base {
        Some(t) => crate::engine::config::overlay(&start, t.clone())
            .and_then(|c: S::Config| S::validate(&c).map(|()| c))
            .context("--config")?,
        None => start,
    };
    let base_table = toml::Table::try_from(&base_config).map_err(|e| anyhow!("{e}"))?;
    if file.grid.is_empty() {
        bail!("[grid] names no factor");
    }
    let sweep_keys: &[&str] = if point { &SWEEP_KEYS } else { &ARM_SWEEP_KEYS };
    let print = if point {
        "host-sim config --print-default"
    } else {
        "host-sim config --arm --print-default"
    };
    let mut factors = Vec::new();
    for (key, values) in file.grid {
        if sweep_keys.contains(&key.as_str()) {
            bail!(
                "grid key `{key}` is set for the whole sweep (top-level `{key} = ...`), not per cell"
            );
        }
        if lookup(&base_table, &key).is_none() {
            bail!("grid key `{key}` is not a configuration key (see `{print}`)");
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
    let (base_seed, base_trials, base_spaces) = S::run_of(&base_config);
    let grid = Grid {
        study: S::NAME,
        preset,
        spaces: file.spaces.unwrap_or(base_spaces),
        trials: trials.or(file.trials).unwrap_or(base_trials),
        seed: seed.or(file.seed).unwrap_or(base_seed),
        base,
        factors,
    };
    grid.check::<S>()?;
    Ok(grid)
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
pub(crate) fn insert(t: &mut toml::Table, key: &str, v: toml::Value) {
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
