/*
 * uart_nrf51.c: Nordic nRF51 UART0 (nRF51 Series Reference Manual v3.0,
 * chapter 29 "UART"). Registers of UART0 at 0x40002000: TASKS_STARTRX
 * (+0x000), TASKS_STARTTX (+0x008), EVENTS_RXDRDY (+0x108), EVENTS_TXDRDY
 * (+0x11C), INTENSET (+0x304), INTENCLR (+0x308), ENABLE (+0x500), RXD
 * (+0x518), TXD (+0x51C). Each is a 32-bit device register, word-aligned
 * and mapped for the whole run, so the volatile accesses below are safe.
 */

#include "board.h"

#if !defined(BOARD_MICROBIT)
#error "uart_nrf51.c is the UART of microbit: the Makefile compiles it for that board only"
#endif

#define UART_BASE 0x40002000u
#define UART_TASKS_STARTRX (UART_BASE + 0x000u)
#define UART_TASKS_STARTTX (UART_BASE + 0x008u)
#define UART_EVENTS_RXDRDY (UART_BASE + 0x108u)
#define UART_EVENTS_TXDRDY (UART_BASE + 0x11Cu)
#define UART_INTENSET (UART_BASE + 0x304u)
#define UART_INTENCLR (UART_BASE + 0x308u)
#define UART_ENABLE (UART_BASE + 0x500u)
#define UART_RXD (UART_BASE + 0x518u)
#define UART_TXD (UART_BASE + 0x51Cu)
/** INTENSET/INTENCLR bit 2: the RXDRDY event's interrupt. */
#define INT_RXDRDY (1u << 2)
/** ENABLE value 4: the UART is enabled. */
#define ENABLE_UART 4u

/** UART0 is peripheral ID 2, so NVIC line 2. */
const uint32_t uart_irq = 2;

void uart_regs_init(void)
{
    REG32(UART_ENABLE) = ENABLE_UART;
    REG32(UART_TASKS_STARTRX) = 1u;
    REG32(UART_TASKS_STARTTX) = 1u;
}

void uart_regs_arm_rx_interrupt(bool on)
{
    REG32(on ? UART_INTENSET : UART_INTENCLR) = INT_RXDRDY;
}

bool uart_regs_try_read(uint8_t *b)
{
    if (REG32(UART_EVENTS_RXDRDY) == 0u) {
        return false;
    }
    REG32(UART_EVENTS_RXDRDY) = 0u;
    *b = (uint8_t)REG32(UART_RXD);
    return true;
}

void uart_regs_write(uint8_t b)
{
    REG32(UART_EVENTS_TXDRDY) = 0u;
    REG32(UART_TXD) = b;
    while (REG32(UART_EVENTS_TXDRDY) == 0u) {
    }
}
