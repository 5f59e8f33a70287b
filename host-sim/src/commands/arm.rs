//! `host-sim arm`: the robotic-arm study.

use crate::studies::arm::ArmStudy;
use crate::studies::arm::config::ArmConfig;
use anyhow::Result;
use std::path::PathBuf;

/// Flags of `arm`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Trials, seed, threads, config file.
    #[command(flatten)]
    pub run: super::RunArgs,
    /// Figure size and resolution.
    #[command(flatten)]
    pub figures: super::FigureArgs,
    /// Output directory.
    #[arg(long, default_value = "results/arm")]
    pub out: PathBuf,
}

/// Runs it.
pub fn run(a: Args, quiet: bool) -> Result<()> {
    let mut c = match &a.run.config {
        Some(p) => ArmConfig::from_toml_file(p)?,
        None => ArmConfig::default(),
    };
    c.trials = a.run.trials.unwrap_or(c.trials);
    c.seed = a.run.seed.unwrap_or(c.seed);
    c.precision = a.run.precision.unwrap_or(c.precision);
    c.validate()?;
    super::run_and_write(
        &ArmStudy::mico(c),
        a.run.threads,
        &a.out,
        "arm",
        quiet,
        &a.figures,
    )
}
