//! `host-sim golden`: records golden traces for the firmware to replay.

use crate::render::output::{Artifact, write_all};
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
    #[arg(long, default_value_t = crate::board::hil::SELECTION_BUDGET)]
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
    let r32 = crate::board::golden::record::<f32>(a.ticks, a.seed, a.selection_budget)?;
    let r64 = crate::board::golden::record::<f64>(a.ticks, a.seed, a.selection_budget)?;
    let (runs32, t32, p32, b32) = (r32.runs, r32.ticks, r32.presses, r32.bytes);
    let (runs64, t64, p64, b64) = (r64.runs, r64.ticks, r64.presses, r64.bytes);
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
        "golden: f32 {runs32} runs, {t32} ticks, {p32} mode-button presses, {n32} bytes; f64 {runs64} runs, {t64} ticks, {p64} presses, {n64} bytes -> {}",
        a.out.display()
    );
    Ok(())
}
