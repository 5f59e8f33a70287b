//! `host-sim instructions`: runs one case of the deterministic benchmark
//! (for `scripts/instructions`, which counts its instructions under
//! callgrind), or lists the cases.

use crate::board::instructions::{Case, run as run_case};
use anyhow::{Result, bail};

/// Flags of `instructions`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// The case to run (`select/SPACE/SCHEME`, `trial/SPACE/CONDITION`,
    /// `arm/TASK/CONDITION`).
    #[arg(long, required_unless_present = "list")]
    pub case: Option<String>,
    /// Trials a trial case runs (0, 1, ...); the baseline uses 1.
    #[arg(long, default_value_t = 1)]
    pub trials: u32,
    /// Print every case's name, one a line.
    #[arg(long)]
    pub list: bool,
}

/// Runs it.
pub fn run(a: Args) -> Result<()> {
    if a.list {
        for c in Case::all() {
            say!("{}", c.name());
        }
        return Ok(());
    }
    let Some(name) = a.case else {
        bail!("--case or --list is needed");
    };
    run_case(Case::parse(&name)?, a.trials)
}
