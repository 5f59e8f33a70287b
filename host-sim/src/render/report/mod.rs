//! What a study writes: the records as CSV, `summary.json`, the Markdown
//! report with a verdict on each of the paper's claims, and the figures.
//! One path serves every study; a study's
//! [`Layout`](crate::engine::layout::Layout) holds what differs (file
//! names, columns, the claims).

use crate::analysis::{GroupStats, analyse, group_json};
use crate::engine::catalog::{Condition, Metric};
use crate::engine::layout::{ALPHA, Claim, Unpaired};
use crate::engine::{Record, Study};
use crate::render::figure;
use crate::render::output::Artifact;
use anyhow::Result;
use intent_core::SelectionScheme;
use std::fmt::Write;

/// One variant of the sensitivity grid, analysed.
#[derive(Debug, Clone)]
pub struct Sensitivity {
    /// What changed.
    pub label: String,
    /// Trials per group.
    pub trials: u32,
    /// Its conditions.
    pub conditions: Vec<Condition>,
    /// Its statistics.
    pub stats: Vec<GroupStats>,
}

/// Every output of a study run: records, summary, report (with the
/// sensitivity table), figures; and the statistics they were made from.
pub fn outputs<S: Study>(
    study: &S,
    records: &[Record],
    seconds: f64,
    sensitivity: &[Sensitivity],
    size: &figure::FigureSize,
) -> Result<(Vec<Artifact>, Vec<GroupStats>)> {
    let layout = study.layout();
    let conditions = study.conditions();
    let groups = study.groups();
    let mut sorted: Vec<&Record> = records.iter().collect();
    sorted.sort_by_key(|r| r.key(&groups, &conditions));
    let stats = analyse(records, &groups, &conditions);
    let mut artifacts = vec![
        Artifact {
            name: layout.trials_file.into(),
            bytes: crate::render::output::records_csv(layout, &sorted)?,
        },
        Artifact {
            name: layout.summary_file.into(),
            bytes: serde_json::to_vec_pretty(&summary_json(study, &stats))?,
        },
        Artifact {
            name: layout.report_file.into(),
            bytes: report_md(study, &stats, seconds, sensitivity).into_bytes(),
        },
    ];
    for (name, bytes) in figure::study_figures(layout, &conditions, &sorted, &stats, size)? {
        artifacts.push(Artifact { name, bytes });
    }
    Ok((artifacts, stats))
}

/// The summary document.
pub fn summary_json<S: Study>(study: &S, stats: &[GroupStats]) -> serde_json::Value {
    let groups: serde_json::Map<String, serde_json::Value> = stats
        .iter()
        .map(|g| (g.group.name().to_string(), group_json(g)))
        .collect();
    let mut doc = serde_json::Map::new();
    if let serde_json::Value::Object(p) = crate::render::provenance::json() {
        doc.extend(p);
    }
    doc.insert("config".into(), study.config_json());
    doc.insert("seed".into(), study.seed().into());
    doc.insert(
        "conditions".into(),
        study
            .conditions()
            .iter()
            .map(|c| c.name())
            .collect::<Vec<_>>()
            .into(),
    );
    doc.insert(study.layout().group_key.into(), groups.into());
    doc.into()
}

/// Whether `z` (scheme minus GRD) points the way the metric improves.
fn better(metric: Metric, z: f64) -> bool {
    if metric.lower_is_better() {
        z < 0.0
    } else {
        z > 0.0
    }
}

/// The schemes a claim is about: the named one, or the paper's
/// disambiguation schemes (not GRD, not ADA, which the paper did not test).
fn claim_schemes(claim: &Claim, conditions: &[Condition]) -> Vec<Condition> {
    conditions
        .iter()
        .copied()
        .filter(|c| c.is_plain_scheme() && *c != Condition::BASELINE)
        .filter(|c| match claim.scheme {
            Some(s) => c.scheme() == s,
            None => c.scheme() != SelectionScheme::Adaptive,
        })
        .collect()
}

