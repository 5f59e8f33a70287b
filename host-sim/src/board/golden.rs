//! Golden traces: whole trials of both studies, run on the core in a chosen
//! precision and recorded as the core's inputs and outputs, for the firmware
//! to replay bit for bit.

use crate::board::hil::{TraceModel, frame_bytes, header};
use crate::engine::Study;
use crate::engine::catalog::{Condition, Group, Task};
use crate::engine::episode::{Episode, narrow, narrow_episode, run_episode};
use crate::engine::user::{SimulatedUser, UserModel};
use crate::studies::arm::ArmStudy;
use crate::studies::arm::config::ArmConfig;
use crate::studies::point::PointStudy;
use crate::studies::point::config::{Preset, StudyConfig};
use anyhow::{Result, anyhow};
use intent_core::arm::{Arm, Joints, mico};
use intent_core::trace::{TraceEnd, TraceFrame, TraceSwitch, TraceTick};
use intent_core::{PointRobot, ProjectionCommands, Real, SelectionScheme, Space};

/// Every scheme a firmware may run, and the stall-aware ones the studies
/// run (SPEC §12).
const CONDITIONS: [Condition; 8] = [
    Condition::Scheme(SelectionScheme::Greedy),
    Condition::Scheme(SelectionScheme::Entropy),
    Condition::Scheme(SelectionScheme::EntropyArgmax),
    Condition::Scheme(SelectionScheme::Kl),
    Condition::Scheme(SelectionScheme::Heuristic),
    Condition::Scheme(SelectionScheme::Adaptive),
    Condition::StallAware(SelectionScheme::Greedy),
    Condition::StallAware(SelectionScheme::Adaptive),
];

struct Writer {
    out: Vec<u8>,
    runs: u16,
    ticks: u32,
    presses: u32,
}

impl Writer {
    fn push<R: Real>(&mut self, f: &TraceFrame<R>) -> Result<()> {
        self.out.extend(frame_bytes(f)?);
        Ok(())
    }
}

/// A recorded trace file and what it holds.
#[derive(Debug)]
pub struct Recording {
    /// The file's bytes.
    pub bytes: Vec<u8>,
    /// Runs.
    pub runs: u16,
    /// Ticks over all runs.
    pub ticks: u32,
    /// Mode-button presses over all runs.
    pub presses: u32,
}

/// Records, in precision `R`, whole trials (cut at `ticks` ticks when given)
/// of both studies, as COBS-framed, CRC-checked postcard frames:
///
/// * for every space and inference scheme, one trial under every selection
///   scheme, and under GRD-S and ADA-S (stall-aware);
/// * ENT, KL and ADA with the sampled-user projection in R2 and SE(3);
/// * every selection scheme, GRD-S and ADA-S on each arm task;
/// * KL, GRD-S and ADA-S with the vertex-switching user (the mode button)
///   in every space;
///
/// each run once with whole mode selections and, when `budget > 0`, once
/// more with selections sliced to `budget` projection steps per tick (the
/// firmware's control loop). Returns the bytes, runs and ticks.
pub fn record<R: Real>(ticks: Option<u16>, seed: u64, budget: u32) -> Result<Recording> {
    let mut w = Writer {
        out: Vec::new(),
        runs: 0,
        ticks: 0,
        presses: 0,
    };
    let budgets: &[u32] = if budget > 0 { &[0, budget] } else { &[0] };
    let mut config = StudyConfig::preset(Preset::Paper);
    config.seed = seed;
    if let Some(t) = ticks {
        config.world.steps = u32::from(t);
    }
    let points = PointStudy::new(config);
    for &budget in budgets {
        for space in Space::ALL {
            for (ii, inference) in points.config.inference_schemes().into_iter().enumerate() {
                // One trial per (space, inference), so every scheme starts alike.
                let mut setup = points.draw(Group::Space(space), (ii * 7) as u32)?;
                setup.inference = inference;
                for condition in CONDITIONS {
                    let mut ep64 = points.episode(&setup, condition);
                    ep64.config.selection_budget = budget;
                    let ep = narrow_episode::<R, _, _>(
                        &ep64,
                        PointRobot { space },
                        narrow(&setup.start)?,
                    )?;
                    let mut user =
                        SimulatedUser::new(points.config.world.user, None, setup.user_seed);
                    record_run(&mut w, &ep, &mut user)?;
                }
            }
        }
    }
    // The sampled-user projection, whose generator must give the same bits
    // on every target: the schemes that use it, in R2 and SE(3).
    let mut sampled = points.clone();
    sampled.config.controller.selection.projection = ProjectionCommands::SampledUser {
        kappa: 20.0,
        samples_per_goal: 5,
        horizon_steps: 40,
    };
    for space in [Space::R2, Space::Se3] {
        let setup = sampled.draw(Group::Space(space), 3)?;
        for scheme in [
            SelectionScheme::Entropy,
            SelectionScheme::Kl,
            SelectionScheme::Adaptive,
        ] {
            let ep64 = sampled.episode(&setup, Condition::Scheme(scheme));
            let ep = narrow_episode::<R, _, _>(&ep64, PointRobot { space }, narrow(&setup.start)?)?;
            let mut user = SimulatedUser::new(sampled.config.world.user, None, setup.user_seed);
            record_run(&mut w, &ep, &mut user)?;
        }
    }
    let mut arm_config = ArmConfig {
        seed,
        ..ArmConfig::default()
    };
    if let Some(t) = ticks {
        arm_config.steps = u32::from(t);
    }
    let arms = ArmStudy::mico(arm_config);
    for &budget in budgets {
        for task in Task::ALL {
            let t = arms.draw(Group::Task(task), 0)?;
            for condition in CONDITIONS {
                let mut ep64 = arms.episode(&t, condition)?;
                ep64.config.selection_budget = budget;
                let start: Joints<R, 6> = t.start.map(R::lit);
                let ep = narrow_episode::<R, Arm<R, 6>, _>(&ep64, mico::<R>(), start)?;
                // The user without idle time, so every tick carries a command.
                let mut user = SimulatedUser::new(arms.config.user, None, t.user_seed);
                record_run(&mut w, &ep, &mut user)?;
            }
        }
    }
    // Recorded last, so the runs above keep their ids.
    record_switching::<R>(&mut w, &points, budgets)?;
    let (runs, total) = (w.runs, w.ticks);
    w.push::<R>(&TraceFrame::End(TraceEnd { runs, ticks: total }))?;
    Ok(Recording {
        bytes: w.out,
        runs,
        ticks: total,
        presses: w.presses,
    })
}

