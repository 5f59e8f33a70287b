//! The replay application: streams a golden trace from a host file
//! (semihosting file I/O, so its length is not bounded by flash), replays it
//! through the controller, reports over the semihosting console, and exits 0
//! only when every output matched bit for bit. It then times the stress
//! scenario of [`firmware::running::budget_scenario`] on the 64-bit SysTick
//! clock. On the host the same replay runs on files named on the command
//! line, so `cargo test` covers it too.

#![cfg_attr(target_os = "none", no_std, no_main)]

#[cfg(target_os = "none")]
mod target {
    use cortex_m_rt::entry;
    use cortex_m_semihosting::{debug, hprintln};
    #[cfg(not(feature = "f64"))]
    use firmware::board::clock;
    use firmware::board::{self, host_file::File};
    use firmware::replay::{Replayer, Verdict};
    use intent_core::frame::FrameBuffer;

    #[cfg(not(feature = "f64"))]
    type Precision = f32;
    #[cfg(feature = "f64")]
    type Precision = f64;

    #[cfg(not(feature = "f64"))]
    const TRACE: &core::ffi::CStr = c"golden_f32.bin";
    #[cfg(feature = "f64")]
    const TRACE: &core::ffi::CStr = c"golden_f64.bin";

    use board::fail;

    #[entry]
    fn main() -> ! {
        let name = if cfg!(feature = "f64") { "f64" } else { "f32" };
        let Some(mut file) = File::open(TRACE) else {
            fail("cannot open the trace file (run from the directory holding it)");
        };
        let verdict = replay_file(&mut file);
        drop(file);
        let ticks = match verdict {
            Verdict::Pass { runs, ticks } => {
                hprintln!("replay {}: PASS runs={} ticks={}", name, runs, ticks);
                ticks
            }
            Verdict::Mismatch { run, tick, field } => {
                hprintln!(
                    "replay {}: mismatch run={} tick={} field={}",
                    name,
                    run,
                    tick,
                    field
                );
                fail("mismatch");
            }
            Verdict::Rejected { run, tick } => {
                hprintln!("replay {}: rejected run={} tick={}", name, run, tick);
                fail("rejected");
            }
            Verdict::Corrupt { offset } => {
                hprintln!("replay {}: corrupt frame at byte {}", name, offset);
                fail("corrupt");
            }
        };
        #[cfg(not(feature = "f64"))]
        {
            let Some(p) = cortex_m::Peripherals::take() else {
                fail("no peripherals");
            };
            clock::start(p.SYST);
            tick_cost();
        }
        hprintln!("stack: high-water {} bytes", board::stack_high_water());
        hprintln!("replay: PASS ticks={}", ticks);
        debug::exit(debug::EXIT_SUCCESS);
        #[allow(clippy::empty_loop)]
        loop {}
    }

    /// The trace streamed through a replayer. Out of line, so that its
    /// controller and frame buffer are off the stack before the stress
    /// scenario builds its own: the high-water is the larger of the two,
    /// not their sum.
    #[inline(never)]
    fn replay_file(file: &mut File) -> Verdict {
        let mut replayer = Replayer::<Precision>::new();
        let mut frame = FrameBuffer::<1024>::new();
        let mut chunk = [0u8; 64];
        loop {
            let n = file.read(&mut chunk);
            if n == 0 {
                return replayer.truncated();
            }
            for &b in &chunk[..n] {
                if let Some(f) = frame.push(b)
                    && let Some(v) = replayer.frame(f)
                {
                    return v;
                }
            }
        }
    }

    /// The stress scenario's worst tick per scheme, whole and sliced, in
    /// instructions (timer counts over the calibration's counts per
    /// instruction: deterministic under QEMU's `-icount`).
    #[cfg(not(feature = "f64"))]
    #[inline(never)]
    fn tick_cost() {
        use firmware::running::{SELECTION_BUDGET, budget_scenario};
        use intent_core::SelectionScheme;
        let per_mega = u64::from(clock::counts_per_mega_instruction().max(1));
        for scheme in SelectionScheme::ALL {
            let mut worst = [0u64; 2];
            for (slot, budget) in worst.iter_mut().zip([0, SELECTION_BUDGET]) {
                let Ok((mut c, x, u)) = budget_scenario(scheme, budget) else {
                    fail("stress scenario rejected");
                };
                // 12 ticks: whole selections, or in slices of SELECTION_BUDGET
                // (10) the first 120 of HEU's 240 steps; no sliced tick does
                // more than 10 steps, whichever part of a selection it runs.
                for _ in 0..12 {
                    let t0 = clock::now();
                    let _ = c.tick(&u, &x);
                    let counts = clock::now() - t0;
                    *slot = (*slot).max(counts * 1_000_000 / per_mega);
                }
            }
            hprintln!(
                "tick-cost: scheme={} worst_instructions={} sliced_{}_worst_instructions={}",
                scheme.abbreviation(),
                worst[0],
                SELECTION_BUDGET,
                worst[1]
            );
        }
    }
}

#[cfg(not(target_os = "none"))]
fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [f32_path, f64_path] = args.as_slice() else {
        eprintln!("usage: replay golden_f32.bin golden_f64.bin");
        std::process::exit(2);
    };
    let read = |p: &str| {
        std::fs::read(p).unwrap_or_else(|e| {
            eprintln!("replay: cannot read {p}: {e}");
            std::process::exit(2);
        })
    };
    let mut scratch = [0u8; 2048];
    let mut total = 0;
    for (name, verdict) in [
        (
            "f32",
            firmware::replay::replay::<f32>(&read(f32_path), &mut scratch),
        ),
        (
            "f64",
            firmware::replay::replay::<f64>(&read(f64_path), &mut scratch),
        ),
    ] {
        match verdict {
            firmware::replay::Verdict::Pass { runs, ticks } => {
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
