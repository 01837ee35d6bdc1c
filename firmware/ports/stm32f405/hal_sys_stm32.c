// SPDX-License-Identifier: Apache-2.0
// hal_sys on the STM32F405: the 96-bit factory UID (RM0090 39.1) as the unit
// serial; restarts through AIRCR.SYSRESETREQ. For the ROM bootloader (USB
// DFU, AN2606) a two-word request survives the reset in .noinit RAM, and
// isr_reset jumps to system memory before touching clocks or RAM contents.
#include <stdint.h>
#include <string.h>

#include "hal_sys.h"
#include "hal_sys_stm32.h"
#include "stm32f405_regs.h"

#define UID_BASE 0x1FFF7A10u    // 12 bytes, read-only
#define SYSMEM_BASE 0x1FFF0000u // ROM bootloader: initial SP, then its reset vector
#define AIRCR REG32(0xE000ED0Cu)
#define AIRCR_VECTKEY (0x05FAu << 16)
#define AIRCR_SYSRESETREQ (1u << 2)
#define RCC_APB2ENR_ADDR REG32(0x40023844u)
#define RCC_APB2ENR_SYSCFGEN (1u << 14)
#define SYSCFG_MEMRMP REG32(0x40013800u)
#define SYSCFG_MEMRMP_SYSTEM 1u // system flash at address 0

// Two words, so RAM's power-on garbage is vanishingly unlikely to ask for the bootloader.
#define BOOT_REQ_MAGIC 0x44465521u // "DFU!"
__attribute__((section(".noinit"))) static volatile uint32_t boot_req[2];

void hal_sys_unique_id(uint8_t out[HAL_SYS_UID_BYTES])
{
    const volatile uint8_t *uid = (const volatile uint8_t *)UID_BASE;
    for (unsigned i = 0u; i < HAL_SYS_UID_BYTES; i++) {
        out[i] = uid[i];
    }
}

bool hal_sys_has_bootloader(void)
{
    return true;
}

void hal_sys_restart(hal_sys_restart_t kind)
{
    if (kind == HAL_SYS_RESTART_BOOTLOADER) {
        boot_req[0] = BOOT_REQ_MAGIC;
        boot_req[1] = ~BOOT_REQ_MAGIC;
    }
    __asm volatile("dsb" ::: "memory");
    AIRCR = AIRCR_VECTKEY | AIRCR_SYSRESETREQ;
    __asm volatile("dsb" ::: "memory");
    for (;;) {
        // the reset takes a few cycles to arrive
    }
}

void hal_sys_boot_check(void)
{
    if (boot_req[0] != BOOT_REQ_MAGIC || boot_req[1] != ~BOOT_REQ_MAGIC) {
        return;
    }
    boot_req[0] = 0u; // once: the bootloader's own reset comes back to this firmware
    boot_req[1] = 0u;
    RCC_APB2ENR_ADDR |= RCC_APB2ENR_SYSCFGEN;
    SYSCFG_MEMRMP = SYSCFG_MEMRMP_SYSTEM;
    uint32_t sp = *(const volatile uint32_t *)SYSMEM_BASE;
    uint32_t entry = *(const volatile uint32_t *)(SYSMEM_BASE + 4u);
    __asm volatile("msr msp, %0\n bx %1" : : "r"(sp), "r"(entry) : "memory");
}
