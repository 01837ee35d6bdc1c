// SPDX-License-Identifier: Apache-2.0
// Host port's hal_link: two byte rings between the firmware and the simulator.
#ifndef HAL_HOST_LINK_H
#define HAL_HOST_LINK_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/// Empty both rings and zero the counters; attached: the connected state.
void host_link_reset(bool attached);

/// Simulator side: queue bytes from the host; returns how many fit (bytes).
size_t host_link_put(const uint8_t *bytes, size_t n);

/// Simulator side: take bytes the firmware wrote; returns the count (bytes).
size_t host_link_take(uint8_t *buf, size_t max);

/// Bytes hal_link_write could not accept, since reset (count).
uint32_t host_link_tx_refused(void);

/// Record a restart the firmware asked for (hal_sys_restart_t value); kept until reset.
void host_link_note_restart(uint32_t kind);

/// The last restart asked for since reset (hal_sys_restart_t value), 0 if none.
uint32_t host_link_restart_request(void);

#endif
