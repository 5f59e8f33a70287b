/*
 * clock.c: a 64-bit monotonic clock from the 24-bit SysTick. The counter
 * wraps every WRAP_COUNTS counts (50 ms) and the SysTick exception counts
 * the wraps, so times of any length are measured on every core, the M0 and
 * M3 included.
 *
 * SysTick registers (ARMv6-M / ARMv7-M Architecture Reference Manual,
 * B3.3): SYST_CSR 0xE000E010 (control and status), SYST_RVR 0xE000E014
 * (reload value), SYST_CVR 0xE000E018 (current value; any write clears
 * it). ICSR 0xE000ED04 (Interrupt Control and State Register, B3.2.4) bit
 * 26 PENDSTSET reads 1 while the SysTick exception is pending. All are
 * 32-bit System Control Space registers, present on every Cortex-M and
 * word-aligned, so the volatile accesses below are safe; the clock owns
 * SysTick for the whole run (nothing else reloads it).
 */

#include "board.h"

#define SYST_CSR 0xE000E010u
#define SYST_RVR 0xE000E014u
#define SYST_CVR 0xE000E018u
/** SYST_CSR bit 0 ENABLE: the counter runs. */
#define CSR_ENABLE (1u << 0)
/** SYST_CSR bit 1 TICKINT: a wrap pends the SysTick exception. */
#define CSR_TICKINT (1u << 1)
/** SYST_CSR bit 2 CLKSOURCE: the processor clock. */
#define CSR_CLKSOURCE (1u << 2)
#define SCB_ICSR 0xE000ED04u
#define ICSR_PENDSTSET (1u << 26)

/** Wraps counted by the SysTick exception (the only writer). */
static volatile uint32_t wraps;

void SysTick_Handler(void);
void SysTick_Handler(void) { wraps = wraps + 1u; }

void clock_start(void)
{
    REG32(SYST_CSR) |= CSR_CLKSOURCE;
    REG32(SYST_RVR) = WRAP_COUNTS - 1u;
    REG32(SYST_CVR) = 0u;
    REG32(SYST_CSR) |= CSR_TICKINT;
    REG32(SYST_CSR) |= CSR_ENABLE;
}

/** PRIMASK, and interrupts masked: the start of a critical section. */
static inline uint32_t interrupts_disable(void)
{
    uint32_t primask;
    __asm__ volatile("mrs %0, primask\n\tcpsid i" : "=r"(primask)::"memory");
    return primask;
}

/** Ends a critical section: interrupts back on if they were on before. */
static inline void interrupts_restore(uint32_t primask)
{
    if ((primask & 1u) == 0u) {
        __asm__ volatile("cpsie i" ::: "memory");
    }
}

uint64_t clock_now(void)
{
    uint32_t primask = interrupts_disable();
    uint32_t w = wraps;
    uint32_t current = REG32(SYST_CVR);
    /* A wrap the exception has not yet counted (it waits for this critical
     * section): count it, and read the counter after it. */
    if ((REG32(SCB_ICSR) & ICSR_PENDSTSET) != 0u) {
        w = w + 1u;
        current = REG32(SYST_CVR);
    }
    interrupts_restore(primask);
    return (uint64_t)w * WRAP_COUNTS + (uint64_t)(WRAP_COUNTS - 1u - current);
}

/*
 * The calibration loop: ITERATIONS passes of two instructions, `subs` and
 * `bne`, so 2 * 500 000 = 1 000 000 instructions -- the loop the Rust
 * firmware times (`cortex_m::asm::delay(499_999)`, which runs n + 1 passes
 * of the same two instructions, its top aligned to 8 bytes the same way).
 * The register is a low one ("l"), as Thumb-1 `subs` needs on the M0.
 */
#define ITERATIONS 500000u

uint32_t clock_counts_per_mega_instruction(void)
{
    uint32_t n = ITERATIONS;
    uint64_t t0 = clock_now();
    __asm__ volatile(".p2align 3\n"
                     "1:\n\t"
                     "subs %0, #1\n\t"
                     "bne 1b"
                     : "+l"(n)
                     :
                     : "cc");
    uint64_t counts = clock_now() - t0;
    return counts > UINT32_MAX ? UINT32_MAX : (uint32_t)counts;
}
