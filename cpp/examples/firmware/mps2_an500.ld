/* Memory map of the MPS2-AN500 FPGA image (Cortex-M7, as QEMU's mps2-an500 board models it):
 * ZBT SSRAM1 at 0x00000000 holds the image (code, read-only data, the vector table at reset's
 * VTOR = 0), ZBT SSRAM2/3 at 0x20000000 the data, heap and stack. Both are 4 MiB; the footprint
 * of the planner is far below what a real part's flash and SRAM offer (bench/README.md). */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

STACK_SIZE = 32K;

ENTRY(Reset_Handler)

SECTIONS
{
  .isr_vector : { KEEP(*(.isr_vector)) } > FLASH

  .text : {
    *(.text .text.*)
    *(.glue_7 .glue_7t .vfp11_veneer .v4_bx)
  } > FLASH

  .rodata : ALIGN(8) { *(.rodata .rodata.*) } > FLASH

  .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > FLASH
  .ARM.exidx : {
    __exidx_start = .;
    *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    __exidx_end = .;
  } > FLASH

  .init_array : ALIGN(4) {
    PROVIDE_HIDDEN(__preinit_array_start = .);
    KEEP(*(.preinit_array))
    PROVIDE_HIDDEN(__preinit_array_end = .);
    PROVIDE_HIDDEN(__init_array_start = .);
    KEEP(*(SORT(.init_array.*)))
    KEEP(*(.init_array))
    PROVIDE_HIDDEN(__init_array_end = .);
    PROVIDE_HIDDEN(__fini_array_start = .);
    KEEP(*(SORT(.fini_array.*)))
    KEEP(*(.fini_array))
    PROVIDE_HIDDEN(__fini_array_end = .);
  } > FLASH

  /* Initialised data: stored after the read-only sections, copied to RAM by the startup. */
  _sidata = LOADADDR(.data);
  .data : ALIGN(8) {
    _sdata = .;
    *(.data .data.*)
    . = ALIGN(8);
    _edata = .;
  } > RAM AT > FLASH

  .bss (NOLOAD) : ALIGN(8) {
    _sbss = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(8);
    _ebss = .;
  } > RAM

  /* Heap from the end of .bss up to the stack (startup.cpp: _sbrk), the stack at the top. */
  __heap_start = ALIGN(_ebss, 8);
  _estack = ORIGIN(RAM) + LENGTH(RAM);
  __stack_limit = _estack - STACK_SIZE;
  __heap_end = __stack_limit;
  ASSERT(__heap_start < __heap_end, "no room for the heap")
}
