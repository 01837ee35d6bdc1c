// SPDX-License-Identifier: Apache-2.0
#include "tactile/tact_proc.h"

#include <string.h>

bool tact_proc_init(tact_proc_t *p, const tact_proc_cfg_t *cfg, uint8_t rows, uint8_t cols,
                    uint8_t col_drive)
{
    memset(p, 0, sizeof *p);
    if (!tact_proc_cfg_valid(cfg) || rows == 0u || rows > TACT_MAX_ROWS || cols == 0u ||
        cols > TACT_MAX_COLS || col_drive > (uint8_t)TACT_COL_DRIVE_MUX) {
        return false;
    }
    p->cfg = *cfg;
    p->rows = rows;
    p->cols = cols;
    p->col_drive = col_drive;
    for (uint16_t k = 0; k < TACT_MAX_TAXELS; k++) {
        p->gain_q8[k] = TACT_GAIN_ONE;
    }
    tact_baseline_init(&p->bl, (uint16_t)((uint16_t)rows * cols), cfg->baseline_n);
    if (cfg->steps.baseline) {
        (void)tact_baseline_start(&p->bl); // boot is at rest: the first frames are the baseline
    }
    tact_evq_init(&p->evq);
    for (uint8_t pad = 0; pad < TACT_N_PADS; pad++) {
        tact_fault_init(&p->flt[pad]);
        tact_detect_init(&p->det[pad]);
    }
    return true;
}

static void emit_fault(tact_proc_t *p, uint8_t pad, const tact_fault_change_t *c, uint32_t t_us,
                       uint32_t seq)
{
    tact_event_t e;
    memset(&e, 0, sizeof e);
    e.t_us = t_us;
    e.frame_seq = seq;
    e.type = (uint8_t)(c->active ? TACT_EV_FAULT : TACT_EV_FAULT_CLEARED);
    e.pad = pad;
    e.code = c->code;
    e.row = TACT_EV_LINE_NONE;
    e.col = TACT_EV_LINE_NONE;
    if (c->code == (uint16_t)TFG_ERR_TACT_DEAD_ROW) {
        e.row = c->line;
    } else if (c->code == (uint16_t)TFG_ERR_TACT_DEAD_COL ||
               c->code == (uint16_t)TFG_ERR_TACT_SHORTED_COL) {
        e.col = c->line;
    }
    e.value = p->flt[pad].rep.n_saturated;
    tact_evq_push(&p->evq, &e);
}

static void simple_event(tact_proc_t *p, tact_event_type_t type, uint32_t t_us, uint32_t seq,
                         uint32_t value)
{
    tact_event_t e;
    memset(&e, 0, sizeof e);
    e.t_us = t_us;
    e.frame_seq = seq;
    e.type = (uint8_t)type;
    e.pad = 0xFFu;
    e.row = TACT_EV_LINE_NONE;
    e.col = TACT_EV_LINE_NONE;
    e.value = value;
    tact_evq_push(&p->evq, &e);
}

static void track_frames(tact_proc_t *p, const tact_frame_t *f)
{
    if (p->have_seq && f->seq != p->stats.last_seq + 1u) {
        uint32_t lost = f->seq - p->stats.last_seq - 1u;
        p->stats.frames_lost += lost;
        simple_event(p, TACT_EV_FRAMES_LOST, f->t_end_us, f->seq, lost);
    }
    p->have_seq = true;
    p->stats.last_seq = f->seq;
    p->stats.last_t_us = f->t_end_us;
    p->stats.frames++;
}

static void faults_pad(tact_proc_t *p, const tact_frame_t *f, uint8_t pad)
{
    tact_fault_change_t ch[TACT_FAULT_MAX_CHANGES];
    uint8_t n = tact_fault_update(&p->flt[pad], &p->cfg, f->raw[pad], p->rows, p->cols, ch);
    for (uint8_t i = 0; i < n; i++) {
        emit_fault(p, pad, &ch[i], f->t_end_us, f->seq);
    }
}

static void compensate_pad(tact_proc_t *p, const tact_frame_t *f, uint8_t pad)
{
    uint16_t n = (uint16_t)((uint16_t)p->rows * p->cols);
    uint16_t *v = &p->comp[pad * TACT_MAX_TAXELS_PER_PAD];
    uint16_t off = p->cfg.adc_offset_counts;
    for (uint16_t k = 0; k < n; k++) {
        uint16_t raw = f->raw[pad][k];
        v[k] = raw > off ? (uint16_t)(raw - off) : 0u;
    }
    if (!p->cfg.steps.xtalk) {
        return;
    }
    uint16_t fs = (uint16_t)(p->cfg.full_scale_counts - off);
    if (p->col_drive == (uint8_t)TACT_COL_DRIVE_MUX) {
        tact_xtalk_mux(v, v, p->rows, p->cols, fs, p->cfg.xtalk_iterations, &p->xw);
    } else {
        tact_xtalk_595(v, v, p->rows, p->cols, fs);
    }
}

static int16_t sat16(int32_t x)
{
    return (int16_t)(x > INT16_MAX ? INT16_MAX : (x < INT16_MIN ? INT16_MIN : x));
}

