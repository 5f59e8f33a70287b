//! `host-sim golden`: records golden traces for the firmware to replay.

use crate::output::{Artifact, write_all};
use anyhow::{Result, bail};
use std::path::PathBuf;

/// Flags of `golden`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Ticks per run in the f32 trace.
    #[arg(long, default_value_t = 8)]
    pub ticks: u16,
    /// Ticks per run in the f64 trace.
    #[arg(long, default_value_t = 4)]
    pub ticks_f64: u16,
    /// Seed of the recorded trials.
    #[arg(long, default_value_t = 2018)]
    pub seed: u64,
    /// Output directory (the files are golden_f32.bin and golden_f64.bin).
    #[arg(long, default_value = "target/golden")]
    pub out: PathBuf,
}

/// Runs it.
pub fn run(a: Args) -> Result<()> {
    if a.ticks == 0 || a.ticks_f64 == 0 {
        bail!("--ticks and --ticks-f64 must be at least 1");
    }
    let (b32, runs32, t32) = crate::golden::record::<f32>(a.ticks, a.seed)?;
    let (b64, runs64, t64) = crate::golden::record::<f64>(a.ticks_f64, a.seed)?;
    let (n32, n64) = (b32.len(), b64.len());
    write_all(
        &a.out,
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
