//! The statistics of one study, per group (space or task): summaries,
//! success rates, the unpaired tests SPEC §6 and §7 ask for, and the paired
//! tests the design calls for (every condition runs on every trial).

pub mod effects;
pub mod runs;
pub mod stats;

use crate::analysis::runs::{GroupRuns, RunTable, Runs};
use crate::analysis::stats::{
    Friedman, KruskalWallis, Pairwise, RankSum, SignedRank, Summary, friedman, holm,
    kruskal_wallis, mcnemar_exact, paired_difference, rank_sum, signed_rank, summarise, wilson_95,
};
use crate::engine::Record;
use crate::engine::catalog::{Condition, Group, Metric};
use crate::engine::outcome::Outcome;
use serde::Serialize;

/// A metric's value in one run; "never reached" is an infinite time to goal,
/// so it ranks behind every reached trial.
pub fn value(metric: Metric, r: &Record) -> f64 {
    metric_value(metric, &r.outcome)
}

/// [`value`] of an outcome.
pub fn metric_value(metric: Metric, o: &Outcome) -> f64 {
    match metric {
        Metric::Onset => o.onset(),
        Metric::TotalAssistance => o.total_assistance(),
        Metric::Accuracy => o.accuracy(),
        Metric::OnsetSeconds => o.onset_seconds(),
        Metric::TimeToGoal => o.time_to_goal().unwrap_or(f64::INFINITY),
        Metric::ModeSwitches => f64::from(o.mode_switches),
    }
}

/// Success of one condition in one group.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Success {
    /// Trials.
    pub n: usize,
    /// Trials that reached the goal.
    pub reached: usize,
    /// `reached / n`.
    pub rate: f64,
    /// Wilson 95 % interval of the rate.
    pub wilson_95: [f64; 2],
    /// Median time to goal over the reached trials (s).
    pub median_time_to_goal_s: Option<f64>,
    /// Unreached trials that ended in a finished mode (every dimension of
    /// the mode within one user step of the goal).
    pub stalled: usize,
}

/// A condition in summaries by its name (`GRD`, `ADA-S`, ...), as every
/// other file spells it.
fn by_name<S: serde::Serializer>(c: &Condition, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(c.name())
}

/// McNemar's test of success, one condition against GRD.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct McNemar {
    /// The condition (written by name).
    #[serde(serialize_with = "by_name")]
    pub a: Condition,
    /// The baseline (written by name).
    #[serde(serialize_with = "by_name")]
    pub b: Condition,
    /// Trials only `a` reached.
    pub only_a: u64,
    /// Trials only `b` reached.
    pub only_b: u64,
    /// Exact two-sided p.
    pub p: f64,
    /// Holm-adjusted over the comparisons of the group.
    pub p_holm: f64,
}

/// The signed-rank test of one condition against GRD on one metric.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Paired {
    /// The condition (written by name).
    #[serde(serialize_with = "by_name")]
    pub a: Condition,
    /// The baseline (written by name).
    #[serde(serialize_with = "by_name")]
    pub b: Condition,
    /// `W+` of `a - b`.
    pub w: f64,
    /// z (positive when `a` is larger).
    pub z: f64,
    /// Two-sided p.
    pub p: f64,
    /// Holm-adjusted over the comparisons of one metric.
    pub p_holm: f64,
    /// Trials on which `a` did better than `b` (by the metric's direction).
    pub wins: usize,
    /// Trials on which `a` did worse.
    pub losses: usize,
    /// Trials with equal values (dropped by the test).
    pub ties: usize,
}

/// One metric in one group.
#[derive(Debug, Clone, PartialEq)]
pub struct MetricStats {
    /// The metric.
    pub metric: Metric,
    /// Per condition (time to goal over reached trials only).
    pub summaries: Vec<(Condition, Summary)>,
    /// Kruskal-Wallis across the compared schemes.
    pub kruskal_wallis: KruskalWallis,
    /// Tukey-Kramer pairs after it.
    pub posthoc: Vec<Pairwise>,
    /// Rank-sum of each scheme against GRD.
    pub rank_sum_vs_grd: Vec<(Condition, RankSum)>,
    /// Friedman across the compared schemes.
    pub friedman: Friedman,
    /// Signed-rank of each scheme against GRD, Holm-adjusted.
    pub paired: Vec<Paired>,
}

