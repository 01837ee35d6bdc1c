// SPDX-License-Identifier: Apache-2.0
// hal_link over the USB CDC-ACM device (core/usb on usb_otgfs_stm32.c). The
// device is started by board_init; without the 48 MHz clock (HSI fallback,
// QEMU) USB stays off and the link reports "not connected", so link_app sends
// nothing and the grip runs on its own, as with no link at all.
#include "hal_link.h"
#include "port_link.h"
#include "usb_otgfs_stm32.h"

static usb_dev_t g_usb;

const char *port_link_init(void)
{
    if (!usb_otgfs_init(&g_usb)) {
        return "link: USB off (no 48 MHz clock on HSI), no host link";
    }
    return "link: USB CDC-ACM on OTG FS PA11/PA12, id 1209:0001";
}

size_t hal_link_write(const uint8_t *bytes, size_t n)
{
    return usb_otgfs_write(bytes, n);
}

size_t hal_link_read(uint8_t *buf, size_t max)
{
    return usb_otgfs_read(buf, max);
}

size_t hal_link_rx_pending(void)
{
    return usb_otgfs_rx_pending();
}

bool hal_link_connected(void)
{
    return usb_otgfs_connected();
}

hal_link_kind_t hal_link_kind(void)
{
    return HAL_LINK_USB;
}
