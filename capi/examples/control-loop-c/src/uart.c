/*
 * uart.c: blocking byte reads and writes on the board's UART. Reads sleep
 * in `wfi` until the receive interrupt: a core polling a device register
 * keeps the emulator's device lock busy (QEMU then lets bytes in very
 * slowly); a sleeping one lets them in.
 */

#include "board.h"

/*
 * NVIC_ISER0, the NVIC's Interrupt Set-Enable Register for IRQs 0-31
 * (ARMv6-M / ARMv7-M Architecture Reference Manual, B3.4): writing a 1 bit
 * enables that interrupt line, 0 bits change nothing.
 */
#define NVIC_ISER0 0xE000E100u

void uart_init(void)
{
    uart_regs_init();
    /* Safe: a write-one-to-set register; only the UART's line is set. */
    REG32(NVIC_ISER0) = 1u << uart_irq;
}

uint8_t uart_read_byte(void)
{
    uint8_t b;
    for (;;) {
        if (uart_regs_try_read(&b)) {
            return b;
        }
        uart_regs_arm_rx_interrupt(true);
        /* A byte that arrived before the interrupt was armed. */
        if (uart_regs_try_read(&b)) {
            uart_regs_arm_rx_interrupt(false);
            return b;
        }
        /* A byte arriving after the check pends the (unmasked) interrupt,
         * whose handler masks it again; `wfi` then returns at the latest
         * at the next SysTick wrap, and the loop reads the byte. */
        wait_for_interrupt();
    }
}

void uart_on_interrupt(void) { uart_regs_arm_rx_interrupt(false); }

void uart_write_all(const uint8_t *bytes, size_t len)
{
    for (size_t i = 0; i < len; i++) {
        uart_regs_write(bytes[i]);
    }
}
