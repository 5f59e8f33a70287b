//! The control loop's side of the link ([`intent_core::link`]): one input
//! frame in, one answer out. No timing and no I/O here, so the same code runs
//! on the board and in `cargo test`.

use crate::running::Running;
use intent_core::Real;
use intent_core::frame::{FrameError, decode_frame};
use intent_core::link::{BoardFrame, HostFrame, LinkError, LoopReport};

/// What the board keeps between frames: the run in progress and the
/// counters.
#[derive(Debug)]
pub struct Session<R: Real> {
    run: Option<Running<R>>,
    /// The loop's counters. The session counts ticks and rejected frames;
    /// the timing fields belong to whoever paces the loop.
    pub report: LoopReport,
}

impl<R: Real> Default for Session<R> {
    fn default() -> Self {
        Self::new()
    }
}

impl<R: Real> Session<R> {
    /// No run yet.
    pub const fn new() -> Self {
        Self {
            run: None,
            report: LoopReport {
                ticks: 0,
                rejected: 0,
                deadline_misses: 0,
                worst_tick_counts: 0,
                timer_hz: 0,
                counts_per_mega_instruction: 0,
                stack_high_water: 0,
            },
        }
    }

    /// Answers one input frame (its zero byte included, decoded in place),
    /// or the error of a frame too long to collect. A rejected frame changes
    /// nothing but the `rejected` count.
    pub fn answer(&mut self, frame: Result<&mut [u8], FrameError>) -> BoardFrame<R> {
        let answer = self.handle(frame);
        if matches!(answer, BoardFrame::Error(_)) {
            self.report.rejected = self.report.rejected.wrapping_add(1);
        }
        answer
    }

    fn handle(&mut self, frame: Result<&mut [u8], FrameError>) -> BoardFrame<R> {
        let message = match frame.and_then(decode_frame::<HostFrame<R>>) {
            Ok(m) => m,
            Err(e) => return BoardFrame::Error(LinkError::Frame(e)),
        };
        match message {
            HostFrame::Start(header) => {
                let id = header.id;
                match Running::new(header) {
                    Ok(run) => {
                        self.run = Some(run);
                        BoardFrame::Started { id }
                    }
                    Err(e) => BoardFrame::Error(LinkError::Config(e)),
                }
            }
            HostFrame::Tick { user, state } => {
                let Some(run) = self.run.as_mut() else {
                    return BoardFrame::Error(LinkError::NotStarted);
                };
                match run.tick(&user, &state) {
                    Ok(out) => {
                        self.report.ticks = self.report.ticks.wrapping_add(1);
                        BoardFrame::Output(out)
                    }
                    Err(e) => BoardFrame::Error(LinkError::Tick(e)),
                }
            }
            HostFrame::Report => BoardFrame::Report(self.report),
        }
    }
}
