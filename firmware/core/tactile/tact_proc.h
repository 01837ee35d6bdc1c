// SPDX-License-Identifier: Apache-2.0
// The tactile signal chain for both pads, one call per scanned frame:
//   raw -> faults (raw) -> offset removal -> crosstalk compensation
//       -> baseline capture / subtraction -> per-taxel gain -> fault masking
//       -> features -> contact / slip events -> baseline tracking (at rest only)
// Each step can be switched off in tact_steps_t. Arrays use the frame's flat
// layout: pad p, row r, column c at [p * TACT_MAX_TAXELS_PER_PAD + r * cols + c].
// Integer arithmetic only; all memory is in tact_proc_t (static, no heap).
#ifndef TACT_PROC_H
#define TACT_PROC_H

#include <stdbool.h>
#include <stdint.h>

#include "tactile/tact_baseline.h"
#include "tactile/tact_cfg.h"
#include "tactile/tact_event.h"
#include "tactile/tact_fault.h"
#include "tactile/tact_feat.h"
#include "tactile/tact_scan.h"
#include "tactile/tact_xtalk.h"
#include "tfg_err.h"

#define TACT_GAIN_ONE 256u ///< per-taxel gain of 1.0 (Q8)

/// Counters since init.
typedef struct {
    uint32_t frames;      ///< frames processed (count)
    uint32_t frames_lost; ///< frame numbers missing between processed frames (count)
    uint32_t last_seq;    ///< number of the last frame processed
    uint32_t last_t_us;   ///< end time of the last frame processed (us)
} tact_proc_stats_t;

/// Whole signal chain state.
typedef struct {
    tact_proc_cfg_t cfg;                   ///< configuration (copied at init)
    uint8_t rows;                          ///< rows per pad (count)
    uint8_t cols;                          ///< columns per pad (count)
    uint8_t col_drive;                     ///< tact_col_drive_t: picks the crosstalk model
    bool have_seq;                         ///< a frame was processed before
    bool ref_primed[TACT_N_PADS];          ///< slip reference initialised since baseline
    uint16_t gain_q8[TACT_MAX_TAXELS];     ///< per-taxel gain (Q8, 256 = 1.0)
    uint16_t comp[TACT_MAX_TAXELS];        ///< offset-free, crosstalk-compensated (counts)
    int16_t out[TACT_MAX_TAXELS];          ///< processed frame (counts, signed)
    int32_t ref_q4[TACT_MAX_TAXELS];       ///< slip reference (counts, Q4)
    tact_xtalk_work_t xw;                  ///< crosstalk scratch
    tact_baseline_t bl;                    ///< baseline
    tact_fault_t flt[TACT_N_PADS];         ///< fault detectors
    tact_detect_t det[TACT_N_PADS];        ///< contact / slip detectors
    tact_pad_features_t feat[TACT_N_PADS]; ///< features of the last frame
    tact_evq_t evq;                        ///< pending events
    tact_proc_stats_t stats;               ///< counters
} tact_proc_t;

_Static_assert(sizeof(tact_proc_t) < 32u * 1024u, "tactile processing fits its RAM budget");

/// Set up for rows x cols pads read with col_drive; starts a baseline capture. False if invalid.
bool tact_proc_init(tact_proc_t *p, const tact_proc_cfg_t *cfg, uint8_t rows, uint8_t cols,
                    uint8_t col_drive);

/// Run the chain on one scanned frame (events go to the queue).
void tact_proc_frame(tact_proc_t *p, const tact_frame_t *f);

/// Start a new baseline capture; refused while frozen or while a pad is in contact.
tfg_err_t tact_proc_capture_baseline(tact_proc_t *p);

/// Same, as the median of n_frames frames (even: one more, above TACT_BASELINE_MAX_N: the
/// most); n_frames 0 means the configured baseline_n. Later captures use that count again.
tfg_err_t tact_proc_capture_baseline_n(tact_proc_t *p, uint8_t n_frames);

/// Freeze (grasp holding: never re-baseline) or unfreeze the baseline.
void tact_proc_freeze_baseline(tact_proc_t *p, bool frozen);

/// Set pad's per-taxel gains (Q8, rows * cols values, row-major); TFG_ERR_TACT_CFG if pad is bad.
tfg_err_t tact_proc_set_gain(tact_proc_t *p, uint8_t pad, const uint16_t *gain_q8);

/// Pop the oldest event; false if none.
bool tact_proc_pop_event(tact_proc_t *p, tact_event_t *out);

/// Features of pad from the last frame (NULL if pad is out of range).
const tact_pad_features_t *tact_proc_features(const tact_proc_t *p, uint8_t pad);

/// Reported faults of pad (NULL if pad is out of range).
const tact_pad_faults_t *tact_proc_faults(const tact_proc_t *p, uint8_t pad);

/// True if pad's data can be trusted: baseline ready, not disconnected, no shorted column.
bool tact_proc_pad_usable(const tact_proc_t *p, uint8_t pad);

/// True if pad is in contact (false when unusable).
bool tact_proc_in_contact(const tact_proc_t *p, uint8_t pad);

/// True if pad's slip indicator was above threshold on the last frame.
bool tact_proc_slipping(const tact_proc_t *p, uint8_t pad);

/// True once a baseline exists (and no capture is running).
bool tact_proc_baseline_ready(const tact_proc_t *p);

#endif
