//! The Markdown report of a study.

use super::Sensitivity;
use super::verdict::*;
use crate::analysis::GroupStats;
use crate::engine::Study;
use crate::engine::catalog::{Condition, Metric};
use crate::engine::layout::{ALPHA, Layout, Unpaired};
use std::fmt::Write;

pub(super) fn yes(b: bool) -> &'static str {
    if b { "yes" } else { "no" }
}

pub(super) fn fmt_opt(x: Option<f64>) -> String {
    x.map_or("-".into(), |v| format!("{v:.1}"))
}

/// The Markdown report: what a researcher needs first (success, time to
/// goal, chance level), then the claims, then every metric in detail.
pub fn report_md<S: Study>(
    study: &S,
    stats: &[GroupStats],
    seconds: f64,
    sensitivity: &[Sensitivity],
) -> String {
    let layout = study.layout();
    let conditions = study.conditions();
    let mut r = String::new();
    title(&mut r, layout, &study.protocol(), seconds, &conditions);
    success_section(&mut r, layout, stats);
    claims_section(&mut r, layout, stats, &conditions);
    adaptive_section(&mut r, layout, stats);
    stall_aware_section(&mut r, layout, stats, &conditions);
    sensitivity_section(&mut r, layout, sensitivity);
    metrics_section(&mut r, stats);
    r
}

/// Title, protocol and conditions.
fn title(r: &mut String, layout: &Layout, protocol: &str, seconds: f64, conditions: &[Condition]) {
    let _ = writeln!(r, "# {}\n", layout.title);
    let _ = writeln!(r, "{} {seconds:.1} s wall time.\n", protocol);
    let _ = writeln!(
        r,
        "Conditions: {}. `USER` (when present) is the no-assistance control: the user alone on GRD's mode switching, alpha = 0.\n",
        conditions
            .iter()
            .map(|c| c.name())
            .collect::<Vec<_>>()
            .join(", ")
    );
}

/// Success, its intervals and McNemar tests, time to goal, chance level.
fn success_section(r: &mut String, layout: &Layout, stats: &[GroupStats]) {
    let _ = writeln!(r, "## Success and time to goal\n");
    let _ = writeln!(
        r,
        "Success: the stop rule held within the trial. McNemar: exact test of success against GRD on the same trials, Holm-adjusted. Time to goal: median over the reached trials. Stalled: of the unreached trials, those that ended in a mode every dimension of which was within one user step of the goal (the user could do nothing more there).\n"
    );
    let _ = writeln!(
        r,
        "| {} | condition | success | 95 % CI (Wilson) | median time to goal (s) | only this / only GRD | McNemar p_Holm | unreached: stalled |",
        layout.group_column
    );
    let _ = writeln!(r, "|---|---|---:|---|---:|---:|---:|---:|");
    for g in stats {
        for (c, s) in &g.success {
            let mc = g.mcnemar.iter().find(|m| m.a == *c);
            let _ = writeln!(
                r,
                "| {} | {} | {:.3} | {:.3}-{:.3} | {} | {} | {} | {} / {} |",
                g.group.title(),
                c.name(),
                s.rate,
                s.wilson_95[0],
                s.wilson_95[1],
                fmt_opt(s.median_time_to_goal_s),
                mc.map_or("-".into(), |m| format!("{} / {}", m.only_a, m.only_b)),
                mc.map_or("-".into(), |m| fmt_p(m.p_holm)),
                s.stalled,
                s.n - s.reached,
            );
        }
    }
    let _ = writeln!(r, "\nChance-level accuracy (`1/n_g` averaged over trials):");
    for g in stats {
        let _ = write!(r, " {} {:.3};", g.group.title(), g.chance_accuracy);
    }
    let _ = writeln!(r, "\n");
}

