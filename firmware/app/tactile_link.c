// SPDX-License-Identifier: Apache-2.0
#include "tactile_link.h"

#include <string.h>

#include "grip_app.h"
#include "tactile_app.h"
#include "tactile_bridge.h"

typedef struct {
    uint16_t owed;      // requested frames not started yet (count)
    bool have_seen;     // a frame has been looked at
    uint32_t last_seq;  // number of that frame
    bool sending;       // snap is leaving, chunk by chunk
    uint8_t next_chunk; // next chunk of snap to hand over
    uint8_t n_chunks;   // chunks of snap (both pads)
    uint8_t per_pad;    // chunks per pad
    uint8_t chunk_rows; // rows per chunk
    uint8_t rows;       // shape of snap
    uint8_t cols;
    uint32_t seq;        // frame number of snap
    uint32_t t_start_us; // its first column drive (us)
    uint16_t snap[TACT_N_PADS][TACT_MAX_TAXELS_PER_PAD];
    tactile_link_stats_t st;
} tactile_link_t;

_Static_assert(LINK_TACTILE_CHUNK_COUNTS_MAX >= TACT_MAX_COLS, "a chunk holds a whole row");

static tactile_link_t tlink_g;

void tactile_link_init(void)
{
    memset(&tlink_g, 0, sizeof tlink_g);
}

tfg_err_t tactile_link_baseline(uint32_t now_us, uint8_t n_frames)
{
    (void)now_us;
    if (!tactile_app_running()) {
        return TFG_ERR_TACT_CFG;
    }
    return tactile_app_capture_baseline_n(n_frames);
}

tfg_err_t tactile_link_request(uint32_t now_us, uint8_t n_frames)
{
    (void)now_us;
    if (!tactile_app_running()) {
        return TFG_ERR_TACT_CFG;
    }
    uint32_t owed = (uint32_t)tlink_g.owed + n_frames;
    tlink_g.owed = (uint16_t)(owed > TACTILE_LINK_REQUEST_MAX ? TACTILE_LINK_REQUEST_MAX : owed);
    return TFG_OK;
}

static void take_snapshot(uint32_t seq, uint32_t t_start_us)
{
    tactile_link_t *t = &tlink_g;
    const tact_proc_t *p = tactile_app_proc();
    t->rows = p->rows;
    t->cols = p->cols;
    uint16_t n = (uint16_t)((uint16_t)p->rows * p->cols);
    for (uint8_t pad = 0u; pad < TACT_N_PADS; pad++) {
        const int16_t *src = &p->out[pad * TACT_MAX_TAXELS_PER_PAD];
        for (uint16_t k = 0u; k < n; k++) {
            t->snap[pad][k] = src[k] > 0 ? (uint16_t)src[k] : 0u;
        }
    }
    t->chunk_rows = (uint8_t)(LINK_TACTILE_CHUNK_COUNTS_MAX / p->cols);
    t->per_pad = (uint8_t)((p->rows + t->chunk_rows - 1u) / t->chunk_rows);
    t->n_chunks = (uint8_t)(TACT_N_PADS * t->per_pad);
    t->next_chunk = 0u;
    t->seq = seq;
    t->t_start_us = t_start_us;
    t->sending = true;
}

// A new frame: start sending it if it is streamed or owed.
static bool start_frame(uint16_t decimation)
{
    tactile_link_t *t = &tlink_g;
    uint32_t seq = 0u;
    uint32_t t0 = 0u;
    if (!tactile_app_running() || !tactile_app_last_frame(&seq, &t0) ||
        (t->have_seen && seq == t->last_seq)) {
        return false;
    }
    bool streamed = decimation != 0u;
    if (streamed && t->have_seen) {
        uint32_t crossed = seq / decimation - t->last_seq / decimation;
        streamed = crossed != 0u;
        t->st.frames_skipped += crossed > 1u ? crossed - 1u : 0u;
    }
    t->have_seen = true;
    t->last_seq = seq;
    bool owed = t->owed > 0u;
    if (!streamed && !owed) {
        return false;
    }
    if (owed) {
        t->owed--;
    }
    take_snapshot(seq, t0);
    return true;
}

