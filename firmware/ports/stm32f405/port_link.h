// SPDX-License-Identifier: Apache-2.0
// Start-up of the host link's transport on this board, one implementation per
// CMake TFG_LINK choice: hal_link_usb_stm32.c (USB CDC-ACM on OTG FS, the
// default), hal_link_uart_stm32.c (USART3 fallback, same framing),
// hal_link_none.c (no link). Called once by board_init.
#ifndef PORT_LINK_H
#define PORT_LINK_H

/// Start the link transport; returns one line for the boot log saying what runs (text).
const char *port_link_init(void);

#endif
