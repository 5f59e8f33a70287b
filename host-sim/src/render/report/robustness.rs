//! The robustness report (SPEC §12): the stall-aware conditions against
//! GRD when the user is not the paper's. The settled-dimension filter reads
//! the user's own commands, so its evidence rules were chosen against users
//! who oscillate, stop, add noise or sit idle; this table shows, per user
//! and space, whether ADA's criteria still hold and how often a dimension
//! was settled while the goal was still more than two steps away along it.

use super::verdict::verdict_against_grd;
use crate::analysis::GroupStats;
use crate::engine::catalog::Condition;
use intent_core::SelectionScheme;
use std::fmt::Write as _;

/// One user variant's study, analysed.
#[derive(Debug, Clone)]
pub struct RobustnessRun {
    /// Short name (the row label).
    pub label: &'static str,
    /// The user in words.
    pub user: String,
    /// Per-group statistics.
    pub stats: Vec<GroupStats>,
    /// Mean false settles per trial, per group and condition.
    pub false_settles: Vec<(crate::engine::catalog::Group, Condition, f64)>,
}

const GRD_S: Condition = Condition::StallAware(SelectionScheme::Greedy);
const ADA_S: Condition = Condition::StallAware(SelectionScheme::Adaptive);
const ADA: Condition = Condition::Scheme(SelectionScheme::Adaptive);

fn success(g: &GroupStats, c: Condition) -> String {
    g.success
        .iter()
        .find(|(x, _)| *x == c)
        .map_or("-".into(), |(_, s)| format!("{:.3}", s.rate))
}

fn stalled(g: &GroupStats, c: Condition) -> String {
    g.success
        .iter()
        .find(|(x, _)| *x == c)
        .map_or("-".into(), |(_, s)| s.stalled.to_string())
}

/// `yes`, or `no:` and the criteria that failed.
fn holds(g: &GroupStats, c: Condition) -> String {
    match verdict_against_grd(g, c, false) {
        None => "-".into(),
        Some((true, _)) => "yes".into(),
        Some((false, parts)) => {
            let failed: Vec<String> = parts
                .into_iter()
                .filter(|p| {
                    p.contains("worse")
                        || (p.contains("no different") && !p.starts_with("time_to_goal"))
                })
                .map(|p| p.split(" (").next().unwrap_or_default().to_string())
                .collect();
            format!("no: {}", failed.join("; "))
        }
    }
}

fn false_settles(r: &RobustnessRun, g: &GroupStats, c: Condition) -> String {
    r.false_settles
        .iter()
        .find(|(gg, cc, _)| *gg == g.group && *cc == c)
        .map_or("-".into(), |(_, _, v)| format!("{v:.2}"))
}

/// `robustness.md`.
pub fn robustness_md(runs: &[RobustnessRun], trials: u32, seed: u64) -> String {
    let mut r = String::new();
    let _ = writeln!(r, "# Robustness of stall-aware selection\n");
    let _ = writeln!(
        r,
        "The point-robot study (the paper's protocol otherwise), seed {seed}, {trials} trials per space, with GRD, ADA and the stall-aware GRD-S and ADA-S (SPEC §12), once per simulated user. \"Holds\" applies ADA's criteria against GRD: at least as good on success (McNemar) and time to goal, better on onset, total assistance and accuracy (signed-rank, p_Holm < 0.05). A false settle is a dimension the filter settled while the intended goal was more than two user steps away along it (mean per trial). Stalled: unreached trials that ended in a mode every dimension of which was within one user step of the goal.\n"
    );
    for run in runs {
        let _ = writeln!(r, "* **{}**: {}.", run.label, run.user);
    }
    let _ = writeln!(
        r,
        "\n| user | space | success GRD | ADA | GRD-S | ADA-S | GRD-S holds | ADA-S holds | false settles GRD-S | ADA-S | stalled GRD | ADA-S |"
    );
    let _ = writeln!(
        r,
        "|---|---|---:|---:|---:|---:|---|---|---:|---:|---:|---:|"
    );
    for run in runs {
        for g in &run.stats {
            let _ = writeln!(
                r,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                run.label,
                g.group.title(),
                success(g, Condition::BASELINE),
                success(g, ADA),
                success(g, GRD_S),
                success(g, ADA_S),
                holds(g, GRD_S),
                holds(g, ADA_S),
                false_settles(run, g, GRD_S),
                false_settles(run, g, ADA_S),
                stalled(g, Condition::BASELINE),
                stalled(g, ADA_S),
            );
        }
    }
    r
}

/// `robustness.csv`: one row per user, space and condition.
pub fn robustness_csv(runs: &[RobustnessRun]) -> String {
    let mut r = String::from(
        "user,space,condition,trials,success_rate,stalled,false_settles_per_trial,holds_vs_grd\n",
    );
    for run in runs {
        for g in &run.stats {
            for (c, s) in &g.success {
                let fs = run
                    .false_settles
                    .iter()
                    .find(|(gg, cc, _)| *gg == g.group && cc == c)
                    .map_or(String::new(), |(_, _, v)| v.to_string());
                let holds = if *c == Condition::BASELINE {
                    String::new()
                } else {
                    verdict_against_grd(g, *c, false)
                        .map_or(String::new(), |(ok, _)| ok.to_string())
                };
                let _ = writeln!(
                    r,
                    "{},{},{},{},{},{},{},{}",
                    run.label,
                    g.group.name(),
                    c.name(),
                    s.n,
                    s.rate,
                    s.stalled,
                    fs,
                    holds
                );
            }
        }
    }
    r
}