/// The mode button (SPEC §12): KL, GRD-S and ADA-S with the
/// vertex-switching user, one trial per space, at each budget.
fn record_switching<R: Real>(w: &mut Writer, points: &PointStudy, budgets: &[u32]) -> Result<()> {
    // The paper user's speed (its step over one second).
    let switching = UserModel::VertexSwitching {
        speed: points.config.world.user.step(1.0),
    };
    for &budget in budgets {
        for space in Space::ALL {
            let setup = points.draw(Group::Space(space), 1)?;
            // KL stalls in finished modes, so its user presses most.
            for condition in [
                Condition::Scheme(SelectionScheme::Kl),
                Condition::StallAware(SelectionScheme::Greedy),
                Condition::StallAware(SelectionScheme::Adaptive),
            ] {
                let mut ep64 = points.episode(&setup, condition);
                ep64.config.selection_budget = budget;
                let ep =
                    narrow_episode::<R, _, _>(&ep64, PointRobot { space }, narrow(&setup.start)?)?;
                let mut user = SimulatedUser::new(switching, None, setup.user_seed);
                record_run(w, &ep, &mut user)?;
            }
        }
    }
    Ok(())
}

/// Only the mode-button runs of [`record`] (whole trials), as a complete
/// trace file: for tests that need presses without recording everything.
pub fn record_mode_button<R: Real>(seed: u64, budget: u32) -> Result<Recording> {
    let mut w = Writer {
        out: Vec::new(),
        runs: 0,
        ticks: 0,
        presses: 0,
    };
    let mut config = StudyConfig::preset(Preset::Paper);
    config.seed = seed;
    let points = PointStudy::new(config);
    let budgets: &[u32] = if budget > 0 { &[0, budget] } else { &[0] };
    record_switching::<R>(&mut w, &points, budgets)?;
    let (runs, total) = (w.runs, w.ticks);
    w.push::<R>(&TraceFrame::End(TraceEnd { runs, ticks: total }))?;
    Ok(Recording {
        bytes: w.out,
        runs,
        ticks: total,
        presses: w.presses,
    })
}

/// Runs one episode through the studies' loop and records its header and
/// every tick.
fn record_run<R: Real, K: TraceModel<R> + Clone>(
    w: &mut Writer,
    ep: &Episode<R, K>,
    user: &mut SimulatedUser,
) -> Result<()> {
    let mut ticks = Vec::new();
    let mut presses = 0u32;
    run_episode(ep, user, false, |t| {
        if let Some(mode) = t.pressed {
            presses += 1;
            ticks.push(TraceFrame::Switch(TraceSwitch { mode }));
        }
        ticks.push(TraceFrame::Tick(TraceTick {
            user: *t.user,
            state: K::trace_state(t.state),
            output: *t.output,
        }));
    })?;
    let n_ticks = ticks.len() - presses as usize;
    let n = u16::try_from(n_ticks).map_err(|_| anyhow!("run too long for a trace"))?;
    w.push(&TraceFrame::Header(header(w.runs, ep, n)))?;
    for t in &ticks {
        w.push(t)?;
    }
    w.ticks += n_ticks as u32;
    w.presses += presses;
    w.runs += 1;
    Ok(())
}
