/* One memory map that fits all three QEMU boards: lm3s6965evb (Cortex-M3),
   mps2-an386 (Cortex-M4F) and microbit (nRF51, Cortex-M0). Flash at 0 and
   RAM at 0x2000_0000; build.rs sets the RAM length per target (16 KiB for
   the microbit, 64 KiB for the others). */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 256K
  RAM   : ORIGIN = 0x20000000, LENGTH = 16K
}
