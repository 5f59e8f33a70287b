//! The experiment engine: what a study is ([`Study`]), and the one parallel
//! runner that serves every study. Each trial's randomness comes from
//! (seed, group, trial index) alone, so any range of trials can be run on
//! its own (a shard) and the records of several ranges, put in
//! [`Record::key`] order, are the records of the whole run; the thread
//! count never changes a bit.

pub mod catalog;
pub mod config;
pub mod episode;
pub mod layout;
pub mod outcome;
pub mod projection;
pub mod user;

use crate::engine::catalog::{Condition, Group};
use crate::engine::layout::Layout;
use crate::engine::outcome::Outcome;
use anyhow::Result;
use indicatif::{ParallelProgressIterator, ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::ops::Range;

/// SplitMix64's finaliser: a bijective 64-bit mix.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of one random stream of one trial: a function of (study seed,
/// group, trial index, stream) alone, so results do not depend on
/// scheduling. Stream 0 draws the trial, stream 1 the user's noise.
pub fn trial_seed(seed: u64, group: Group, trial: u32, stream: u64) -> u64 {
    mix(mix(mix(mix(seed) ^ group.id()) ^ u64::from(trial)) ^ stream)
}

/// What describes a trial in the results file besides its outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialInfo {
    /// The inference scheme's name.
    pub inference: &'static str,
    /// Number of goals.
    pub n_goals: usize,
    /// The study's own columns, in [`Layout::descriptor_columns`] order.
    pub columns: Vec<String>,
}

/// One run: a trial of a group under one condition.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// The group (space or task).
    pub group: Group,
    /// Trial index within the group.
    pub trial: u32,
    /// The condition.
    pub condition: Condition,
    /// The trial's description.
    pub info: TrialInfo,
    /// What the run measured.
    pub outcome: Outcome,
}

impl Record {
    /// The order of records in every output: group, trial, condition (the
    /// order the study lists them in).
    pub fn key(&self, study_groups: &[Group], conditions: &[Condition]) -> (usize, u32, usize) {
        let pos = |g: &Group| {
            study_groups
                .iter()
                .position(|x| x == g)
                .unwrap_or(usize::MAX)
        };
        let cpos = conditions
            .iter()
            .position(|c| *c == self.condition)
            .unwrap_or(usize::MAX);
        (pos(&self.group), self.trial, cpos)
    }
}

/// What every study's configuration says about its size and conditions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings<'a> {
    /// Study seed.
    pub seed: u64,
    /// Trials per group.
    pub trials: u32,
    /// The mode-selection schemes (GRD among them).
    pub schemes: &'a [intent_core::SelectionScheme],
    /// The schemes that also run stall-aware (`<S>-S`).
    pub stall_aware: &'a [intent_core::SelectionScheme],
    /// Whether the no-assistance control runs too.
    pub control: bool,
}

impl<'a> Settings<'a> {
    /// Settings from their five values.
    pub const fn new(
        seed: u64,
        trials: u32,
        schemes: &'a [intent_core::SelectionScheme],
        stall_aware: &'a [intent_core::SelectionScheme],
        control: bool,
    ) -> Self {
        Self {
            seed,
            trials,
            schemes,
            stall_aware,
            control,
        }
    }
}