/// The paper's claims: the paired and the unpaired verdict on each.
fn claims_section(r: &mut String, layout: &Layout, stats: &[GroupStats], conditions: &[Condition]) {
    let _ = writeln!(r, "## The paper's claims ({})\n", layout.claims_section);
    let unpaired_name = match layout.unpaired {
        Unpaired::TukeyKramer => "Kruskal-Wallis, then Tukey-Kramer on mean ranks",
        Unpaired::RankSum => "Wilcoxon rank-sum against GRD",
    };
    let _ = writeln!(
        r,
        "Decided on the paired test: the Wilcoxon signed-rank test of each named scheme against GRD on the same trials (Holm-adjusted over the schemes of one metric); evidence lists wins/losses/ties against GRD. The paper's unpaired test ({unpaired_name}) is shown beside it.\n"
    );
    let _ = writeln!(
        r,
        "| claim | {} | supported (paired) | paired evidence | unpaired verdict | unpaired evidence |",
        layout.group_column
    );
    let _ = writeln!(r, "|---|---|---|---|---|---|");
    for claim in layout.claims {
        for g in stats {
            let p = paired_verdict(claim, g, conditions);
            let u = unpaired_verdict(claim, g, conditions, layout.unpaired);
            let _ = writeln!(
                r,
                "| {} | {} | {} | {} | {} | {} |",
                claim.text,
                g.group.title(),
                yes(p.supported),
                p.evidence,
                yes(u.supported),
                u.evidence
            );
        }
    }
    let _ = writeln!(r);
}

/// ADA against GRD, where ADA runs.
fn adaptive_section(r: &mut String, layout: &Layout, stats: &[GroupStats]) {
    let verdicts: Vec<_> = stats
        .iter()
        .filter_map(|g| adaptive_verdict(g).map(|v| (g, v)))
        .collect();
    if !verdicts.is_empty() {
        let _ = writeln!(
            r,
            "## The adaptive scheme (ADA) against GRD
"
        );
        let _ = writeln!(
            r,
            "ADA holds in a {} when it is at least as good as GRD on success (not significantly lower, McNemar) and time to goal (not significantly later, signed-rank), and better on onset, total assistance and accuracy (signed-rank, p_Holm < {ALPHA}).\n",
            layout.group_column
        );
        let _ = writeln!(r, "| {} | ADA holds | evidence |", layout.group_column);
        let _ = writeln!(r, "|---|---|---|");
        for (g, (ok, parts)) in &verdicts {
            let _ = writeln!(
                r,
                "| {} | {} | {} |",
                g.group.title(),
                yes(*ok),
                parts.join("; ")
            );
        }
        let _ = writeln!(r);
    }
}

/// The stall-aware schemes against GRD, where they run.
fn stall_aware_section(
    r: &mut String,
    layout: &Layout,
    stats: &[GroupStats],
    conditions: &[Condition],
) {
    // Per group, each stall-aware condition against GRD, then ADA-S
    // against GRD-S when both run.
    let rows: Vec<_> = stats
        .iter()
        .flat_map(|g| {
            let against_grd = conditions
                .iter()
                .copied()
                .filter(|c| c.stall_aware())
                .filter_map(move |c| {
                    verdict_against_grd(g, c, true).map(|v| (g, c.name().to_string(), v))
                });
            let pair = verdict_ada_s_vs_grd_s(g).map(|v| (g, "ADA-S vs GRD-S".to_string(), v));
            against_grd.chain(pair)
        })
        .collect();
    if !rows.is_empty() {
        let _ = writeln!(r, "## Stall-aware selection against GRD\n");
        let _ = writeln!(
            r,
            "The schemes with SPEC §12's settled-dimension filter (only modes with a dimension the user has not finished are scored), judged by ADA's criteria: at least as good as GRD on success (McNemar) and time to goal (signed-rank), better on onset, total assistance and accuracy (signed-rank, p_Holm < {ALPHA}); the row ADA-S vs GRD-S applies the same criteria to ADA-S against GRD-S (each a single comparison). Stalled: unreached trials that ended in a mode every dimension of which was within one user step of the goal.\n"
        );
        let _ = writeln!(
            r,
            "| {} | condition | holds | evidence |",
            layout.group_column
        );
        let _ = writeln!(r, "|---|---|---|---|");
        for (g, label, (ok, parts)) in &rows {
            let _ = writeln!(
                r,
                "| {} | {} | {} | {} |",
                g.group.title(),
                label,
                yes(*ok),
                parts.join("; ")
            );
        }
        let _ = writeln!(r);
    }
}

