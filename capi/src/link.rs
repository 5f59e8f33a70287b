//! The control-loop link's frames and the golden traces' frames, encoded
//! and decoded by the core's own code (postcard, CRC-32, COBS; written down
//! in `docs/link-protocol.md`), so a C program speaks the protocol without
//! reimplementing it.

#![allow(unsafe_code)]

use crate::INTENT_MAX_DIMS;
use crate::edge::{bytes_mut, input, output, write};
use crate::status::IntentStatus;
use crate::types::{IntentLoopReport, IntentOutput, IntentStart, IntentState};
use intent_core::frame::{decode_frame, encode_frame};
use intent_core::link::{BoardFrame, HostFrame, LinkError};
use intent_core::trace::{TraceEnd, TraceFrame, TraceSwitch, TraceTick};
use intent_core::{Command, MAX_DIMS, Real};
use serde::Serialize;

/// Kinds of the host's requests (`IntentHostMessage::kind`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntentHostKind {
    /// Start a run (`start`).
    Start = 0,
    /// One control period's input (`user`, `state`).
    Tick = 1,
    /// Ask for the loop's counters.
    Report = 2,
    /// The user pressed the mode button (the next mode, cyclically).
    Switch = 3,
}

/// Kinds of the board's answers (`IntentBoardMessage::kind`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntentBoardKind {
    /// The run `id` has started.
    Started = 0,
    /// A tick's output (`output`).
    Output = 1,
    /// The frame was rejected (`error`, an `IntentStatus`); nothing changed.
    Error = 2,
    /// The loop's counters (`report`).
    Report = 3,
    /// The mode button was pressed; the run is now in mode `mode`.
    Switched = 4,
}

/// Kinds of golden-trace frames (`IntentTraceMessage::kind`).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IntentTraceKind {
    /// The start of a run (`header`).
    Header = 0,
    /// One tick: its inputs (`user`, `state`) and the recorded `output`.
    Tick = 1,
    /// The end of the file (`runs`, `total_ticks`).
    End = 2,
    /// A mode-button press between two ticks: the recording build's new
    /// mode (`mode`).
    Switch = 3,
}

/// A request from the world (the host) to the board.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntentHostMessage<R> {
    /// An `IntentHostKind` value.
    pub kind: u32,
    /// `START`: the run.
    pub start: IntentStart<R>,
    /// `TICK`: the user's command, one value per dimension (zero beyond the
    /// robot's).
    pub user: [R; INTENT_MAX_DIMS],
    /// `TICK`: the robot's state.
    pub state: IntentState<R>,
}

/// An answer from the board.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntentBoardMessage<R> {
    /// An `IntentBoardKind` value.
    pub kind: u32,
    /// `STARTED`: the run's id.
    pub id: u16,
    /// `OUTPUT`: the tick's output.
    pub output: IntentOutput<R>,
    /// `ERROR`: why the frame was rejected, an `IntentStatus` value (a
    /// frame, build, tick or link status).
    pub error: u32,
    /// `REPORT`: the counters.
    pub report: IntentLoopReport,
    /// `SWITCHED`: the new mode's index.
    pub mode: u8,
}

/// A golden-trace frame.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntentTraceMessage<R> {
    /// An `IntentTraceKind` value.
    pub kind: u32,
    /// `HEADER`: the run.
    pub header: IntentStart<R>,
    /// `TICK`: the user's command.
    pub user: [R; INTENT_MAX_DIMS],
    /// `TICK`: the robot's state.
    pub state: IntentState<R>,
    /// `TICK`: the output the recording build computed.
    pub output: IntentOutput<R>,
    /// `END`: runs in the file.
    pub runs: u16,
    /// `END`: ticks in the file.
    pub total_ticks: u32,
    /// `SWITCH`: the mode the recording build switched to.
    pub mode: u8,
}

/// The largest plain (pre-COBS) encoding of a host request: an f64 MICO
/// start is about 900 bytes.
const HOST_SCRATCH: usize = 1024;
/// The largest plain encoding of a board answer: an f64 output with eight
/// goals is about 130 bytes.
const BOARD_SCRATCH: usize = 256;
/// A frame of `n` plain bytes and its CRC: COBS adds a byte per 254 and
/// the terminating zero.
const fn frame_room(n: usize) -> usize {
    n + 5 + n / 254 + 2
}

fn status(r: Result<(), IntentStatus>) -> IntentStatus {
    r.err().unwrap_or(IntentStatus::Ok)
}

