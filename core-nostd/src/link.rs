//! The control-loop link: the messages between the world (sensors and the
//! user's interface, or a simulator on a host) and a board running the
//! [`Controller`](crate::Controller) once per control period. Each message
//! travels as one [`frame`](crate::frame) (postcard, CRC-32, COBS).
//!
//! The exchange is strictly request and answer:
//!
//! | host sends | board answers |
//! |---|---|
//! | [`HostFrame::Start`]: robot, configuration, goals, modes, start state | [`BoardFrame::Started`] or [`BoardFrame::Error`] |
//! | [`HostFrame::Tick`]: the user's command and the robot's state | [`BoardFrame::Output`] or [`BoardFrame::Error`] |
//! | [`HostFrame::Report`] | [`BoardFrame::Report`] |
//! | [`HostFrame::Switch`]: the user pressed the mode button | [`BoardFrame::Switched`] or [`BoardFrame::Error`] |
//!
//! A frame that fails its CRC, does not decode, or carries values the
//! controller rejects is answered with [`BoardFrame::Error`] and changes
//! nothing on the board: the run continues from the same state when the
//! next good frame arrives.

use crate::trace::{TraceHeader, TraceState};
use crate::{Command, ConfigError, Real, TickError, TickOutput, frame::FrameError};
use serde::{Deserialize, Serialize};

/// What the world sends the board.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(bound = "R: Real")]
pub enum HostFrame<R: Real> {
    /// Build the controller this header describes (its `ticks` field is
    /// not used) and start a run; replaces any run in progress.
    Start(TraceHeader<R>),
    /// One control period's input.
    Tick {
        /// The user's command.
        user: Command<R>,
        /// The robot's state.
        state: TraceState<R>,
    },
    /// Ask for the loop's counters.
    Report,
    /// The user pressed the mode button
    /// ([`Controller::request_switch`](crate::Controller::request_switch)):
    /// the next mode, cyclically, between two ticks. Appended last, so the
    /// other variants keep their encodings.
    Switch,
}

/// What the board answers.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(bound = "R: Real")]
pub enum BoardFrame<R: Real> {
    /// The run of this id has started.
    Started {
        /// The header's id.
        id: u16,
    },
    /// The tick's output.
    Output(TickOutput<R>),
    /// The frame was rejected; nothing changed.
    Error(LinkError),
    /// The loop's counters.
    Report(LoopReport),
    /// The mode button was pressed; the run is now in this mode.
    Switched {
        /// The new mode's index.
        mode: u8,
    },
}

/// Why the board rejected a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum LinkError {
    /// The bytes are not a good frame.
    Frame(FrameError),
    /// The start frame describes a controller that cannot be built.
    Config(ConfigError),
    /// The controller rejected the tick's input.
    Tick(TickError),
    /// A tick arrived before any start frame.
    NotStarted,
}

impl core::fmt::Display for LinkError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Frame(e) => write!(f, "frame: {e}"),
            Self::Config(e) => write!(f, "start: {e}"),
            Self::Tick(e) => write!(f, "tick: {e}"),
            Self::NotStarted => f.write_str("a tick arrived before any start frame"),
        }
    }
}

impl core::error::Error for LinkError {}

/// A control loop's counters since reset.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct LoopReport {
    /// Control periods in which a tick ran.
    pub ticks: u32,
    /// Frames answered with an error.
    pub rejected: u32,
    /// Ticks whose answer went out after their period had ended.
    pub deadline_misses: u32,
    /// The most timer counts one tick's work took (from its input frame's
    /// last byte to its answer's last byte).
    pub worst_tick_counts: u32,
    /// Timer counts per second.
    pub timer_hz: u32,
    /// Timer counts per 1 000 000 instructions, measured at reset on a
    /// loop of known length (deterministic under an instruction-counting
    /// emulator; on hardware it also reflects wait states).
    pub counts_per_mega_instruction: u32,
    /// The deepest the stack has reached (bytes).
    pub stack_high_water: u32,
}

impl LoopReport {
    /// The worst tick in instructions (0 when uncalibrated).
    pub fn worst_tick_instructions(&self) -> u64 {
        if self.counts_per_mega_instruction == 0 {
            return 0;
        }
        u64::from(self.worst_tick_counts) * 1_000_000 / u64::from(self.counts_per_mega_instruction)
    }
}