impl MetricStats {
    /// The paired comparison of `c` against GRD.
    pub fn paired_of(&self, c: Condition) -> Option<&Paired> {
        self.paired.iter().find(|p| p.a == c)
    }

    /// The summary of `c`.
    pub fn summary_of(&self, c: Condition) -> Option<&Summary> {
        self.summaries.iter().find(|(x, _)| *x == c).map(|(_, s)| s)
    }
}

/// Everything about one group.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupStats {
    /// The group.
    pub group: Group,
    /// Trials.
    pub trials: usize,
    /// Chance-level accuracy, `1 / n_g` averaged over the trials.
    pub chance_accuracy: f64,
    /// Per condition.
    pub success: Vec<(Condition, Success)>,
    /// Each scheme against GRD.
    pub mcnemar: Vec<McNemar>,
    /// Per metric, in [`Metric::ALL`] order.
    pub metrics: Vec<MetricStats>,
    /// ADA-S against GRD-S, when both run.
    pub stall_aware_pair: Option<HeadToHead>,
}

/// One stall-aware condition against the other (ADA-S against GRD-S, SPEC
/// §12) on success and ADA's four paired criteria; each a single
/// comparison, so `p_holm = p`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HeadToHead {
    /// Success, McNemar.
    pub mcnemar: McNemar,
    /// Time to goal, onset, total assistance, accuracy: signed-rank.
    pub paired: Vec<(Metric, Paired)>,
}

impl HeadToHead {
    /// The paired comparison on `m`.
    pub fn paired_of(&self, m: Metric) -> Option<&Paired> {
        self.paired.iter().find(|(x, _)| *x == m).map(|(_, p)| p)
    }
}

impl GroupStats {
    /// The statistics of one metric.
    pub fn metric(&self, m: Metric) -> Option<&MetricStats> {
        self.metrics.iter().find(|s| s.metric == m)
    }
}

/// The statistics of every group that has records. The compared schemes
/// (omnibus tests, and one Holm family of paired tests against GRD) are
/// the schemes without the stall-aware filter, GRD first; the stall-aware
/// ones are tested against GRD in a Holm family of their own, so adding
/// them changes nothing of the others' statistics; the no-assistance
/// control has summaries and a success rate only.
pub fn analyse(
    records: &[Record],
    groups: &[Group],
    conditions: &[Condition],
) -> anyhow::Result<Vec<GroupStats>> {
    Ok(analyse_runs(&RunTable::from_records(
        records, groups, conditions,
    )?))
}

/// [`analyse`] of a table of runs (what a streamed study keeps).
pub fn analyse_runs(table: &RunTable) -> Vec<GroupStats> {
    let conditions = &table.conditions;
    let compared: Vec<Condition> = conditions
        .iter()
        .copied()
        .filter(|c| c.is_plain_scheme())
        .collect();
    table
        .groups
        .iter()
        .filter(|g| g.runs.first().is_some_and(|r| !r.is_empty()))
        .map(|g| analyse_group(g, conditions, &compared))
        .collect()
}