static void output_pad(tact_proc_t *p, uint8_t pad, bool base_ok)
{
    const tact_pad_faults_t *rep = &p->flt[pad].rep;
    bool mask = p->cfg.steps.faults && p->cfg.steps.mask_faulty;
    uint16_t base = (uint16_t)(pad * TACT_MAX_TAXELS_PER_PAD);
    for (uint8_t r = 0; r < p->rows; r++) {
        for (uint8_t c = 0; c < p->cols; c++) {
            uint16_t k = (uint16_t)(base + (uint16_t)r * p->cols + c);
            int32_t v = p->comp[k];
            if (p->cfg.steps.baseline) {
                v = base_ok ? v - (int32_t)tact_baseline_at(&p->bl, k) : 0;
            }
            if (p->cfg.steps.gain) {
                v = (v * (int32_t)p->gain_q8[k]) / (int32_t)TACT_GAIN_ONE;
            }
            if (mask && tact_fault_masks(rep, r, c)) {
                v = 0;
            }
            p->out[k] = sat16(v);
        }
    }
}

static void detect_pad(tact_proc_t *p, const tact_frame_t *f, uint8_t pad, bool base_ok)
{
    uint16_t base = (uint16_t)(pad * TACT_MAX_TAXELS_PER_PAD);
    tact_pad_features_t *ft = &p->feat[pad];
    bool prime = !p->ref_primed[pad];
    tact_feat_compute(&p->cfg, &p->out[base], &p->ref_q4[base], p->rows, p->cols, prime, ft);
    ft->n_saturated = p->flt[pad].rep.n_saturated;
    p->ref_primed[pad] = base_ok;

    bool usable = base_ok && !tact_fault_pad_unusable(&p->flt[pad].rep);
    if (!p->cfg.steps.events || !usable) {
        tact_detect_init(&p->det[pad]); // the grasp logic falls back: no tactile contact
        return;
    }
    tact_detect_step(&p->det[pad], &p->cfg, ft, pad, f->t_end_us, f->seq, &p->evq);
}

void tact_proc_frame(tact_proc_t *p, const tact_frame_t *f)
{
    track_frames(p, f);
    for (uint8_t pad = 0; pad < TACT_N_PADS; pad++) {
        if (p->cfg.steps.faults) {
            faults_pad(p, f, pad);
        }
        compensate_pad(p, f, pad);
    }
    if (p->cfg.steps.baseline && tact_baseline_feed(&p->bl, p->comp)) {
        simple_event(p, TACT_EV_BASELINE_DONE, f->t_end_us, f->seq, p->bl.captures);
        p->ref_primed[0] = false;
        p->ref_primed[1] = false;
    }
    bool base_ok = !p->cfg.steps.baseline || tact_proc_baseline_ready(p);
    for (uint8_t pad = 0; pad < TACT_N_PADS; pad++) {
        output_pad(p, pad, base_ok);
        detect_pad(p, f, pad, base_ok);
        if (p->cfg.steps.baseline && p->cfg.steps.track && base_ok && !p->det[pad].in_contact &&
            !p->det[pad].onset_candidate) {
            tact_baseline_track(&p->bl, pad, p->comp, p->cfg.track_shift);
        }
    }
}

tfg_err_t tact_proc_capture_baseline(tact_proc_t *p)
{
    return tact_proc_capture_baseline_n(p, 0u);
}

tfg_err_t tact_proc_capture_baseline_n(tact_proc_t *p, uint8_t n_frames)
{
    if (p->bl.frozen) {
        return TFG_ERR_TACT_BASELINE_FROZEN;
    }
    for (uint8_t pad = 0; pad < TACT_N_PADS; pad++) {
        if (p->det[pad].in_contact) {
            return TFG_ERR_TACT_NOT_AT_REST;
        }
    }
    uint8_t n = n_frames == 0u ? p->cfg.baseline_n : n_frames;
    n = n > TACT_BASELINE_MAX_N ? (uint8_t)TACT_BASELINE_MAX_N : (uint8_t)(n | 1u); // odd median
    p->bl.n = n; // a capture in progress starts over (tact_baseline_start), so n may change
    return tact_baseline_start(&p->bl);
}

void tact_proc_freeze_baseline(tact_proc_t *p, bool frozen)
{
    tact_baseline_freeze(&p->bl, frozen);
}

tfg_err_t tact_proc_set_gain(tact_proc_t *p, uint8_t pad, const uint16_t *gain_q8)
{
    if (pad >= TACT_N_PADS || gain_q8 == NULL) {
        return TFG_ERR_TACT_CFG;
    }
    uint16_t n = (uint16_t)((uint16_t)p->rows * p->cols);
    memcpy(&p->gain_q8[pad * TACT_MAX_TAXELS_PER_PAD], gain_q8, n * sizeof(uint16_t));
    return TFG_OK;
}

bool tact_proc_pop_event(tact_proc_t *p, tact_event_t *out)
{
    return tact_evq_pop(&p->evq, out);
}

const tact_pad_features_t *tact_proc_features(const tact_proc_t *p, uint8_t pad)
{
    return pad < TACT_N_PADS ? &p->feat[pad] : NULL;
}

const tact_pad_faults_t *tact_proc_faults(const tact_proc_t *p, uint8_t pad)
{
    return pad < TACT_N_PADS ? &p->flt[pad].rep : NULL;
}

bool tact_proc_baseline_ready(const tact_proc_t *p)
{
    return p->bl.valid && !p->bl.capturing;
}

bool tact_proc_pad_usable(const tact_proc_t *p, uint8_t pad)
{
    if (pad >= TACT_N_PADS) {
        return false;
    }
    bool base_ok = !p->cfg.steps.baseline || tact_proc_baseline_ready(p);
    return base_ok && !tact_fault_pad_unusable(&p->flt[pad].rep);
}

bool tact_proc_in_contact(const tact_proc_t *p, uint8_t pad)
{
    return tact_proc_pad_usable(p, pad) && p->det[pad].in_contact;
}

bool tact_proc_slipping(const tact_proc_t *p, uint8_t pad)
{
    return tact_proc_in_contact(p, pad) && p->det[pad].slipping;
}
