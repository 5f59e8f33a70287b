//! `host-sim trial`: one trial under every condition, drawn as the paper's
//! Fig. 2.

use crate::catalog::Group;
use crate::config::{Preset, SpaceName, StudyConfig};
use crate::engine::Study;
use crate::output::{Artifact, OutputDir};
use crate::plot;
use crate::point::PointStudy;
use anyhow::Result;
use std::path::PathBuf;

/// Flags of `trial`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Space.
    #[arg(long, value_enum, default_value = "r2")]
    pub space: SpaceName,
    /// Seed.
    #[arg(long, default_value_t = 2018)]
    pub seed: u64,
    /// Trial index under that seed.
    #[arg(long, default_value_t = 0)]
    pub index: u32,
    /// Parameter preset.
    #[arg(long, value_enum, default_value = "paper")]
    pub preset: Preset,
    /// TOML overrides.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Output directory.
    #[arg(long, default_value = "results/trial")]
    pub out: PathBuf,
}

/// Runs it.
pub fn run(a: Args) -> Result<()> {
    let mut config = StudyConfig::load(a.preset, a.config.as_deref())?;
    config.seed = a.seed;
    config.validate()?;
    let study = PointStudy::new(config);
    let dir = OutputDir::open(&a.out, "trial", crate::output::BASE_ESTIMATE)?;
    let space = a.space.space();
    let setup = study.draw(Group::Space(space), a.index)?;
    let runs = study
        .conditions()
        .into_iter()
        .map(|c| Ok((c, study.run(&setup, c, true)?)))
        .collect::<Result<Vec<_>>>()?;
    let caption = format!(
        "{} trial {} (seed {}): {} goals, {}, {}",
        space,
        a.index,
        a.seed,
        setup.goals.len(),
        setup.modes,
        setup.inference.name()
    );
    let mut artifacts: Vec<Artifact> = plot::trial_plot(
        setup.goals.poses(),
        setup.intended,
        &runs,
        study.config.world.workspace,
        &caption,
    )?
    .into_iter()
    .map(|(name, bytes)| Artifact { name, bytes })
    .collect();
    let rows: Vec<serde_json::Value> = runs
        .iter()
        .map(|(c, o)| {
            serde_json::json!({
                "scheme": c.name(), "steps": o.steps, "reached": o.reached,
                "onset": o.onset(), "total_assistance": o.total_assistance(),
                "accuracy": o.accuracy(), "onset_s": o.onset_seconds(),
                "time_to_goal_s": o.time_to_goal(), "mode_switches": o.mode_switches,
                "path": o.path,
            })
        })
        .collect();
    artifacts.push(Artifact {
        name: "trial.json".into(),
        bytes: serde_json::to_vec_pretty(&serde_json::json!({
            "space": space.name(), "seed": a.seed, "trial": a.index,
            "intended_goal": setup.intended, "mode_set": setup.modes.to_string(),
            "inference": setup.inference.name(), "outcomes": rows,
        }))?,
    });
    dir.commit(&artifacts)?;
    say!("{caption}");
    for (c, o) in &runs {
        say!(
            "  {:<4} steps {:>3} reached {:<5} onset {:.3} assistance {:.3} accuracy {:.3} switches {}",
            c.name(),
            o.steps,
            o.reached,
            o.onset(),
            o.total_assistance(),
            o.accuracy(),
            o.mode_switches
        );
    }
    say!("wrote {}", a.out.display());
    Ok(())
}
