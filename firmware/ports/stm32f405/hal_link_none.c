// SPDX-License-Identifier: Apache-2.0
// "No host link on this build" (TFG_LINK=none). Never connected, accepts
// nothing, reads nothing, so link_app sends no telemetry and the grip runs on
// its own.
#include "hal_link.h"
#include "port_link.h"

const char *port_link_init(void)
{
    return "link: none on this build (TFG_LINK=none)";
}

size_t hal_link_write(const uint8_t *bytes, size_t n)
{
    (void)bytes;
    (void)n;
    return 0u;
}

size_t hal_link_read(uint8_t *buf, size_t max)
{
    (void)buf;
    (void)max;
    return 0u;
}

size_t hal_link_rx_pending(void)
{
    return 0u;
}

bool hal_link_connected(void)
{
    return false;
}

hal_link_kind_t hal_link_kind(void)
{
    return HAL_LINK_NONE;
}