/// The sensitivity grid's variants, when there are any.
fn sensitivity_section(r: &mut String, layout: &Layout, sensitivity: &[Sensitivity]) {
    if !sensitivity.is_empty() {
        let _ = writeln!(r, "## Sensitivity\n");
        let _ = writeln!(
            r,
            "The same study with one parameter changed, on fewer trials (same seed, so the first trials are the main run's). Success rate, mean accuracy and median onset per condition; paired z of each scheme against GRD on accuracy.\n"
        );
        let _ = writeln!(
            r,
            "| variant | trials | {} | success | mean accuracy | median onset | accuracy z vs GRD |",
            layout.group_column
        );
        let _ = writeln!(r, "|---|---:|---|---|---|---|---|");
        for v in sensitivity {
            for g in &v.stats {
                let per = |f: &dyn Fn(Condition) -> Option<String>| -> String {
                    v.conditions
                        .iter()
                        .filter_map(|&c| f(c).map(|x| format!("{} {x}", c.name())))
                        .collect::<Vec<_>>()
                        .join(", ")
                };
                let success = per(&|c| {
                    g.success
                        .iter()
                        .find(|(x, _)| *x == c)
                        .map(|(_, s)| format!("{:.2}", s.rate))
                });
                let metric = |m: Metric, mean: bool| {
                    per(&|c| {
                        g.metric(m)
                            .and_then(|ms| ms.summary_of(c))
                            .map(|s| format!("{:.2}", if mean { s.mean } else { s.median }))
                    })
                };
                let z = per(&|c| {
                    g.metric(Metric::Accuracy)
                        .and_then(|ms| ms.paired_of(c))
                        .map(|p| format!("{:+.1}", p.z))
                });
                let _ = writeln!(
                    r,
                    "| {} | {} | {} | {success} | {} | {} | {z} |",
                    v.label,
                    v.trials,
                    g.group.title(),
                    metric(Metric::Accuracy, true),
                    metric(Metric::Onset, false)
                );
            }
        }
        let _ = writeln!(r);
    }
}

/// Every metric per group: summaries and the signed-rank test against GRD.
fn metrics_section(r: &mut String, stats: &[GroupStats]) {
    let _ = writeln!(
        r,
        "## Every metric\n\nOnset (fraction, 1.0 = never), onset_s (s, the protocol's full duration when never), time to goal and mode switches: lower is better. Total assistance and accuracy: higher is better. Time to goal is summarised over reached trials; in the tests an unreached trial ranks behind every reached one.\n"
    );
    for g in stats {
        let _ = writeln!(r, "### {}\n", g.group.title());
        let _ = writeln!(
            r,
            "| metric | condition | n | median | q1 | q3 | mean | wins/losses/ties vs GRD | signed-rank z | p_Holm |"
        );
        let _ = writeln!(r, "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|");
        for ms in &g.metrics {
            for (c, s) in &ms.summaries {
                let (wlt, z, p) = ms.paired_of(*c).map_or(
                    ("-".to_string(), "-".to_string(), "-".to_string()),
                    |p| {
                        (
                            format!("{}/{}/{}", p.wins, p.losses, p.ties),
                            format!("{:.2}", p.z),
                            fmt_p(p.p_holm),
                        )
                    },
                );
                let _ = writeln!(
                    r,
                    "| {} | {} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {wlt} | {z} | {p} |",
                    ms.metric.name(),
                    c.name(),
                    s.n,
                    s.median,
                    s.q1,
                    s.q3,
                    s.mean
                );
            }
        }
        let _ = writeln!(
            r,
            "\n| metric | Friedman chi2 | df | p | Kruskal-Wallis H | df | p |"
        );
        let _ = writeln!(r, "|---|---:|---:|---:|---:|---:|---:|");
        for ms in &g.metrics {
            let _ = writeln!(
                r,
                "| {} | {:.2} | {} | {} | {:.2} | {} | {} |",
                ms.metric.name(),
                ms.friedman.chi2,
                ms.friedman.df,
                fmt_p(ms.friedman.p),
                ms.kruskal_wallis.h,
                ms.kruskal_wallis.df,
                fmt_p(ms.kruskal_wallis.p)
            );
        }
        let _ = writeln!(r);
    }
}
