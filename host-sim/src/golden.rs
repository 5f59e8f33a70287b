//! Golden traces: short whole trials of the point-robot study, run on the
//! core in f32 (the MCU's type) and recorded as the core's inputs and
//! outputs, for the firmware to replay bit for bit.

use crate::config::{Preset, StudyConfig};
use crate::world::{SimulatedUser, TrialSetup};
use anyhow::{Context, Result, anyhow};
use intent_core::trace::{CheckedFrame, TraceEnd, TraceFrame, TraceHeader, TraceTick, crc32};
use intent_core::{
    Controller, ControllerConfig, GoalSet, PointRobot, Pose, SelectionScheme, Space,
};
use serde::{Serialize, de::DeserializeOwned};

/// Re-types an f64 value as f32 through its serialised form (each number
/// rounded to nearest), then re-validates it through the type's own checks.
fn narrow<A: Serialize, B: DeserializeOwned>(x: &A) -> Result<B> {
    serde_json::from_value(serde_json::to_value(x)?).context("narrowing to f32")
}

/// Every scheme a firmware may run, the study's four and the authors' ENT.
const SCHEMES: [SelectionScheme; 5] = [
    SelectionScheme::Greedy,
    SelectionScheme::Entropy,
    SelectionScheme::EntropyArgmax,
    SelectionScheme::Kl,
    SelectionScheme::Heuristic,
];

/// Records one run per (space, inference scheme, selection scheme), each of
/// `ticks` ticks, as COBS-framed postcard frames.
pub fn record(ticks: u16, seed: u64) -> Result<(Vec<u8>, u16, u32)> {
    let mut config = StudyConfig::preset(Preset::Paper);
    config.seed = seed;
    let mut out = Vec::new();
    let mut push = |f: &TraceFrame<f32>| -> Result<()> {
        let plain = postcard::to_allocvec(f).map_err(|e| anyhow!("postcard: {e}"))?;
        let checked = CheckedFrame {
            frame: f.clone(),
            crc: crc32(&plain),
        };
        out.extend(postcard::to_allocvec_cobs(&checked).map_err(|e| anyhow!("postcard: {e}"))?);
        Ok(())
    };
    let (mut runs, mut total) = (0u16, 0u32);
    for space in Space::ALL {
        for (ii, inference) in config.inference_schemes().into_iter().enumerate() {
            // One trial per (space, inference), so every scheme starts alike.
            let mut setup = TrialSetup::draw(&config, space, (ii * 7) as u32)?;
            setup.inference = inference;
            for scheme in SCHEMES {
                let cfg64 = config.controller_config(inference, scheme);
                let cfg: ControllerConfig<f32> = narrow(&cfg64)?;
                let goals: GoalSet<f32> = narrow(&setup.goals)?;
                let start: Pose<f32> = narrow(&setup.start)?;
                let header = TraceHeader {
                    id: runs,
                    space,
                    config: cfg,
                    goals: goals.clone(),
                    modes: setup.modes.clone(),
                    initial_mode: setup.initial_mode as u8,
                    start,
                    ticks,
                };
                push(&TraceFrame::Header(header))?;
                let mut c = Controller::new(
                    PointRobot { space },
                    cfg,
                    goals.clone(),
                    setup.modes.clone(),
                    setup.initial_mode,
                    &start,
                )
                .map_err(|e| anyhow!("{e}"))?;
                let mut user = SimulatedUser::new(config.world.user, setup.user_seed);
                let mut x = start;
                let goal = goals.poses()[setup.intended];
                for _ in 0..ticks {
                    // The world runs in f64; only the core's inputs are f32.
                    let to_goal64: Pose<f64> = narrow(&x)?;
                    let goal64: Pose<f64> = narrow(&goal)?;
                    let d = to_goal64.delta_to(&goal64).map_err(|e| anyhow!("{e}"))?;
                    let mode = setup.modes.get(c.mode()).unwrap_or(setup.modes.modes()[0]);
                    let u64c = user.command(mode, &d);
                    let u = u64c.map(|v| v as f32);
                    let output = c.tick(&u, &x).map_err(|e| anyhow!("{e}"))?;
                    push(&TraceFrame::Tick(TraceTick {
                        user: u,
                        state: x,
                        output,
                    }))?;
                    x = x.step(&output.command, cfg.dt);
                    total += 1;
                }
                runs += 1;
            }
        }
    }
    push(&TraceFrame::End(TraceEnd { runs, ticks: total }))?;
    Ok((out, runs, total))
}
