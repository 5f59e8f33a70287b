//! `host-sim config`: prints a configuration.

use crate::studies::arm::config::ArmConfig;
use crate::studies::point::config::{Preset, StudyConfig};
use anyhow::{Result, bail};

/// Flags of `config`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Print the full default configuration as TOML.
    #[arg(long)]
    pub print_default: bool,
    /// Preset to print.
    #[arg(long, value_enum, default_value = "paper")]
    pub preset: Preset,
    /// Print the arm study's defaults (`host-sim arm`, an arm sweep's keys)
    /// instead of the point-robot study's.
    #[arg(long, conflicts_with = "preset")]
    pub arm: bool,
}

/// Runs it.
pub fn run(a: Args) -> Result<()> {
    if !a.print_default {
        bail!("nothing to do: pass --print-default");
    }
    if a.arm {
        say_raw!("{}", ArmConfig::default().to_toml());
    } else {
        say_raw!("{}", StudyConfig::preset(a.preset).to_toml());
    }
    Ok(())
}
