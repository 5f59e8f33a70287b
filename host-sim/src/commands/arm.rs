//! `host-sim arm`: the robotic-arm study.

use crate::arm::{ArmConfig, ArmStudy};
use anyhow::Result;
use std::path::PathBuf;

/// Flags of `arm`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Trials per task.
    #[arg(long)]
    pub trials: Option<u32>,
    /// Study seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// TOML file whose keys replace the defaults.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Output directory.
    #[arg(long, default_value = "results/arm")]
    pub out: PathBuf,
}

/// Runs it.
pub fn run(a: Args, quiet: bool) -> Result<()> {
    let mut c = match &a.config {
        Some(p) => ArmConfig::from_toml_file(p)?,
        None => ArmConfig::default(),
    };
    if let Some(t) = a.trials {
        c.trials = t;
    }
    if let Some(s) = a.seed {
        c.seed = s;
    }
    c.validate()?;
    super::run_and_write(&ArmStudy::mico(c), a.threads, &a.out, quiet)
}
