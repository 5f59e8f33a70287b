//! The firmware: replays the embedded golden trace through the controller,
//! reports over semihosting, and exits 0 only when every output matched bit
//! for bit. On the host the same program reads the trace from a file, so the
//! replay logic is tested by `cargo test` too.

#![cfg_attr(target_os = "none", no_std, no_main)]

#[cfg(target_os = "none")]
mod target {
    use cortex_m_rt::entry;
    use cortex_m_semihosting::{debug, hprintln};
    use replay::{Verdict, replay};

    static TRACE: &[u8] = include_bytes!(env!("GOLDEN_TRACE"));

    #[cfg(not(feature = "f64"))]
    type Precision = f32;
    #[cfg(feature = "f64")]
    type Precision = f64;

    #[entry]
    fn main() -> ! {
        let name = if cfg!(feature = "f64") { "f64" } else { "f32" };
        let total = {
            let mut scratch = [0u8; 2048];
            match replay::<Precision>(TRACE, &mut scratch) {
                Verdict::Pass { runs, ticks } => {
                    hprintln!("replay {}: PASS runs={} ticks={}", name, runs, ticks);
                    ticks
                }
                Verdict::Mismatch { run, tick, field } => {
                    hprintln!(
                        "replay {}: FAIL mismatch run={} tick={} field={}",
                        name,
                        run,
                        tick,
                        field
                    );
                    debug::exit(debug::EXIT_FAILURE);
                    0
                }
                Verdict::Rejected { run, tick } => {
                    hprintln!("replay {}: FAIL rejected run={} tick={}", name, run, tick);
                    debug::exit(debug::EXIT_FAILURE);
                    0
                }
                Verdict::Corrupt { offset } => {
                    hprintln!("replay {}: FAIL corrupt frame at byte {}", name, offset);
                    debug::exit(debug::EXIT_FAILURE);
                    0
                }
            }
        };
        // The budget scenario is the MCU's type, f32, on the M4F (the other
        // boards' counts would overflow the 24-bit SysTick).
        #[cfg(all(not(feature = "f64"), target_abi = "eabihf"))]
        timing::report();
        hprintln!("stack: high-water {} bytes", stack::high_water());
        hprintln!("replay: PASS ticks={}", total);
        debug::exit(debug::EXIT_SUCCESS);
        #[allow(clippy::empty_loop)]
        loop {}
    }

    #[cfg(all(not(feature = "f64"), target_abi = "eabihf"))]
    mod timing {
        //! Per-tick cost, counted by SysTick. Under QEMU with `-icount`,
        //! virtual time advances a fixed amount per instruction, so the count
        //! is deterministic; it is converted to instructions by timing a
        //! loop of known length (`cortex_m::asm::delay`: two instructions per
        //! iteration).
        use cortex_m::peripheral::{SYST, syst::SystClkSource};
        use cortex_m_semihosting::hprintln;
        use intent_core::SelectionScheme;

        const MAX: u32 = 0x00FF_FFFF;

        fn elapsed(syst: &SYST, f: impl FnOnce()) -> u32 {
            let before = SYST::get_current();
            f();
            let after = SYST::get_current();
            let _ = syst;
            before.wrapping_sub(after) & MAX
        }

