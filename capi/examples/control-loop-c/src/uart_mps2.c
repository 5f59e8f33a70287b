/*
 * uart_mps2.c: ARM CMSDK APB UART (UART0 of the MPS2 FPGA images; ARM
 * Cortex-M System Design Kit Technical Reference Manual, 4.3 "UART").
 * Registers of UART0 at 0x40004000: DATA (+0x00), STATE (+0x04), CTRL
 * (+0x08), INTSTATUS/INTCLEAR (+0x0C), BAUDDIV (+0x10). Each is a 32-bit
 * device register, word-aligned and mapped for the whole run, so the
 * volatile accesses below are safe.
 */

#include "board.h"

#if !defined(BOARD_MPS2)
#error "uart_mps2.c is the UART of mps2: the Makefile compiles it for that board only"
#endif

#define UART_BASE 0x40004000u
#define UART_DATA (UART_BASE + 0x00u)
#define UART_STATE (UART_BASE + 0x04u)
#define UART_CTRL (UART_BASE + 0x08u)
#define UART_INTSTATUS (UART_BASE + 0x0Cu)
#define UART_BAUDDIV (UART_BASE + 0x10u)
/** STATE bit 0: transmit buffer full. */
#define STATE_TX_FULL (1u << 0)
/** STATE bit 1: receive buffer full. */
#define STATE_RX_FULL (1u << 1)
/** CTRL bits 0 and 1: transmitter and receiver enabled. */
#define CTRL_ON 0x3u
/** CTRL bit 3: receive interrupt enabled. */
#define CTRL_RX_INTERRUPT (1u << 3)
/** INTSTATUS bit 1: the receive interrupt (write 1 to clear). */
#define INT_RX (1u << 1)

/** UART0's receive interrupt is IRQ 0 on the AN385/AN386 images. */
const uint32_t uart_irq = 0;

void uart_regs_init(void)
{
    /* The smallest divider the part accepts; then TX and RX on. */
    REG32(UART_BAUDDIV) = 16u;
    REG32(UART_CTRL) = CTRL_ON;
}

void uart_regs_arm_rx_interrupt(bool on)
{
    if (on) {
        REG32(UART_CTRL) = CTRL_ON | CTRL_RX_INTERRUPT;
    } else {
        REG32(UART_CTRL) = CTRL_ON;
        REG32(UART_INTSTATUS) = INT_RX;
    }
}

bool uart_regs_try_read(uint8_t *b)
{
    if ((REG32(UART_STATE) & STATE_RX_FULL) == 0u) {
        return false;
    }
    *b = (uint8_t)REG32(UART_DATA);
    return true;
}

void uart_regs_write(uint8_t b)
{
    while ((REG32(UART_STATE) & STATE_TX_FULL) != 0u) {
    }
    REG32(UART_DATA) = b;
}
