//! `host-sim golden`: records golden traces for the firmware to replay.

use crate::output::{Artifact, write_all};
use anyhow::{Result, bail};
use std::path::PathBuf;

/// Flags of `golden`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Ticks per run at most (default: whole trials, to the studies' step
    /// limits).
    #[arg(long)]
    pub ticks: Option<u16>,
    /// Projection steps per tick of the sliced runs (0: none); the
    /// firmware's control loop runs with 10.
    #[arg(long, default_value_t = crate::hil::SELECTION_BUDGET)]
    pub selection_budget: u32,
    /// Seed of the recorded trials.
    #[arg(long, default_value_t = 2018)]
    pub seed: u64,
    /// Output directory (the files are golden_f32.bin and golden_f64.bin).
    #[arg(long, default_value = "target/golden")]
    pub out: PathBuf,
}

/// Runs it.
pub fn run(a: Args) -> Result<()> {
    if a.ticks == Some(0) {
        bail!("--ticks must be at least 1");
    }
    let (b32, runs32, t32) = crate::golden::record::<f32>(a.ticks, a.seed, a.selection_budget)?;
    let (b64, runs64, t64) = crate::golden::record::<f64>(a.ticks, a.seed, a.selection_budget)?;
    let (n32, n64) = (b32.len(), b64.len());
    write_all(
        &a.out,
        "golden",
        &[
            Artifact {
                name: "golden_f32.bin".into(),
                bytes: b32,
            },
            Artifact {
                name: "golden_f64.bin".into(),
                bytes: b64,
            },
        ],
    )?;
    say!(
        "golden: f32 {runs32} runs, {t32} ticks, {n32} bytes; f64 {runs64} runs, {t64} ticks, {n64} bytes -> {}",
        a.out.display()
    );
    Ok(())
}
