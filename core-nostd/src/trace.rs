//! Golden traces: a whole controller run, recorded as its inputs and outputs,
//! so another build of the core (another target, another compiler) can replay
//! it and prove it computes the same bits (SPEC §8).
//!
//! Wire format: a sequence of [`crate::frame`]s (COBS-framed postcard with a
//! CRC-32), each a [`TraceFrame`]. A trace is one [`TraceHeader`] frame, then
//! one [`TraceTick`] frame per tick (and a [`TraceSwitch`] frame where the
//! user pressed the mode button between two ticks), then one [`TraceEnd`]
//! frame. A corrupt
//! or truncated frame fails to decode or fails its check; the replayer
//! reports it and stops.

use crate::arm::{Arm, Joints, mico};
use crate::{
    Command, ConfigError, Controller, ControllerConfig, GoalSet, ModeSet, PointRobot, Pose,
    PoseError, Real, Space, TickError, TickOutput,
};

/// Which kinematics model a run used.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TraceRobot {
    /// A point robot in a space.
    Point(Space),
    /// The Kinova MICO ([`crate::arm::mico`]).
    Mico,
}

/// A robot state: a pose for a point robot, joint angles for the arm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound = "R: Real")]
pub enum TraceState<R: Real> {
    /// Point-robot pose.
    Pose(Pose<R>),
    /// MICO joint angles (rad).
    Joints([R; 6]),
}
use serde::{Deserialize, Serialize};

/// The start of one recorded run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(bound = "R: Real")]
pub struct TraceHeader<R: Real> {
    /// Identifies the run in reports.
    pub id: u16,
    /// The kinematics model.
    pub robot: TraceRobot,
    /// The controller's configuration.
    pub config: ControllerConfig<R>,
    /// Goals.
    pub goals: GoalSet<R>,
    /// Mode set.
    pub modes: ModeSet,
    /// Initial mode.
    pub initial_mode: u8,
    /// Start state.
    pub start: TraceState<R>,
    /// Ticks that follow.
    pub ticks: u16,
}

/// One recorded tick: the inputs and the output the recording build computed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(bound = "R: Real")]
pub struct TraceTick<R: Real> {
    /// The user's command.
    pub user: Command<R>,
    /// The robot state.
    pub state: TraceState<R>,
    /// What the controller returned.
    pub output: TickOutput<R>,
}

/// The end of the whole trace file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct TraceEnd {
    /// Number of runs in the file.
    pub runs: u16,
    /// Total ticks in the file.
    pub ticks: u32,
}

/// The user pressed the mode button between two ticks
/// ([`Controller::request_switch`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct TraceSwitch {
    /// The mode the recording build switched to.
    pub mode: u8,
}

/// A frame of a trace file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(bound = "R: Real")]
pub enum TraceFrame<R: Real> {
    /// Start of a run.
    Header(TraceHeader<R>),
    /// One tick of the current run.
    Tick(TraceTick<R>),
    /// End of the file.
    End(TraceEnd),
    /// A mode-button press in the current run. Appended last, so the other
    /// variants keep their encodings (traces without presses are unchanged).
    Switch(TraceSwitch),
}

/// The controller a [`TraceHeader`] (or a link's start frame) describes: a
/// point robot or the MICO arm, ticked on states of the matching kind. Every
/// replayer and control loop builds its controller through this one type, so
/// a header means the same controller everywhere.
#[derive(Debug, Clone)]
pub enum Running<R: Real> {
    /// Point robot.
    Point(Controller<R, PointRobot>),
    /// Kinova MICO.
    Arm(Controller<R, Arm<R, 6>>),
}

impl<R: Real> Running<R> {
    /// Builds the controller a trace header describes; a robot whose start
    /// state is of the other kind is [`ConfigError::Mismatch`].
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

    /// The controller's configuration.
    pub fn config(&self) -> &ControllerConfig<R> {
        match self {
            Running::Point(c) => c.config(),
            Running::Arm(c) => c.config(),
        }
    }

    /// One tick on a recorded state; a state of the wrong kind is rejected
    /// as [`PoseError::SpaceMismatch`] and changes nothing.
    pub fn tick(
        &mut self,
        user: &Command<R>,
        state: &TraceState<R>,
    ) -> Result<TickOutput<R>, TickError> {
        match (self, state) {
            (Running::Point(c), TraceState::Pose(x)) => c.tick(user, x),
            (Running::Arm(c), TraceState::Joints(q)) => c.tick(user, &Joints::from(*q)),
            _ => Err(TickError::State(PoseError::SpaceMismatch)),
        }
    }

