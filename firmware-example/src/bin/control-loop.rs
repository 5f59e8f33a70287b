//! The control-loop application: the controller as a wheelchair or arm
//! controller runs it. A periodic task at the control period (SysTick; the
//! run's `dt`, 10 Hz in the studies)
//! reads one input frame from the UART (the first of a run carries the
//! goals, modes and configuration; the others the user's command and the
//! robot's state), answers with one output frame, and counts deadline
//! misses. Frames are the core's link frames ([`intent_core::link`]); a bad
//! one is answered with an error frame and changes nothing.
//!
//! Timing: the period starts when the clock reaches it (the core sleeps in
//! `wfi` until then, and while it waits for bytes). The tick's work is timed
//! from its input frame's last byte to its answer's last byte; a deadline
//! miss is a tick whose work exceeds the period. The time spent waiting for
//! the input is the world's, not the board's: in the loop the host steps
//! the world in lockstep, and a sensor frame that comes late is not the
//! controller's miss. Under QEMU with `-icount shift=5,sleep=off` virtual
//! time runs by instructions and skips the sleeps, so a whole trial runs as
//! fast as the host and the emulator allow and every count is
//! deterministic.

#![cfg_attr(target_os = "none", no_std, no_main)]

#[cfg(target_os = "none")]
mod target {
    use cortex_m_rt::entry;
    use firmware::board::{self, clock, uart};
    use firmware::session::Session;
    use intent_core::frame::{FrameBuffer, encode_frame};
    use intent_core::link::{BoardFrame, LinkError};

    /// The control period before any run has started: 100 ms, the
    /// studies' `dt`. A run's own `dt` replaces it.
    const DEFAULT_PERIOD: u64 = clock::TIMER_HZ as u64 / 10;

    #[entry]
    fn main() -> ! {
        let Some(p) = cortex_m::Peripherals::take() else {
            board::fail("no peripherals");
        };
        uart::init();
        clock::start(p.SYST);
        let mut session = Session::<f32>::new();
        session.report.timer_hz = clock::TIMER_HZ;
        session.report.counts_per_mega_instruction = clock::counts_per_mega_instruction();
        let mut input = FrameBuffer::<1024>::new();
        // The answer's plain encoding (for its CRC) and its frame: an
        // output with eight goals is about 70 bytes.
        let mut scratch = [0u8; 192];
        let mut output = [0u8; 200];
        let mut period_start = clock::now();
        let mut period = DEFAULT_PERIOD;
        loop {
            while clock::now() < period_start {
                cortex_m::asm::wfi();
            }
            let (answer, t_in) = loop {
                if let Some(frame) = input.push(uart::read_byte()) {
                    let t_in = clock::now();
                    break (session.answer(frame), t_in);
                }
            };
            let is_tick = matches!(answer, BoardFrame::Output(_));
            if matches!(answer, BoardFrame::Started { .. })
                && let Some(dt) = session.control_period()
            {
                // dt is validated positive and finite; the cast saturates.
                period = ((dt * clock::TIMER_HZ as f32) as u64).max(1);
            }
            if matches!(answer, BoardFrame::Report(_)) {
                session.report.stack_high_water = board::stack_high_water() as u32;
            }
            let answer = match answer {
                BoardFrame::Report(_) => BoardFrame::Report(session.report),
                other => other,
            };
            let sent = match encode_frame(&answer, &mut scratch, &mut output) {
                Ok(f) => f,
                Err(e) => {
                    let error = BoardFrame::<f32>::Error(LinkError::Frame(e));
                    match encode_frame(&error, &mut scratch, &mut output) {
                        Ok(f) => f,
                        Err(_) => &mut [],
                    }
                }
            };
            uart::write_all(sent);
            let t_out = clock::now();
            let r = &mut session.report;
            if is_tick {
                let work = t_out - t_in;
                r.worst_tick_counts = r
                    .worst_tick_counts
                    .max(u32::try_from(work).unwrap_or(u32::MAX));
                if work > period {
                    r.deadline_misses = r.deadline_misses.wrapping_add(1);
                }
            }
            // The next period; after an overrun, the first one not yet begun.
            period_start += period;
            while period_start + period <= t_out {
                period_start += period;
            }
        }
    }
}

#[cfg(not(target_os = "none"))]
fn main() {
    eprintln!(
        "control-loop runs on a Cortex-M board: build it with --target thumbv7em-none-eabihf (or thumbv7m-none-eabi, thumbv6m-none-eabi) and run it under `host-sim hil`"
    );
    std::process::exit(2);
}
