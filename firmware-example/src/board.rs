//! What differs between the three emulated boards, and what touches
//! hardware: the UART, the SysTick clock, the stack high-water mark,
//! semihosting file reads, and the fault and panic handlers. Cortex-M only.
//!
//! | board (QEMU machine) | core | UART | SysTick clock |
//! |---|---|---|---|
//! | `lm3s6965evb` | Cortex-M3 | PL011 UART0 at `0x4000_C000` | 12.5 MHz |
//! | `mps2-an386` | Cortex-M4F | CMSDK APB UART0 at `0x4000_4000` | 25 MHz |
//! | `microbit` (nRF51822) | Cortex-M0 | nRF51 UART0 at `0x4000_2000` | 16 MHz |
//!
//! (The clocks are QEMU 7.2's: with `-icount shift=5` one instruction is
//! 32 ns of virtual time, and a million instructions measure 400 000, 800 000
//! and 512 000 counts on the three boards.)
//!
//! Registers are reached by volatile loads and stores at the addresses of
//! each part's manual; nothing else in the firmware uses `unsafe`.

#![allow(unsafe_code)]

/// Volatile access to one 32-bit device register.
fn read(addr: usize) -> u32 {
    // SAFETY: every caller passes a register address of this board's UART,
    // word-aligned and mapped for as long as the program runs.
    unsafe { core::ptr::read_volatile(addr as *const u32) }
}

fn write(addr: usize, value: u32) {
    // SAFETY: as for `read`.
    unsafe { core::ptr::write_volatile(addr as *mut u32, value) }
}

/// The board's UART: blocking byte reads and writes by polling.
pub mod uart {
    #[cfg(board = "lm3s6965")]
    mod regs {
        //! ARM PrimeCell PL011 (Stellaris UART0).
        const BASE: usize = 0x4000_C000;
        const DR: usize = BASE;
        const FR: usize = BASE + 0x18;
        const LCRH: usize = BASE + 0x2C;
        const CR: usize = BASE + 0x30;
        const IMSC: usize = BASE + 0x38;
        const FR_RXFE: u32 = 1 << 4;
        const FR_TXFF: u32 = 1 << 5;
        /// Receive and receive-timeout interrupts.
        const RX_INTERRUPTS: u32 = (1 << 4) | (1 << 6);
        pub const IRQ: u32 = 5;

        pub fn init() {
            // 8 data bits, FIFOs left off: QEMU's PL011 empties its receive
            // FIFO whenever FEN changes, so switching it on here could drop
            // a byte the host sent before this line ran (seen as a corrupt
            // first frame under load). UART, transmitter, receiver on.
            super::super::write(LCRH, 0x60);
            super::super::write(CR, 0x301);
        }
        pub fn arm_rx_interrupt(on: bool) {
            super::super::write(IMSC, if on { RX_INTERRUPTS } else { 0 });
        }
        pub fn try_read() -> Option<u8> {
            (super::super::read(FR) & FR_RXFE == 0).then(|| super::super::read(DR) as u8)
        }
        pub fn write(b: u8) {
            while super::super::read(FR) & FR_TXFF != 0 {}
            super::super::write(DR, u32::from(b));
        }
    }

    #[cfg(board = "mps2")]
    mod regs {
        //! ARM CMSDK APB UART (MPS2 UART0).
        const BASE: usize = 0x4000_4000;
        const DATA: usize = BASE;
        const STATE: usize = BASE + 0x04;
        const CTRL: usize = BASE + 0x08;
        const INTSTATUS: usize = BASE + 0x0C;
        const BAUDDIV: usize = BASE + 0x10;
        const STATE_TX_FULL: u32 = 1 << 0;
        const STATE_RX_FULL: u32 = 1 << 1;
        const CTRL_ON: u32 = 0x3;
        const CTRL_RX_INTERRUPT: u32 = 1 << 3;
        const INT_RX: u32 = 1 << 1;
        pub const IRQ: u32 = 0;

        pub fn init() {
            // The smallest divider the part accepts; then TX and RX on.
            super::super::write(BAUDDIV, 16);
            super::super::write(CTRL, CTRL_ON);
        }
        pub fn arm_rx_interrupt(on: bool) {
            if on {
                super::super::write(CTRL, CTRL_ON | CTRL_RX_INTERRUPT);
            } else {
                super::super::write(CTRL, CTRL_ON);
                super::super::write(INTSTATUS, INT_RX);
            }
        }
        pub fn try_read() -> Option<u8> {
            (super::super::read(STATE) & STATE_RX_FULL != 0).then(|| super::super::read(DATA) as u8)
        }
        pub fn write(b: u8) {
            while super::super::read(STATE) & STATE_TX_FULL != 0 {}
            super::super::write(DATA, u32::from(b));
        }
    }

