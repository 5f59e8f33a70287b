/* The memory of lm3s6965evb (Cortex-M3): 256 KiB flash, 64 KiB RAM. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 256K
  RAM   : ORIGIN = 0x20000000, LENGTH = 64K
}
