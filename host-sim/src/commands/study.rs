//! `host-sim study`: the point-robot study (the default command).

use crate::config::{Preset, SpaceName, StudyConfig};
use crate::point::PointStudy;
use anyhow::Result;
use std::path::PathBuf;

/// Flags of `study`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Spaces to run (comma-separated).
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
}

impl Default for Args {
    fn default() -> Self {
        Self {
            spaces: None,
            run: super::RunArgs::default(),
            preset: Preset::Paper,
            out: PathBuf::from("results"),
            selection_budget: None,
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
    super::run_and_write(&study, a.run.threads, &a.out, "study", quiet)
}
