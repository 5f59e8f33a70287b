//! The experiment engine: what a study is ([`Study`]), and the one parallel
//! runner that serves every study. Each trial's randomness comes from
//! (seed, group, trial index) alone, so any range of trials can be run on
//! its own (a shard) and the records of several ranges, put in
//! [`Record::key`] order, are the records of the whole run; the thread
//! count never changes a bit.

pub mod branch;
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

/// One of the report's sensitivity grids as a study declares it: configuration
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
    /// Runs each of `conditions` on a trial, the outcomes in their order:
    /// [`run`](Self::run)'s, bit for bit. A study may share the work its
    /// conditions have in common ([`branch::run_episodes`]).
    fn run_conditions(
        &self,
        trial: &Self::Trial,
        conditions: &[Condition],
        record: bool,
    ) -> Result<Vec<Outcome>> {
        run_alone(self, trial, conditions, record)
    }
    /// One paragraph on the protocol, for the report.
    fn protocol(&self) -> String;
    /// The report's sensitivity grids: small sweeps over this study's own
    /// configuration, one factor each, reported in this order (none: no
    /// sensitivity section).
    fn sensitivity(&self) -> Vec<SensitivityGrid>;
    /// The full configuration, for `summary.json`.
    fn config_json(&self) -> serde_json::Value {
        serde_json::to_value(self.config()).unwrap_or_default()
    }
}

/// Trials the runner hands to the workers at a time: their records are all
/// a run holds before they are passed on in trial order, so memory stays
/// bounded however many trials run, and a chunk is long enough that the
/// workers idle at its end for a trial's time only.
pub const CHUNK: u32 = 4096;

/// `work` on every index of `range`, in parallel on the current pool,
/// `each` on the results in index order. Results that finish early wait
/// in a reorder buffer of at most `chunk` slots (one chunk's, filled in
/// any order and emptied in index order) until the ones before them are
/// done. The first error in index order ends the run.
pub fn in_order<T: Send>(
    range: Range<u32>,
    chunk: u32,
    progress: &ProgressBar,
    work: impl Fn(u32) -> Result<T> + Sync,
    mut each: impl FnMut(T) -> Result<()>,
) -> Result<()> {
    let mut start = range.start;
    while start < range.end {
        let end = start.saturating_add(chunk.max(1)).min(range.end);
        let slots: Vec<Result<T>> = (start..end)
            .into_par_iter()
            .progress_with(progress.clone())
            .map(&work)
            .collect();
        for r in slots {
            each(r?)?;
        }
        start = end;
    }
    Ok(())
}

/// Runs each of `conditions` on `trial` on its own ([`Study::run`]): the
/// default of [`Study::run_conditions`], and its fallback where a study
/// cannot share work.
pub fn run_alone<S: Study + ?Sized>(
    study: &S,
    trial: &S::Trial,
    conditions: &[Condition],
    record: bool,
) -> Result<Vec<Outcome>> {
    conditions
        .iter()
        .map(|&c| study.run(trial, c, record))
        .collect()
}

/// Runs trials `range` of `group` under every condition, in parallel, and
/// passes each trial's records (in condition order) to `each` in trial
/// order, as they finish: [`CHUNK`] trials at a time are all it holds.
pub fn for_each_trial<S: Study>(
    study: &S,
    group: Group,
    range: Range<u32>,
    progress: &ProgressBar,
    each: impl FnMut(Vec<Record>) -> Result<()>,
) -> Result<()> {
    let conditions = study.conditions();
    let work = |i: u32| -> Result<Vec<Record>> {
        let trial = study.draw(group, i)?;
        let info = study.info(&trial);
        let outcomes = study.run_conditions(&trial, &conditions, false)?;
        Ok(conditions
            .iter()
            .zip(outcomes)
            .map(|(&condition, outcome)| Record {
                group,
                trial: i,
                condition,
                info: info.clone(),
                outcome,
            })
            .collect())
    };
    in_order(range, CHUNK, progress, work, each)
}

/// Runs trials `range` of `group` under every condition, in parallel,
/// records in trial then condition order.
pub fn run_trials<S: Study>(
    study: &S,
    group: Group,
    range: Range<u32>,
    progress: &ProgressBar,
) -> Result<Vec<Record>> {
    let mut out = Vec::new();
    for_each_trial(study, group, range, progress, |rs| {
        out.extend(rs);
        Ok(())
    })?;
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

/// Runs every trial of every group, passing each trial's records to
/// `each` in [`Record::key`] order as they finish.
pub fn stream_study<S: Study>(
    study: &S,
    quiet: bool,
    mut each: impl FnMut(Vec<Record>) -> Result<()>,
) -> Result<()> {
    let groups = study.groups();
    let bar = progress_bar(u64::from(study.trials()) * groups.len() as u64, quiet)?;
    for g in groups {
        bar.set_message(g.title());
        for_each_trial(study, g, 0..study.trials(), &bar, &mut each)?;
    }
    bar.finish_and_clear();
    Ok(())
}

/// Runs every trial of every group and keeps the records (for studies
/// small enough to hold; [`stream_study`] holds none).
pub fn run_study<S: Study>(study: &S, quiet: bool) -> Result<Vec<Record>> {
    let mut records = Vec::new();
    stream_study(study, quiet, |rs| {
        records.extend(rs);
        Ok(())
    })?;
    Ok(records)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[test]
    fn results_come_out_in_index_order_and_the_buffer_holds_one_chunk() {
        // Later indices finish first within a chunk (the work sleeps less
        // the higher the index), yet `each` sees 0, 1, 2, ... And no index
        // starts before every index of the chunk before it has been passed
        // on: started - passed never exceeds the chunk.
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(4)
            .build()
            .unwrap();
        let (started, passed) = (AtomicUsize::new(0), AtomicUsize::new(0));
        let most_held = AtomicUsize::new(0);
        let chunk = 8;
        let mut seen = Vec::new();
        pool.install(|| {
            in_order(
                0..29,
                chunk,
                &ProgressBar::hidden(),
                |i| {
                    let held =
                        started.fetch_add(1, Ordering::SeqCst) + 1 - passed.load(Ordering::SeqCst);
                    most_held.fetch_max(held, Ordering::SeqCst);
                    std::thread::sleep(std::time::Duration::from_millis(u64::from(
                        (chunk - i % chunk) * 2,
                    )));
                    Ok(i)
                },
                |i| {
                    passed.fetch_add(1, Ordering::SeqCst);
                    seen.push(i);
                    Ok(())
                },
            )
        })
        .unwrap();
        assert_eq!(seen, (0..29).collect::<Vec<_>>());
        let held = most_held.load(Ordering::SeqCst);
        assert!(held <= chunk as usize, "{held} results held at once");
    }

    #[test]
    fn the_first_error_in_index_order_ends_the_run() {
        let mut seen = Vec::new();
        let e = in_order(
            0..20,
            4,
            &ProgressBar::hidden(),
            |i| {
                if i == 9 || i == 14 {
                    anyhow::bail!("trial {i}")
                }
                Ok(i)
            },
            |i| {
                seen.push(i);
                Ok(())
            },
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "trial 9");
        assert_eq!(seen, (0..9).collect::<Vec<_>>());
    }
}
