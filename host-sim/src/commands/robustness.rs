//! `host-sim robustness`: the stall-aware conditions against GRD under the
//! paper's user and four others (SPEC §12), the noisy one also with the
//! filter's minor components off, each a point-robot study run
//! through the one study runner; writes `robustness.md` and
//! `robustness.csv`.

use crate::analysis::analyse;
use crate::engine::Study;
use crate::engine::catalog::Condition;
use crate::engine::run_study;
use crate::engine::user::UserModel;
use crate::render::output::{Artifact, BASE_ESTIMATE, OutputDir};
use crate::render::report::{RobustnessRun, robustness_csv, robustness_md};
use crate::studies::point::PointStudy;
use crate::studies::point::config::{Preset, StudyConfig};
use anyhow::Result;
use intent_core::SelectionScheme;
use std::path::PathBuf;

/// Flags of `robustness`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Trials per space and user.
    #[arg(long, default_value_t = 1000)]
    pub trials: u32,
    /// Study seed.
    #[arg(long, default_value_t = 2018)]
    pub seed: u64,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Output directory.
    #[arg(long, default_value = "results/robustness")]
    pub out: PathBuf,
}

/// One run: a label, the user, its idle range, and the filter's
/// `minor_share` when not the default.
type UserRun = (&'static str, UserModel, Option<[f64; 2]>, Option<f64>);

/// The users, the paper's first; the noisy user also with the filter
/// counting every component (`minor_share = 0`, the rule before minor
/// components), the variant beside the default.
fn users() -> [UserRun; 6] {
    let paper = UserModel::paper(0.2);
    let noisy = UserModel::Noisy {
        speed: 0.2,
        kappa: 20.0,
        max_zero_probability: 0.125,
        max_scale_probability: 0.125,
    };
    [
        ("paper", paper, None, None),
        ("noisy", noisy, None, None),
        ("noisy (minor_share 0)", noisy, None, Some(0.0)),
        ("idle", paper, Some([0.2, 0.8]), None),
        (
            "deadband",
            UserModel::Deadband {
                speed: 0.2,
                deadband: 0.01,
            },
            None,
            None,
        ),
        (
            "vertex-switching",
            UserModel::VertexSwitching { speed: 0.2 },
            None,
            None,
        ),
    ]
}

/// Runs it.
pub fn run(a: Args, quiet: bool) -> Result<()> {
    let pool = super::pool(a.threads)?;
    let mut runs = Vec::new();
    let mut configs = Vec::new();
    for (label, user, idle, minor_share) in users() {
        let mut c = StudyConfig::preset(Preset::Paper);
        c.trials = a.trials;
        c.seed = a.seed;
        c.schemes = vec![SelectionScheme::Greedy, SelectionScheme::Adaptive];
        c.stall_aware_schemes = vec![SelectionScheme::Greedy, SelectionScheme::Adaptive];
        c.world.user = user;
        c.world.idle = idle;
        if let Some(share) = minor_share {
            c.controller.selection.minor_share = share;
        }
        c.validate()?;
        configs.push((label, c));
    }
    let rows: u64 = configs
        .iter()
        .map(|(_, c)| u64::from(c.trials) * c.spaces.len() as u64 * 4)
        .sum();
    let dir = OutputDir::open(&a.out, "robustness", rows * 100 + BASE_ESTIMATE)?;
    for (label, c) in configs {
        let idle = c.world.idle;
        let study = PointStudy::new(c);
        let records = pool.install(|| run_study(&study, quiet))?;
        let (groups, conditions) = (study.groups(), study.conditions());
        let mut false_settles = Vec::new();
        for g in &groups {
            for cond in conditions
                .iter()
                .filter(|c| matches!(c, Condition::StallAware(_)))
            {
                let (n, sum) = records
                    .iter()
                    .filter(|r| r.group == *g && r.condition == *cond)
                    .fold((0u32, 0u64), |(n, s), r| {
                        (n + 1, s + u64::from(r.outcome.false_settles))
                    });
                false_settles.push((*g, *cond, sum as f64 / f64::from(n.max(1))));
            }
        }
        let mut user = study.config.world.user.to_string();
        if let Some([low, high]) = idle {
            user.push_str(&format!(
                ", idle on a period with a per-trial probability drawn in [{low}, {high}]"
            ));
        }
        let share = study.config.controller.selection.minor_share;
        if share != intent_core::SelectionParams::<f64>::paper().minor_share {
            user.push_str(&format!("; the filter with minor_share = {share}"));
            if share == 0.0 {
                user.push_str(" (every non-zero component counts as evidence)");
            }
        }
        runs.push(RobustnessRun {
            label,
            user,
            stats: analyse(&records, &groups, &conditions)?,
            false_settles,
        });
    }
    let md = robustness_md(&runs, a.trials, a.seed);
    let written = dir.commit(&[
        Artifact {
            name: "robustness.md".into(),
            bytes: md.clone().into_bytes(),
        },
        Artifact {
            name: "robustness.csv".into(),
            bytes: robustness_csv(&runs).into_bytes(),
        },
    ])?;
    say!(
        "robustness: {} users x {} trials per space; wrote {} files to {} (open robustness.md)",
        runs.len(),
        a.trials,
        written.len(),
        a.out.display()
    );
    Ok(())
}
