/*
 * fault_test.c: a check of the fault path, not part of the control loop.
 * Linked with the same startup, clock and UART code as the firmware, it
 * executes a permanently undefined instruction; the core takes HardFault
 * (on the M3 and M4F the UsageFault it raises escalates, being disabled at
 * reset), whose handler must print `firmware: FAIL hard fault` on the
 * semihosting console and exit with a failing status. The hil script runs
 * it under QEMU on each board before the study.
 */

#include "board.h"

int main(void)
{
    uart_init();
    clock_start();
    __asm__ volatile("udf #0" ::: "memory");
    fail("no fault taken");
}
