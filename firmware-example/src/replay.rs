//! Replays a golden trace through this build of the core and checks every
//! output bit for bit, a frame at a time, so a trace can stream in from a
//! file of any length.

use crate::running::Running;
use intent_core::Real;
use intent_core::frame::{FrameError, decode_frame};
use intent_core::trace::{TraceFrame, first_difference};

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

/// A replay in progress: feed it the trace's frames in order.
#[derive(Debug)]
pub struct Replayer<R: Real> {
    controller: Option<(u16, Running<R>)>,
    tick_in_run: u32,
    ticks: u32,
    runs: u16,
    offset: usize,
}

impl<R: Real> Default for Replayer<R> {
    fn default() -> Self {
        Self::new()
    }
}

impl<R: Real> Replayer<R> {
    /// Before the first frame.
    pub const fn new() -> Self {
        Self {
            controller: None,
            tick_in_run: 0,
            ticks: 0,
            runs: 0,
            offset: 0,
        }
    }

    /// Takes the trace's next frame (its zero byte included; decoded in
    /// place), or the error of a frame too long to collect. Returns the
    /// verdict once the trace has ended or failed, `None` while it goes on.
    pub fn frame(&mut self, frame: Result<&mut [u8], FrameError>) -> Option<Verdict> {
        let offset = self.offset;
        let corrupt = Some(Verdict::Corrupt { offset });
        let Ok(frame) = frame else {
            return corrupt;
        };
        self.offset += frame.len();
        let Ok(decoded) = decode_frame::<TraceFrame<R>>(frame) else {
            return corrupt;
        };
        match decoded {
            TraceFrame::Header(h) => {
                let id = h.id;
                let Ok(c) = Running::new(h) else {
                    return corrupt;
                };
                self.controller = Some((id, c));
                self.tick_in_run = 0;
                let Some(runs) = self.runs.checked_add(1) else {
                    return corrupt;
                };
                self.runs = runs;
                None
            }
            TraceFrame::Tick(t) => {
                let Some((id, c)) = self.controller.as_mut() else {
                    return corrupt;
                };
                let run = *id;
                let tick = self.tick_in_run;
                let Ok(out) = c.tick(&t.user, &t.state) else {
                    return Some(Verdict::Rejected { run, tick });
                };
                if let Some(field) = first_difference(&out, &t.output) {
                    return Some(Verdict::Mismatch { run, tick, field });
                }
                self.tick_in_run += 1;
                self.ticks += 1;
                None
            }
            TraceFrame::End(e) => Some(if e.runs != self.runs || e.ticks != self.ticks {
                Verdict::Corrupt { offset }
            } else {
                Verdict::Pass {
                    runs: self.runs,
                    ticks: self.ticks,
                }
            }),
        }
    }

    /// The verdict when the bytes ran out before an end frame: truncated.
    pub fn truncated(&self) -> Verdict {
        Verdict::Corrupt {
            offset: self.offset,
        }
    }
}

/// Replays a whole trace held in memory. Each frame is copied into
/// `scratch` to be decoded in place; 1 KiB is enough for every frame of the
/// golden traces (the largest, an f64 arm header with five goals, is under
/// that).
pub fn replay<R: Real>(trace: &[u8], scratch: &mut [u8]) -> Verdict {
    let mut r = Replayer::<R>::new();
    let buf = scratch;
    let mut rest = trace;
    while let Some(end) = rest.iter().position(|&b| b == 0) {
        let (frame, tail) = rest.split_at(end + 1);
        rest = tail;
        let frame = match buf.get_mut(..frame.len()) {
            Some(b) => {
                b.copy_from_slice(frame);
                Ok(b)
            }
            None => Err(FrameError::TooLarge),
        };
        if let Some(v) = r.frame(frame) {
            return v;
        }
    }
    r.truncated()
}
