// SPDX-License-Identifier: Apache-2.0
// The reset-time half of hal_sys on the STM32F405: a restart into the ROM
// bootloader is a reset with a request left in uninitialised RAM, taken by
// the very first code after reset, while the chip is still in its reset state.
#ifndef HAL_SYS_STM32_H
#define HAL_SYS_STM32_H

/// Called first thing in isr_reset: enter the system bootloader if a restart asked for it.
void hal_sys_boot_check(void);

#endif
