//! `host-sim config`: prints a configuration.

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
}

/// Runs it.
pub fn run(a: Args) -> Result<()> {
    if !a.print_default {
        bail!("nothing to do: pass --print-default");
    }
    say_raw!("{}", StudyConfig::preset(a.preset).to_toml());
    Ok(())
}