        pub fn report() {
            let Some(mut p) = cortex_m::Peripherals::take() else {
                hprintln!("tick-cost: no peripherals");
                return;
            };
            let syst = &mut p.SYST;
            syst.set_clock_source(SystClkSource::Core);
            syst.set_reload(MAX);
            syst.clear_current();
            syst.enable_counter();
            // Calibration: 400 000 loop iterations, 800 000 instructions.
            let calib = elapsed(syst, || cortex_m::asm::delay(800_000));
            if calib == 0 {
                hprintln!("tick-cost: SysTick does not advance");
                return;
            }
            // Projection steps per tick when sliced: 20 steps of about 4 400
            // instructions each, plus the tick itself, stay well under the
            // 168 000 cycles of 1 ms at 168 MHz even at 1.5 cycles each.
            const SLICE: u32 = 20;
            for scheme in [
                SelectionScheme::Greedy,
                SelectionScheme::Entropy,
                SelectionScheme::Kl,
                SelectionScheme::Heuristic,
                SelectionScheme::Adaptive,
            ] {
                let mut worst = [0u64; 2];
                for (slot, budget) in worst.iter_mut().zip([0, SLICE]) {
                    let Ok((mut c, x, u)) = replay::budget_scenario(scheme, budget) else {
                        hprintln!("tick-cost: scenario rejected");
                        return;
                    };
                    // 12 ticks cover a whole HEU selection (240 steps) in slices of 20.
                    for _ in 0..12 {
                        let counts = elapsed(syst, || {
                            let _ = c.tick(&u, &x);
                        });
                        *slot = (*slot).max(u64::from(counts) * 800_000 / u64::from(calib));
                    }
                }
                hprintln!(
                    "tick-cost: scheme={} worst_instructions={} sliced_{}_worst_instructions={}",
                    scheme.abbreviation(),
                    worst[0],
                    SLICE,
                    worst[1]
                );
            }
        }
    }

    // Reading RAM below the stack pointer needs raw pointers.
    #[allow(unsafe_code)]
    mod stack {
        //! Stack high-water: cortex-m-rt's `paint-stack` fills the stack with
        //! `0xCCCC_CCCC` at reset; the lowest word no longer holding it marks
        //! the deepest the stack has reached.

        unsafe extern "C" {
            static _stack_start: u32;
            static _stack_end: u32;
        }

        pub fn high_water() -> usize {
            let bottom = core::ptr::addr_of!(_stack_end) as usize;
            let top = core::ptr::addr_of!(_stack_start) as usize;
            let mut p = bottom;
            // SAFETY: the linker places `_stack_end` below `_stack_start`,
            // both word-aligned in RAM; every word between them is RAM that
            // the program owns, read with volatile loads only.
            while p < top && unsafe { core::ptr::read_volatile(p as *const u32) } == 0xCCCC_CCCC {
                p += 4;
            }
            top - p
        }
    }

    /// A fault (a stack overflow, say) ends the run with a message and a
    /// failing exit status instead of a silent hang.
    #[cortex_m_rt::exception]
    #[allow(unsafe_code)]
    unsafe fn HardFault(_frame: &cortex_m_rt::ExceptionFrame) -> ! {
        hprintln!("replay: FAIL hard fault");
        debug::exit(debug::EXIT_FAILURE);
        #[allow(clippy::empty_loop)]
        loop {}
    }

    mod panic_exit {
        use core::panic::PanicInfo;
        use cortex_m_semihosting::{debug, hprintln};

        #[panic_handler]
        fn panic(_info: &PanicInfo) -> ! {
            // No message formatting: it would cost flash for a path the core
            // never takes (it does not panic).
            hprintln!("replay: FAIL panic");
            debug::exit(debug::EXIT_FAILURE);
            #[allow(clippy::empty_loop)]
            loop {}
        }
    }
}

#[cfg(not(target_os = "none"))]
fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [f32_path, f64_path] = args.as_slice() else {
        eprintln!("usage: firmware-example golden_f32.bin golden_f64.bin");
        std::process::exit(2);
    };
    let read = |p: &str| {
        std::fs::read(p).unwrap_or_else(|e| {
            eprintln!("firmware-example: cannot read {p}: {e}");
            std::process::exit(2);
        })
    };
    let mut scratch = [0u8; 2048];
    let mut total = 0;
    for (name, verdict) in [
        ("f32", replay::replay::<f32>(&read(f32_path), &mut scratch)),
        ("f64", replay::replay::<f64>(&read(f64_path), &mut scratch)),
    ] {
        match verdict {
            replay::Verdict::Pass { runs, ticks } => {
                println!("replay {name}: PASS runs={runs} ticks={ticks}");
                total += ticks;
            }
            other => {
                println!("replay {name}: FAIL {other:?}");
                std::process::exit(1);
            }
        }
    }
    println!("replay: PASS ticks={total}");
}