bool tactile_link_chunk(uint16_t decimation, link_tactile_chunk_t *out)
{
    tactile_link_t *t = &tlink_g;
    if (!t->sending && !start_frame(decimation)) {
        return false;
    }
    uint8_t pad = (uint8_t)(t->next_chunk / t->per_pad);
    uint8_t row0 = (uint8_t)((t->next_chunk % t->per_pad) * t->chunk_rows);
    uint8_t n_rows = (uint8_t)(t->rows - row0 < t->chunk_rows ? t->rows - row0 : t->chunk_rows);
    memset(out, 0, sizeof(*out));
    out->frame_id = (uint16_t)t->seq;
    out->t_scan_us = t->t_start_us;
    out->pad = pad;
    out->row0 = row0;
    out->n_rows = n_rows;
    out->n_cols = t->cols;
    out->chunk_index = t->next_chunk;
    out->n_chunks = t->n_chunks;
    out->n_counts = (uint16_t)((uint16_t)n_rows * t->cols);
    memcpy(out->counts, &t->snap[pad][(uint16_t)row0 * t->cols], out->n_counts * sizeof(uint16_t));
    if (++t->next_chunk == t->n_chunks) {
        t->sending = false;
        t->st.frames_sent++;
    }
    return true;
}

static uint16_t centroid_q8(int32_t c)
{
    if (c == TACT_CENTROID_NONE || c < 0) {
        return TACTILE_LINK_CENTROID_NONE;
    }
    return (uint16_t)(c >= (int32_t)TACTILE_LINK_CENTROID_NONE ? TACTILE_LINK_CENTROID_NONE - 1u
                                                               : (uint32_t)c);
}

void tactile_link_fill_state(link_state_t *out)
{
    for (unsigned pad = 0u; pad < LINK_STATE_TACT_SUM_COUNT; pad++) {
        out->tact_centroid_row_q8[pad] = TACTILE_LINK_CENTROID_NONE;
        out->tact_centroid_col_q8[pad] = TACTILE_LINK_CENTROID_NONE;
    }
    if (!tactile_app_running()) {
        return;
    }
    const tact_proc_t *p = tactile_app_proc();
    uint16_t slip = 0u;
    for (uint8_t pad = 0u; pad < TACT_N_PADS && pad < LINK_STATE_TACT_SUM_COUNT; pad++) {
        const tact_pad_features_t *f = &p->feat[pad];
        out->tact_sum[pad] = f->total_counts;
        out->tact_contact_taxels[pad] = f->area_taxels;
        out->tact_centroid_row_q8[pad] = centroid_q8(f->centroid_row_q8);
        out->tact_centroid_col_q8[pad] = centroid_q8(f->centroid_col_q8);
        if (tact_proc_in_contact(p, pad) && f->slip_permille > slip) {
            slip = f->slip_permille;
        }
    }
    out->slip_score_permille = slip > 1000u ? 1000u : slip;
    tactile_bridge_stats_t bs;
    tactile_bridge_stats(&bs);
    if (bs.fault_mask != 0u) {
        out->fault_flags |= LINK_FAULT_TACTILE;
    }
}

bool tactile_link_pop_event(link_event_t *out)
{
    tact_event_t e;
    if (!tactile_bridge_pop_link_event(&e)) {
        return false;
    }
    grip_status_t gs;
    grip_app_status(&gs);
    uint8_t state = gs.state < LINK_GRASP_STATE_COUNT ? gs.state : (uint8_t)LINK_GRASP_STATE_IDLE;
    tactile_bridge_stats_t bs;
    tactile_bridge_stats(&bs);
    memset(out, 0, sizeof(*out));
    out->t_event_us = e.t_us;
    out->state_from = state;
    out->state_to = state;
    out->code = e.code;
    out->value = (int32_t)(((uint32_t)e.pad << 16) | ((uint32_t)e.row << 8) | e.col);
    out->fault_flags = bs.fault_mask != 0u ? LINK_FAULT_TACTILE : 0u;
    if (e.type == TACT_EV_FAULT) {
        out->kind = LINK_EVENT_KIND_FAULT_SET;
        out->fault_flags |= LINK_FAULT_TACTILE;
    } else if (e.type == TACT_EV_FAULT_CLEARED) {
        out->kind = LINK_EVENT_KIND_FAULT_CLEARED;
    } else {
        out->kind = LINK_EVENT_KIND_BASELINE_DONE;
        out->value = (int32_t)e.value;
    }
    return true;
}

uint32_t tactile_link_capabilities(void)
{
    return tactile_app_running() ? LINK_CAPABILITY_TACTILE : 0u;
}

void tactile_link_stats(tactile_link_stats_t *out)
{
    *out = tlink_g.st;
}
