//! `summary.json` and `report.md`: what the study found, and whether it
//! supports each claim of the paper's §VI-A.

use crate::config::StudyConfig;
use crate::study::{METRICS, MetricStats};
use std::collections::BTreeMap;
use std::fmt::Write;

/// Statistics keyed space -> metric.
pub type Stats = BTreeMap<&'static str, BTreeMap<&'static str, MetricStats>>;

/// The `summary.json` document.
pub fn summary_json(config: &StudyConfig, stats: &Stats) -> serde_json::Value {
    let mut spaces = serde_json::Map::new();
    for (space, metrics) in stats {
        let mut m = serde_json::Map::new();
        for (metric, s) in metrics {
            m.insert(
                (*metric).to_string(),
                serde_json::json!({
                    "schemes": s.schemes,
                    "kruskal_wallis": s.kruskal_wallis,
                    "posthoc": s.posthoc,
                }),
            );
        }
        spaces.insert((*space).to_string(), serde_json::Value::Object(m));
    }
    serde_json::json!({
        "config": config,
        "seed": config.seed,
        "spaces": spaces,
    })
}

/// Significance level of every claim check.
pub const ALPHA: f64 = 0.05;

/// Lower is better only for onset.
fn better_is_lower(metric: &str) -> bool {
    metric == "onset"
}

/// The disambiguation schemes that beat GRD significantly on `metric`, with
/// their p-values.
pub fn winners(s: &MetricStats, metric: &str) -> Vec<(String, f64)> {
    s.posthoc
        .iter()
        .filter(|p| p.a == "GRD" && p.p < ALPHA)
        .filter(|p| {
            // a = GRD, so a negative difference means GRD ranks lower.
            if better_is_lower(metric) {
                p.mean_rank_difference > 0.0
            } else {
                p.mean_rank_difference < 0.0
            }
        })
        .map(|p| (p.b.clone(), p.p))
        .collect()
}

fn claim(metric: &str) -> &'static str {
    match metric {
        "onset" => "assistance begins earlier with disambiguation than with GRD (Fig. 3)",
        "total_assistance" => {
            "total assistance is higher with disambiguation than with GRD (Fig. 4)"
        }
        _ => "inference is more accurate with disambiguation than with GRD (Fig. 5)",
    }
}

fn space_title(s: &str) -> &'static str {
    match s {
        "r2" => "R2",
        "r3" => "R3",
        "se2" => "SE(2)",
        _ => "SE(3)",
    }
}

/// The Markdown report.
pub fn report_md(config: &StudyConfig, stats: &Stats, seconds: f64) -> String {
    let mut r = String::new();
    let _ = writeln!(r, "# Point-robot study: intent disambiguation\n");
    let _ = writeln!(
        r,
        "Preset `{:?}`, seed {}, {} trials per space, every scheme on every trial; {:.1} s wall time.\n",
        config.preset, config.seed, config.trials, seconds
    );
    let _ = writeln!(
        r,
        "Onset of assistance: lower is better (1.0 = assistance never began). Total assistance and accuracy: higher is better.\n"
    );
    for (space, metrics) in stats {
        let _ = writeln!(r, "## {}\n", space_title(space));
        let _ = writeln!(r, "| metric | scheme | n | median | q1 | q3 | mean |");
        let _ = writeln!(r, "|---|---|---:|---:|---:|---:|---:|");
        for m in METRICS {
            if let Some(s) = metrics.get(m) {
                for scheme in ["GRD", "ENT", "KL", "HEU"] {
                    if let Some(x) = s.schemes.get(scheme) {
                        let _ = writeln!(
                            r,
                            "| {m} | {scheme} | {} | {:.3} | {:.3} | {:.3} | {:.3} |",
                            x.n, x.median, x.q1, x.q3, x.mean
                        );
                    }
                }
            }
        }
        let _ = writeln!(
            r,
            "\n| metric | Kruskal-Wallis H | df | p | GRD vs ENT | GRD vs KL | GRD vs HEU |"
        );
        let _ = writeln!(r, "|---|---:|---:|---:|---:|---:|---:|");
        for m in METRICS {
            if let Some(s) = metrics.get(m) {
                let pair = |b: &str| {
                    s.posthoc
                        .iter()
                        .find(|p| p.a == "GRD" && p.b == b)
                        .map_or("-".to_string(), |p| format!("{:.2e}", p.p))
                };
                let _ = writeln!(
                    r,
                    "| {m} | {:.2} | {} | {:.2e} | {} | {} | {} |",
                    s.kruskal_wallis.h,
                    s.kruskal_wallis.df,
                    s.kruskal_wallis.p,
                    pair("ENT"),
                    pair("KL"),
                    pair("HEU")
                );
            }
        }
        let _ = writeln!(r);
    }
    let _ = writeln!(r, "## The paper's claims (§VI-A)\n");
    let _ = writeln!(
        r,
        "A claim is supported in a space when Kruskal-Wallis rejects equal groups (p < {ALPHA}) and at least one disambiguation scheme beats GRD in the Tukey-Kramer comparison of mean ranks (p < {ALPHA}) in the claimed direction.\n"
    );
    let _ = writeln!(r, "| claim | space | supported | evidence |");
    let _ = writeln!(r, "|---|---|---|---|");
    for m in METRICS {
        for (space, metrics) in stats {
            let Some(s) = metrics.get(m) else { continue };
            let w = winners(s, m);
            let kw_ok = s.kruskal_wallis.p < ALPHA;
            let supported = kw_ok && !w.is_empty();
            let evidence = if w.is_empty() {
                format!("KW p = {:.2e}; no scheme beats GRD", s.kruskal_wallis.p)
            } else {
                let list: Vec<String> = w.iter().map(|(n, p)| format!("{n} p = {p:.2e}")).collect();
                format!("KW p = {:.2e}; {}", s.kruskal_wallis.p, list.join(", "))
            };
            let _ = writeln!(
                r,
                "| {} | {} | {} | {} |",
                claim(m),
                space_title(space),
                if supported { "yes" } else { "no" },
                evidence
            );
        }
    }
    r
}
