//! Shards of a sweep: what `sweep --shard K/N` writes and `merge` reads.
//!
//! A shard directory holds `records.bin` (the runs in postcard, exact
//! bits) and `shard.json`: the build that ran it, the record format, the
//! study, the grid, every cell's fully resolved configuration, the table of condition
//! names the records index into, K, N, the unit range, the record count
//! and the SHA-256 of `records.bin`. `merge` refuses, with one line, a
//! shard whose build, format or resolved configuration differ from its own,
//! whose `records.bin` does not match its digest or does not decode to
//! exactly its records, or whose records do not cover its unit range
//! exactly once, in order.

use crate::engine::catalog::Condition;
use crate::engine::outcome::Outcome;
use crate::engine::{Record, Study};
use crate::render::output::Artifact;
use crate::render::provenance::{Build, RECORD_FORMAT, sha256_hex};
use crate::sweep::grid::Grid;
use crate::sweep::run::{CellRecord, studies};
use crate::sweep::study::{StudyName, SweepStudy};
use anyhow::{Context, Result, anyhow, bail};
use serde::{Deserialize, Serialize};
use std::ops::Range;
use std::path::Path;

/// What a shard directory's `shard.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardInfo<C> {
    /// Always `host-sim sweep shard`.
    pub format: String,
    /// The build that ran it.
    pub build: Build,
    /// The layout of `records.bin` ([`RECORD_FORMAT`]).
    pub record_format: u32,
    /// The study the grid sweeps.
    pub study: StudyName,
    /// The grid, seed and trials.
    pub grid: Grid,
    /// Every cell's configuration, fully resolved (the preset's values,
    /// not its name).
    pub configs: Vec<C>,
    /// The condition names a record's `condition` indexes.
    pub conditions: Vec<String>,
    /// `K` (1-based).
    pub shard: u32,
    /// `N`.
    pub of: u32,
    /// The units it ran.
    pub units: [u64; 2],
    /// Records in `records.bin`.
    pub records: u64,
    /// SHA-256 of `records.bin`, lower-case hex.
    pub records_sha256: String,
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
    /// The group's index in the grid's groups (its spaces, or the tasks).
    space: u8,
    trial: u32,
    /// Index into [`ShardInfo::conditions`].
    condition: u8,
    steps: u32,
    reached: bool,
    onset_step: Option<u32>,
    assisted_steps: u32,
    correct_steps: u32,
    mode_switches: u32,
    stalled: bool,
}

/// Every cell's conditions.
fn cell_conditions<S: Study>(studies: &[S]) -> Vec<Vec<Condition>> {
    studies.iter().map(Study::conditions).collect()
}

