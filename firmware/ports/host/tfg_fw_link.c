// SPDX-License-Identifier: Apache-2.0
// The link ABI: the simulator's end of the host port's hal_link rings.
#include "tfg_fw_link.h"

#include "hal_host_link.h"

uint32_t tfg_fw_link_abi_version(void)
{
    return TFG_FW_LINK_ABI_VERSION;
}

void tfg_fw_link_reset(int attached)
{
    host_link_reset(attached != 0);
}

size_t tfg_fw_link_put(const uint8_t *bytes, size_t n)
{
    return host_link_put(bytes, n);
}

size_t tfg_fw_link_take(uint8_t *buf, size_t max)
{
    return host_link_take(buf, max);
}

uint32_t tfg_fw_link_tx_refused(void)
{
    return host_link_tx_refused();
}

uint32_t tfg_fw_link_restart_request(void)
{
    return host_link_restart_request();
}
