//! The cases of the deterministic benchmark: one mode selection per scheme
//! and space, and one whole study trial per condition and group, each run
//! by [`measure`] alone so that `valgrind --tool=callgrind
//! --toggle-collect='*instructions::measure*'` counts its instructions and
//! nothing else (no start-up, no set-up, no output). `scripts/instructions`
//! runs every case and compares the counts with the committed baseline.

use crate::engine::Study;
use crate::engine::catalog::{Condition, Group};
use crate::studies::arm::ArmStudy;
use crate::studies::arm::config::ArmConfig;
use crate::studies::point::PointStudy;
use crate::studies::point::config::{Preset, StudyConfig};
use anyhow::{Result, anyhow};
use intent_core::selection::{SelectionContext, SelectionJob};
use intent_core::{
    GoalDistribution, Inference, MAX_DIMS, MAX_GOALS, PointRobot, SelectionScheme, Space,
};
use std::hint::black_box;

/// One case: what it runs, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Case {
    /// One mode selection from trial 0's start, with the paper's DNF and a
    /// uniform goal distribution.
    Selection(Space, SelectionScheme),
    /// Trial 0 of a point-robot space under one condition.
    PointTrial(Space, Condition),
    /// Trial 0 of an arm task (its index among the arm study's groups).
    ArmTrial(usize, Condition),
}

fn scheme_key(s: SelectionScheme) -> String {
    s.abbreviation().to_ascii_lowercase()
}

impl Case {
    /// Every case, in the baseline file's order.
    pub fn all() -> Vec<Case> {
        let mut cases = Vec::new();
        for space in Space::ALL {
            for scheme in SelectionScheme::ALL {
                cases.push(Case::Selection(space, scheme));
            }
        }
        let point = PointStudy::new(StudyConfig::preset(Preset::Paper));
        for space in Space::ALL {
            for c in point.conditions() {
                cases.push(Case::PointTrial(space, c));
            }
        }
        let arm = ArmStudy::mico(ArmConfig::default());
        for (task, _) in arm.groups().iter().enumerate() {
            for c in arm.conditions() {
                cases.push(Case::ArmTrial(task, c));
            }
        }
        cases
    }

    /// Its name: `select/SPACE/SCHEME`, `trial/SPACE/CONDITION` or
    /// `arm/TASK/CONDITION`.
    pub fn name(&self) -> String {
        let cond = |c: &Condition| c.name().to_ascii_lowercase();
        match self {
            Case::Selection(space, s) => format!("select/{space}/{}", scheme_key(*s)),
            Case::PointTrial(space, c) => format!("trial/{space}/{}", cond(c)),
            Case::ArmTrial(task, c) => format!("arm/{task}/{}", cond(c)),
        }
    }

    /// The case called `name`.
    pub fn parse(name: &str) -> Result<Case> {
        Case::all()
            .into_iter()
            .find(|c| c.name() == name)
            .ok_or_else(|| {
                anyhow!("no benchmark case `{name}` (see `host-sim instructions --list`)")
            })
    }
}

/// Sets the case up, then runs it inside [`measure`]: trial cases run
/// trials `0..trials` (the baseline's cases run trial 0 alone), selection
/// cases one selection.
pub fn run(case: Case, trials: u32) -> Result<()> {
    match case {
        Case::Selection(space, scheme) => {
            let study = PointStudy::new(StudyConfig::preset(Preset::Paper));
            let setup = study.draw(Group::Space(space), 0)?;
            let inference = Inference::paper_dnf();
            let config = study
                .config
                .controller_config(inference, Condition::Scheme(scheme));
            let p = GoalDistribution::uniform(setup.goals.len())?;
            let ctx = SelectionContext {
                kinematics: &PointRobot { space },
                goals: &setup.goals,
                inference: &inference,
                dt: config.dt,
                params: &config.selection,
                modes: &setup.modes,
                greedy_scale: &[[1.0; MAX_DIMS]; MAX_GOALS],
                weights: None,
            };
            let job = SelectionJob::new(scheme, p, setup.start, setup.initial_mode, 7);
            measure(|| {
                let mut job = job;
                while job.run(&ctx, u32::MAX).is_none() {}
                Ok(())
            })
        }
        Case::PointTrial(space, c) => {
            let study = PointStudy::new(StudyConfig::preset(Preset::Paper));
            let setups = (0..trials)
                .map(|i| study.draw(Group::Space(space), i))
                .collect::<Result<Vec<_>>>()?;
            measure(|| {
                setups
                    .iter()
                    .try_for_each(|t| study.run(t, c, false).map(|_| ()))
            })
        }
        Case::ArmTrial(task, c) => {
            let study = ArmStudy::mico(ArmConfig::default());
            let group = *study
                .groups()
                .get(task)
                .ok_or_else(|| anyhow!("no arm task {task}"))?;
            let setups = (0..trials)
                .map(|i| study.draw(group, i))
                .collect::<Result<Vec<_>>>()?;
            measure(|| {
                setups
                    .iter()
                    .try_for_each(|t| study.run(t, c, false).map(|_| ()))
            })
        }
    }
}

/// The measured region: callgrind collects from entry to return.
#[inline(never)]
pub fn measure(f: impl FnOnce() -> Result<()>) -> Result<()> {
    black_box(f())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_parse_back() {
        let all = Case::all();
        // 4 spaces x 6 schemes; 4 spaces x 7 conditions (the 5 schemes,
        // GRD-S, ADA-S); 2 tasks x 8 (the same and the user alone).
        assert_eq!(all.len(), 24 + 28 + 16);
        for c in &all {
            assert_eq!(Case::parse(&c.name()).unwrap(), *c);
        }
        assert!(Case::parse("select/r9/grd").is_err());
    }
}
