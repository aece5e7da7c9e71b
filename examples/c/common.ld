/* Sections of both boards: the vector table first in flash, code and read-only data, then the
 * initialised data (copied to RAM by the startup code) and the zeroed data; the stack grows
 * down from the end of RAM. */
ENTRY(reset_handler)
_stack_top = ORIGIN(RAM) + LENGTH(RAM);

SECTIONS
{
  .vectors : { LONG(_stack_top); KEEP(*(.vectors)) } > FLASH
  .text : { *(.text .text.*) } > FLASH
  .rodata : { *(.rodata .rodata.*) } > FLASH
  .ARM.exidx : { *(.ARM.exidx .ARM.exidx.*) } > FLASH
  .data : ALIGN(8)
  {
    _data_start = .;
    *(.data .data.*)
    . = ALIGN(8);
    _data_end = .;
  } > RAM AT > FLASH
  _data_load = LOADADDR(.data);
  .bss (NOLOAD) : ALIGN(8)
  {
    _bss_start = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(8);
    _bss_end = .;
  } > RAM
}
