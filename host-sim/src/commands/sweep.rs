//! `host-sim sweep` and `host-sim merge`: factorial sweeps, whole or in
//! shards, and the merge of shards into the whole run's outputs.

use crate::engine::config::{parse_table, read_text};
use crate::render::output::{BASE_ESTIMATE, OutputDir};
use crate::studies::arm::ArmStudy;
use crate::studies::point::PointStudy;
use crate::sweep::grid::{DEFAULT_MAX_CELLS, Grid, parse_shard};
use crate::sweep::run::{CellRecord, run_units};
use crate::sweep::shard::{read_shards, shard_artifacts, shard_study};
use crate::sweep::study::{StudyName, SweepStudy};
use crate::sweep::{coverage, outputs};
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Flags of `sweep`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// The grid file: `study` ("point", the default, or "arm"), `preset`
    /// and `spaces` (the point-robot study's), `trials`, `seed` (all
    /// optional) and a `[grid]` table of config keys (dotted paths, as
    /// `host-sim config --print-default` prints them, `--arm` for the arm
    /// study's) to lists of values. An arm cell runs every task.
    #[arg(long)]
    pub grid: PathBuf,
    /// Trials per space and cell, seed (both over the grid file's), threads,
    /// and a config file whose keys every cell starts from.
    #[command(flatten)]
    pub run: super::RunArgs,
    /// Run shard K of N (1 <= K <= N) and write a shard directory for
    /// `host-sim merge`.
    #[arg(long)]
    pub shard: Option<String>,
    /// Also write `trials.csv` (every run of the sweep; it can be large).
    #[arg(long)]
    pub trials_csv: bool,
    /// Refuse grids of more cells than this unless `--yes`.
    #[arg(long, default_value_t = DEFAULT_MAX_CELLS)]
    pub max_cells: usize,
    /// Run a grid of more than `--max-cells` cells.
    #[arg(long)]
    pub yes: bool,
    /// Output directory (a shard directory with `--shard`).
    #[arg(long, default_value = "sweep")]
    pub out: PathBuf,
    /// Figure size and resolution.
    #[command(flatten)]
    pub figures: super::FigureArgs,
}

/// Flags of `merge`.
#[derive(clap::Args, Debug, Clone)]
pub struct MergeArgs {
    /// The shard directories (every shard of one sweep, once each).
    #[arg(required = true)]
    pub shards: Vec<PathBuf>,
    /// Also write `trials.csv`.
    #[arg(long)]
    pub trials_csv: bool,
    /// Output directory.
    #[arg(long, default_value = "sweep")]
    pub out: PathBuf,
    /// Figure size and resolution.
    #[command(flatten)]
    pub figures: super::FigureArgs,
}

/// Conditions a cell runs, at most (the free-space estimate's).
const MAX_CONDITIONS: u64 = 8;
/// Bytes a shard stores per run, at most (postcard varints, with room).
const SHARD_RECORD_BYTES: u64 = 48;
/// Bytes a cell adds to `cells.csv` and `sweep.json`, at most.
const CELL_BYTES: u64 = 256 << 10;

/// The free space a sweep's or merge's outputs need, about.
fn sweep_estimate(cells: usize, runs: u64, trials_csv: bool) -> u64 {
    let mut bytes = (cells as u64)
        .saturating_mul(CELL_BYTES)
        .saturating_add(BASE_ESTIMATE);
    if trials_csv {
        bytes = bytes.saturating_add(runs.saturating_mul(super::ROW_BYTES));
    }
    bytes
}

