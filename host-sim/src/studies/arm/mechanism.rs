//! Why the arm's assisted accuracy falls below the user's alone, measured
//! tick by tick (issue: "the arm study, explained"): for every condition of
//! a task, where assistance starts and toward which goal, and where the
//! unreached trials end (parked beside a wrong goal with the autonomy
//! holding them there, or stalled in a finished mode).
//!
//! It runs the study's own episodes (same trials, users, controllers) with
//! an observer on each tick; nothing of the study's outputs changes.

use super::{ArmStudy, ArmTrial};
use crate::engine::Study;
use crate::engine::catalog::{Condition, Group, Task};
use crate::engine::episode::{TickRecord, run_episode};
use crate::engine::outcome::Outcome;
use crate::render::report::{MechanismRow, median};
use anyhow::{Result, anyhow};
use intent_core::arm::Arm;
use intent_core::pose::{dimension_weights, norm_n};
use intent_core::{Command, Kinematics, Pose, Space};
use rayon::prelude::*;

/// An unreached run is *parked* at a wrong goal when it ends nearer to a
/// goal other than the intended one than this weighted distance (m, with
/// rotations at the study's `rotation_length`) ...
pub const PARK_RADIUS: f64 = 0.1;
/// ... and moved less than this over its last [`LAST_TICKS`] ticks.
pub const PARK_MOTION: f64 = 0.01;
/// The window at the end of a run over which parking is judged (10 s).
pub const LAST_TICKS: usize = 100;

/// What one run shows.
#[derive(Debug, Clone, Copy, PartialEq)]
struct RunTrace {
    reached: bool,
    stalled: bool,
    accuracy: f64,
    /// The first assisted tick: its index, the user's non-zero commands
    /// until then, `g*` there, whether `g*` is the intended goal.
    onset: Option<(u32, u32, bool)>,
    /// Parked at a wrong goal: its distance at the end, the mean `p` of
    /// that goal and the mean alpha over the last [`LAST_TICKS`] ticks.
    /// Poses are the ones the ticks saw, the last a period before the end.
    parked: Option<(f64, f64, f64)>,
}

/// One tick as the observer keeps it.
struct Tick {
    pose: Pose<f64>,
    alpha: f64,
    p: [f64; intent_core::MAX_GOALS],
}

fn distance(a: &Pose<f64>, b: &Pose<f64>, weights: &Command<f64>) -> Result<f64> {
    let d = a.delta_to(b).map_err(|e| anyhow!("{e}"))?;
    Ok(norm_n(&d.component_mul(weights), 6))
}