    /// Sets the mode by hand; out of range is rejected and changes nothing.
    pub fn set_mode(&mut self, mode: usize) -> Result<(), crate::ModeError> {
        match self {
            Running::Point(c) => c.set_mode(mode),
            Running::Arm(c) => c.set_mode(mode),
        }
    }

    /// The user pressed the mode button: the next mode, cyclically
    /// ([`Controller::request_switch`]). Returns the new mode.
    pub fn request_switch(&mut self) -> usize {
        match self {
            Running::Point(c) => c.request_switch(),
            Running::Arm(c) => c.request_switch(),
        }
    }

    /// The current mode's index.
    pub fn mode(&self) -> usize {
        match self {
            Running::Point(c) => c.mode(),
            Running::Arm(c) => c.mode(),
        }
    }

    /// The current goal distribution.
    pub fn distribution(&self) -> &crate::GoalDistribution<R> {
        match self {
            Running::Point(c) => c.distribution(),
            Running::Arm(c) => c.distribution(),
        }
    }
}

/// The first field in which two tick outputs differ, comparing floats by
/// their bits and NaN as a class (NaN payloads differ between x86 and ARM).
pub fn first_difference<R: Real>(a: &TickOutput<R>, b: &TickOutput<R>) -> Option<&'static str> {
    let same = |x: R, y: R| (x.r_is_nan() && y.r_is_nan()) || x.to_bits64() == y.to_bits64();
    if !a
        .command
        .iter()
        .zip(b.command.iter())
        .all(|(&x, &y)| same(x, y))
    {
        return Some("command");
    }
    if a.mode != b.mode || a.mode_changed != b.mode_changed {
        return Some("mode");
    }
    if a.goal != b.goal {
        return Some("goal");
    }
    if !same(a.alpha, b.alpha) {
        return Some("alpha");
    }
    let (pa, pb) = (
        a.distribution.probabilities(),
        b.distribution.probabilities(),
    );
    if pa.len() != pb.len() || !pa.iter().zip(pb).all(|(&x, &y)| same(x, y)) {
        return Some("distribution");
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::{FrameError, decode_frame, encode_frame};

    fn encode(frame: &TraceFrame<f32>, out: &mut [u8]) -> usize {
        let mut plain = [0u8; 256];
        encode_frame(frame, &mut plain, out).unwrap().len()
    }

    #[test]
    fn frames_round_trip_and_corruption_is_caught() {
        let frame = TraceFrame::<f32>::End(TraceEnd { runs: 3, ticks: 99 });
        let mut buf = [0u8; 64];
        let n = encode(&frame, &mut buf);
        assert_eq!(buf[n - 1], 0, "COBS frames end in a zero byte");
        let mut copy = buf;
        assert_eq!(
            decode_frame::<TraceFrame<f32>>(&mut copy[..n]),
            Ok(frame.clone())
        );
        // Change one payload byte to another non-zero value: the frame still
        // decodes (COBS and postcard accept it) but the CRC rejects it.
        let mut flipped = buf;
        flipped[2] ^= 0x01;
        if flipped[2] == 0 {
            flipped[2] = 0x7f;
        }
        let r = decode_frame::<TraceFrame<f32>>(&mut flipped[..n]);
        assert!(
            matches!(r, Err(FrameError::Checksum) | Err(FrameError::Decode)),
            "{r:?}"
        );
        // Truncated: not a frame.
        let mut cut = buf;
        assert_eq!(
            decode_frame::<TraceFrame<f32>>(&mut cut[..n / 2]),
            Err(FrameError::Decode)
        );
    }

    #[test]
    fn nan_compares_as_a_class() {
        let d = crate::GoalDistribution::<f32>::uniform(2).unwrap();
        let out = |alpha: f32| TickOutput {
            command: Command::zeros(),
            mode: 0,
            mode_changed: false,
            goal: 0,
            alpha,
            distribution: d,
        };
        // Two NaNs with different payloads are the same; 0.0 and -0.0 are not.
        let a = out(f32::from_bits(0x7fc0_0000));
        let b = out(f32::from_bits(0x7fc0_0001));
        assert_eq!(first_difference(&a, &b), None);
        assert_eq!(first_difference(&out(0.0), &out(-0.0)), Some("alpha"));
    }
}
