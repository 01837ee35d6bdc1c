// SPDX-License-Identifier: Apache-2.0
// C ABI of libtfg_fw, the lockstep build of the firmware that hil_sim loads.
// The simulator owns time: it queues bytes that arrive on the servo line,
// advances the firmware to an exact time, and collects the bytes it sent.
// Keep this ABI small and flat (ctypes mirrors it); bump TFG_FW_ABI_VERSION
// on any change.
#ifndef TFG_FW_H
#define TFG_FW_H

#include <stddef.h>
#include <stdint.h>

#include "bus_app.h"

#define TFG_FW_ABI_VERSION 2u ///< version of this C ABI (integer)

/// ABI version of the loaded library (compare with TFG_FW_ABI_VERSION).
uint32_t tfg_fw_abi_version(void);

/// Firmware banner (NUL-terminated text).
const char *tfg_fw_banner_text(void);

/// Reset everything to t = 0 and start the bus app with cfg (NULL: defaults).
void tfg_fw_start(const bus_app_cfg_t *cfg);

/// Run the firmware until simulated time t_ns (ns), waking it at every event in between.
void tfg_fw_advance_to(uint64_t t_ns);

/// Let time pass to t_ns without running the firmware (a halted MCU: debugger, stall).
void tfg_fw_halt_until(uint64_t t_ns);

/// Current simulated time (ns).
uint64_t tfg_fw_now_ns(void);

/// Next time the firmware wants to run: app deadline, byte landing, TX end or tactile ADC
/// sequence end (ns). The tactile pads' analog input: tfg_fw_tactile.h (tfg_fw_tact_set_map).
uint64_t tfg_fw_next_event_ns(void);

/// Take up to max bytes the firmware transmitted, with each stop-bit end time (ns); returns count.
size_t tfg_fw_take_tx(uint8_t *bytes, uint64_t *t_done_ns, size_t max);

/// Queue bytes arriving on the servo line at times t_done_ns (ns, non-decreasing); returns count
/// queued.
size_t tfg_fw_put_rx(const uint8_t *bytes, const uint64_t *t_done_ns, size_t n);

/// Callback run right after the firmware queues bytes on the servo line (NULL: none).
typedef void (*tfg_fw_tx_hook_t)(void);

/// Install the TX callback; it may call tfg_fw_take_tx and tfg_fw_put_rx (not advance).
void tfg_fw_set_tx_hook(tfg_fw_tx_hook_t hook);

/// Line rate the firmware's UART is set to (bit/s).
uint32_t tfg_fw_uart_baud(void);

/// Bytes that landed while the firmware was transmitting and were lost (count).
uint32_t tfg_fw_uart_collisions(void);

/// Number of app wake-ups since start (count): the cost of the run in steps.
uint64_t tfg_fw_steps(void);

#endif
