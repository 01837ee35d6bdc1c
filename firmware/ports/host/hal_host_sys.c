// SPDX-License-Identifier: Apache-2.0
// Host port's hal_sys: a fixed unit ID and a restart that is only recorded,
// for the simulator to see through tfg_fw_link_restart_request().
#include <string.h>

#include "hal_host_link.h"
#include "hal_sys.h"

// Documented in tfg_fw_link.h: every simulated unit reports this serial.
static const uint8_t host_uid[HAL_SYS_UID_BYTES] = {'T', 'F', 'G', '-', 'S', 'I',
                                                    'M', '-', '0', '0', '0', '1'};

void hal_sys_unique_id(uint8_t out[HAL_SYS_UID_BYTES])
{
    memcpy(out, host_uid, HAL_SYS_UID_BYTES);
}

bool hal_sys_has_bootloader(void)
{
    return true; // recorded like a reboot, so the host's bootloader path can be tested
}

void hal_sys_restart(hal_sys_restart_t kind)
{
    host_link_note_restart((uint32_t)kind);
}
