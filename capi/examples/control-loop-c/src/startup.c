/*
 * startup.c: the vector table, the reset sequence (stack painting, FPU,
 * .data and .bss), the exception handlers, the semihosting console and the
 * stack high-water mark.
 */

#include "board.h"

int main(void);

/* Linker-script symbols (link.ld): addresses only, never read as values. */
extern uint32_t __stack_top;   /* the top of RAM: the initial stack pointer */
extern uint32_t __stack_limit; /* the end of .bss: the lowest stack address */
extern uint32_t __data_start, __data_end, __data_load;
extern uint32_t __bss_start, __bss_end;

void Reset_Handler(void);
void reset_continue(void);
void Fault_Handler(void);
void Default_Handler(void);
void SysTick_Handler(void);

/* ---- semihosting (ARM "Semihosting for AArch32 and AArch64", 2.0) ---- */

/** SYS_WRITE0: writes a NUL-terminated string to the debug console. */
#define SYS_WRITE0 0x04
/** SYS_EXIT: ends the program; on AArch32 r1 is the reason code. */
#define SYS_EXIT 0x18
/** ADP_Stopped_RunTimeErrorUnknown: QEMU exits with status 1. */
#define ADP_STOPPED_RUN_TIME_ERROR_UNKNOWN 0x20023u

/** One semihosting call: the operation in r0, its argument in r1, then
 * `bkpt 0xAB`, which QEMU (`-semihosting-config enable=on`) serves. */
static uint32_t semihosting(uint32_t op, uintptr_t arg)
{
    register uint32_t r0 __asm__("r0") = op;
    register uintptr_t r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

static void console_write(const char *s) { (void)semihosting(SYS_WRITE0, (uintptr_t)s); }

void fail(const char *what)
{
    console_write("firmware: FAIL ");
    console_write(what);
    console_write("\n");
    (void)semihosting(SYS_EXIT, ADP_STOPPED_RUN_TIME_ERROR_UNKNOWN);
    for (;;) {
    }
}

/* ---- exceptions ---- */

/** NMI, HardFault and (M3/M4F) MemManage, BusFault, UsageFault: a fault
 * (a stack overflow, say) ends the run with a message and a failing exit
 * status instead of a silent hang. */
void Fault_Handler(void) { fail("hard fault"); }

/** Every device interrupt: the only one enabled is the UART's receive. */
void Default_Handler(void) { uart_on_interrupt(); }

/** The device interrupt lines the table fills (IRQ 0-31). */
#define DEVICE_VECTORS 32

/** The vector table (ARMv6-M / ARMv7-M ARM, B1.5.3): the initial stack
 * pointer, then the handlers; link.ld places it at address 0. */
struct vector_table {
    uint32_t *initial_sp;
    void (*exceptions[15])(void);
    void (*interrupts[DEVICE_VECTORS])(void);
};

__attribute__((section(".vector_table"), used)) static const struct vector_table vectors = {
    .initial_sp = &__stack_top,
    .exceptions =
        {
            Reset_Handler,   /*  1 Reset */
            Fault_Handler,   /*  2 NMI */
            Fault_Handler,   /*  3 HardFault */
            Fault_Handler,   /*  4 MemManage (reserved on ARMv6-M) */
            Fault_Handler,   /*  5 BusFault (reserved on ARMv6-M) */
            Fault_Handler,   /*  6 UsageFault (reserved on ARMv6-M) */
            0,               /*  7 reserved */
            0,               /*  8 reserved */
            0,               /*  9 reserved */
            0,               /* 10 reserved */
            Default_Handler, /* 11 SVCall */
            Default_Handler, /* 12 DebugMonitor (reserved on ARMv6-M) */
            0,               /* 13 reserved */
            Default_Handler, /* 14 PendSV */
            SysTick_Handler, /* 15 SysTick */
        },
    .interrupts =
        {
            Default_Handler, Default_Handler, Default_Handler, Default_Handler,
            Default_Handler, Default_Handler, Default_Handler, Default_Handler,
            Default_Handler, Default_Handler, Default_Handler, Default_Handler,
            Default_Handler, Default_Handler, Default_Handler, Default_Handler,
            Default_Handler, Default_Handler, Default_Handler, Default_Handler,
            Default_Handler, Default_Handler, Default_Handler, Default_Handler,
            Default_Handler, Default_Handler, Default_Handler, Default_Handler,
            Default_Handler, Default_Handler, Default_Handler, Default_Handler,
        },
};

/* ---- reset ---- */

/** The stack's fill at reset; a word no longer holding it has been used. */
#define STACK_PAINT 0xCCCCCCCCu

/*
 * Reset, in registers only (no stack yet): paints the whole stack region
 * [__stack_limit, __stack_top) with STACK_PAINT, enables the FPU on a core
 * that has one (CPACR 0xE000ED88, ARMv7-M ARM B3.2.20: CP10 and CP11 full
 * access, bits 20-23; then `dsb`/`isb` so the next instruction sees it),
 * and goes on in C. Thumb-1 instructions only, so the M0 runs it too.
 */
__attribute__((naked, noreturn)) void Reset_Handler(void)
{
    __asm__ volatile("ldr r0, =__stack_limit\n\t"
                     "ldr r1, =__stack_top\n\t"
                     "ldr r2, =0xCCCCCCCC\n"
                     "1:\n\t"
                     "cmp r0, r1\n\t"
                     "bhs 2f\n\t"
                     "str r2, [r0]\n\t"
                     "adds r0, #4\n\t"
                     "b 1b\n"
                     "2:\n\t"
#if defined(__ARM_FP)
                     "ldr r0, =0xE000ED88\n\t"
                     "ldr r1, [r0]\n\t"
                     "ldr r2, =0x00F00000\n\t"
                     "orrs r1, r2\n\t"
                     "str r1, [r0]\n\t"
                     "dsb\n\t"
                     "isb\n\t"
#endif
                     "bl reset_continue\n\t"
                     ".ltorg");
}

/** The rest of reset: .data from flash, .bss zeroed, then main. */
__attribute__((noreturn, used)) void reset_continue(void)
{
    /* Safe: the linker script bounds both regions in RAM, word-aligned;
     * nothing has used them yet. Volatile so the loops stay loops (no call
     * into the library before its data is in place). */
    volatile uint32_t *dst = &__data_start;
    const uint32_t *src = &__data_load;
    while (dst < &__data_end) {
        *dst++ = *src++;
    }
    for (volatile uint32_t *p = &__bss_start; p < &__bss_end; p++) {
        *p = 0u;
    }
    (void)main();
    fail("main returned");
}

uint32_t stack_high_water(void)
{
    /* Safe: every word of [__stack_limit, __stack_top) is RAM the program
     * owns (link.ld), read with volatile loads only. */
    const volatile uint32_t *p = &__stack_limit;
    const volatile uint32_t *top = &__stack_top;
    while (p < top && *p == STACK_PAINT) {
        p++;
    }
    return (uint32_t)((uintptr_t)top - (uintptr_t)p);
}