/// The artifacts of shard `k` of `n`.
pub fn shard_artifacts<S: SweepStudy>(
    grid: &Grid,
    k: u32,
    n: u32,
    units: Range<u64>,
    records: &[CellRecord],
) -> Result<Vec<Artifact>> {
    let studies = studies::<S>(grid)?;
    let groups = grid.groups();
    let mut table: Vec<String> = Vec::new();
    for c in cell_conditions(&studies).into_iter().flatten() {
        if !table.iter().any(|t| t == c.name()) {
            table.push(c.name().to_string());
        }
    }
    let stored: Vec<StoredRecord> = records
        .iter()
        .map(|r| {
            let o = &r.record.outcome;
            let group = r.record.group;
            let space = groups
                .iter()
                .position(|g| *g == group)
                .ok_or_else(|| anyhow!("a record of {} is not in the grid", group.name()))?;
            let condition = table
                .iter()
                .position(|t| t == r.record.condition.name())
                .ok_or_else(|| anyhow!("a record's condition is not in the table"))?;
            Ok(StoredRecord {
                cell: u32::try_from(r.cell)?,
                space: u8::try_from(space)?,
                trial: r.record.trial,
                condition: u8::try_from(condition)?,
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
    let bytes = postcard::to_allocvec(&stored).map_err(|e| anyhow!("shard records: {e}"))?;
    let info = ShardInfo {
        format: SHARD_FORMAT.into(),
        build: Build::current(),
        record_format: RECORD_FORMAT,
        study: S::NAME,
        grid: grid.clone(),
        configs: studies.iter().map(|s| s.config().clone()).collect(),
        conditions: table,
        shard: k,
        of: n,
        units: [units.start, units.end],
        records: stored.len() as u64,
        records_sha256: sha256_hex(&bytes),
    };
    Ok(vec![
        Artifact {
            name: SHARD_INFO.into(),
            bytes: serde_json::to_vec_pretty(&info)?,
        },
        Artifact {
            name: SHARD_RECORDS.into(),
            bytes,
        },
    ])
}

/// `dir`'s description as JSON, when it is one.
fn read_value(dir: &Path) -> Result<serde_json::Value> {
    let d = dir.display();
    let path = dir.join(SHARD_INFO);
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("{d} is not a shard directory (no {SHARD_INFO})"))?;
    let value: serde_json::Value = serde_json::from_str(&text)
        .map_err(|_| anyhow!("{d}: {SHARD_INFO} is not a sweep shard description"))?;
    if value.get("format").and_then(|f| f.as_str()) != Some(SHARD_FORMAT) {
        bail!("{d}: {SHARD_INFO} is not a sweep shard description");
    }
    Ok(value)
}

/// The study a shard directory's sweep runs (what [`read_shards`] is then
/// called with).
pub fn shard_study(dir: &Path) -> Result<StudyName> {
    study_of(dir, &read_value(dir)?)
}

/// The study a description names (a shard of an older build names none:
/// it is the point-robot study's).
fn study_of(dir: &Path, value: &serde_json::Value) -> Result<StudyName> {
    match value.get("study") {
        None => Ok(StudyName::Point),
        Some(s) => serde_json::from_value(s.clone())
            .map_err(|_| anyhow!("{}: {SHARD_INFO} names an unknown study {s}", dir.display())),
    }
}

/// Reads `dir`'s description, refusing one from another build, format,
/// study or configuration than this binary's.
fn read_info<S: SweepStudy>(dir: &Path) -> Result<ShardInfo<S::Config>> {
    let d = dir.display();
    let value = read_value(dir)?;
    let format = value.get("record_format").and_then(|f| f.as_u64());
    if format != Some(u64::from(RECORD_FORMAT)) {
        bail!(
            "{d}: records in format {}, this host-sim reads format {RECORD_FORMAT}: rerun the shard with this build",
            format.map_or("1 (no record_format)".into(), |f| f.to_string())
        );
    }
    let study = study_of(dir, &value)?;
    if study != S::NAME {
        bail!(
            "{d}: a shard of a sweep of the {} study, not of the {} study",
            study.as_str(),
            S::NAME.as_str()
        );
    }
    let info: ShardInfo<S::Config> = serde_json::from_value(value).map_err(|e| {
        anyhow!(
            "{d}: {SHARD_INFO} is damaged: {}",
            crate::engine::config::one_line(&e.to_string())
        )
    })?;
    let here = Build::current();
    if !info.build.same_code(&here) {
        bail!(
            "{d} was made by host-sim {}, this is host-sim {}: merge with the build that ran the shards",
            info.build.short(),
            here.short()
        );
    }
    let cells = info.grid.count_cells().filter(|&c| c > 0).ok_or_else(|| {
        anyhow!("{d}: {SHARD_INFO} is damaged (its grid has no cells, or too many)")
    })?;
    if info.study != S::NAME || info.grid.study != S::NAME {
        bail!(
            "{d}: a shard of a sweep of the {} study, not of the {} study",
            info.study.as_str(),
            S::NAME.as_str()
        );
    }
    if info.grid.groups().is_empty() || info.grid.trials == 0 {
        bail!("{d}: {SHARD_INFO} is damaged (no spaces or no trials)");
    }
    if info.configs.len() != cells {
        bail!(
            "{d}: {SHARD_INFO} holds {} cell configurations for {cells} cells",
            info.configs.len()
        );
    }
    for (cell, stored) in info.configs.iter().enumerate() {
        if info.grid.config::<S>(cell)? != *stored {
            bail!(
                "{d}: cell {cell}'s configuration differs from what its grid resolves to in this build (preset or default values changed)"
            );
        }
    }
    Ok(info)
}

/// Reads `dir`'s records: checks the digest, decodes every record (nothing
/// left over), and checks that they are its units' runs exactly once, in
/// unit order, each unit's conditions in its cell's order.
fn read_records<C>(
    dir: &Path,
    info: &ShardInfo<C>,
    conditions: &[Vec<Condition>],
) -> Result<Vec<StoredRecord>> {
    let d = dir.display();
    let bytes = std::fs::read(dir.join(SHARD_RECORDS))
        .with_context(|| format!("{d}: cannot read {SHARD_RECORDS}"))?;
    if sha256_hex(&bytes) != info.records_sha256 {
        bail!(
            "{d}: {SHARD_RECORDS} does not match the digest in {SHARD_INFO} (damaged or altered)"
        );
    }
    let (stored, rest): (Vec<StoredRecord>, &[u8]) = postcard::take_from_bytes(&bytes)
        .map_err(|e| anyhow!("{d}: {SHARD_RECORDS} is damaged: {e}"))?;
    if !rest.is_empty() {
        bail!(
            "{d}: {SHARD_RECORDS} has {} bytes after its records",
            rest.len()
        );
    }
    if stored.len() as u64 != info.records {
        bail!(
            "{d}: {SHARD_RECORDS} holds {} records, {SHARD_INFO} says {}",
            stored.len(),
            info.records
        );
    }
    let grid = &info.grid;
    let t = u64::from(grid.trials);
    let s = grid.groups().len() as u64;
    let mut next = stored.iter().enumerate();
    for unit in info.units[0]..info.units[1] {
        let cell = unit / (s * t);
        let (space, trial) = ((unit / t) % s, unit % t);
        let cell_conditions = usize::try_from(cell)
            .ok()
            .and_then(|c| conditions.get(c))
            .ok_or_else(|| anyhow!("{d}: unit {unit} is past the grid"))?;
        for c in cell_conditions {
            let Some((i, r)) = next.next() else {
                bail!(
                    "{d}: {SHARD_RECORDS} ends before unit {unit} (cell {cell}, space {space}, trial {trial}, {})",
                    c.name()
                );
            };
            let name = info.conditions.get(usize::from(r.condition));
            if (u64::from(r.cell), u64::from(r.space), u64::from(r.trial)) != (cell, space, trial)
                || name.map(String::as_str) != Some(c.name())
            {
                bail!(
                    "{d}: record {i} is cell {}, space {}, trial {}, {}; expected cell {cell}, space {space}, trial {trial}, {} (records must cover units {}..{} once, in order)",
                    r.cell,
                    r.space,
                    r.trial,
                    name.map_or("an unknown condition", String::as_str),
                    c.name(),
                    info.units[0],
                    info.units[1]
                );
            }
        }
    }
    if let Some((i, _)) = next.next() {
        bail!("{d}: record {i} is past the shard's units");
    }
    Ok(stored)
}

/// Reads shard directories, checks that they are every shard of one sweep
/// exactly once (and each shard whole: digest, decoding, unit coverage), and
/// returns the grid and the records in unit order.
pub fn read_shards<S: SweepStudy>(dirs: &[&Path]) -> Result<(Grid, Vec<CellRecord>)> {
    let mut infos: Vec<(ShardInfo<S::Config>, &Path)> = Vec::new();
    for dir in dirs {
        infos.push((read_info::<S>(dir)?, dir));
    }
    let Some((first, first_dir)) = infos.first() else {
        bail!("no shard directories given");
    };
    let (grid, n) = (first.grid.clone(), first.of);
    for (info, dir) in &infos {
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
        if info.shard == 0
            || info.shard > n
            || info.units != {
                let r = grid.shard_units(info.shard.max(1), n);
                [r.start, r.end]
            }
        {
            bail!(
                "{}: its units do not match shard {}/{n}",
                dir.display(),
                info.shard
            );
        }
    }
    for k in 1..=n {
        let count = infos.iter().filter(|(i, _)| i.shard == k).count();
        if count == 0 {
            bail!("shard {k}/{n} is missing");
        }
        if count > 1 {
            bail!("shard {k}/{n} is given {count} times");
        }
    }
    infos.sort_by_key(|(i, _)| i.shard);
    let studies = studies::<S>(&grid)?;
    let conditions = cell_conditions(&studies);
    let mut out = Vec::new();
    for (info, dir) in &infos {
        for s in read_records(dir, info, &conditions)? {
            out.push(rebuild(&grid, &studies, &info.conditions, &s)?);
        }
    }
    Ok((grid, out))
}

/// The record a stored one came from (its trial drawn again for the
/// description).
fn rebuild<S: SweepStudy>(
    grid: &Grid,
    studies: &[S],
    table: &[String],
    s: &StoredRecord,
) -> Result<CellRecord> {
    let cell = s.cell as usize;
    let study = studies
        .get(cell)
        .ok_or_else(|| anyhow!("a shard record names cell {cell}, which the grid does not have"))?;
    let group = *grid
        .groups()
        .get(usize::from(s.space))
        .ok_or_else(|| anyhow!("a shard record names an unknown space or task"))?;
    let name = table
        .get(usize::from(s.condition))
        .ok_or_else(|| anyhow!("a shard record names an unknown condition"))?;
    let condition = study
        .conditions()
        .into_iter()
        .find(|c| c.name() == name)
        .ok_or_else(|| anyhow!("cell {cell} has no condition {name}"))?;
    let trial = study.draw(group, s.trial)?;
    let (max_steps, dt) = study.limits();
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
                max_steps,
                dt,
                reached: s.reached,
                onset_step: s.onset_step,
                assisted_steps: s.assisted_steps,
                correct_steps: s.correct_steps,
                mode_switches: s.mode_switches,
                stalled: s.stalled,
                false_settles: 0,
                path: Vec::new(),
            },
        },
    })
}
