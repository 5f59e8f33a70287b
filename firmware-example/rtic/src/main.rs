//! The control loop on RTIC 2, on the lm3s6965evb (Cortex-M3): the same
//! session ([`firmware::session::Session`]), link frames and report as the
//! hand-written `control-loop` application, with RTIC's tasks in place of
//! its loop.
//!
//! * `uart_rx`, a hardware task bound to the PL011's interrupt (UART0,
//!   priority 2), moves each received byte into a channel (`rtic-sync`).
//!   When the channel is full it masks the interrupt and leaves the byte in
//!   the UART (QEMU's PL011 then holds back the next): no byte is lost.
//!   `tick` masks it too while it works on a frame, and arms it again when
//!   the channel is empty.
//! * `tick`, a software task (priority 1), is the periodic task: spawned
//!   once per control period, it reads one input frame from the channel
//!   (waiting for its bytes, asleep), answers it, and sets when the next
//!   period begins.
//! * `idle` starts each period: it sleeps in `wfi` until the board's clock
//!   reaches the period's start (the SysTick exception wakes it every
//!   50 ms, the UART's interrupt when bytes come), then spawns `tick`.
//!
//! The period is driven from the board's clock (`firmware::board::clock`,
//! SysTick at 12.5 MHz counting its wraps), not from an `rtic-monotonics`
//! timer: that clock already owns the SysTick exception and times each
//! tick to the count, where the monotonic's SysTick driver (3.0) defines
//! the same exception handler and interrupts once per tick of its rate, so
//! it counts in whole interrupts (1 ms at its default 1 kHz).
//!
//! Timing is the hand-written loop's: a tick's work runs from its input
//! frame's last byte to its answer's last byte, and a deadline miss is a
//! tick whose work exceeds the period.

#![cfg_attr(target_os = "none", no_std, no_main)]

#[cfg(target_os = "none")]
#[rtic::app(device = lm3s6965, dispatchers = [SSI0])]
mod app {
    use firmware::board::{self, clock, uart};
    use firmware::session::Session;
    use intent_core::frame::{FrameBuffer, encode_frame};
    use intent_core::link::{BoardFrame, LinkError};
    use rtic_sync::channel::{Channel, Receiver, Sender};

    /// The control period before any run has started: 100 ms, the
    /// studies' `dt`. A run's own `dt` replaces it.
    const DEFAULT_PERIOD: u64 = clock::TIMER_HZ as u64 / 10;

    /// Received bytes the channel holds (at most 255).
    const RX_QUEUE: usize = 32;

    #[shared]
    struct Shared {
        /// When the next period begins (clock counts), once `tick` has
        /// finished the last one; `idle` takes it and spawns `tick`.
        due: Option<u64>,
    }

    #[local]
    struct Local {
        tx: Sender<'static, u8, RX_QUEUE>,
        rx: Receiver<'static, u8, RX_QUEUE>,
        /// Here rather than in `tick`'s own resources: made at run time, it
        /// goes to zeroed RAM, where a constant one would be initialised
        /// data, its bytes copied from flash.
        session: Session<f32>,
        period_start: u64,
        period: u64,
    }

    #[init(local = [channel: Channel<u8, RX_QUEUE> = Channel::new()])]
    fn init(cx: init::Context) -> (Shared, Local) {
        uart::init();
        clock::start(cx.core.SYST);
        let mut session = Session::new();
        session.report.timer_hz = clock::TIMER_HZ;
        session.report.counts_per_mega_instruction = clock::counts_per_mega_instruction();
        let (tx, rx) = cx.local.channel.split();
        uart::listen(true);
        let period_start = clock::now();
        (
            Shared {
                due: Some(period_start),
            },
            Local {
                tx,
                rx,
                session,
                period_start,
                period: DEFAULT_PERIOD,
            },
        )
    }

