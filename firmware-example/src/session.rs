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

    /// The run's control period `dt` (s), when a run has started.
    pub fn control_period(&self) -> Option<R> {
        self.run.as_ref().map(|r| r.config().dt)
    }

    /// The answer to a report request: the counters as they stand.
    pub fn report_answer(&self) -> BoardFrame<R> {
        BoardFrame::Report(self.report)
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
            HostFrame::Report => self.report_answer(),
            HostFrame::Switch => match self.run.as_mut() {
                // A mode index fits u8: mode sets hold at most MAX_MODES.
                Some(run) => BoardFrame::Switched {
                    mode: u8::try_from(run.request_switch()).unwrap_or(u8::MAX),
                },
                None => BoardFrame::Error(LinkError::NotStarted),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use intent_core::frame::encode_frame;
    use intent_core::trace::{TraceHeader, TraceRobot, TraceState};
    use intent_core::{
        Command, Controller, ControllerConfig, GoalSet, Inference, ModeSet, PointRobot, Pose,
        SelectionScheme, Space,
    };
    use nalgebra::Vector2;

    fn header() -> TraceHeader<f32> {
        TraceHeader {
            id: 7,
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
            ticks: 0,
        }
    }

    fn tick(x: f32) -> HostFrame<f32> {
        let mut user = Command::zeros();
        user[0] = 0.2;
        HostFrame::Tick {
            user,
            state: TraceState::Pose(Pose::R2(Vector2::new(x, 0.0))),
        }
    }

    /// Encodes `m`, optionally flips one bit of the frame, and answers it.
    fn send(s: &mut Session<f32>, m: &HostFrame<f32>, flip: Option<usize>) -> BoardFrame<f32> {
        let (mut plain, mut out) = ([0u8; 512], [0u8; 600]);
        let n = encode_frame(m, &mut plain, &mut out).unwrap().len();
        if let Some(at) = flip {
            out[at] ^= 0x04;
            if out[at] == 0 {
                out[at] = 0x55;
            }
        }
        s.answer(Ok(&mut out[..n]))
    }

    #[test]
    fn a_run_on_the_link_computes_what_the_controller_computes() {
        let h = header();
        let TraceState::Pose(start) = h.start else {
            unreachable!()
        };
        let mut local = Controller::new(
            PointRobot { space: Space::R2 },
            h.config,
            h.goals.clone(),
            h.modes.clone(),
            0,
            &start,
        )
        .unwrap();
        let mut s = Session::<f32>::new();
        assert_eq!(
            send(&mut s, &HostFrame::Start(h), None),
            BoardFrame::Started { id: 7 }
        );
        for k in 0..6 {
            let x = 0.02 * k as f32;
            let HostFrame::Tick { user, .. } = tick(x) else {
                unreachable!()
            };
            let want = local.tick(&user, &Pose::R2(Vector2::new(x, 0.0))).unwrap();
            assert_eq!(send(&mut s, &tick(x), None), BoardFrame::Output(want));
        }
        assert_eq!(s.report.ticks, 6);
        assert_eq!(s.report.rejected, 0);
    }

    #[test]
    fn the_mode_button_on_the_link_is_the_controllers_request_switch() {
        // Before any start: refused. After: the next mode, cyclically (two
        // modes: 0 -> 1 -> 0), not counted as a tick; the next tick runs in
        // the mode the press chose, as the controller's own press does.
        let mut s = Session::<f32>::new();
        assert_eq!(
            send(&mut s, &HostFrame::Switch, None),
            BoardFrame::Error(LinkError::NotStarted)
        );
        let h = header();
        let TraceState::Pose(start) = h.start else {
            unreachable!()
        };
        let mut local = Controller::new(
            PointRobot { space: Space::R2 },
            h.config,
            h.goals.clone(),
            h.modes.clone(),
            0,
            &start,
        )
        .unwrap();
        send(&mut s, &HostFrame::Start(h), None);
        assert_eq!(
            send(&mut s, &HostFrame::Switch, None),
            BoardFrame::Switched { mode: 1 }
        );
        assert_eq!(local.request_switch(), 1);
        let HostFrame::Tick { user, .. } = tick(0.0) else {
            unreachable!()
        };
        let want = local
            .tick(&user, &Pose::R2(Vector2::new(0.0, 0.0)))
            .unwrap();
        assert_eq!(send(&mut s, &tick(0.0), None), BoardFrame::Output(want));
        assert_eq!(
            send(&mut s, &HostFrame::Switch, None),
            BoardFrame::Switched { mode: 0 }
        );
        assert_eq!((s.report.ticks, s.report.rejected), (1, 1));
    }

    #[test]
    fn a_corrupt_frame_gets_an_error_frame_and_changes_nothing() {
        // Two sessions see the same run; one also gets a tick frame with a
        // flipped bit between the same good frames. Their outputs agree.
        let (mut a, mut b) = (Session::<f32>::new(), Session::<f32>::new());
        send(&mut a, &HostFrame::Start(header()), None);
        send(&mut b, &HostFrame::Start(header()), None);
        for k in 0..4 {
            let x = 0.03 * k as f32;
            if k == 2 {
                for at in [1, 5, 11] {
                    let r = send(&mut b, &tick(0.4), Some(at));
                    assert!(
                        matches!(r, BoardFrame::Error(LinkError::Frame(_))),
                        "flip at {at}: {r:?}"
                    );
                }
            }
            assert_eq!(send(&mut a, &tick(x), None), send(&mut b, &tick(x), None));
        }
        assert_eq!((a.report.ticks, b.report.ticks), (4, 4));
        assert_eq!((a.report.rejected, b.report.rejected), (0, 3));
        // A frame too long to collect is rejected the same way.
        assert_eq!(
            b.answer(Err(FrameError::TooLarge)),
            BoardFrame::Error(LinkError::Frame(FrameError::TooLarge))
        );
    }

    #[test]
    fn ticks_before_a_start_and_bad_inputs_are_refused() {
        let mut s = Session::<f32>::new();
        assert_eq!(
            send(&mut s, &tick(0.0), None),
            BoardFrame::Error(LinkError::NotStarted)
        );
        // A start frame whose initial mode is out of range: no run begins.
        let mut h = header();
        h.initial_mode = 9;
        assert!(matches!(
            send(&mut s, &HostFrame::Start(h), None),
            BoardFrame::Error(LinkError::Config(_))
        ));
        assert_eq!(
            send(&mut s, &tick(0.0), None),
            BoardFrame::Error(LinkError::NotStarted)
        );
        // A NaN command is the controller's to refuse.
        send(&mut s, &HostFrame::Start(header()), None);
        let HostFrame::Tick { mut user, state } = tick(0.0) else {
            unreachable!()
        };
        user[1] = f32::NAN;
        assert!(matches!(
            send(&mut s, &HostFrame::Tick { user, state }, None),
            BoardFrame::Error(LinkError::Tick(_))
        ));
        // The report counts the four refusals and no tick.
        let BoardFrame::Report(r) = send(&mut s, &HostFrame::Report, None) else {
            panic!("no report")
        };
        assert_eq!((r.ticks, r.rejected), (0, 4));
    }
}
