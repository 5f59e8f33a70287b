//! `host-sim mechanism`: the arm study tick by tick, to show why assisted
//! accuracy falls below the user's alone; writes `arm_mechanism.md`.

use crate::engine::catalog::{Group, Task};
use crate::render::output::{Artifact, BASE_ESTIMATE, OutputDir};
use crate::render::report::{MechanismRun, mechanism_md};
use crate::studies::arm::ArmStudy;
use crate::studies::arm::config::ArmConfig;
use crate::studies::arm::mechanism::{PARK_MOTION, PARK_RADIUS};
use anyhow::Result;
use std::path::PathBuf;

/// Flags of `mechanism`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Trials per task (the study's first ones).
    #[arg(long, default_value_t = 1000)]
    pub trials: u32,
    /// Study seed.
    #[arg(long, default_value_t = 2018)]
    pub seed: u64,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output directory.
    #[arg(long, default_value = "results/mechanism")]
    pub out: PathBuf,
}

/// The configurations run: the arm study's default, and the same with the
/// DNF's proximity term off.
fn variants(a: &Args) -> Vec<(String, ArmConfig)> {
    let base = ArmConfig {
        trials: a.trials,
        seed: a.seed,
        ..ArmConfig::default()
    };
    let mut no_proximity = base.clone();
    no_proximity.inference.proximity_radius = None;
    vec![
        ("The default configuration".into(), base),
        (
            "The DNF's proximity term off (`inference.proximity_radius` unset)".into(),
            no_proximity,
        ),
    ]
}

/// Runs it.
pub fn run(a: Args, quiet: bool) -> Result<()> {
    let pool = super::pool(a.threads)?;
    let dir = OutputDir::open(&a.out, "mechanism", BASE_ESTIMATE)?;
    let mut runs: Vec<MechanismRun> = Vec::new();
    for (label, config) in variants(&a) {
        config.validate()?;
        let study = ArmStudy::mico(config);
        let mut tasks = Vec::new();
        for task in Task::ALL {
            if !quiet {
                say!("mechanism: {label}, {}", Group::Task(task).title());
            }
            let rows = pool.install(|| study.mechanism(task, a.trials))?;
            tasks.push((Group::Task(task).title().to_string(), rows));
        }
        runs.push((label, tasks));
    }
    let md = mechanism_md(&runs, a.trials, a.seed, (PARK_RADIUS, PARK_MOTION));
    let written = dir.commit(&[Artifact {
        name: "arm_mechanism.md".into(),
        bytes: md.into_bytes(),
    }])?;
    say!(
        "mechanism: {} trials per task, {} configurations; wrote {} file to {} (open arm_mechanism.md)",
        a.trials,
        runs.len(),
        written.len(),
        a.out.display()
    );
    Ok(())
}
