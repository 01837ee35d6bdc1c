// SPDX-License-Identifier: Apache-2.0
// The tactile application: runs the scan of both pads through hal_gpio (column
// drive, pad select) and hal_adc (row bursts), and feeds every frame to the
// signal chain. Driven like bus_app: call tactile_app_step() whenever the port
// wakes (timer, ADC sequence done) and sleep until tactile_app_next_wakeup_us().
// One static instance (no heap).
#ifndef TACTILE_APP_H
#define TACTILE_APP_H

#include <stdbool.h>
#include <stdint.h>

#include "tactile/tact_proc.h"
#include "tactile/tact_scan.h"
#include "tfg_err.h"

/// Configuration fixed at init.
typedef struct {
    tact_scan_cfg_t scan; ///< scan shape and timing
    tact_proc_cfg_t proc; ///< signal chain
} tactile_app_cfg_t;

/// Called for every completed frame, right after processing (raw frame and chain state).
typedef void (*tactile_app_frame_hook_t)(const tact_frame_t *frame, const tact_proc_t *proc);

/// Defaults: tact_scan_default_cfg() and tact_proc_default_cfg().
tactile_app_cfg_t tactile_app_default_cfg(void);

/// Start (or restart) scanning at now_us; TFG_ERR_TACT_CFG (and nothing runs) if cfg is invalid.
tfg_err_t tactile_app_init(const tactile_app_cfg_t *cfg, uint32_t now_us);

/// Run everything due at now_us (never blocks).
void tactile_app_step(uint32_t now_us);

/// Earliest absolute time the app needs to run again if the ADC does not finish first (us).
uint32_t tactile_app_next_wakeup_us(void);

/// The signal chain: processed frame, features, faults (valid after init).
const tact_proc_t *tactile_app_proc(void);

/// Pop the oldest tactile event; false if none.
bool tactile_app_pop_event(tact_event_t *out);

/// Freeze (true, grasp holding) or unfreeze the baseline.
void tactile_app_freeze_baseline(bool frozen);

/// Ask for a new baseline capture (refused while frozen or in contact).
tfg_err_t tactile_app_capture_baseline(void);

/// Same, as the median of n_frames scans (0: the configured count; see tact_proc.h).
tfg_err_t tactile_app_capture_baseline_n(uint8_t n_frames);

/// True once tactile_app_init succeeded (the pads are being scanned).
bool tactile_app_running(void);

/// Number (seq) and start time (us) of the last frame processed; false before the first.
bool tactile_app_last_frame(uint32_t *seq, uint32_t *t_start_us);

/// True if pad's tactile data can be used by the grasp logic (else: force control only).
bool tactile_app_pad_usable(uint8_t pad);

/// Copy the scan counters.
void tactile_app_scan_stats(tact_scan_stats_t *out);

/// Install the per-frame hook (NULL: none).
void tactile_app_set_frame_hook(tactile_app_frame_hook_t hook);

#endif
