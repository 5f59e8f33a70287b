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

    static TRACE: &[u8] = include_bytes!(env!("GOLDEN_TRACE_PATH"));

    #[entry]
    fn main() -> ! {
        let mut scratch = [0u8; 1024];
        let verdict = replay(TRACE, &mut scratch);
        match verdict {
            Verdict::Pass { runs, ticks } => {
                hprintln!("replay: PASS runs={} ticks={}", runs, ticks);
                debug::exit(debug::EXIT_SUCCESS);
            }
            other => {
                hprintln!("replay: FAIL {:?}", other);
                debug::exit(debug::EXIT_FAILURE);
            }
        }
        #[allow(clippy::empty_loop)]
        loop {}
    }

    mod panic_exit {
        use core::panic::PanicInfo;
        use cortex_m_semihosting::{debug, hprintln};

        #[panic_handler]
        fn panic(info: &PanicInfo) -> ! {
            hprintln!("replay: PANIC {}", info);
            debug::exit(debug::EXIT_FAILURE);
            #[allow(clippy::empty_loop)]
            loop {}
        }
    }
}

#[cfg(not(target_os = "none"))]
fn main() {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: firmware-example TRACE.bin");
        std::process::exit(2);
    };
    let trace = match std::fs::read(&path) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("firmware-example: cannot read {path}: {e}");
            std::process::exit(2);
        }
    };
    let mut scratch = [0u8; 1024];
    match replay::replay(&trace, &mut scratch) {
        replay::Verdict::Pass { runs, ticks } => println!("replay: PASS runs={runs} ticks={ticks}"),
        other => {
            println!("replay: FAIL {other:?}");
            std::process::exit(1);
        }
    }
}
