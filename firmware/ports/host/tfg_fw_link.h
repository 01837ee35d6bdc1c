// SPDX-License-Identifier: Apache-2.0
// C ABI of the host link in libtfg_fw (tfg.link.transport.LockstepTransport
// mirrors it with ctypes): the simulator is the host end of hal_link. Bytes
// put here are what the firmware's hal_link_read returns; bytes taken here
// are what it wrote with hal_link_write. Bump TFG_FW_LINK_ABI_VERSION on any
// change (2: tfg_fw_link_restart_request).
#ifndef TFG_FW_LINK_H
#define TFG_FW_LINK_H

#include <stddef.h>
#include <stdint.h>

#define TFG_FW_LINK_ABI_VERSION 2u  ///< version of this C ABI (integer)
#define TFG_FW_LINK_RX_BYTES 4096u  ///< host -> firmware buffer (bytes)
#define TFG_FW_LINK_TX_BYTES 16384u ///< firmware -> host buffer (bytes)

/// ABI version of the loaded library (compare with TFG_FW_LINK_ABI_VERSION).
uint32_t tfg_fw_link_abi_version(void);

/// Empty both buffers and zero the counters; attached: whether hal_link_connected() is true.
void tfg_fw_link_reset(int attached);

/// Queue n bytes from the host; returns how many fit (bytes). Attaches the host.
size_t tfg_fw_link_put(const uint8_t *bytes, size_t n);

/// Take up to max bytes the firmware sent to the host; returns the count (bytes).
size_t tfg_fw_link_take(uint8_t *buf, size_t max);

/// Bytes the firmware offered but the full buffer refused, since reset (count).
uint32_t tfg_fw_link_tx_refused(void);

/// Restart the firmware asked for since the last tfg_fw_link_reset (a reboot or bootloader
/// command): 0 none, 1 reboot, 2 bootloader (hal_sys_restart_t). The firmware keeps running:
/// the simulator decides what a restart means (tfg_fw_start again, or a closed port).
/// Unit serial of the host port (hal_sys_unique_id): the 12 ASCII bytes "TFG-SIM-0001".
uint32_t tfg_fw_link_restart_request(void);

#endif