/// A start of zeros (and the default configuration): what the unused
/// parts of a decoded message hold.
fn zero_start<R: Real>() -> IntentStart<R> {
    let pose = crate::types::IntentPose {
        space: 0,
        position: [R::zero(); 3],
        heading: R::zero(),
        rotation: [[R::zero(); 3]; 3],
    };
    IntentStart {
        id: 0,
        robot: 0,
        config: crate::types::IntentConfig::paper(),
        n_goals: 0,
        goals: [pose; crate::INTENT_MAX_GOALS],
        n_dims: 0,
        n_modes: 0,
        modes: [0; crate::INTENT_MAX_MODES],
        initial_mode: 0,
        start: IntentState {
            kind: 0,
            pose,
            joints: [R::zero(); 6],
        },
        ticks: 0,
    }
}

fn zero_output<R: Real>() -> IntentOutput<R> {
    IntentOutput {
        command: [R::zero(); MAX_DIMS],
        mode: 0,
        mode_changed: 0,
        goal: 0,
        n_goals: 0,
        alpha: R::zero(),
        distribution: [R::zero(); crate::INTENT_MAX_GOALS],
    }
}

fn zero_state<R: Real>() -> IntentState<R> {
    IntentState::from_core(&intent_core::trace::TraceState::Pose(
        intent_core::Pose::origin(intent_core::Space::R2),
    ))
}

/// Encodes `message` into the caller's buffer; the frame's length goes to
/// `written`. The frame is built aside and copied only when it fits, so a
/// refused call writes nothing.
///
/// # Safety
/// `out` must point to `capacity` writable bytes; `written` to a `size_t`.
unsafe fn encode<T: Serialize, const SCRATCH: usize, const FRAME: usize>(
    message: &T,
    out: *mut u8,
    capacity: usize,
    written: *mut usize,
) -> Result<(), IntentStatus> {
    let written = output(written)?;
    let mut scratch = [0u8; SCRATCH];
    let mut frame = [0u8; FRAME];
    let frame =
        encode_frame(message, &mut scratch, &mut frame).map_err(|_| IntentStatus::FrameTooLarge)?;
    if frame.len() > capacity {
        return Err(IntentStatus::BufferTooSmall);
    }
    // SAFETY: the caller's contract.
    let buffer = unsafe { bytes_mut(out, capacity)? };
    buffer[..frame.len()].copy_from_slice(frame);
    // SAFETY: checked by `output`; the caller's contract.
    unsafe { write(written, frame.len()) };
    Ok(())
}

/// Encodes a host request.
///
/// # Safety
/// The contract of the exported function.
pub unsafe fn encode_host<R: Real>(
    m: *const IntentHostMessage<R>,
    out: *mut u8,
    capacity: usize,
    written: *mut usize,
) -> IntentStatus {
    status((|| {
        // SAFETY: the caller's contract.
        let m = unsafe { input(m)? };
        let frame = match m.kind {
            0 => HostFrame::Start(m.start.core_value()?),
            1 => HostFrame::Tick {
                user: Command::from_column_slice(&m.user),
                state: m.state.core_value()?,
            },
            2 => HostFrame::Report,
            3 => HostFrame::Switch,
            _ => return Err(IntentStatus::BadEnum),
        };
        // SAFETY: the caller's contract.
        unsafe {
            encode::<_, HOST_SCRATCH, { frame_room(HOST_SCRATCH) }>(&frame, out, capacity, written)
        }
    })())
}

/// Decodes a host request in place.
///
/// # Safety
/// The contract of the exported function.
pub unsafe fn decode_host<R: Real>(
    frame: *mut u8,
    len: usize,
    out: *mut IntentHostMessage<R>,
) -> IntentStatus {
    status((|| {
        let out = output(out)?;
        // SAFETY: the caller's contract.
        let bytes = unsafe { bytes_mut(frame, len)? };
        let mut m = IntentHostMessage {
            kind: IntentHostKind::Report as u32,
            start: zero_start(),
            user: [R::zero(); MAX_DIMS],
            state: zero_state(),
        };
        match decode_frame::<HostFrame<R>>(bytes)? {
            HostFrame::Start(h) => {
                m.kind = IntentHostKind::Start as u32;
                m.start = IntentStart::from_core(&h);
            }
            HostFrame::Tick { user, state } => {
                m.kind = IntentHostKind::Tick as u32;
                m.user.copy_from_slice(user.as_slice());
                m.state = IntentState::from_core(&state);
            }
            HostFrame::Report => {}
            HostFrame::Switch => m.kind = IntentHostKind::Switch as u32,
        }
        // SAFETY: checked by `output`; the caller's contract.
        unsafe { write(out, m) };
        Ok(())
    })())
}

