// SPDX-License-Identifier: Apache-2.0
// C ABI of the tactile part of libtfg_fw: the scan and signal chain
// (tactile_app) run in lockstep against an analog source that the simulator
// provides, either as a map of ADC counts per taxel that it updates as time
// goes (fast), or as a callback asked at every sample instant (exact).
// The tactile lockstep owns the simulated clock while it runs: use it on its
// own (tfg_fw_tact_start resets the clock), not interleaved with tfg_fw_advance_to.
//
// The whole firmware (tfg_fw_start / tfg_fw_advance_to) scans the same front-end
// model: after tfg_fw_start the maps hold TFG_FW_TACT_REST_COUNTS (pads at rest),
// tfg_fw_tact_set_map changes what they read from then on, frame records and the
// accessors below (records, last frame, processed, faults, bridge) work as well.
// Keep flat (ctypes mirrors it); bump TFG_FW_TACT_ABI_VERSION on any change.
#ifndef TFG_FW_TACTILE_H
#define TFG_FW_TACTILE_H

#include <stddef.h>
#include <stdint.h>

#include "tactile/tact_event.h"
#include "tactile/tact_feat.h"
#include "tactile/tact_proc.h"
#include "tactile/tact_scan.h"
#include "tactile_app.h"
#include "tactile_bridge.h"

#define TFG_FW_TACT_ABI_VERSION 2u  ///< version of this C ABI (integer)
#define TFG_FW_TACT_REST_COUNTS 40u ///< what every taxel reads after tfg_fw_start (counts)

/// Sizes of the structures ctypes mirrors, to refuse a stale binding.
typedef enum {
    TFG_FW_TACT_SIZE_SCAN_CFG = 0,   ///< sizeof(tact_scan_cfg_t)
    TFG_FW_TACT_SIZE_PROC_CFG = 1,   ///< sizeof(tact_proc_cfg_t)
    TFG_FW_TACT_SIZE_FRAME = 2,      ///< sizeof(tact_frame_t)
    TFG_FW_TACT_SIZE_FEATURES = 3,   ///< sizeof(tact_pad_features_t)
    TFG_FW_TACT_SIZE_EVENT = 4,      ///< sizeof(tact_event_t)
    TFG_FW_TACT_SIZE_FAULTS = 5,     ///< sizeof(tact_pad_faults_t)
    TFG_FW_TACT_SIZE_PROC = 6,       ///< sizeof(tact_proc_t)
    TFG_FW_TACT_SIZE_SCAN_STATS = 7, ///< sizeof(tact_scan_stats_t)
    TFG_FW_TACT_SIZE_RECORD = 8,     ///< sizeof(tfg_fw_tact_record_t)
    TFG_FW_TACT_SIZE_BRIDGE = 9,     ///< sizeof(tactile_bridge_stats_t)
} tfg_fw_tact_size_t;

/// Per-frame record kept for the simulator (header and features of both pads).
typedef struct {
    uint32_t seq;                          ///< frame number
    uint32_t t_start_us;                   ///< first column drive (us)
    uint32_t t_end_us;                     ///< last conversion (us)
    uint32_t flags;                        ///< bit p: pad p usable; bit 2 + p: pad p in contact
    tact_pad_features_t feat[TACT_N_PADS]; ///< features
} tfg_fw_tact_record_t;

/// Callback analog source: ADC counts of (pad, row, col) at t_ns.
typedef uint16_t (*tfg_fw_tact_sampler_t)(uint8_t pad, uint8_t row, uint8_t col, uint64_t t_ns);

/// ABI version of the loaded library (compare with TFG_FW_TACT_ABI_VERSION).
uint32_t tfg_fw_tact_abi_version(void);

/// sizeof the structure named by which (bytes), 0 if unknown.
size_t tfg_fw_tact_sizeof(uint32_t which);

/// Reset the clock to 0 and start tactile_app with cfg (NULL: defaults) and a conversion time
/// of conv_ns (0: the STM32 port's 1286 ns); returns tfg_err_t.
uint32_t tfg_fw_tact_start(const tactile_app_cfg_t *cfg, uint32_t conv_ns);

/// Run until simulated time t_ns (ns), waking at every sample and deadline in between.
void tfg_fw_tact_advance_to(uint64_t t_ns);

/// Current simulated time (ns).
uint64_t tfg_fw_tact_now_ns(void);

/// Set pad's analog map: rows * cols ADC counts, row-major, read by samples from now on.
void tfg_fw_tact_set_map(uint8_t pad, const uint16_t *counts, size_t n);

/// Use a callback source instead of the map (NULL: back to the map).
void tfg_fw_tact_set_sampler(tfg_fw_tact_sampler_t fn);

/// Take up to max frame records completed since the last call, oldest first; returns count.
size_t tfg_fw_tact_take_records(tfg_fw_tact_record_t *out, size_t max);

/// Records dropped because the simulator did not take them in time (count).
uint32_t tfg_fw_tact_records_lost(void);

/// Copy the last completed raw frame (returns false before the first frame).
bool tfg_fw_tact_last_frame(tact_frame_t *out);

/// Copy the processed frame of the last frame (flat layout, TACT_MAX_TAXELS values).
void tfg_fw_tact_processed(int16_t *out);

/// Copy the processed frame of any tact_proc_t (flat layout, TACT_MAX_TAXELS values).
void tfg_fw_tact_proc_copy_out(const tact_proc_t *p, int16_t *out);

/// Number of app wake-ups since start (count).
uint64_t tfg_fw_tact_steps(void);

/// Pin-level glitches seen by the front-end model: both pads enabled, two columns on (count).
uint32_t tfg_fw_tact_glitches(void);

/// Copy pad's reported faults from tactile_app's chain; false if pad is out of range.
bool tfg_fw_tact_faults(uint8_t pad, tact_pad_faults_t *out);

/// Copy the tactile bridge's counters (whole firmware only: tfg_fw_start).
void tfg_fw_tact_bridge_stats(tactile_bridge_stats_t *out);

#endif
