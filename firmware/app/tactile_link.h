// SPDX-License-Identifier: Apache-2.0
// The tactile side of the link application: what link_app.c hands to the link
// server (link_srv_ops_t.tactile_*) and adds to state telemetry and events.
//  * state: tact_sum = total_counts, tact_contact_taxels = area_taxels, centroid
//    in 1/256 taxel (TACTILE_LINK_CENTROID_NONE when nothing presses the pad),
//    slip_score = the largest slip indicator of a pad in contact (else 0);
//    fault flag TACTILE while any pad has a reported fault;
//  * events: FAULT_SET / FAULT_CLEARED with code = TFG_ERR_TACT_* and
//    value = pad << 16 | row << 8 | col (0xFF: not one line; pad 0xFF: both),
//    BASELINE_DONE with value = captures so far;
//  * frames: tactile_chunk carries the processed frame (offset-free, crosstalk
//    compensated, baseline subtracted; negative noise shown as 0), rows of one
//    pad per chunk (128 / cols rows each), frame_id = frame number, t_scan_us =
//    the frame's first column drive.
// One static instance (no heap).
#ifndef TACTILE_LINK_H
#define TACTILE_LINK_H

#include <stdbool.h>
#include <stdint.h>

#include "link/link_msgs.h"
#include "tfg_err.h"

#define TACTILE_LINK_CENTROID_NONE 0xFFFFu ///< centroid of a pad with nothing on it
#define TACTILE_LINK_REQUEST_MAX 255u      ///< requested frames outstanding, at most (count)

/// Counters since init.
typedef struct {
    uint32_t frames_sent;    ///< full frames whose last chunk was handed over (count)
    uint32_t frames_skipped; ///< frames due while the previous one was still leaving (count)
} tactile_link_stats_t;

/// Forget requests and any frame being sent.
void tactile_link_init(void);

/// tactile_baseline: capture over n_frames scans; TACT_BASELINE_FROZEN while a grasp
/// squeezes, TACT_NOT_AT_REST while a pad is in contact, TACT_CFG without pads.
tfg_err_t tactile_link_baseline(uint32_t now_us, uint8_t n_frames);

/// tactile_request: send the next n_frames frames (added to those still owed).
tfg_err_t tactile_link_request(uint32_t now_us, uint8_t n_frames);

/// Next chunk to send (every decimation-th frame, 0 = only requested ones); false if none.
bool tactile_link_chunk(uint16_t decimation, link_tactile_chunk_t *out);

/// Fill the tactile fields of a state sample and OR the TACTILE fault flag in.
void tactile_link_fill_state(link_state_t *out);

/// Pop the oldest tactile event for the host as a link event; false if none.
bool tactile_link_pop_event(link_event_t *out);

/// LINK_CAPABILITY_TACTILE when the pads are scanned, else 0.
uint32_t tactile_link_capabilities(void);

/// Copy the counters.
void tactile_link_stats(tactile_link_stats_t *out);

#endif
