//! Replays a golden trace through this build of the core and checks every
//! output bit for bit. `no_std`, no heap: the same code runs on the MCU and
//! on the host.

#![no_std]
#![forbid(unsafe_code)]

use intent_core::arm::{Arm, Joints, mico};
use intent_core::trace::{
    TraceFrame, TraceHeader, TraceRobot, TraceState, decode_frame, first_difference,
};
use intent_core::{ConfigError, Controller, PointRobot, Real, TickError, TickOutput};

/// The controllers a firmware may run: a point robot or the MICO arm.
#[derive(Debug)]
pub enum Running<R: Real> {
    /// Point robot.
    Point(Controller<R, PointRobot>),
    /// Kinova MICO.
    Arm(Controller<R, Arm<R, 6>>),
}

impl<R: Real> Running<R> {
    /// Builds the controller a trace header describes.
    pub fn new(h: TraceHeader<R>) -> Result<Self, ConfigError> {
        let mode = usize::from(h.initial_mode);
        match (h.robot, h.start) {
            (TraceRobot::Point(space), TraceState::Pose(start)) => Controller::new(
                PointRobot { space },
                h.config,
                h.goals,
                h.modes,
                mode,
                &start,
            )
            .map(Running::Point),
            (TraceRobot::Mico, TraceState::Joints(q)) => {
                Controller::new(mico(), h.config, h.goals, h.modes, mode, &Joints::from(q))
                    .map(Running::Arm)
            }
            _ => Err(ConfigError::Mismatch),
        }
    }

    /// One tick on a recorded state; a state of the wrong kind is rejected.
    pub fn tick(
        &mut self,
        user: &intent_core::Command<R>,
        state: &TraceState<R>,
    ) -> Result<TickOutput<R>, TickError> {
        match (self, state) {
            (Running::Point(c), TraceState::Pose(x)) => c.tick(user, x),
            (Running::Arm(c), TraceState::Joints(q)) => c.tick(user, &Joints::from(*q)),
            _ => Err(TickError::State(intent_core::PoseError::SpaceMismatch)),
        }
    }
}

/// How a replay ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Every tick matched.
    Pass {
        /// Runs replayed.
        runs: u16,
        /// Ticks compared.
        ticks: u32,
    },
    /// A tick's output differed.
    Mismatch {
        /// Run id.
        run: u16,
        /// Tick within the run.
        tick: u32,
        /// First differing field.
        field: &'static str,
    },
    /// The trace could not be decoded, or a run could not be rebuilt.
    Corrupt {
        /// Byte offset of the bad frame.
        offset: usize,
    },
    /// The tick was rejected by this build but accepted by the recorder.
    Rejected {
        /// Run id.
        run: u16,
        /// Tick within the run.
        tick: u32,
    },
}

/// Decodes and replays every run in `trace`. `scratch` holds one frame
/// twice over (COBS decoding in place, then the re-encoding its CRC is
/// checked on); 2048 bytes are enough for every frame of the golden traces
/// (the largest, an f64 arm header with five goals, is under 1 KiB).
pub fn replay<R: Real>(trace: &[u8], scratch: &mut [u8]) -> Verdict {
    let mut offset = 0;
    let mut controller: Option<(u16, Running<R>)> = None;
    let mut tick_in_run = 0u32;
    let mut ticks = 0u32;
    let mut runs = 0u16;
    while offset < trace.len() {
        let Some(len) = trace[offset..].iter().position(|&b| b == 0) else {
            return Verdict::Corrupt { offset };
        };
        let frame = &trace[offset..offset + len + 1];
        let half = scratch.len() / 2;
        let (buf, check) = scratch.split_at_mut(half);
        let Some(buf) = buf.get_mut(..frame.len()) else {
            return Verdict::Corrupt { offset };
        };
        buf.copy_from_slice(frame);
        let Ok(decoded) = decode_frame::<R>(buf, check) else {
            return Verdict::Corrupt { offset };
        };
        match decoded {
            TraceFrame::Header(h) => {
                let id = h.id;
                let Ok(c) = Running::new(h) else {
                    return Verdict::Corrupt { offset };
                };
                controller = Some((id, c));
                tick_in_run = 0;
                runs += 1;
            }
            TraceFrame::Tick(t) => {
                let Some((id, c)) = controller.as_mut() else {
                    return Verdict::Corrupt { offset };
                };
                let Ok(out) = c.tick(&t.user, &t.state) else {
                    return Verdict::Rejected {
                        run: *id,
                        tick: tick_in_run,
                    };
                };
                if let Some(field) = first_difference(&out, &t.output) {
                    return Verdict::Mismatch {
                        run: *id,
                        tick: tick_in_run,
                        field,
                    };
                }
                tick_in_run += 1;
                ticks += 1;
            }
            TraceFrame::End(e) => {
                if e.runs != runs || e.ticks != ticks {
                    return Verdict::Corrupt { offset };
                }
                return Verdict::Pass { runs, ticks };
            }
        }
        offset += len + 1;
    }
    // No end frame: truncated.
    Verdict::Corrupt { offset }
}

/// A controller, the robot state and the user's command of the budget run.
pub type BudgetRun = (
    Controller<f32, PointRobot>,
    intent_core::Pose<f32>,
    intent_core::Command<f32>,
);

/// The budget scenario of the firmware's timing run: 8 goals in SE(3), six
/// one-dimension modes, the DNF, and mode selection on every tick, so that
/// every tick pays for a full selection with `scheme` (or, with a non-zero
/// `selection_budget`, for at most that many projection steps of one). Returns the
/// controller, the robot state and the user's command.
pub fn budget_scenario(
    scheme: intent_core::SelectionScheme,
    selection_budget: u32,
) -> Result<BudgetRun, ConfigError> {
    use intent_core::rotation::exp_so3;
    use intent_core::{ControllerConfig, GoalSet, Inference, ModeSet, Pose, Space};
    use nalgebra::Vector3;
    let mut goals = [Pose::origin(Space::Se3); 8];
    for (i, g) in goals.iter_mut().enumerate() {
        let a = i as f32 * core::f32::consts::FRAC_PI_4;
        *g = Pose::Se3 {
            position: Vector3::new(0.4 * libm::cosf(a), 0.4 * libm::sinf(a), 0.05 * i as f32),
            rotation: exp_so3(&Vector3::new(0.3 * libm::sinf(a), 0.2, 0.4 * libm::cosf(a))),
        };
    }
    let goals = GoalSet::new(&goals).map_err(ConfigError::Pose)?;
    let modes = ModeSet::singles(6).map_err(ConfigError::Mode)?;
    let mut cfg = ControllerConfig::paper(Inference::paper_dnf(), scheme);
    cfg.select_every = 1;
    cfg.selection_budget = selection_budget;
    let start = Pose::Se3 {
        position: Vector3::new(0.05, -0.02, 0.1),
        rotation: exp_so3(&Vector3::new(0.1, -0.2, 0.05)),
    };
    let c = Controller::new(
        PointRobot { space: Space::Se3 },
        cfg,
        goals,
        modes,
        0,
        &start,
    )?;
    let mut u = intent_core::Command::zeros();
    u[0] = 0.2;
    Ok((c, start, u))
}