    /// Starts each period when the clock reaches it.
    #[idle(shared = [due])]
    fn idle(mut cx: idle::Context) -> ! {
        loop {
            // With interrupts masked, so that no wake-up falls between the
            // check and the sleep: a pending interrupt still ends `wfi`,
            // and its handler runs when the mask is lifted.
            cortex_m::interrupt::free(|_| {
                let begun = cx.shared.due.lock(|due| match *due {
                    Some(start) if clock::now() >= start => due.take(),
                    _ => None,
                });
                if begun.is_none() {
                    cortex_m::asm::wfi();
                } else if tick::spawn().is_err() {
                    // `due` is set as `tick`'s last step, so it has ended.
                    board::fail("tick spawned while running");
                }
            });
        }
    }

    /// The UART's receive interrupt: every byte waiting goes into the
    /// channel, or, when it is full, the interrupt is masked until `tick`
    /// has emptied it.
    #[task(binds = UART0, priority = 2, local = [tx])]
    fn uart_rx(cx: uart_rx::Context) {
        let tx = cx.local.tx;
        loop {
            if tx.is_full() {
                uart::listen(false);
                return;
            }
            let Some(byte) = uart::try_read() else {
                return;
            };
            if tx.try_send(byte).is_err() {
                board::fail("UART channel");
            }
        }
    }

    /// One control period: one input frame in, one answer out.
    #[task(
        priority = 1,
        shared = [due],
        local = [
            rx,
            session,
            period_start,
            period,
            input: FrameBuffer<1024> = FrameBuffer::new(),
            // The answer's plain encoding (for its CRC) and its frame: an
            // output with eight goals is about 70 bytes.
            scratch: [u8; 192] = [0; 192],
            output: [u8; 200] = [0; 200],
        ]
    )]
    async fn tick(mut cx: tick::Context) {
        let l = cx.local;
        let (answer, t_in) = loop {
            let byte = match l.rx.try_recv() {
                Ok(b) => b,
                Err(_) => {
                    // Empty: let bytes in again (the interrupt may have been
                    // masked on a full channel) and wait for one.
                    uart::listen(true);
                    match l.rx.recv().await {
                        Ok(b) => b,
                        Err(_) => board::fail("UART channel closed"),
                    }
                }
            };
            if let Some(frame) = l.input.push(byte) {
                let t_in = clock::now();
                // Bytes that come during the work (the host's next frame,
                // which under QEMU can overtake the end of this tick) wait
                // in the UART, as in the hand-written loop: otherwise
                // `uart_rx` would take up to a channel's worth of them
                // inside the timed work, a varying count of instructions.
                uart::listen(false);
                break (l.session.answer(frame), t_in);
            }
        };
        let is_tick = matches!(answer, BoardFrame::Output(_));
        if matches!(answer, BoardFrame::Started { .. })
            && let Some(dt) = l.session.control_period()
        {
            // dt is validated positive and finite; the cast saturates.
            *l.period = ((dt * clock::TIMER_HZ as f32) as u64).max(1);
        }
        if matches!(answer, BoardFrame::Report(_)) {
            l.session.report.stack_high_water = board::stack_high_water() as u32;
        }
        let answer = match answer {
            BoardFrame::Report(_) => BoardFrame::Report(l.session.report),
            other => other,
        };
        let sent = match encode_frame(&answer, &mut l.scratch[..], &mut l.output[..]) {
            Ok(f) => f,
            Err(e) => {
                let error = BoardFrame::<f32>::Error(LinkError::Frame(e));
                match encode_frame(&error, &mut l.scratch[..], &mut l.output[..]) {
                    Ok(f) => f,
                    Err(_) => &mut [],
                }
            }
        };
        uart::write_all(sent);
        let t_out = clock::now();
        let period = *l.period;
        let r = &mut l.session.report;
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
        let mut start = *l.period_start + period;
        while start + period <= t_out {
            start += period;
        }
        *l.period_start = start;
        cx.shared.due.lock(|due| *due = Some(start));
    }
}

#[cfg(not(target_os = "none"))]
fn main() {
    eprintln!(
        "control-loop-rtic runs on the lm3s6965evb (Cortex-M3): build it with --target thumbv7m-none-eabi and run it under `host-sim hil --target m3 --image`"
    );
    std::process::exit(2);
}
