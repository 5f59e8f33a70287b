//! The verdicts on the paper's claims and on ADA's and the stall-aware
//! schemes' criteria, from a group's statistics.

use crate::analysis::{GroupStats, McNemar, Paired};
use crate::engine::catalog::{Condition, Metric};
use crate::engine::layout::{ALPHA, Claim, Unpaired};
use intent_core::SelectionScheme;

/// Whether `z` (scheme minus GRD) points the way the metric improves.
pub(super) fn better(metric: Metric, z: f64) -> bool {
    if metric.lower_is_better() {
        z < 0.0
    } else {
        z > 0.0
    }
}

/// The schemes a claim is about: the named one, or the paper's
/// disambiguation schemes (not GRD, not ADA, which the paper did not test).
pub(super) fn claim_schemes(claim: &Claim, conditions: &[Condition]) -> Vec<Condition> {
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
    let mc = g
        .mcnemar
        .iter()
        .find(|m| m.a == ada && m.b == Condition::BASELINE)?;
    criteria(g, mc, |m| g.metric(m)?.paired_of(ada), stalls)
}

/// ADA-S against GRD-S by the same criteria (SPEC §12), when both run.
pub fn verdict_ada_s_vs_grd_s(g: &GroupStats) -> Option<(bool, Vec<String>)> {
    let h = g.stall_aware_pair.as_ref()?;
    criteria(g, &h.mcnemar, |m| h.paired_of(m), true)
}

/// At least as good as `mc.b` on success and time to goal, better on onset,
/// total assistance and accuracy; the evidence in words.
fn criteria<'g>(
    g: &'g GroupStats,
    mc: &McNemar,
    paired_of: impl Fn(Metric) -> Option<&'g Paired>,
    stalls: bool,
) -> Option<(bool, Vec<String>)> {
    let (a, b) = (mc.a, mc.b);
    let (_, s_a) = g.success.iter().find(|(c, _)| *c == a)?;
    let (_, s_b) = g.success.iter().find(|(c, _)| *c == b)?;
    let mut parts = Vec::new();
    let success_ok = s_a.rate >= s_b.rate || mc.p_holm >= ALPHA;
    parts.push(format!(
        "success {:.3} vs {:.3} (McNemar p_Holm {}): {}",
        s_a.rate,
        s_b.rate,
        fmt_p(mc.p_holm),
        if success_ok {
            "at least as good"
        } else {
            "worse"
        }
    ));
    if !success_ok || stalls {
        parts.push(format!(
            "{} of its {} unreached trials stalled in a finished mode ({}: {} of {})",
            s_a.stalled,
            s_a.n - s_a.reached,
            b.name(),
            s_b.stalled,
            s_b.n - s_b.reached
        ));
    }
    let mut ok = success_ok;
    for (m, need_better) in [
        (Metric::TimeToGoal, false),
        (Metric::Onset, true),
        (Metric::TotalAssistance, true),
        (Metric::Accuracy, true),
    ] {
        let p = paired_of(m)?;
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
pub(super) fn fmt_p(p: f64) -> String {
    if p < 1e-300 {
        "< 1e-300".into()
    } else {
        format!("{p:.1e}")
    }
}
