/* SPDX-License-Identifier: Apache-2.0 */
/* STM32F405RG/VG memory map (RM0090 section 2.3). The stack sits at the
 * BOTTOM of SRAM: an overflow runs into the unmapped space below 0x20000000
 * and faults at once instead of silently overwriting .data/.bss.
 * CCM (64 KB, CPU-only, no DMA) has a NOLOAD section for future buffers;
 * note that QEMU's netduinoplus2 does not map CCM: touching it there faults. */

ENTRY(isr_reset)

MEMORY
{
    FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 1024K
    SRAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 128K
    CCM   (rw)  : ORIGIN = 0x10000000, LENGTH = 64K
}

/* Main stack (MSP) reserved for thread mode and every interrupt handler. */
tfg_stack_reserve = 8K;

SECTIONS
{
    tfg_flash_start = ORIGIN(FLASH);

    .isr_vector ORIGIN(FLASH) :
    {
        KEEP(*(.isr_vector))
    } > FLASH

    .text : ALIGN(4)
    {
        *(.text .text.*)
        *(.rodata .rodata.*)
        . = ALIGN(4);
    } > FLASH

    /* Unwind tables some libgcc/newlib objects carry. */
    .ARM.exidx : ALIGN(4)
    {
        *(.ARM.exidx* .gnu.linkonce.armexidx.*)
    } > FLASH

    /* startup.c runs no constructors: refuse to link any. */
    .init_array : { KEEP(*(.preinit_array* .init_array*)) } > FLASH
    .fini_array : { KEEP(*(.fini_array*)) } > FLASH
    ASSERT(SIZEOF(.init_array) == 0, "C constructors are not run by startup.c")

    .stack (NOLOAD) : ALIGN(8)
    {
        tfg_stack_bottom = .;
        . += tfg_stack_reserve;
        . = ALIGN(8);
        tfg_stack_top = .;
    } > SRAM

    .data : ALIGN(4)
    {
        tfg_data_start = .;
        *(.data .data.*)
        . = ALIGN(4);
        tfg_data_end = .;
    } > SRAM AT > FLASH
    tfg_data_load = LOADADDR(.data);

    /* The integrity trailer (boot_image.c, filled in by firmware/tools/image_stamp.py):
     * last in flash, right after the .data load image, so the bytes before it are the
     * whole image and the .bin ends with it. */
    .image_trailer : ALIGN(4)
    {
        KEEP(*(.image_trailer))
    } > FLASH
    ASSERT(SIZEOF(.image_trailer) == 0 ||
           ADDR(.image_trailer) == tfg_data_load + SIZEOF(.data),
           "the image trailer must follow the .data load image")

    .bss (NOLOAD) : ALIGN(4)
    {
        tfg_bss_start = .;
        *(.bss .bss.*)
        *(COMMON)
        . = ALIGN(4);
        tfg_bss_end = .;
    } > SRAM

    /* Kept across reset (fault record); never cleared by startup. */
    .noinit (NOLOAD) : ALIGN(4)
    {
        *(.noinit .noinit.*)
    } > SRAM

    tfg_sram_free_start = .;
    tfg_sram_end = ORIGIN(SRAM) + LENGTH(SRAM);

    .ccm (NOLOAD) : ALIGN(4)
    {
        *(.ccm .ccm.*)
    } > CCM

    /* No heap: the firmware allocates nothing at run time. */
    /DISCARD/ :
    {
        *(.heap .heap.*)
    }

    .ARM.attributes 0 : { *(.ARM.attributes) }
}
