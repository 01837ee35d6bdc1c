// SPDX-License-Identifier: Apache-2.0
// The MCU itself: who it is (its factory unique ID, sent as the unit serial)
// and restarting it on the host's request (plain reboot, or into the ROM
// bootloader for flashing over USB DFU). One implementation per port.
#ifndef HAL_SYS_H
#define HAL_SYS_H

#include <stdbool.h>
#include <stdint.h>

#define HAL_SYS_UID_BYTES 12u ///< bytes of the unique ID (the STM32F4's 96-bit UID)

/// What a restart leads to.
typedef enum {
    HAL_SYS_RESTART_FIRMWARE = 1,   ///< run this firmware again from reset
    HAL_SYS_RESTART_BOOTLOADER = 2, ///< enter the system bootloader (USB DFU)
} hal_sys_restart_t;

/// Copy the unique ID (HAL_SYS_UID_BYTES, as stored by the factory) into out.
void hal_sys_unique_id(uint8_t out[HAL_SYS_UID_BYTES]);

/// True if HAL_SYS_RESTART_BOOTLOADER is possible on this port.
bool hal_sys_has_bootloader(void);

/// Restart as asked. Does not return on hardware; the host port records the request for the
/// simulator and returns.
void hal_sys_restart(hal_sys_restart_t kind);

#endif
