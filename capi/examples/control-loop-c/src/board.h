/*
 * board.h: what differs between the emulated boards, and what touches
 * hardware: the UART, the SysTick clock, the stack high-water mark, the
 * semihosting console and the fault handlers.
 *
 * | BOARD (QEMU machine) | core       | UART                            | SysTick clock |
 * |----------------------|------------|---------------------------------|---------------|
 * | lm3s6965 (lm3s6965evb) | Cortex-M3  | PL011 UART0 at 0x4000C000, IRQ 5 | 12.5 MHz |
 * | mps2 (mps2-an386)    | Cortex-M4F | CMSDK APB UART0 at 0x40004000, IRQ 0 | 25 MHz |
 * | microbit (nRF51822)  | Cortex-M0  | nRF51 UART0 at 0x40002000, IRQ 2 | 16 MHz |
 *
 * (QEMU 7.2's clocks: with `-icount shift=5` one instruction is 32 ns of
 * virtual time, so a million instructions measure 400 000, 800 000 and
 * 512 000 counts on the three boards.)
 *
 * The Makefile defines exactly one of BOARD_LM3S6965, BOARD_MPS2 and
 * BOARD_MICROBIT.
 */

#ifndef BOARD_H
#define BOARD_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#if defined(BOARD_LM3S6965)
/** SysTick counts per second (the core clock as QEMU models it). */
#define TIMER_HZ 12500000u
#elif defined(BOARD_MPS2)
#define TIMER_HZ 25000000u
#elif defined(BOARD_MICROBIT)
#define TIMER_HZ 16000000u
#else
#error "define BOARD_LM3S6965, BOARD_MPS2 or BOARD_MICROBIT"
#endif

/**
 * Counts between SysTick wraps: 50 ms, under the 2^24 limit of the 24-bit
 * counter even at 168 MHz (8.4 million counts).
 */
#define WRAP_COUNTS (TIMER_HZ / 20u)

/** Volatile access to one 32-bit memory-mapped register. */
#define REG32(addr) (*(volatile uint32_t *)(uintptr_t)(addr))

/* The UART (uart.c, with the board's registers in uart_<part>.c). */

/** Enables the UART (receiver and transmitter) and its interrupt line. */
void uart_init(void);
/** The next received byte, waiting for it asleep in `wfi`. */
uint8_t uart_read_byte(void);
/** Sends every byte, waiting for room. */
void uart_write_all(const uint8_t *bytes, size_t len);
/** The receive interrupt: masks it again, so the main loop reads the byte. */
void uart_on_interrupt(void);

/* The part's UART registers (uart_<part>.c). */

/** The UART's interrupt number (its NVIC line). */
extern const uint32_t uart_irq;
/** Configures and enables the UART. */
void uart_regs_init(void);
/** Unmasks (on) or masks (off) the receive interrupt. */
void uart_regs_arm_rx_interrupt(bool on);
/** A received byte into `*b` and true, or false when none is waiting. */
bool uart_regs_try_read(uint8_t *b);
/** Sends one byte, waiting for room in the transmitter. */
void uart_regs_write(uint8_t b);

/* The clock (clock.c). */

/** Starts the 64-bit clock; SysTick then wakes the core every 50 ms. */
void clock_start(void);
/** Counts since clock_start(). */
uint64_t clock_now(void);
/** Counts per 1 000 000 instructions, timed on a loop of known length. */
uint32_t clock_counts_per_mega_instruction(void);

/* Reset, faults, semihosting (startup.c). */

/** The deepest the stack has reached since reset (bytes). */
uint32_t stack_high_water(void);
/** Prints `firmware: FAIL <what>` on the semihosting console and exits
 * with a failing status. */
__attribute__((noreturn)) void fail(const char *what);

/** Sleeps until an interrupt or event. */
static inline void wait_for_interrupt(void) { __asm__ volatile("wfi" ::: "memory"); }

#endif /* BOARD_H */
