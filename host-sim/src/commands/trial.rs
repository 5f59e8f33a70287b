//! `host-sim trial`: one trial under every condition, drawn as the paper's
//! Fig. 2, with every tick logged (`ticks.csv`, `trial.json`).

use crate::render::figure;
use crate::render::output::{Artifact, OutputDir};
use crate::studies::point::PointStudy;
use crate::studies::point::config::{Preset, SpaceName, StudyConfig};
use crate::studies::point::ticks;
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
    /// Figure size and resolution.
    #[command(flatten)]
    pub figures: super::FigureArgs,
}

/// Runs it.
pub fn run(a: Args) -> Result<()> {
    let mut config = StudyConfig::load(a.preset, a.config.as_deref())?;
    config.seed = a.seed;
    config.validate()?;
    let size = a.figures.size()?;
    let study = PointStudy::new(config);
    let dir = OutputDir::open(&a.out, "trial", crate::render::output::BASE_ESTIMATE)?;
    let space = a.space.space();
    let (setup, logged) = ticks::log_trial(&study, space, a.index)?;
    let caption = format!(
        "{} trial {} (seed {}): {} goals, modes {}, {} inference",
        space,
        a.index,
        a.seed,
        setup.goals.len(),
        setup.modes,
        setup.inference.name()
    );
    let runs: Vec<_> = logged
        .iter()
        .map(|l| (l.condition, l.outcome.clone()))
        .collect();
    let mut artifacts: Vec<Artifact> = figure::trial_plot(
        setup.goals.poses(),
        setup.intended,
        &runs,
        study.config.world.workspace,
        &caption,
        &size,
    )?
    .into_iter()
    .map(|(name, bytes)| Artifact { name, bytes })
    .collect();
    artifacts.push(Artifact {
        name: "ticks.csv".into(),
        bytes: ticks::ticks_csv(&setup, &logged)?,
    });
    artifacts.push(Artifact {
        name: "trial.json".into(),
        bytes: ticks::trial_json(a.seed, &setup, &logged)?,
    });
    let written = dir.commit(&artifacts)?;
    say!("{caption}");
    let mut table = crate::render::report::table(&[
        "scheme",
        "steps",
        "reached",
        "onset",
        "assistance",
        "accuracy",
        "switches",
    ]);
    for (c, o) in &runs {
        table.add_row(vec![
            c.name().to_string(),
            o.steps.to_string(),
            o.reached.to_string(),
            format!("{:.3}", o.onset()),
            format!("{:.3}", o.total_assistance()),
            format!("{:.3}", o.accuracy()),
            o.mode_switches.to_string(),
        ]);
    }
    say!("{table}");
    say!("wrote {} files to {}:", written.len(), a.out.display());
    say!("  fig2_trial.png / .pdf / .svg  the trajectories (open the PNG in any image viewer)");
    say!(
        "  ticks.csv   every tick of every scheme (time, pose, commands, mode, alpha, g*, distribution)"
    );
    say!("  trial.json  goals, start, intended goal and each scheme's outcome");
    Ok(())
}