/// ADA's verdict in one group (SPEC §11): at least as good as GRD on
/// success and time to goal (not significantly worse), and better on
/// onset, total assistance and accuracy (paired, p_Holm < 0.05).
pub fn adaptive_verdict(g: &GroupStats) -> Option<(bool, Vec<String>)> {
    verdict_against_grd(g, Condition::Scheme(SelectionScheme::Adaptive), false)
}

/// ADA's criteria for any condition against GRD; `stalls` always reports
/// the stalled trials (otherwise only when success is worse).
pub fn verdict_against_grd(
    g: &GroupStats,
    ada: Condition,
    stalls: bool,
) -> Option<(bool, Vec<String>)> {
    let (_, s_ada) = g.success.iter().find(|(c, _)| *c == ada)?;
    let (_, s_grd) = g.success.iter().find(|(c, _)| *c == Condition::BASELINE)?;
    let mc = g.mcnemar.iter().find(|m| m.a == ada.name())?;
    let mut parts = Vec::new();
    let success_ok = s_ada.rate >= s_grd.rate || mc.p_holm >= ALPHA;
    parts.push(format!(
        "success {:.3} vs {:.3} (McNemar p_Holm {}): {}",
        s_ada.rate,
        s_grd.rate,
        fmt_p(mc.p_holm),
        if success_ok {
            "at least as good"
        } else {
            "worse"
        }
    ));
    if !success_ok || stalls {
        parts.push(format!(
            "{} of its {} unreached trials stalled in a finished mode (GRD: {} of {})",
            s_ada.stalled,
            s_ada.n - s_ada.reached,
            s_grd.stalled,
            s_grd.n - s_grd.reached
        ));
    }
    let mut ok = success_ok;
    for (m, need_better) in [
        (Metric::TimeToGoal, false),
        (Metric::Onset, true),
        (Metric::TotalAssistance, true),
        (Metric::Accuracy, true),
    ] {
        let p = g.metric(m)?.paired_of(ada)?;
        let is_better = better(m, p.z) && p.p_holm < ALPHA;
        let is_worse = better(m, -p.z) && p.p_holm < ALPHA;
        let this_ok = if need_better { is_better } else { !is_worse };
        ok &= this_ok;
        let word = if is_better {
            "better"
        } else if is_worse {
            "worse"
        } else {
            "no different"
        };
        parts.push(format!(
            "{} {word} (z = {:.2}, p_Holm {})",
            m.name(),
            p.z,
            fmt_p(p.p_holm)
        ));
    }
    Some((ok, parts))
}

/// A verdict and its evidence.
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    /// Whether the claim holds.
    pub supported: bool,
    /// The numbers behind it.
    pub evidence: String,
}

/// The claim decided on the paired test: some named scheme beats GRD with
/// Holm-adjusted signed-rank p below the claim's level (or, for a claim of
/// direction, has more wins than losses).
pub fn paired_verdict(claim: &Claim, g: &GroupStats, conditions: &[Condition]) -> Verdict {
    let Some(ms) = g.metric(claim.metric) else {
        return Verdict {
            supported: false,
            evidence: "no data".into(),
        };
    };
    let mut supported = false;
    let mut parts = Vec::new();
    for c in claim_schemes(claim, conditions) {
        let Some(p) = ms.paired_of(c) else { continue };
        let ok = better(claim.metric, p.z) && (!claim.significant || p.p_holm < claim.alpha);
        supported |= ok;
        parts.push(format!(
            "{} {}/{}/{} z = {:.2}, p_Holm = {}",
            c.name(),
            p.wins,
            p.losses,
            p.ties,
            p.z,
            fmt_p(p.p_holm)
        ));
    }
    Verdict {
        supported,
        evidence: parts.join("; "),
    }
}