/// Encodes a board answer.
///
/// # Safety
/// The contract of the exported function.
pub unsafe fn encode_board<R: Real>(
    m: *const IntentBoardMessage<R>,
    out: *mut u8,
    capacity: usize,
    written: *mut usize,
) -> IntentStatus {
    status((|| {
        // SAFETY: the caller's contract.
        let m = unsafe { input(m)? };
        let frame: BoardFrame<R> = match m.kind {
            0 => BoardFrame::Started { id: m.id },
            1 => BoardFrame::Output(m.output.core_value()?),
            2 => BoardFrame::Error(link_error(m.error)?),
            3 => BoardFrame::Report(m.report.into()),
            4 => BoardFrame::Switched { mode: m.mode },
            _ => return Err(IntentStatus::BadEnum),
        };
        // SAFETY: the caller's contract.
        unsafe {
            encode::<_, BOARD_SCRATCH, { frame_room(BOARD_SCRATCH) }>(
                &frame, out, capacity, written,
            )
        }
    })())
}

fn link_error(raw: u32) -> Result<LinkError, IntentStatus> {
    IntentStatus::from_raw(raw)
        .and_then(IntentStatus::link_error)
        .ok_or(IntentStatus::NotALinkError)
}

/// Decodes a board answer in place.
///
/// # Safety
/// The contract of the exported function.
pub unsafe fn decode_board<R: Real>(
    frame: *mut u8,
    len: usize,
    out: *mut IntentBoardMessage<R>,
) -> IntentStatus {
    status((|| {
        let out = output(out)?;
        // SAFETY: the caller's contract.
        let bytes = unsafe { bytes_mut(frame, len)? };
        let mut m = IntentBoardMessage {
            kind: IntentBoardKind::Started as u32,
            id: 0,
            output: zero_output(),
            error: IntentStatus::Ok as u32,
            report: IntentLoopReport::default(),
            mode: 0,
        };
        match decode_frame::<BoardFrame<R>>(bytes)? {
            BoardFrame::Started { id } => m.id = id,
            BoardFrame::Output(o) => {
                m.kind = IntentBoardKind::Output as u32;
                m.output = IntentOutput::from_core(&o);
            }
            BoardFrame::Error(e) => {
                m.kind = IntentBoardKind::Error as u32;
                m.error = IntentStatus::from(e) as u32;
            }
            BoardFrame::Report(r) => {
                m.kind = IntentBoardKind::Report as u32;
                m.report = r.into();
            }
            BoardFrame::Switched { mode } => {
                m.kind = IntentBoardKind::Switched as u32;
                m.mode = mode;
            }
        }
        // SAFETY: checked by `output`; the caller's contract.
        unsafe { write(out, m) };
        Ok(())
    })())
}

/// Decodes a golden-trace frame in place.
///
/// # Safety
/// The contract of the exported function.
pub unsafe fn decode_trace<R: Real>(
    frame: *mut u8,
    len: usize,
    out: *mut IntentTraceMessage<R>,
) -> IntentStatus {
    status((|| {
        let out = output(out)?;
        // SAFETY: the caller's contract.
        let bytes = unsafe { bytes_mut(frame, len)? };
        let mut m = IntentTraceMessage {
            kind: IntentTraceKind::End as u32,
            header: zero_start(),
            user: [R::zero(); MAX_DIMS],
            state: zero_state(),
            output: zero_output(),
            runs: 0,
            total_ticks: 0,
            mode: 0,
        };
        match decode_frame::<TraceFrame<R>>(bytes)? {
            TraceFrame::Header(h) => {
                m.kind = IntentTraceKind::Header as u32;
                m.header = IntentStart::from_core(&h);
            }
            TraceFrame::Tick(TraceTick {
                user,
                state,
                output,
            }) => {
                m.kind = IntentTraceKind::Tick as u32;
                m.user.copy_from_slice(user.as_slice());
                m.state = IntentState::from_core(&state);
                m.output = IntentOutput::from_core(&output);
            }
            TraceFrame::End(TraceEnd { runs, ticks }) => {
                m.runs = runs;
                m.total_ticks = ticks;
            }
            TraceFrame::Switch(TraceSwitch { mode }) => {
                m.kind = IntentTraceKind::Switch as u32;
                m.mode = mode;
            }
        }
        // SAFETY: checked by `output`; the caller's contract.
        unsafe { write(out, m) };
        Ok(())
    })())
}