/// The report's sensitivity grid as a study declares it: configuration
/// keys (dotted paths, as the study's configuration prints them) and their
/// values, which the sweep runs as a grid over the study's configuration
/// (same seed, fewer trials), one variant per cell.
#[derive(Debug, Clone, PartialEq)]
pub struct SensitivityGrid {
    /// Trials per group of every variant.
    pub trials: u32,
    /// Keys every variant sets (over the study's configuration).
    pub set: Vec<(&'static str, toml::Value)>,
    /// The factors: a key and its values each.
    pub factors: Vec<(&'static str, Vec<toml::Value>)>,
}

/// A study: its groups, how trial `i` of a group is drawn, and how one
/// condition runs on it. The point-robot study and the arm study implement
/// it; everything after (records, statistics, report, figures) is shared.
pub trait Study: Sync {
    /// One trial's randomised initial conditions, shared by every condition.
    type Trial: Send + Sync;
    /// The study's configuration (TOML and JSON both ways: grids set its
    /// keys, shards store it).
    type Config: serde::Serialize
        + serde::de::DeserializeOwned
        + Clone
        + PartialEq
        + std::fmt::Debug;
    /// Its configuration.
    fn config(&self) -> &Self::Config;
    /// File names, columns, claims.
    fn layout(&self) -> &'static Layout;
    /// The groups, in report order.
    fn groups(&self) -> Vec<Group>;
    /// Seed, size and conditions.
    fn protocol_settings(&self) -> Settings<'_>;
    /// Trials per group.
    fn trials(&self) -> u32 {
        self.protocol_settings().trials
    }
    /// The conditions every trial runs: GRD, the other schemes in the
    /// order configured, the stall-aware ones, then the no-assistance
    /// control when asked for.
    fn conditions(&self) -> Vec<Condition> {
        let s = self.protocol_settings();
        config::conditions(s.schemes, s.stall_aware, s.control)
    }
    /// The study seed.
    fn seed(&self) -> u64 {
        self.protocol_settings().seed
    }
    /// Draws trial `index` of `group`.
    fn draw(&self, group: Group, index: u32) -> Result<Self::Trial>;
    /// The trial's description.
    fn info(&self, trial: &Self::Trial) -> TrialInfo;
    /// Runs one condition on a trial (keeping the path when `record`).
    fn run(&self, trial: &Self::Trial, condition: Condition, record: bool) -> Result<Outcome>;
    /// One paragraph on the protocol, for the report.
    fn protocol(&self) -> String;
    /// The report's sensitivity grid: a small sweep over this study's own
    /// configuration (`None`: no sensitivity section).
    fn sensitivity(&self) -> Option<SensitivityGrid>;
    /// The full configuration, for `summary.json`.
    fn config_json(&self) -> serde_json::Value {
        serde_json::to_value(self.config()).unwrap_or_default()
    }
}

/// Runs trials `range` of `group` under every condition, in parallel,
/// records in trial then condition order.
pub fn run_trials<S: Study>(
    study: &S,
    group: Group,
    range: Range<u32>,
    progress: &ProgressBar,
) -> Result<Vec<Record>> {
    let conditions = study.conditions();
    let per_trial: Vec<Result<Vec<Record>>> = range
        .into_par_iter()
        .progress_with(progress.clone())
        .map(|i| {
            let trial = study.draw(group, i)?;
            let info = study.info(&trial);
            conditions
                .iter()
                .map(|&c| {
                    Ok(Record {
                        group,
                        trial: i,
                        condition: c,
                        info: info.clone(),
                        outcome: study.run(&trial, c, false)?,
                    })
                })
                .collect()
        })
        .collect();
    let mut out = Vec::new();
    for r in per_trial {
        out.extend(r?);
    }
    Ok(out)
}

/// A progress bar over `total` trials (hidden when `quiet`).
pub fn progress_bar(total: u64, quiet: bool) -> Result<ProgressBar> {
    if quiet {
        return Ok(ProgressBar::hidden());
    }
    let b = ProgressBar::new(total);
    b.set_style(
        ProgressStyle::with_template(
            "{msg:>24} [{bar:30}] {pos}/{len} trials, {elapsed} elapsed, eta {eta}",
        )
        .map_err(|e| anyhow::anyhow!("{e}"))?
        .progress_chars("=> "),
    );
    Ok(b)
}

/// Runs every trial of every group.
pub fn run_study<S: Study>(study: &S, quiet: bool) -> Result<Vec<Record>> {
    let groups = study.groups();
    let bar = progress_bar(u64::from(study.trials()) * groups.len() as u64, quiet)?;
    let mut records = Vec::new();
    for g in groups {
        bar.set_message(g.title());
        records.extend(run_trials(study, g, 0..study.trials(), &bar)?);
    }
    bar.finish_and_clear();
    Ok(records)
}