/// The claim decided on the paper's unpaired test.
pub fn unpaired_verdict(
    claim: &Claim,
    g: &GroupStats,
    conditions: &[Condition],
    unpaired: Unpaired,
) -> Verdict {
    let Some(ms) = g.metric(claim.metric) else {
        return Verdict {
            supported: false,
            evidence: "no data".into(),
        };
    };
    let mut supported = false;
    let mut parts = Vec::new();
    let base = Condition::BASELINE.name();
    match unpaired {
        Unpaired::TukeyKramer => {
            let kw_ok = ms.kruskal_wallis.p < claim.alpha;
            parts.push(format!("KW p = {}", fmt_p(ms.kruskal_wallis.p)));
            for c in claim_schemes(claim, conditions) {
                let Some(pair) = ms.posthoc.iter().find(|p| p.a == base && p.b == c.name()) else {
                    continue;
                };
                // a = GRD, so the scheme ranks higher when the difference is negative.
                let ok = kw_ok
                    && pair.p < claim.alpha
                    && better(claim.metric, -pair.mean_rank_difference);
                supported |= ok;
                parts.push(format!("{} p = {}", c.name(), fmt_p(pair.p)));
            }
        }
        Unpaired::RankSum => {
            for c in claim_schemes(claim, conditions) {
                let Some((_, r)) = ms.rank_sum_vs_grd.iter().find(|(x, _)| *x == c) else {
                    continue;
                };
                let ok = better(claim.metric, r.z) && (!claim.significant || r.p < claim.alpha);
                supported |= ok;
                parts.push(format!("{} z = {:.2}, p = {}", c.name(), r.z, fmt_p(r.p)));
            }
        }
    }
    Verdict {
        supported,
        evidence: parts.join("; "),
    }
}

/// A p-value for the report; one that underflowed f64 is `< 1e-300`.
fn fmt_p(p: f64) -> String {
    if p < 1e-300 {
        "< 1e-300".into()
    } else {
        format!("{p:.1e}")
    }
}

fn yes(b: bool) -> &'static str {
    if b { "yes" } else { "no" }
}

fn fmt_opt(x: Option<f64>) -> String {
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
    let _ = writeln!(r, "# {}\n", layout.title);
    let _ = writeln!(r, "{} {seconds:.1} s wall time.\n", study.protocol());
    let _ = writeln!(
        r,
        "Conditions: {}. `USER` (when present) is the no-assistance control: the user alone on GRD's mode switching, alpha = 0.\n",
        conditions
            .iter()
            .map(|c| c.name())
            .collect::<Vec<_>>()
            .join(", ")
    );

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
            let mc = g.mcnemar.iter().find(|m| m.a == c.name());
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
            let p = paired_verdict(claim, g, &conditions);
            let u = unpaired_verdict(claim, g, &conditions, layout.unpaired);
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

    let stall_aware: Vec<_> = stats
        .iter()
        .flat_map(|g| {
            study
                .conditions()
                .into_iter()
                .filter(|c| c.stall_aware())
                .filter_map(move |c| verdict_against_grd(g, c, true).map(|v| (g, c, v)))
        })
        .collect();
    if !stall_aware.is_empty() {
        let _ = writeln!(r, "## Stall-aware selection against GRD\n");
        let _ = writeln!(
            r,
            "The schemes with SPEC §12's settled-dimension filter (only modes with a dimension the user has not finished are scored), judged by ADA's criteria: at least as good as GRD on success (McNemar) and time to goal (signed-rank), better on onset, total assistance and accuracy (signed-rank, p_Holm < {ALPHA}). Stalled: unreached trials that ended in a mode every dimension of which was within one user step of the goal.\n"
        );
        let _ = writeln!(
            r,
            "| {} | condition | holds | evidence |",
            layout.group_column
        );
        let _ = writeln!(r, "|---|---|---|---|");
        for (g, c, (ok, parts)) in &stall_aware {
            let _ = writeln!(
                r,
                "| {} | {} | {} | {} |",
                g.group.title(),
                c.name(),
                yes(*ok),
                parts.join("; ")
            );
        }
        let _ = writeln!(r);
    }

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
    r
}

/// A console table with `header`: UTF-8 borders, numbers right-aligned
/// (every column but the first), as wide as its content.
pub fn table(header: &[&str]) -> comfy_table::Table {
    let mut t = comfy_table::Table::new();
    t.load_preset(comfy_table::presets::UTF8_FULL_CONDENSED)
        .set_content_arrangement(comfy_table::ContentArrangement::Disabled)
        .set_header(header.iter().copied());
    for i in 1..header.len() {
        if let Some(col) = t.column_mut(i) {
            col.set_cell_alignment(comfy_table::CellAlignment::Right);
        }
    }
    t
}

