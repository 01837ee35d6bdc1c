// SPDX-License-Identifier: Apache-2.0
#include "board.h"

#include <stdbool.h>

#include "board_wake.h"
#include "boot_image.h"
#include "clock.h"
#include "debug_uart.h"
#include "fault.h"
#include "hal_console.h"
#include "hal_time.h"
#include "hal_uart.h"
#include "port_link.h"
#include "port_time.h"
#include "port_uart.h"
#include "semihost.h"
#include "stm32f405_regs.h"
#include "text.h"
#include "tfg_version.h"

static volatile bool g_wake;

void board_wake_signal(void)
{
    g_wake = true;
}

bool board_wake_take(void)
{
    bool was = g_wake;
    g_wake = false;
    return was;
}

bool board_wake_pending(void)
{
    return g_wake;
}

static void board_banner(void)
{
    const clock_info_t *clk = clock_info();
    char line[128];
    text_t t;
    text_init(&t, line, sizeof line);
    text_str(&t, tfg_fw_banner);
    text_str(&t, " stm32f405 clock=");
    text_str(&t, clock_src_name(clk->src));
    text_str(&t, " ");
    text_u32(&t, clk->core_hz);
    text_str(&t, " Hz");
    hal_console_line(line);

    if (clk->status != CLOCK_OK) {
        text_init(&t, line, sizeof line);
        text_str(&t, "clock: ");
        text_str(&t, clock_status_text(clk->status));
        text_str(&t, " after ");
        text_u32(&t, clk->polls);
        text_str(&t, " polls, running on HSI");
        hal_console_line(line);
    }
}

void board_init(void)
{
    debug_uart_init();
    board_banner();
    boot_image_verify(); // before the bus or the link starts: a bad image drives nothing

    fault_record_t previous;
    if (fault_take_previous(&previous)) {
        fault_print("previous run ended by ", &previous);
    }

    port_time_init();
    port_uart_init();

    char line[128];
    text_t t;
    text_init(&t, line, sizeof line);
    text_str(&t, "board: ready, bus USART1 PA9 half-duplex ");
    text_u32(&t, hal_uart_baud());
    text_str(&t, " bit/s, console USART2 PA2 ");
    text_u32(&t, DEBUG_UART_BAUD_BPS);
    text_str(&t, " bit/s, semihosting host: ");
    text_str(&t, semihost_present() ? "yes" : "no");
    hal_console_line(line);

    hal_console_line(port_link_init()); // USB (or the UART fallback) for the host link
}

void board_sleep_until(uint32_t wake_us)
{
    // Masked, WFI still wakes on a pending interrupt; the handler runs once
    // PRIMASK is restored. So nothing raised after the checks is missed.
    uint32_t primask = irq_save();
    if (!board_wake_pending()) {
        port_time_wake_at(wake_us);
        if (!hal_time_after(hal_time_us(), wake_us)) {
            __asm volatile("dsb\n wfi" ::: "memory");
        }
    }
    irq_restore(primask);
}
