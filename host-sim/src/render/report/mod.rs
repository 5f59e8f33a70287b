//! What a study writes: the records as CSV, `summary.json`, the Markdown
//! report with a verdict on each of the paper's claims, and the figures.
//! One path serves every study; a study's
//! [`Layout`](crate::engine::layout::Layout) holds what differs (file
//! names, columns, the claims).

use crate::analysis::runs::RunTable;
use crate::analysis::{GroupStats, analyse_runs, group_json};
use crate::engine::Study;
use crate::engine::catalog::{Condition, Metric};
use crate::render::figure;
use crate::render::output::Artifact;
use anyhow::Result;

mod markdown;
mod mechanism;
mod robustness;
mod verdict;

pub use markdown::report_md;
pub use mechanism::{MechanismRow, MechanismRun, mechanism_md, median};
pub use robustness::{RobustnessRun, robustness_csv, robustness_md};
pub use verdict::{
    Verdict, adaptive_verdict, paired_verdict, unpaired_verdict, verdict_ada_s_vs_grd_s,
    verdict_against_grd,
};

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

/// Every output of a study run but its records (which the run streams to
/// the records file as the trials finish): summary, report (with the
/// sensitivity table), figures; and the statistics they were made from.
pub fn outputs<S: Study>(
    study: &S,
    runs: &RunTable,
    seconds: f64,
    sensitivity: &[Sensitivity],
    size: &figure::FigureSize,
) -> Result<(Vec<Artifact>, Vec<GroupStats>)> {
    let layout = study.layout();
    let conditions = study.conditions();
    let stats = analyse_runs(runs);
    let mut artifacts = vec![
        Artifact {
            name: layout.summary_file.into(),
            bytes: serde_json::to_vec_pretty(&summary_json(study, &stats))?,
        },
        Artifact {
            name: layout.report_file.into(),
            bytes: report_md(study, &stats, seconds, sensitivity).into_bytes(),
        },
    ];
    for (name, bytes) in figure::study_figures(layout, &conditions, runs, &stats, size)? {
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
    use super::verdict::fmt_p;
    use super::*;
    use crate::analysis::analyse;
    use crate::engine::catalog::Group;
    use crate::engine::layout::{ALPHA, Claim};
    use crate::engine::outcome::Outcome;
    use crate::engine::{Record, TrialInfo};
    use intent_core::SelectionScheme;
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
                false_settles: 0,
                path: vec![],
            },
        }
    }

    #[test]
    fn ada_s_is_judged_against_grd_s_on_the_same_trials() {
        // 30 trials, GRD present as every analysis needs. ADA-S starts
        // assisting earlier than GRD-S on every trial (onset (20 + i)/100
        // against (50 + 2i)/100: W+ = 0, z = -4.772 as in the test below)
        // and is more accurate on every one; both reach the goal on all 30
        // trials, so McNemar has no discordant pair (p = 1, at least as
        // good), time to goal ties everywhere (steps are equal: no
        // different) and total assistance ties (assisted steps equal), so
        // the criteria fail on total assistance alone.
        let ada_s = Condition::StallAware(SelectionScheme::Adaptive);
        let grd_s = Condition::StallAware(SelectionScheme::Greedy);
        let conds = [Condition::BASELINE, grd_s, ada_s];
        let mut records = Vec::new();
        for i in 0..30 {
            records.push(record(i, Condition::BASELINE, 50 + 2 * i, 80));
            records.push(record(i, grd_s, 50 + 2 * i, 60 - i));
            records.push(record(i, ada_s, 20 + i, 80));
        }
        let stats = analyse(&records, &[Group::Space(Space::R2)], &conds).unwrap();
        let h = stats[0].stall_aware_pair.as_ref().unwrap();
        assert_eq!((h.mcnemar.a, h.mcnemar.b), (ada_s, grd_s));
        assert_eq!((h.mcnemar.only_a, h.mcnemar.only_b), (0, 0));
        assert_eq!(h.mcnemar.p, 1.0);
        let onset = h.paired_of(Metric::Onset).unwrap();
        assert!((onset.z + 4.772).abs() < 1e-3, "{onset:?}");
        assert_eq!((onset.a, onset.b), (ada_s, grd_s));
        let (ok, parts) = verdict_ada_s_vs_grd_s(&stats[0]).unwrap();
        assert!(!ok, "{parts:?}");
        assert!(parts[0].contains("at least as good"), "{parts:?}");
        assert!(
            parts.iter().any(|p| p.starts_with("onset better")),
            "{parts:?}"
        );
        assert!(
            parts.iter().any(|p| p.starts_with("accuracy better")),
            "{parts:?}"
        );
        assert!(
            parts
                .iter()
                .any(|p| p.starts_with("total_assistance no different")),
            "{parts:?}"
        );
        // Without GRD-S there is nothing to compare.
        let only = [Condition::BASELINE, ada_s];
        let r: Vec<Record> = records
            .into_iter()
            .filter(|r| r.condition != grd_s)
            .collect();
        assert!(
            analyse(&r, &[Group::Space(Space::R2)], &only).unwrap()[0]
                .stall_aware_pair
                .is_none()
        );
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
        let stats = analyse(&records, &[Group::Space(Space::R2)], &conds).unwrap();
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