/// Runs `sweep`.
pub fn run(a: Args, quiet: bool) -> Result<()> {
    let size = a.figures.size()?;
    let mut base = match &a.run.config {
        Some(p) => Some(parse_table(&read_text(p)?).context("--config")?),
        None => None,
    };
    if let Some(p) = a.run.precision {
        let name = match p {
            crate::engine::config::Precision::F32 => "f32",
            crate::engine::config::Precision::F64 => "f64",
        };
        base.get_or_insert_with(toml::Table::new)
            .insert("precision".into(), toml::Value::String(name.into()));
    }
    let shard = a.shard.as_deref().map(parse_shard).transpose()?;
    let max_cells = (!a.yes).then_some(a.max_cells);
    let grid = Grid::parse(
        &read_text(&a.grid)?,
        base,
        a.run.trials,
        a.run.seed,
        max_cells,
    )
    .with_context(|| format!("grid {}", a.grid.display()))?;
    let cells = grid.cells();
    let pool = super::pool(a.run.threads)?;
    let (k, n) = shard.unwrap_or((1, 1));
    let units = grid.shard_units(k, n);
    // A unit runs every condition of its cell: at most every scheme and
    // the no-assistance control.
    let runs = (units.end - units.start).saturating_mul(MAX_CONDITIONS);
    let estimate = match shard {
        Some(_) => runs.saturating_mul(SHARD_RECORD_BYTES),
        None => sweep_estimate(cells, runs, a.trials_csv),
    };
    let dir = OutputDir::open(
        &a.out,
        if shard.is_some() {
            "sweep --shard"
        } else {
            "sweep"
        },
        estimate,
    )?;
    let t0 = Instant::now();
    let (records, artifacts) = pool.install(|| match grid.study {
        StudyName::Point => run_as::<PointStudy>(&grid, shard, a.trials_csv, &size, quiet),
        StudyName::Arm => run_as::<ArmStudy>(&grid, shard, a.trials_csv, &size, quiet),
    })?;
    let seconds = t0.elapsed().as_secs_f64();
    let written = dir.commit(&artifacts)?;
    let what = match shard {
        Some((k, n)) => format!(
            "shard {k}/{n}: units {}..{} of {}",
            units.start,
            units.end,
            grid.units()
        ),
        None => format!(
            "{cells} cells x {} {} x {} trials",
            grid.groups().len(),
            match grid.study {
                StudyName::Point => "spaces",
                StudyName::Arm => "tasks",
            },
            grid.trials
        ),
    };
    say!(
        "{what}, {} runs in {seconds:.2} s; wrote {} files to {}",
        records.len(),
        written.len(),
        a.out.display()
    );
    Ok(())
}

/// Runs the units of `shard` (all of them when `None`) of a grid of study
/// `S`: the records and what they make (a shard directory's files, or the
/// sweep's outputs).
fn run_as<S: SweepStudy>(
    grid: &Grid,
    shard: Option<(u32, u32)>,
    trials_csv: bool,
    size: &crate::render::figure::FigureSize,
    quiet: bool,
) -> Result<(Vec<CellRecord>, Vec<crate::render::output::Artifact>)> {
    let (k, n) = shard.unwrap_or((1, 1));
    let units = grid.shard_units(k, n);
    let records = run_units::<S>(grid, units.clone(), quiet)?;
    let artifacts = match shard {
        Some((k, n)) => shard_artifacts::<S>(grid, k, n, units, &records)?,
        None => outputs::<S>(grid, &records, trials_csv, size)?,
    };
    Ok((records, artifacts))
}

/// Runs `merge`.
pub fn merge(a: MergeArgs) -> Result<()> {
    let dirs: Vec<&Path> = a.shards.iter().map(PathBuf::as_path).collect();
    match dirs.first().map(|d| shard_study(d)).transpose()? {
        Some(StudyName::Arm) => merge_as::<ArmStudy>(&a, &dirs),
        _ => merge_as::<PointStudy>(&a, &dirs),
    }
}

/// [`merge`] of the shards of a sweep of study `S`.
fn merge_as<S: SweepStudy>(a: &MergeArgs, dirs: &[&Path]) -> Result<()> {
    let (grid, records) = read_shards::<S>(dirs)?;
    let estimate = sweep_estimate(grid.cells(), records.len() as u64, a.trials_csv);
    let size = a.figures.size()?;
    let dir = OutputDir::open(&a.out, "merge", estimate)?;
    let artifacts = outputs::<S>(&grid, &records, a.trials_csv, &size)?;
    let written = dir.commit(&artifacts)?;
    let (cells, trials) = coverage(&records);
    say!(
        "merged {} shards: {cells} cells, {trials} trials ({} runs); wrote {} files to {}",
        dirs.len(),
        records.len(),
        written.len(),
        a.out.display()
    );
    Ok(())
}