    #[cfg(board = "microbit")]
    mod regs {
        //! Nordic nRF51 UART0.
        const BASE: usize = 0x4000_2000;
        const STARTRX: usize = BASE;
        const STARTTX: usize = BASE + 0x008;
        const RXDRDY: usize = BASE + 0x108;
        const TXDRDY: usize = BASE + 0x11C;
        const INTENSET: usize = BASE + 0x304;
        const INTENCLR: usize = BASE + 0x308;
        const INT_RXDRDY: u32 = 1 << 2;
        const ENABLE: usize = BASE + 0x500;
        pub const IRQ: u32 = 2;
        const RXD: usize = BASE + 0x518;
        const TXD: usize = BASE + 0x51C;

        pub fn init() {
            super::super::write(ENABLE, 4);
            super::super::write(STARTRX, 1);
            super::super::write(STARTTX, 1);
        }
        pub fn arm_rx_interrupt(on: bool) {
            super::super::write(if on { INTENSET } else { INTENCLR }, INT_RXDRDY);
        }
        pub fn try_read() -> Option<u8> {
            if super::super::read(RXDRDY) == 0 {
                return None;
            }
            super::super::write(RXDRDY, 0);
            Some(super::super::read(RXD) as u8)
        }
        pub fn write(b: u8) {
            super::super::write(TXDRDY, 0);
            super::super::write(TXD, u32::from(b));
            while super::super::read(TXDRDY) == 0 {}
        }
    }

    /// NVIC's interrupt set-enable register for IRQs 0-31.
    const NVIC_ISER0: usize = 0xE000_E100;

    /// Enables the UART (receiver and transmitter) and its interrupt line.
    pub fn init() {
        regs::init();
        super::write(NVIC_ISER0, 1 << regs::IRQ);
    }

    /// The next received byte, waiting for it asleep: the receive interrupt
    /// wakes the core (its handler, [`on_interrupt`], masks it again). A
    /// core polling a device register keeps an emulator's device lock
    /// busy; a sleeping one lets the bytes in.
    pub fn read_byte() -> u8 {
        loop {
            if let Some(b) = regs::try_read() {
                return b;
            }
            regs::arm_rx_interrupt(true);
            // A byte that arrived before the interrupt was armed.
            if let Some(b) = regs::try_read() {
                regs::arm_rx_interrupt(false);
                return b;
            }
            cortex_m::asm::wfi();
        }
    }

    /// The receive interrupt: masks it, so the main loop reads the byte.
    pub fn on_interrupt() {
        regs::arm_rx_interrupt(false);
    }

    /// The byte waiting in the UART, if there is one, without waiting (for
    /// an application whose own interrupt handler takes the bytes).
    pub fn try_read() -> Option<u8> {
        regs::try_read()
    }

    /// Arms (`true`) or masks the receive interrupt, for such an
    /// application. A masked UART keeps the byte it holds for the next read.
    pub fn listen(on: bool) {
        regs::arm_rx_interrupt(on);
    }

    /// Sends every byte, waiting for room.
    pub fn write_all(bytes: &[u8]) {
        for &b in bytes {
            regs::write(b);
        }
    }
}

/// A 64-bit monotonic clock from the 24-bit SysTick: the counter wraps every
/// [`WRAP_COUNTS`] counts (50 ms) and the exception counts the wraps, so
/// times of any length are measured on every core, the M0 and M3 included.
pub mod clock {
    use core::cell::Cell;
    use cortex_m::interrupt::{self, Mutex};
    use cortex_m::peripheral::{SCB, SYST, syst::SystClkSource};

    /// SysTick counts per second (the core clock as QEMU models it).
    #[cfg(board = "lm3s6965")]
    pub const TIMER_HZ: u32 = 12_500_000;
    /// SysTick counts per second (the core clock as QEMU models it).
    #[cfg(board = "mps2")]
    pub const TIMER_HZ: u32 = 25_000_000;
    /// SysTick counts per second (the core clock as QEMU models it).
    #[cfg(board = "microbit")]
    pub const TIMER_HZ: u32 = 16_000_000;

    /// Counts between wraps: 50 ms, under the 2^24 limit even at 168 MHz
    /// (8.4 million counts; a whole 100 ms period would not fit there).
    pub const WRAP_COUNTS: u32 = TIMER_HZ / 20;

    static WRAPS: Mutex<Cell<u32>> = Mutex::new(Cell::new(0));

    #[cortex_m_rt::exception]
    fn SysTick() {
        interrupt::free(|cs| {
            let w = WRAPS.borrow(cs);
            w.set(w.get().wrapping_add(1));
        });
    }

