// SPDX-License-Identifier: Apache-2.0
// The byte stream to the host (USB CDC-ACM, a UART, or the lockstep simulator's
// pipe). Framing lives above it (core/link); this is only bytes in, bytes out,
// never blocking. One implementation per port, picked at link time.
#ifndef HAL_LINK_H
#define HAL_LINK_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/// Offer n bytes for sending to the host; returns how many were accepted (bytes, 0..n).
size_t hal_link_write(const uint8_t *bytes, size_t n);

/// Move up to max bytes received from the host into buf, oldest first; returns the count.
size_t hal_link_read(uint8_t *buf, size_t max);

/// Bytes received from the host and not read yet (bytes); lets the app ask to run now.
size_t hal_link_rx_pending(void);

/// True while a host is attached (USB configured and port open, or a simulator attached).
bool hal_link_connected(void);

/// What carries the link on this build.
typedef enum {
    HAL_LINK_NONE = 0, ///< no host link (never connected)
    HAL_LINK_SIM = 1,  ///< the simulator's byte rings (host port)
    HAL_LINK_USB = 2,  ///< USB CDC-ACM device
    HAL_LINK_UART = 3, ///< a UART with the same framing
} hal_link_kind_t;

/// The transport of this build (reported to the host as a capability).
hal_link_kind_t hal_link_kind(void);

#endif
