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
            TraceFrame::Switch(sw) => {
                let Some((id, c)) = self.controller.as_mut() else {
                    return corrupt;
                };
                // The press comes between ticks: it belongs to the next one.
                if c.request_switch() != usize::from(sw.mode) {
                    return Some(Verdict::Mismatch {
                        run: *id,
                        tick: self.tick_in_run,
                        field: "mode after the mode button",
                    });
                }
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

#[cfg(test)]
mod tests {
    use super::*;
    use intent_core::frame::encode_frame;
    use intent_core::trace::{
        TraceEnd, TraceHeader, TraceRobot, TraceState, TraceSwitch, TraceTick,
    };
    use intent_core::{
        Command, Controller, ControllerConfig, GoalSet, Inference, ModeSet, PointRobot, Pose,
        SelectionScheme, Space,
    };
    use nalgebra::Vector2;

    /// A two-tick R2 run with a mode-button press between the ticks, as
    /// `host-sim golden` writes it; `wrong` records the other of the two
    /// modes than the one the press gave.
    fn trace(wrong: bool) -> ([u8; 2048], usize) {
        let header = TraceHeader {
            id: 3,
            robot: TraceRobot::Point(Space::R2),
            config: ControllerConfig::paper(Inference::paper_dnf(), SelectionScheme::Kl),
            goals: GoalSet::new(&[
                Pose::R2(Vector2::new(0.5, 0.3)),
                Pose::R2(Vector2::new(0.5, -0.3)),
            ])
            .unwrap(),
            modes: ModeSet::singles(2).unwrap(),
            initial_mode: 0,
            start: TraceState::Pose(Pose::R2(Vector2::new(0.0, 0.0))),
            ticks: 2,
        };
        let mut c = Controller::<f32, _>::new(
            PointRobot { space: Space::R2 },
            header.config,
            header.goals.clone(),
            header.modes.clone(),
            0,
            &Pose::R2(Vector2::new(0.0, 0.0)),
        )
        .unwrap();
        let mut out = [0u8; 2048];
        let mut n = 0;
        let mut push = |f: &TraceFrame<f32>| {
            let mut plain = [0u8; 1024];
            let mut framed = [0u8; 1100];
            let bytes = encode_frame(f, &mut plain, &mut framed).unwrap();
            out[n..n + bytes.len()].copy_from_slice(bytes);
            n += bytes.len();
        };
        push(&TraceFrame::Header(header));
        let mut u = Command::zeros();
        u[0] = 0.2;
        for (k, x) in [0.0f32, 0.02].into_iter().enumerate() {
            let state = TraceState::Pose(Pose::R2(Vector2::new(x, 0.0)));
            let TraceState::Pose(p) = state else {
                unreachable!()
            };
            let output = c.tick(&u, &p).unwrap();
            push(&TraceFrame::Tick(TraceTick {
                user: u,
                state,
                output,
            }));
            if k == 0 {
                let mode = c.request_switch() as u8;
                let mode = if wrong { 1 - mode } else { mode };
                push(&TraceFrame::Switch(TraceSwitch { mode }));
            }
        }
        push(&TraceFrame::End(TraceEnd { runs: 1, ticks: 2 }));
        (out, n)
    }

    #[test]
    fn a_recorded_mode_button_press_replays_and_a_wrong_mode_is_a_mismatch() {
        let mut scratch = [0u8; 1024];
        let (t, n) = trace(false);
        assert_eq!(
            replay::<f32>(&t[..n], &mut scratch),
            Verdict::Pass { runs: 1, ticks: 2 }
        );
        let (t, n) = trace(true);
        assert_eq!(
            replay::<f32>(&t[..n], &mut scratch),
            Verdict::Mismatch {
                run: 3,
                tick: 1,
                field: "mode after the mode button"
            }
        );
    }
}
