//! Golden traces: short whole trials of both studies, run on the core in a
//! chosen precision and recorded as the core's inputs and outputs, for the
//! firmware to replay bit for bit.

use crate::arm::{ArmConfig, ArmStudy};
use crate::catalog::{Condition, Group, Task};
use crate::config::{Preset, StudyConfig};
use crate::engine::Study;
use crate::episode::{Episode, narrow, narrow_episode, run_episode};
use crate::point::PointStudy;
use crate::user::SimulatedUser;
use anyhow::{Result, anyhow};
use intent_core::arm::{Arm, Joints, mico};
use intent_core::trace::{
    CheckedFrame, TraceEnd, TraceFrame, TraceHeader, TraceRobot, TraceState, TraceTick, crc32,
};
use intent_core::{Kinematics, PointRobot, ProjectionCommands, Real, SelectionScheme, Space};

/// Every scheme a firmware may run.
const SCHEMES: [SelectionScheme; 6] = SelectionScheme::ALL;

struct Writer {
    out: Vec<u8>,
    runs: u16,
    ticks: u32,
}

impl Writer {
    fn push<R: Real>(&mut self, f: &TraceFrame<R>) -> Result<()> {
        let plain = postcard::to_allocvec(f).map_err(|e| anyhow!("postcard: {e}"))?;
        let checked = CheckedFrame {
            frame: f.clone(),
            crc: crc32(&plain),
        };
        self.out
            .extend(postcard::to_allocvec_cobs(&checked).map_err(|e| anyhow!("postcard: {e}"))?);
        Ok(())
    }
}

/// Records, in precision `R`, one run per (space, inference scheme,
/// selection scheme) of the point-robot study, ENT, KL and ADA with the
/// sampled-user projection in R2 and SE(3), and one run per selection
/// scheme of each arm task, each of at most `ticks` ticks (a run that
/// reaches its goal ends sooner), as COBS-framed, CRC-checked postcard
/// frames. Returns the bytes, runs and ticks.
pub fn record<R: Real>(ticks: u16, seed: u64) -> Result<(Vec<u8>, u16, u32)> {
    let mut w = Writer {
        out: Vec::new(),
        runs: 0,
        ticks: 0,
    };
    let mut config = StudyConfig::preset(Preset::Paper);
    config.seed = seed;
    config.world.steps = u32::from(ticks);
    let points = PointStudy { config };
    for space in Space::ALL {
        for (ii, inference) in points.config.inference_schemes().into_iter().enumerate() {
            // One trial per (space, inference), so every scheme starts alike.
            let mut setup = points.draw(Group::Space(space), (ii * 7) as u32)?;
            setup.inference = inference;
            for scheme in SCHEMES {
                let ep64 = points.episode(&setup, Condition::Scheme(scheme));
                let ep =
                    narrow_episode::<R, _, _>(&ep64, PointRobot { space }, narrow(&setup.start)?)?;
                let mut user = SimulatedUser::new(points.config.world.user, None, setup.user_seed);
                record_run(&mut w, TraceRobot::Point(space), &ep, &mut user, |x| {
                    TraceState::Pose(*x)
                })?;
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
            record_run(&mut w, TraceRobot::Point(space), &ep, &mut user, |x| {
                TraceState::Pose(*x)
            })?;
        }
    }
    let arms = ArmStudy::mico(ArmConfig {
        seed,
        steps: u32::from(ticks),
        ..ArmConfig::default()
    });
    for task in Task::ALL {
        let t = arms.draw(Group::Task(task), 0)?;
        for scheme in SCHEMES {
            let ep64 = arms.episode(&t, Condition::Scheme(scheme))?;
            let start: Joints<R, 6> = t.start.map(R::lit);
            let ep = narrow_episode::<R, Arm<R, 6>, _>(&ep64, mico::<R>(), start)?;
            // The user without idle time, so every tick carries a command.
            let mut user = SimulatedUser::new(arms.config.user, None, t.user_seed);
            record_run(&mut w, TraceRobot::Mico, &ep, &mut user, |q| {
                let mut a = [R::zero(); 6];
                a.copy_from_slice(q.as_slice());
                TraceState::Joints(a)
            })?;
        }
    }
    let (runs, total) = (w.runs, w.ticks);
    w.push::<R>(&TraceFrame::End(TraceEnd { runs, ticks: total }))?;
    Ok((w.out, runs, total))
}

/// Runs one episode through the studies' loop and records its header and
/// every tick.
fn record_run<R: Real, K: Kinematics<R> + Clone>(
    w: &mut Writer,
    robot: TraceRobot,
    ep: &Episode<R, K>,
    user: &mut SimulatedUser,
    to_state: impl Fn(&K::State) -> TraceState<R>,
) -> Result<()> {
    let mut ticks = Vec::new();
    run_episode(ep, user, false, |t| {
        ticks.push(TraceFrame::Tick(TraceTick {
            user: *t.user,
            state: to_state(t.state),
            output: *t.output,
        }));
    })?;
    let header = TraceHeader {
        id: w.runs,
        robot,
        config: ep.config,
        goals: ep.goals.clone(),
        modes: ep.modes.clone(),
        initial_mode: ep.initial_mode as u8,
        start: to_state(&ep.start),
        ticks: u16::try_from(ticks.len()).map_err(|_| anyhow!("run too long for a trace"))?,
    };
    w.push(&TraceFrame::Header(header))?;
    for t in &ticks {
        w.push(t)?;
    }
    w.ticks += ticks.len() as u32;
    w.runs += 1;
    Ok(())
}
