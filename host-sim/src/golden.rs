//! Golden traces: short whole trials of both studies, run on the core in a
//! chosen precision and recorded as the core's inputs and outputs, for the
//! firmware to replay bit for bit.

use crate::arm_study::{ArmConfig, ArmTrial, Task};
use crate::config::{Preset, StudyConfig};
use crate::world::{SimulatedUser, TrialSetup};
use anyhow::{Context, Result, anyhow};
use intent_core::arm::{Joints, mico};
use intent_core::trace::{
    CheckedFrame, TraceEnd, TraceFrame, TraceHeader, TraceRobot, TraceState, TraceTick, crc32,
};
use intent_core::{
    Command, Controller, ControllerConfig, GoalSet, Kinematics, ModeSet, PointRobot, Pose, Real,
    SelectionScheme, Space,
};
use serde::{Serialize, de::DeserializeOwned};

/// Re-types a value through its serialised form (each number rounded to
/// nearest in the target precision), then re-validates it through the
/// type's own checks.
fn narrow<A: Serialize, B: DeserializeOwned>(x: &A) -> Result<B> {
    serde_json::from_value(serde_json::to_value(x)?).context("changing precision")
}

/// Every scheme a firmware may run: the study's four and the authors' ENT.
const SCHEMES: [SelectionScheme; 5] = [
    SelectionScheme::Greedy,
    SelectionScheme::Entropy,
    SelectionScheme::EntropyArgmax,
    SelectionScheme::Kl,
    SelectionScheme::Heuristic,
];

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
/// selection scheme) of the point-robot study and one run per selection
/// scheme of each arm task, each of `ticks` ticks, as COBS-framed,
/// CRC-checked postcard frames. Returns the bytes, runs and ticks.
pub fn record<R: Real>(ticks: u16, seed: u64) -> Result<(Vec<u8>, u16, u32)> {
    let mut w = Writer {
        out: Vec::new(),
        runs: 0,
        ticks: 0,
    };
    let mut config = StudyConfig::preset(Preset::Paper);
    config.seed = seed;
    for space in Space::ALL {
        for (ii, inference) in config.inference_schemes().into_iter().enumerate() {
            // One trial per (space, inference), so every scheme starts alike.
            let mut setup = TrialSetup::draw(&config, space, (ii * 7) as u32)?;
            setup.inference = inference;
            for scheme in SCHEMES {
                let cfg: ControllerConfig<R> =
                    narrow(&config.controller_config(inference, scheme))?;
                let goals: GoalSet<R> = narrow(&setup.goals)?;
                let start: Pose<R> = narrow(&setup.start)?;
                let robot = PointRobot { space };
                let mut user = SimulatedUser::new(config.world.user, setup.user_seed);
                let goal64 = setup.goals.poses()[setup.intended];
                let user_cmd =
                    |mode: intent_core::ControlMode, x: &Pose<R>| -> Result<Command<R>> {
                        let x64: Pose<f64> = narrow(x)?;
                        let d = x64.delta_to(&goal64).map_err(|e| anyhow!("{e}"))?;
                        Ok(user.command(mode, &d).map(R::lit))
                    };
                run::<R, PointRobot>(
                    &mut w,
                    TraceRobot::Point(space),
                    robot,
                    cfg,
                    goals,
                    setup.modes.clone(),
                    setup.initial_mode,
                    start,
                    TraceState::Pose,
                    ticks,
                    user_cmd,
                )?;
            }
        }
    }
    let arm_cfg = ArmConfig {
        seed,
        ..ArmConfig::default()
    };
    let arm64 = mico::<f64>();
    for task in Task::ALL {
        let t = ArmTrial::draw(&arm_cfg, &arm64, task, 0)?;
        for scheme in SCHEMES {
            let cfg: ControllerConfig<R> = narrow(&arm_cfg.controller(scheme))?;
            let goals: GoalSet<R> = narrow(&t.goals)?;
            let start: Joints<R, 6> = t.start.map(R::lit);
            let goal64 = t.goals.poses()[t.intended];
            let speed = arm_cfg.speed;
            let deadband = arm_cfg.deadband;
            // The user without idle time, so every tick carries a command.
            let user_cmd =
                |mode: intent_core::ControlMode, q: &Joints<R, 6>| -> Result<Command<R>> {
                    let q64: Joints<f64, 6> = q.map(|x| x.to_f64());
                    let d = arm64
                        .pose(&q64)
                        .delta_to(&goal64)
                        .map_err(|e| anyhow!("{e}"))?;
                    let mut u = Command::<R>::zeros();
                    for k in mode.dims() {
                        if d[k].abs() > deadband {
                            u[k] = R::lit(speed * d[k].signum());
                        }
                    }
                    Ok(u)
                };
            run::<R, intent_core::arm::Arm<R, 6>>(
                &mut w,
                TraceRobot::Mico,
                mico::<R>(),
                cfg,
                goals,
                ModeSet::singles(6).map_err(|e| anyhow!("{e}"))?,
                t.initial_mode,
                start,
                |q: Joints<R, 6>| {
                    let mut a = [R::zero(); 6];
                    a.copy_from_slice(q.as_slice());
                    TraceState::Joints(a)
                },
                ticks,
                user_cmd,
            )?;
        }
    }
    let (runs, total) = (w.runs, w.ticks);
    w.push::<R>(&TraceFrame::End(TraceEnd { runs, ticks: total }))?;
    Ok((w.out, runs, total))
}

/// Runs one controller for `ticks` ticks, the world integrating the blended
/// command with the same kinematics, and records every tick.
#[allow(clippy::too_many_arguments)]
fn run<R: Real, K: Kinematics<R> + Copy>(
    w: &mut Writer,
    robot: TraceRobot,
    kinematics: K,
    cfg: ControllerConfig<R>,
    goals: GoalSet<R>,
    modes: ModeSet,
    initial_mode: usize,
    start: K::State,
    to_state: impl Fn(K::State) -> TraceState<R>,
    ticks: u16,
    mut user: impl FnMut(intent_core::ControlMode, &K::State) -> Result<Command<R>>,
) -> Result<()> {
    let header = TraceHeader {
        id: w.runs,
        robot,
        config: cfg,
        goals: goals.clone(),
        modes: modes.clone(),
        initial_mode: initial_mode as u8,
        start: to_state(start),
        ticks,
    };
    w.push(&TraceFrame::Header(header))?;
    let mut c = Controller::new(kinematics, cfg, goals, modes.clone(), initial_mode, &start)
        .map_err(|e| anyhow!("{e}"))?;
    let mut x = start;
    for _ in 0..ticks {
        let mode = modes.get(c.mode()).unwrap_or(modes.modes()[0]);
        let u = user(mode, &x)?;
        let output = c.tick(&u, &x).map_err(|e| anyhow!("{e}"))?;
        w.push(&TraceFrame::Tick(TraceTick {
            user: u,
            state: to_state(x),
            output,
        }))?;
        x = kinematics.step(&x, &output.command, cfg.dt);
        w.ticks += 1;
    }
    w.runs += 1;
    Ok(())
}
