/* The sections of the C control loop; the MEMORY regions come from the
   board's memory-<board>.ld, given first on the command line. Flash holds
   the vector table (at 0, where the core fetches it at reset), code,
   read-only data and the initial .data; RAM holds .data, .bss, and the
   stack from the end of .bss to the top of RAM. */

ENTRY(Reset_Handler)

SECTIONS
{
  .vector_table ORIGIN(FLASH) :
  {
    KEEP(*(.vector_table))
  } > FLASH

  .text :
  {
    *(.text .text.*)
  } > FLASH

  .rodata : ALIGN(4)
  {
    *(.rodata .rodata.*)
    . = ALIGN(4);
  } > FLASH

  .data : ALIGN(4)
  {
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);

  .bss (NOLOAD) : ALIGN(4)
  {
    __bss_start = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM

  /* The stack: full-descending from the top of RAM (8-byte aligned, as
     the AAPCS wants at a public interface) down to the end of .bss. */
  __stack_top = ORIGIN(RAM) + LENGTH(RAM);
  __stack_limit = ALIGN(__bss_end, 8);
  ASSERT(__stack_limit < __stack_top, "no RAM left for the stack")

  /* Unwinding tables: the Rust library is built with panic = abort and
     C needs none; like cortex-m-rt's link.x, drop them. */
  /DISCARD/ :
  {
    *(.ARM.exidx .ARM.exidx.*)
    *(.ARM.extab .ARM.extab.*)
  }
}
