/* Linker script for QEMU's mps2-an386 (Arm MPS2 FPGA image AN386: Cortex-M4
 * with FPv4-SP). Code and read-only data in ZBT SSRAM1 at 0x00000000 (the
 * "flash" of this board; QEMU loads the ELF there), data, bss, heap-less
 * stack in SSRAM2/3 at 0x20000000. On a real Cortex-M4F board change the two
 * MEMORY lines (e.g. STM32F407: FLASH 0x08000000 1M, RAM 0x20000000 128K). */
ENTRY(Reset_Handler)

MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 256K
}

_stack_size = 16K;

SECTIONS
{
  .isr_vector : ALIGN(4)
  {
    KEEP(*(.isr_vector))
  } > FLASH

  .text : ALIGN(4)
  {
    *(.text .text.*)
    *(.rodata .rodata.*)
    . = ALIGN(4);
    __preinit_array_start = .;
    KEEP(*(.preinit_array))
    __preinit_array_end = .;
    __init_array_start = .;
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    __init_array_end = .;
    . = ALIGN(4);
  } > FLASH

  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx : {
    __exidx_start = .;
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    __exidx_end = .;
  } > FLASH

  _sidata = LOADADDR(.data);
  .data : ALIGN(4)
  {
    _sdata = .;
    *(.data .data.*)
    . = ALIGN(4);
    _edata = .;
  } > RAM AT > FLASH

  .bss (NOLOAD) : ALIGN(4)
  {
    _sbss = .;
    *(.bss .bss.*)
    *(COMMON)
    . = ALIGN(4);
    _ebss = .;
    /* newlib's sbrk (nosys) looks for `end`; nothing on the step path uses it */
    end = .;
  } > RAM

  .stack (NOLOAD) : ALIGN(8)
  {
    . = . + _stack_size;
    . = ALIGN(8);
    _estack = .;
  } > RAM

  /DISCARD/ : { *(.note.GNU-stack) }
}
