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
    /// Trials per space.
    #[arg(long)]
    pub trials: Option<u32>,
    /// Study seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// TOML file whose keys replace the preset's.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Parameter preset.
    #[arg(long, value_enum, default_value = "paper")]
    pub preset: Preset,
    /// Output directory.
    #[arg(long, default_value = "results")]
    pub out: PathBuf,
}

impl Default for Args {
    fn default() -> Self {
        Self {
            spaces: None,
            trials: None,
            seed: None,
            threads: None,
            config: None,
            preset: Preset::Paper,
            out: PathBuf::from("results"),
        }
    }
}

/// The configuration the flags describe, validated.
pub fn config(a: &Args) -> Result<StudyConfig> {
    let mut c = StudyConfig::load(a.preset, a.config.as_deref())?;
    if let Some(s) = &a.spaces {
        c.spaces = s.clone();
    }
    if let Some(t) = a.trials {
        c.trials = t;
    }
    if let Some(s) = a.seed {
        c.seed = s;
    }
    c.validate()?;
    Ok(c)
}

/// Runs it.
pub fn run(a: Args, quiet: bool) -> Result<()> {
    let study = PointStudy {
        config: config(&a)?,
    };
    super::run_and_write(&study, a.threads, &a.out, quiet)
}
