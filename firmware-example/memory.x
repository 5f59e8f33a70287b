/* One memory map that fits all three QEMU boards: lm3s6965evb (Cortex-M3),
   mps2-an386 (Cortex-M4F) and microbit (nRF51, Cortex-M0). Flash at 0 and
   16 KiB of RAM at 0x2000_0000 is what the smallest of them has. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 256K
  RAM   : ORIGIN = 0x20000000, LENGTH = 16K
}