/// A few lines for the terminal: per group, success rate and the paper's
/// metrics' medians per condition, as one table.
pub fn console_summary(stats: &[GroupStats], conditions: &[Condition]) -> String {
    let mut header = vec!["group", "metric"];
    header.extend(conditions.iter().map(|c| c.name()));
    let mut t = table(&header);
    if let Some(col) = t.column_mut(1) {
        col.set_cell_alignment(comfy_table::CellAlignment::Left);
    }
    for g in stats {
        let mut row = vec![g.group.title().to_string(), "success rate".to_string()];
        row.extend(g.success.iter().map(|(_, x)| format!("{:.3}", x.rate)));
        t.add_row(row);
        for m in Metric::PAPER {
            let Some(ms) = g.metric(m) else { continue };
            let mut row = vec![String::new(), format!("{} (median)", m.name())];
            row.extend(
                conditions
                    .iter()
                    .map(|c| format!("{:.3}", ms.summary_of(*c).map_or(f64::NAN, |x| x.median))),
            );
            t.add_row(row);
        }
    }
    format!("{t}\n")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::TrialInfo;
    use crate::engine::catalog::Group;
    use crate::engine::outcome::Outcome;
    use intent_core::Space;

    fn record(trial: u32, c: Condition, onset_step: u32, correct: u32) -> Record {
        Record {
            group: Group::Space(Space::R2),
            trial,
            condition: c,
            info: TrialInfo {
                inference: "dnf",
                n_goals: 4,
                columns: vec![],
            },
            outcome: Outcome {
                steps: 100,
                max_steps: 120,
                dt: 0.1,
                reached: true,
                onset_step: Some(onset_step),
                assisted_steps: 50,
                correct_steps: correct,
                mode_switches: 1,
                stalled: false,
                path: vec![],
            },
        }
    }

    #[test]
    fn claims_follow_the_paired_test_and_its_direction() {
        // 30 trials: ENT starts assisting earlier than GRD on every trial
        // (onset (20 + i)/100 against (50 + 2i)/100) and is less accurate on
        // every trial. All 30 differences have one sign and distinct sizes,
        // so W+ = 0 for onset,
        // z = (0 - 232.5 + 0.5) / sqrt(30 31 61 / 24) = -4.772, p = 1.8e-6.
        let ent = Condition::Scheme(SelectionScheme::Entropy);
        let conds = [Condition::BASELINE, ent];
        let mut records = Vec::new();
        for i in 0..30 {
            records.push(record(i, Condition::BASELINE, 50 + 2 * i, 80));
            records.push(record(i, ent, 20 + i, 60 - i));
        }
        let stats = analyse(&records, &[Group::Space(Space::R2)], &conds);
        let g = &stats[0];
        let onset = g.metric(Metric::Onset).unwrap().paired_of(ent).unwrap();
        assert_eq!((onset.wins, onset.losses, onset.ties), (30, 0, 0));
        assert!((onset.z + 4.772).abs() < 1e-3, "{onset:?}");
        assert_eq!(onset.w.to_bits(), 0.0f64.to_bits());
        // The point-robot study's three claims.
        let claim = |metric| Claim {
            metric,
            text: "",
            scheme: None,
            alpha: ALPHA,
            significant: true,
        };
        let onset_claim = &claim(Metric::Onset);
        let assist_claim = &claim(Metric::TotalAssistance);
        let accuracy_claim = &claim(Metric::Accuracy);
        assert!(paired_verdict(onset_claim, g, &conds).supported);
        assert!(!paired_verdict(accuracy_claim, g, &conds).supported);
        // Equal assistance on every trial: no difference, not supported.
        assert!(!paired_verdict(assist_claim, g, &conds).supported);
        assert_eq!(g.chance_accuracy, 0.25);
        assert_eq!(fmt_p(0.0), "< 1e-300");
    }
}
