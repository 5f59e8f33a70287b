/*
 * uart_pl011.c: ARM PrimeCell UART PL011 (Stellaris LM3S6965 UART0; PL011
 * Technical Reference Manual r1p5, 3.2 "Summary of registers"). Registers
 * of UART0 at 0x4000C000: UARTDR (+0x00), UARTFR (+0x18), UARTLCR_H
 * (+0x2C), UARTCR (+0x30), UARTIMSC (+0x38). Each is a 32-bit device
 * register, word-aligned and mapped for the whole run, so the volatile
 * accesses below are safe.
 */

#include "board.h"

#if !defined(BOARD_LM3S6965)
#error "uart_pl011.c is the UART of lm3s6965: the Makefile compiles it for that board only"
#endif

#define UART_BASE 0x4000C000u
#define UART_DR (UART_BASE + 0x00u)
#define UART_FR (UART_BASE + 0x18u)
#define UART_LCRH (UART_BASE + 0x2Cu)
#define UART_CR (UART_BASE + 0x30u)
#define UART_IMSC (UART_BASE + 0x38u)
/** UARTFR bit 4 RXFE: the receive FIFO is empty. */
#define FR_RXFE (1u << 4)
/** UARTFR bit 5 TXFF: the transmit FIFO is full. */
#define FR_TXFF (1u << 5)
/** UARTIMSC bits 4 (RXIM) and 6 (RTIM): receive and receive-timeout. */
#define RX_INTERRUPTS ((1u << 4) | (1u << 6))

/** UART0 is interrupt 5 of the LM3S6965. */
const uint32_t uart_irq = 5;

/** UARTLCR_H: WLEN (bits 5-6) = 0b11, 8 data bits; FEN (bit 4) left 0. */
#define LCRH_8_BITS 0x60u
/** UARTCR: UARTEN (bit 0), TXE (bit 8), RXE (bit 9). */
#define CR_ON 0x301u

void uart_regs_init(void)
{
    /*
     * 8 data bits, the FIFOs left off (one-character holding registers).
     * Not the Rust firmware's 0x70 (FIFOs on): QEMU's PL011 empties its
     * receive FIFO whenever a write changes FEN, so a byte the host sent
     * before this write (the host may write as soon as the UART's socket
     * connects, while the core is still in reset) would be discarded and
     * the first frame arrive corrupt. With FEN unchanged nothing is lost;
     * the host's further bytes wait in QEMU until the core reads.
     */
    REG32(UART_LCRH) = LCRH_8_BITS;
    REG32(UART_CR) = CR_ON;
}

void uart_regs_arm_rx_interrupt(bool on)
{
    REG32(UART_IMSC) = on ? RX_INTERRUPTS : 0u;
}

bool uart_regs_try_read(uint8_t *b)
{
    if ((REG32(UART_FR) & FR_RXFE) != 0u) {
        return false;
    }
    *b = (uint8_t)REG32(UART_DR);
    return true;
}

void uart_regs_write(uint8_t b)
{
    while ((REG32(UART_FR) & FR_TXFF) != 0u) {
    }
    REG32(UART_DR) = b;
}
