// SPDX-License-Identifier: Apache-2.0
// libtfg_fw: the firmware as a discrete-event process. Between two events
// nothing in the firmware changes, so the simulator may jump straight from
// one to the next; at each event we run one fw_step, exactly as the
// MCU's interrupt + superloop would.
#include "tfg_fw.h"

#include "fw_main.h"
#include "hal_host_link.h"
#include "hal_host_tact.h"
#include "hal_host_uart.h"
#include "hal_time.h"
#include "hal_uart.h"
#include "sim_clock.h"
#include "tfg_version.h"

// Wake-ups at one instant before we force time forward by 1 us: a guard
// against an app that keeps asking to run "now" (a bug, but never a hang).
#define MAX_STEPS_PER_INSTANT 64u

static uint64_t n_steps;

uint32_t tfg_fw_abi_version(void)
{
    return TFG_FW_ABI_VERSION;
}

const char *tfg_fw_banner_text(void)
{
    return tfg_fw_banner;
}

void tfg_fw_start(const bus_app_cfg_t *cfg)
{
    sim_clock_reset();
    host_uart_reset();
    host_link_reset(false); // a fresh start has no host attached (tfg_fw_link_put attaches)
    n_steps = 0;
    host_tact_main_reset(); // the pads' front end, before tactile_app drives its pins
    fw_init(cfg, hal_time_us());
    host_tact_main_started();
}

static uint64_t app_wakeup_ns(uint64_t now_ns)
{
    uint32_t now_us = (uint32_t)(now_ns / 1000u);
    int32_t ahead_us = (int32_t)(fw_next_wakeup_us() - now_us);
    if (ahead_us <= 0) {
        return now_ns;
    }
    // Deadlines are whole microseconds: round up to the next one.
    return ((now_ns / 1000u) + (uint64_t)ahead_us) * 1000u;
}

uint64_t tfg_fw_next_event_ns(void)
{
    uint64_t now_ns = sim_clock_now_ns();
    uint64_t next = app_wakeup_ns(now_ns);
    uint64_t uart_next = host_uart_next_event_ns(now_ns);
    next = uart_next < next ? uart_next : next;
    // A finished ADC sequence wakes the MCU (DMA interrupt). Its samples are latched then,
    // from the analog map of that moment, which the simulator refreshes far more slowly
    // than a line takes, so waking at every single sample would change nothing.
    uint64_t adc_done = host_adc_done_ns();
    adc_done = adc_done > now_ns ? adc_done : now_ns;
    return adc_done < next ? adc_done : next;
}

void tfg_fw_advance_to(uint64_t t_ns)
{
    unsigned at_same_instant = 0;
    uint64_t last_ns = sim_clock_now_ns();
    for (;;) {
        uint64_t next = tfg_fw_next_event_ns();
        if (next > t_ns) {
            break;
        }
        if (next <= last_ns) {
            if (++at_same_instant >= MAX_STEPS_PER_INSTANT) {
                next = last_ns + 1000u;
                at_same_instant = 0;
                if (next > t_ns) {
                    break;
                }
            }
        } else {
            at_same_instant = 0;
        }
        sim_clock_set_ns(next);
        last_ns = next;
        host_adc_service(next);
        fw_step(hal_time_us());
        n_steps++;
    }
    sim_clock_set_ns(t_ns);
}

void tfg_fw_halt_until(uint64_t t_ns)
{
    sim_clock_set_ns(t_ns);
}

uint64_t tfg_fw_now_ns(void)
{
    return sim_clock_now_ns();
}

size_t tfg_fw_take_tx(uint8_t *bytes, uint64_t *t_done_ns, size_t max)
{
    return host_uart_take_tx(bytes, t_done_ns, max);
}

size_t tfg_fw_put_rx(const uint8_t *bytes, const uint64_t *t_done_ns, size_t n)
{
    return host_uart_put_rx(bytes, t_done_ns, n);
}

void tfg_fw_set_tx_hook(tfg_fw_tx_hook_t hook)
{
    host_uart_set_tx_hook(hook);
}

uint32_t tfg_fw_uart_baud(void)
{
    return hal_uart_baud();
}

uint32_t tfg_fw_uart_collisions(void)
{
    return host_uart_rx_collisions();
}

uint64_t tfg_fw_steps(void)
{
    return n_steps;
}
