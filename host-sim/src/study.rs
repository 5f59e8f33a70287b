//! The point-robot study: every trial of every space, every scheme on every
//! trial, in parallel, results in trial order.

use crate::config::StudyConfig;
use crate::stats::{KruskalWallis, Pairwise, Summary, kruskal_wallis, summarise};
use crate::world::{Outcome, TrialSetup, run};
use anyhow::Result;
use indicatif::{ParallelProgressIterator, ProgressBar, ProgressStyle};
use intent_core::{SelectionScheme, Space};
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;

/// One row of `trials.csv`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialRow {
    /// Space name.
    pub space: &'static str,
    /// Trial index.
    pub trial: u32,
    /// Scheme abbreviation.
    pub scheme: &'static str,
    /// Inference scheme name.
    pub inference: &'static str,
    /// Goal count.
    pub n_goals: usize,
    /// Mode set as in Table II.
    pub mode_set: String,
    /// Intended goal index.
    pub intended_goal: usize,
    /// Steps run.
    pub steps: u32,
    /// Whether the goal was reached.
    pub reached: bool,
    /// Onset of assistance.
    pub onset: f64,
    /// Total assistance.
    pub total_assistance: f64,
    /// Inference accuracy.
    pub accuracy: f64,
}

/// The metrics, in the paper's order.
pub const METRICS: [&str; 3] = ["onset", "total_assistance", "accuracy"];

/// One metric's value.
pub fn metric(row: &TrialRow, name: &str) -> f64 {
    match name {
        "onset" => row.onset,
        "total_assistance" => row.total_assistance,
        _ => row.accuracy,
    }
}

/// Runs every trial of `space`.
pub fn run_space(
    config: &StudyConfig,
    space: Space,
    progress: &ProgressBar,
) -> Result<Vec<TrialRow>> {
    let per_trial: Vec<Result<Vec<TrialRow>>> = (0..config.trials)
        .into_par_iter()
        .progress_with(progress.clone())
        .map(|i| {
            let setup = TrialSetup::draw(config, space, i)?;
            SelectionScheme::STUDY
                .iter()
                .map(|&s| run(config, &setup, s, false).map(|o| row(&setup, &o)))
                .collect()
        })
        .collect();
    let mut rows = Vec::with_capacity(config.trials as usize * 4);
    for r in per_trial {
        rows.extend(r?);
    }
    Ok(rows)
}

fn row(setup: &TrialSetup, o: &Outcome) -> TrialRow {
    TrialRow {
        space: setup.space.name(),
        trial: setup.index,
        scheme: o.scheme.abbreviation(),
        inference: setup.inference.name(),
        n_goals: setup.goals.len(),
        mode_set: setup.modes.to_string(),
        intended_goal: setup.intended,
        steps: o.steps,
        reached: o.reached,
        onset: o.onset,
        total_assistance: o.total_assistance,
        accuracy: o.accuracy,
    }
}

/// Runs the whole study.
pub fn run_study(config: &StudyConfig, quiet: bool) -> Result<Vec<TrialRow>> {
    let total = u64::from(config.trials) * config.spaces.len() as u64;
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        let b = ProgressBar::new(total);
        b.set_style(
            ProgressStyle::with_template(
                "{msg:>4} [{bar:40}] {pos}/{len} trials, {elapsed} elapsed, eta {eta}",
            )
            .map_err(|e| anyhow::anyhow!("{e}"))?
            .progress_chars("=> "),
        );
        b
    };
    let mut rows = Vec::new();
    for s in &config.spaces {
        bar.set_message(s.space().name());
        rows.extend(run_space(config, s.space(), &bar)?);
    }
    bar.finish_and_clear();
    Ok(rows)
}

/// Statistics of one space and metric.
#[derive(Debug, Clone, Serialize)]
pub struct MetricStats {
    /// Per scheme summary.
    pub schemes: BTreeMap<&'static str, Summary>,
    /// The omnibus test.
    pub kruskal_wallis: KruskalWallis,
    /// All six pairs.
    pub posthoc: Vec<Pairwise>,
}

/// Statistics for every space and metric, keyed space -> metric.
pub fn analyse(rows: &[TrialRow]) -> BTreeMap<&'static str, BTreeMap<&'static str, MetricStats>> {
    let mut out = BTreeMap::new();
    for space in Space::ALL {
        let in_space: Vec<&TrialRow> = rows.iter().filter(|r| r.space == space.name()).collect();
        if in_space.is_empty() {
            continue;
        }
        let mut per_metric = BTreeMap::new();
        for m in METRICS {
            let groups: Vec<(&'static str, Vec<f64>)> = SelectionScheme::STUDY
                .iter()
                .map(|s| {
                    let name = s.abbreviation();
                    (
                        name,
                        in_space
                            .iter()
                            .filter(|r| r.scheme == name)
                            .map(|r| metric(r, m))
                            .collect(),
                    )
                })
                .collect();
            let refs: Vec<(&str, &[f64])> =
                groups.iter().map(|(n, g)| (*n, g.as_slice())).collect();
            let (kw, posthoc) = kruskal_wallis(&refs);
            per_metric.insert(
                m,
                MetricStats {
                    schemes: groups.iter().map(|(n, g)| (*n, summarise(g))).collect(),
                    kruskal_wallis: kw,
                    posthoc,
                },
            );
        }
        out.insert(space.name(), per_metric);
    }
    out
}