impl ArmStudy {
    /// Runs one condition on a trial (f64, in process) with `observe`
    /// seeing every tick, as [`Study::run`] does without it.
    pub fn run_observed(
        &self,
        t: &ArmTrial,
        condition: Condition,
        observe: impl FnMut(TickRecord<'_, f64, Arm<f64, 6>>),
    ) -> Result<Outcome> {
        let mut user = self.user(t);
        let ep = self.episode(t, condition)?;
        run_episode(&ep, &mut user, false, observe)
    }

    fn trace(&self, t: &ArmTrial, condition: Condition) -> Result<RunTrace> {
        let mut ticks: Vec<Tick> = Vec::new();
        let mut onset = None;
        let mut moves = 0u32;
        let outcome = self.run_observed(t, condition, |r| {
            let out = r.output;
            if r.user.iter().any(|&x| x != 0.0) {
                moves += 1;
            }
            if onset.is_none() && out.alpha > 0.0 {
                let tick = ticks.len() as u32;
                onset = Some((tick, moves, usize::from(out.goal) == t.intended));
            }
            let mut p = [0.0; intent_core::MAX_GOALS];
            for (x, &y) in p.iter_mut().zip(out.distribution.probabilities()) {
                *x = y;
            }
            ticks.push(Tick {
                pose: self.arm.pose(r.state),
                alpha: out.alpha,
                p,
            });
        })?;
        let weights = dimension_weights(Space::Se3, self.config.rotation_length);
        let mut parked = None;
        if let (false, Some(last)) = (outcome.reached, ticks.last()) {
            let mut nearest = (0usize, f64::INFINITY);
            for (i, g) in t.goals.poses().iter().enumerate() {
                let d = distance(&last.pose, g, &weights)?;
                if d < nearest.1 {
                    nearest = (i, d);
                }
            }
            let window = &ticks[ticks.len().saturating_sub(LAST_TICKS)..];
            let moved = distance(&window[0].pose, &last.pose, &weights)?;
            if nearest.0 != t.intended && nearest.1 < PARK_RADIUS && moved < PARK_MOTION {
                let n = window.len() as f64;
                let p = window.iter().map(|k| k.p[nearest.0]).sum::<f64>() / n;
                let alpha = window.iter().map(|k| k.alpha).sum::<f64>() / n;
                parked = Some((nearest.1, p, alpha));
            }
        }
        Ok(RunTrace {
            reached: outcome.reached,
            stalled: outcome.stalled,
            accuracy: outcome.accuracy(),
            onset,
            parked,
        })
    }

    /// The mechanism table of `task`: one row per condition over the
    /// study's first `trials` trials of it.
    pub fn mechanism(&self, task: Task, trials: u32) -> Result<Vec<MechanismRow>> {
        let drawn: Vec<ArmTrial> = (0..trials)
            .map(|i| self.draw(Group::Task(task), i))
            .collect::<Result<_>>()?;
        self.conditions()
            .into_iter()
            .map(|condition| {
                let runs: Vec<RunTrace> = drawn
                    .par_iter()
                    .map(|t| self.trace(t, condition))
                    .collect::<Result<_>>()?;
                Ok(row(condition, &runs))
            })
            .collect()
    }
}

fn share(n: usize, of: usize) -> f64 {
    n as f64 / of.max(1) as f64
}

fn row(condition: Condition, runs: &[RunTrace]) -> MechanismRow {
    let unreached: Vec<&RunTrace> = runs.iter().filter(|r| !r.reached).collect();
    let onsets: Vec<(u32, u32, bool)> = runs.iter().filter_map(|r| r.onset).collect();
    let parked: Vec<(f64, f64, f64)> = runs.iter().filter_map(|r| r.parked).collect();
    let col = |v: Vec<f64>| median(&v);
    MechanismRow {
        condition,
        trials: runs.len(),
        success: share(runs.len() - unreached.len(), runs.len()),
        accuracy_median: col(runs.iter().map(|r| r.accuracy).collect()),
        assisted: share(onsets.len(), runs.len()),
        onset_tick_median: col(onsets.iter().map(|o| f64::from(o.0)).collect()),
        onset_moves_median: col(onsets.iter().map(|o| f64::from(o.1)).collect()),
        onset_intended: share(onsets.iter().filter(|o| o.2).count(), onsets.len()),
        parked: share(parked.len(), runs.len()),
        parked_distance_median: col(parked.iter().map(|p| p.0).collect()),
        parked_p_median: col(parked.iter().map(|p| p.1).collect()),
        parked_alpha_median: col(parked.iter().map(|p| p.2).collect()),
        stalled_of_unreached: share(
            unreached.iter().filter(|r| r.stalled).count(),
            unreached.len(),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::studies::arm::config::ArmConfig;

    #[test]
    fn the_observed_run_is_the_studys_run() {
        // The observer sees the run without changing it: the outcome of
        // every condition equals Study::run's on the same trial.
        let study = ArmStudy::mico(ArmConfig::default());
        let t = study
            .draw(Group::Task(Task::DifferentOrientations), 3)
            .unwrap();
        for c in study.conditions() {
            let mut ticks = 0u32;
            let observed = study.run_observed(&t, c, |_| ticks += 1).unwrap();
            let plain = study.run(&t, c, false).unwrap();
            assert_eq!(observed, plain, "{}", c.name());
            assert_eq!(ticks, plain.steps, "{}", c.name());
        }
    }

    #[test]
    fn parked_traces_stay_in_their_ranges() {
        // A parked trace is unreached, within the radius, and its p and
        // alpha (means of values in [0, 1]) lie in [0, 1].
        let study = ArmStudy::mico(ArmConfig::default());
        for i in 0..6 {
            let t = study
                .draw(Group::Task(Task::DifferentOrientations), i)
                .unwrap();
            for c in study.conditions() {
                let r = study.trace(&t, c).unwrap();
                if let Some((d, p, alpha)) = r.parked {
                    assert!(!r.reached);
                    assert!((0.0..PARK_RADIUS).contains(&d), "{d}");
                    assert!((0.0..=1.0).contains(&p) && (0.0..=1.0).contains(&alpha));
                }
            }
        }
        let rows = study.mechanism(Task::DifferentOrientations, 6).unwrap();
        assert_eq!(rows.len(), study.conditions().len());
        for r in &rows {
            // Parked runs are unreached runs.
            assert!(
                r.parked <= 1.0 - r.success + 1e-12,
                "{}",
                r.condition.name()
            );
            // The user alone is never assisted.
            if r.condition == Condition::Unassisted {
                assert_eq!(r.assisted, 0.0);
            }
        }
    }
}
