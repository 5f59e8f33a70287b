//! `host-sim study`: the point-robot study (the default command).

use crate::studies::point::PointStudy;
use crate::studies::point::config::{Preset, SpaceName, StudyConfig};
use anyhow::{Result, bail};
use intent_core::Space;
use std::path::PathBuf;

/// Flags of `study`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Spaces to run (comma-separated) [default: the preset's, or the
    /// config file's: r2,r3,se2,se3].
    #[arg(long, value_delimiter = ',', value_enum)]
    pub spaces: Option<Vec<SpaceName>>,
    /// Trials, seed, threads, config file.
    #[command(flatten)]
    pub run: super::RunArgs,
    /// Parameter preset.
    #[arg(long, value_enum, default_value = "paper")]
    pub preset: Preset,
    /// Output directory.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
    /// Projection steps of mode selection per control period (config key
    /// `controller.selection_budget`; 0, the default, runs each selection
    /// whole).
    #[arg(long)]
    pub selection_budget: Option<u32>,
    /// Also log every tick of these trials (`SPACE:TRIAL`, comma-separated,
    /// e.g. `r2:0,se3:17`): `ticks_SPACE_TRIAL.csv` and
    /// `trial_SPACE_TRIAL.json` in the output directory.
    #[arg(long, value_delimiter = ',', value_name = "SPACE:TRIAL")]
    pub log_ticks: Vec<TrialRef>,
    /// Figure size and resolution.
    #[command(flatten)]
    pub figures: super::FigureArgs,
}

/// One trial of a study, `SPACE:TRIAL`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TrialRef {
    /// The space.
    pub space: Space,
    /// The trial's index in it.
    pub trial: u32,
}

impl std::str::FromStr for TrialRef {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (space, trial) = s
            .split_once(':')
            .ok_or_else(|| format!("{s:?} is not SPACE:TRIAL (e.g. r2:0)"))?;
        let space = <SpaceName as clap::ValueEnum>::from_str(space, true)
            .map_err(|_| format!("{space:?} is not a space (r2, r3, se2, se3)"))?
            .space();
        let trial = trial
            .parse()
            .map_err(|_| format!("{trial:?} is not a trial index"))?;
        Ok(Self { space, trial })
    }
}

impl Default for Args {
    fn default() -> Self {
        Self {
            spaces: None,
            run: super::RunArgs::default(),
            preset: Preset::Paper,
            out: PathBuf::from("results"),
            selection_budget: None,
            log_ticks: Vec::new(),
            figures: super::FigureArgs::default(),
        }
    }
}

/// The configuration the flags describe, validated.
pub fn config(a: &Args) -> Result<StudyConfig> {
    let mut c = StudyConfig::load(a.preset, a.run.config.as_deref())?;
    if let Some(s) = &a.spaces {
        c.spaces = s.clone();
    }
    c.trials = a.run.trials.unwrap_or(c.trials);
    c.seed = a.run.seed.unwrap_or(c.seed);
    c.precision = a.run.precision.unwrap_or(c.precision);
    if let Some(b) = a.selection_budget {
        c.controller.selection_budget = b;
    }
    c.validate()?;
    Ok(c)
}

/// Runs it.
pub fn run(a: Args, quiet: bool) -> Result<()> {
    let study = PointStudy::new(config(&a)?);
    for t in &a.log_ticks {
        if !study.config.spaces.iter().any(|s| s.space() == t.space) {
            bail!(
                "--log-ticks {}:{}: the study does not run {}",
                t.space.name(),
                t.trial,
                t.space.name()
            );
        }
        if t.trial >= study.config.trials {
            bail!(
                "--log-ticks {}:{}: the study runs trials 0 to {} only",
                t.space.name(),
                t.trial,
                study.config.trials.saturating_sub(1)
            );
        }
    }
    let logs = a.log_ticks.clone();
    let pool = super::pool(a.run.threads)?;
    let dir = super::open_for(&study, &a.out, "study")?;
    super::run_and_write_with(&study, &pool, dir, &a.out, quiet, &a.figures, || {
        let mut files = Vec::new();
        for t in &logs {
            files.extend(crate::studies::point::ticks::trial_artifacts(
                &study, t.space, t.trial,
            )?);
        }
        Ok(files)
    })
}