fn analyse_group(g: &GroupRuns, conditions: &[Condition], compared: &[Condition]) -> GroupStats {
    let group = g.group;
    static NONE: Runs = Runs::EMPTY;
    let col = |c: Condition| -> &Runs {
        conditions
            .iter()
            .position(|x| *x == c)
            .map_or(&NONE, |i| &g.runs[i])
    };
    let base = col(Condition::BASELINE);
    let trials = base.len();
    let chance_accuracy = g
        .n_goals
        .iter()
        .map(|&n| 1.0 / f64::from(n.max(1)))
        .sum::<f64>()
        / trials.max(1) as f64;

    let success = conditions
        .iter()
        .map(|&c| {
            let rs = col(c);
            let reached = rs.reached().filter(|&r| r).count();
            let times: Vec<f64> = rs.outcomes().filter_map(|o| o.time_to_goal()).collect();
            let (lo, hi) = wilson_95(reached as u64, rs.len() as u64);
            (
                c,
                Success {
                    n: rs.len(),
                    reached,
                    rate: reached as f64 / rs.len().max(1) as f64,
                    wilson_95: [lo, hi],
                    median_time_to_goal_s: (!times.is_empty()).then(|| summarise(&times).median),
                    stalled: rs.stalled().filter(|&s| s).count(),
                },
            )
        })
        .collect();

    let others: Vec<Condition> = compared
        .iter()
        .copied()
        .filter(|c| *c != Condition::BASELINE)
        .collect();
    let stall_aware: Vec<Condition> = conditions
        .iter()
        .copied()
        .filter(|c| c.stall_aware())
        .collect();
    let families = [others.as_slice(), stall_aware.as_slice()];
    let mcnemar_family = |family: &[Condition]| -> Vec<McNemar> {
        let mut rows: Vec<McNemar> = family
            .iter()
            .map(|&c| {
                let (mut only_a, mut only_b) = (0, 0);
                for (a, b) in col(c).reached().zip(base.reached()) {
                    match (a, b) {
                        (true, false) => only_a += 1,
                        (false, true) => only_b += 1,
                        _ => {}
                    }
                }
                McNemar {
                    a: c,
                    b: Condition::BASELINE,
                    only_a,
                    only_b,
                    p: mcnemar_exact(only_a, only_b),
                    p_holm: 1.0,
                }
            })
            .collect();
        let adj = holm(&rows.iter().map(|m| m.p).collect::<Vec<_>>());
        for (m, p) in rows.iter_mut().zip(adj) {
            m.p_holm = p;
        }
        rows
    };
    let mcnemar: Vec<McNemar> = families.iter().flat_map(|f| mcnemar_family(f)).collect();
    let (ada_s, grd_s) = (
        Condition::StallAware(intent_core::SelectionScheme::Adaptive),
        Condition::StallAware(intent_core::SelectionScheme::Greedy),
    );
    let stall_aware_pair = head_to_head(ada_s, grd_s, col(ada_s), col(grd_s));

    let metrics = Metric::ALL
        .iter()
        .map(|&m| {
            let values = |c: Condition| -> Vec<f64> { col(c).values(m) };
            let summaries = conditions
                .iter()
                .map(|&c| {
                    let v: Vec<f64> = values(c).into_iter().filter(|x| x.is_finite()).collect();
                    (c, summarise(&v))
                })
                .collect();
            let groups: Vec<(&str, Vec<f64>)> =
                compared.iter().map(|&c| (c.name(), values(c))).collect();
            let refs: Vec<(&str, &[f64])> =
                groups.iter().map(|(n, v)| (*n, v.as_slice())).collect();
            let (kw, posthoc) = kruskal_wallis(&refs);
            let base_v = values(Condition::BASELINE);
            let rank_sum_vs_grd = others
                .iter()
                .chain(&stall_aware)
                .map(|&c| (c, rank_sum(&values(c), &base_v)))
                .collect();
            let col_refs: Vec<&[f64]> = groups.iter().map(|(_, v)| v.as_slice()).collect();
            let fr = friedman(&col_refs);
            let paired: Vec<Paired> = families
                .iter()
                .flat_map(|family| {
                    let mut rows: Vec<Paired> = family
                        .iter()
                        .map(|&c| paired_row(m, c, Condition::BASELINE, &values(c), &base_v))
                        .collect();
                    let adj = holm(&rows.iter().map(|p| p.p).collect::<Vec<_>>());
                    for (p, h) in rows.iter_mut().zip(adj) {
                        p.p_holm = h;
                    }
                    rows
                })
                .collect();
            MetricStats {
                metric: m,
                summaries,
                kruskal_wallis: kw,
                posthoc,
                rank_sum_vs_grd,
                friedman: fr,
                paired,
            }
        })
        .collect();
    GroupStats {
        group,
        trials,
        chance_accuracy,
        success,
        mcnemar,
        metrics,
        stall_aware_pair,
    }
}

