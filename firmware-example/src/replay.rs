//! Replays a golden trace through this build of the core and checks every
//! output bit for bit. `no_std`, no heap: the same code runs on the MCU and
//! on the host.

#![no_std]
#![forbid(unsafe_code)]

use intent_core::trace::{TraceFrame, decode_frame, first_difference};
use intent_core::{Controller, PointRobot};

/// The controller instance a firmware runs: f32, point robot.
pub type FirmwareController = Controller<f32, PointRobot>;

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
/// checked on); 1024 bytes are enough.
pub fn replay(trace: &[u8], scratch: &mut [u8]) -> Verdict {
    let mut offset = 0;
    let mut controller: Option<(u16, FirmwareController)> = None;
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
        let Ok(decoded) = decode_frame::<f32>(buf, check) else {
            return Verdict::Corrupt { offset };
        };
        match decoded {
            TraceFrame::Header(h) => {
                let Ok(c) = Controller::new(
                    PointRobot { space: h.space },
                    h.config,
                    h.goals,
                    h.modes,
                    usize::from(h.initial_mode),
                    &h.start,
                ) else {
                    return Verdict::Corrupt { offset };
                };
                controller = Some((h.id, c));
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