    /// Starts the clock; the SysTick exception then wakes the core every
    /// 50 ms. Takes the timer for good: nothing else may reload it.
    pub fn start(mut syst: SYST) {
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(WRAP_COUNTS - 1);
        syst.clear_current();
        syst.enable_interrupt();
        syst.enable_counter();
    }

    /// Counts since [`start`].
    pub fn now() -> u64 {
        interrupt::free(|cs| {
            let mut wraps = WRAPS.borrow(cs).get();
            let mut current = SYST::get_current();
            // A wrap the exception has not yet counted (it waits for this
            // critical section): count it, and read the counter after it.
            if SCB::is_pendst_pending() {
                wraps = wraps.wrapping_add(1);
                current = SYST::get_current();
            }
            u64::from(wraps) * u64::from(WRAP_COUNTS) + u64::from(WRAP_COUNTS - 1 - current)
        })
    }

    /// Counts per 1 000 000 instructions: a delay loop of known length,
    /// timed. `cortex_m::asm::delay(n)` (cortex-m 0.7.10) runs `n + 1`
    /// iterations of two instructions (`subs`, `bne`), so `delay(499_999)`
    /// is 1 000 000 instructions.
    pub fn counts_per_mega_instruction() -> u32 {
        let t0 = now();
        cortex_m::asm::delay(499_999);
        u32::try_from(now() - t0).unwrap_or(u32::MAX)
    }
}

/// Stack high-water: cortex-m-rt's `paint-stack` fills the stack with
/// `0xCCCC_CCCC` at reset; the lowest word no longer holding it marks the
/// deepest the stack has reached.
pub fn stack_high_water() -> usize {
    unsafe extern "C" {
        static _stack_start: u32;
        static _stack_end: u32;
    }
    let bottom = core::ptr::addr_of!(_stack_end) as usize;
    let top = core::ptr::addr_of!(_stack_start) as usize;
    let mut p = bottom;
    // SAFETY: the linker places `_stack_end` below `_stack_start`, both
    // word-aligned in RAM; every word between them is RAM that the program
    // owns, read with volatile loads only.
    while p < top && unsafe { core::ptr::read_volatile(p as *const u32) } == 0xCCCC_CCCC {
        p += 4;
    }
    top - p
}

/// Reading a host file through semihosting (the debugger's, or QEMU's,
/// file I/O).
pub mod host_file {
    use cortex_m_semihosting::{nr, syscall};

    /// An open host file.
    #[derive(Debug)]
    pub struct File(usize);

    impl File {
        /// Opens `path` (NUL-terminated) for binary reading.
        pub fn open(path: &core::ffi::CStr) -> Option<Self> {
            let bytes = path.to_bytes();
            // Mode 1: "rb".
            let args = [bytes.as_ptr() as usize, 1, bytes.len()];
            // SAFETY: SYS_OPEN reads `len` bytes of the NUL-terminated
            // string the first argument points to; both outlive the call.
            let fd = unsafe { syscall(nr::OPEN, &args) };
            (fd != usize::MAX).then_some(Self(fd))
        }

        /// Reads up to `buf.len()` bytes; 0 at the end of the file.
        pub fn read(&mut self, buf: &mut [u8]) -> usize {
            let args = [self.0, buf.as_mut_ptr() as usize, buf.len()];
            // SAFETY: SYS_READ writes at most `len` bytes into the buffer
            // the second argument points to, which is borrowed mutably for
            // the call. It returns the number of bytes it did not read.
            let not_read = unsafe { syscall(nr::READ, &args) };
            buf.len().saturating_sub(not_read)
        }
    }

    impl Drop for File {
        fn drop(&mut self) {
            let args = [self.0];
            // SAFETY: SYS_CLOSE takes the handle SYS_OPEN returned.
            unsafe { syscall(nr::CLOSE, &args) };
        }
    }
}

/// Ends the run: prints `firmware: FAIL` and `what` on the semihosting
/// console and exits with a failing status.
pub fn fail(what: &str) -> ! {
    cortex_m_semihosting::hprintln!("firmware: FAIL {}", what);
    cortex_m_semihosting::debug::exit(cortex_m_semihosting::debug::EXIT_FAILURE);
    #[allow(clippy::empty_loop)]
    loop {}
}

/// Every device interrupt: the only one enabled is the UART's receive.
#[cortex_m_rt::exception]
unsafe fn DefaultHandler(_irqn: i16) {
    uart::on_interrupt();
}

/// A fault (a stack overflow, say) ends the run with a message and a
/// failing exit status instead of a silent hang.
#[cortex_m_rt::exception]
unsafe fn HardFault(_frame: &cortex_m_rt::ExceptionFrame) -> ! {
    fail("hard fault")
}

#[panic_handler]
fn panic(_info: &core::panic::PanicInfo) -> ! {
    // No message formatting: it would cost flash for a path the core never
    // takes (it does not panic).
    fail("panic")
}