/// `a` against `b` on success and ADA's criteria, when both have trials.
fn head_to_head(a: Condition, b: Condition, ra: &Runs, rb: &Runs) -> Option<HeadToHead> {
    if ra.is_empty() || ra.len() != rb.len() {
        return None;
    }
    let (mut only_a, mut only_b) = (0, 0);
    for (x, y) in ra.reached().zip(rb.reached()) {
        match (x, y) {
            (true, false) => only_a += 1,
            (false, true) => only_b += 1,
            _ => {}
        }
    }
    let p = mcnemar_exact(only_a, only_b);
    let paired = [
        Metric::TimeToGoal,
        Metric::Onset,
        Metric::TotalAssistance,
        Metric::Accuracy,
    ]
    .iter()
    .map(|&m| (m, paired_row(m, a, b, &ra.values(m), &rb.values(m))))
    .collect();
    Some(HeadToHead {
        mcnemar: McNemar {
            a,
            b,
            only_a,
            only_b,
            p,
            p_holm: p,
        },
        paired,
    })
}

fn paired_row(metric: Metric, c: Condition, base: Condition, a: &[f64], b: &[f64]) -> Paired {
    let SignedRank { w, z, p, .. } = signed_rank(a, b);
    let (mut wins, mut losses, mut ties) = (0, 0, 0);
    for (&x, &y) in a.iter().zip(b) {
        let d = paired_difference(x, y);
        if d == 0.0 || d.is_nan() {
            ties += 1;
        } else if (d < 0.0) == metric.lower_is_better() {
            wins += 1;
        } else {
            losses += 1;
        }
    }
    Paired {
        a: c,
        b: base,
        w,
        z,
        p,
        p_holm: p,
        wins,
        losses,
        ties,
    }
}

/// One group's statistics as JSON (the `summary.json` schema of the
/// README).
pub fn group_json(g: &GroupStats) -> serde_json::Value {
    let mut out = serde_json::Map::new();
    out.insert("trials".into(), g.trials.into());
    out.insert("chance_accuracy".into(), g.chance_accuracy.into());
    let success: serde_json::Map<String, serde_json::Value> = g
        .success
        .iter()
        .map(|(c, s)| (c.name().to_string(), serde_json::json!(s)))
        .collect();
    out.insert("success".into(), success.into());
    out.insert("mcnemar".into(), serde_json::json!(g.mcnemar));
    if let Some(h) = &g.stall_aware_pair {
        let paired: serde_json::Map<String, serde_json::Value> = h
            .paired
            .iter()
            .map(|(m, p)| (m.name().to_string(), serde_json::json!(p)))
            .collect();
        out.insert(
            "ada_s_vs_grd_s".into(),
            serde_json::json!({"mcnemar": h.mcnemar, "paired": paired}),
        );
    }
    for m in &g.metrics {
        let schemes: serde_json::Map<String, serde_json::Value> = m
            .summaries
            .iter()
            .map(|(c, s)| (c.name().to_string(), serde_json::json!(s)))
            .collect();
        let rank_sum: serde_json::Map<String, serde_json::Value> = m
            .rank_sum_vs_grd
            .iter()
            .map(|(c, r)| (c.name().to_string(), serde_json::json!(r)))
            .collect();
        out.insert(
            m.metric.name().into(),
            serde_json::json!({
                "schemes": schemes,
                "kruskal_wallis": m.kruskal_wallis,
                "posthoc": m.posthoc,
                "rank_sum_vs_grd": rank_sum,
                "friedman": m.friedman,
                "paired": m.paired,
            }),
        );
    }
    out.into()
}
