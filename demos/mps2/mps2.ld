/* demos/board.c on QEMU's MPS2 boards (mps2-an386: Cortex-M4F; mps2-an385:
 * Cortex-M3, for the M0+ build's Thumb-1 code): everything in the 4 MB
 * of SSRAM at address 0, which QEMU models as RAM and loads the ELF's
 * sections into in place (so .data needs no copy); the stack at its top. */
ENTRY(board_reset)
MEMORY
{
    RAM (rwx) : ORIGIN = 0x00000000, LENGTH = 4M
}
SECTIONS
{
    .vectors : { KEEP(*(.vectors)) } > RAM
    .text : { *(.text .text.*) *(.rodata .rodata.*) } > RAM
    .ARM.exidx : { *(.ARM.exidx*) } > RAM
    .data : { *(.data .data.*) } > RAM
    .bss (NOLOAD) : { __bss_start = .; *(.bss .bss.* COMMON) . = ALIGN(4); __bss_end = .; } > RAM
    __stack_top = ORIGIN(RAM) + LENGTH(RAM);
    ASSERT(__bss_end + 0x10000 <= __stack_top, "board: less than 64 KiB left for the stack")
}
