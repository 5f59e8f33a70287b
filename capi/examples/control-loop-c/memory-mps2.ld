/* The memory of mps2-an386 (Cortex-M4F): SSRAM at 0 and at 0x20000000, of which 256 KiB and 64 KiB are used, as the Rust firmware does. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 256K
  RAM   : ORIGIN = 0x20000000, LENGTH = 64K
}
