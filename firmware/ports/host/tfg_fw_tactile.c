// SPDX-License-Identifier: Apache-2.0
// Tactile lockstep: like lockstep.c, but the events are ADC sample instants
// and tactile_app deadlines.
#include "tfg_fw_tactile.h"

#include <string.h>

#include "hal_adc.h"
#include "hal_host_tact.h"
#include "hal_time.h"
#include "sim_clock.h"

#define TACT_DEFAULT_CONV_NS 1286u // STM32F405 port: 27 ADC clocks at 21 MHz
#define TACT_REC_LEN 256u          // frame records kept for the simulator (count)
#define TACT_MAX_STEPS_PER_INSTANT 64u

static uint16_t g_map[TACT_N_PADS][TACT_MAX_TAXELS_PER_PAD];
static tactile_app_cfg_t g_cfg;
static tfg_fw_tact_sampler_t g_sampler;
static tfg_fw_tact_record_t g_rec[TACT_REC_LEN];
static size_t g_rec_head;
static size_t g_rec_n;
static uint32_t g_rec_lost;
static tact_frame_t g_last;
static bool g_have_last;
static uint64_t g_steps;

uint32_t tfg_fw_tact_abi_version(void)
{
    return TFG_FW_TACT_ABI_VERSION;
}

size_t tfg_fw_tact_sizeof(uint32_t which)
{
    switch (which) {
    case TFG_FW_TACT_SIZE_SCAN_CFG:
        return sizeof(tact_scan_cfg_t);
    case TFG_FW_TACT_SIZE_PROC_CFG:
        return sizeof(tact_proc_cfg_t);
    case TFG_FW_TACT_SIZE_FRAME:
        return sizeof(tact_frame_t);
    case TFG_FW_TACT_SIZE_FEATURES:
        return sizeof(tact_pad_features_t);
    case TFG_FW_TACT_SIZE_EVENT:
        return sizeof(tact_event_t);
    case TFG_FW_TACT_SIZE_FAULTS:
        return sizeof(tact_pad_faults_t);
    case TFG_FW_TACT_SIZE_PROC:
        return sizeof(tact_proc_t);
    case TFG_FW_TACT_SIZE_SCAN_STATS:
        return sizeof(tact_scan_stats_t);
    case TFG_FW_TACT_SIZE_RECORD:
        return sizeof(tfg_fw_tact_record_t);
    case TFG_FW_TACT_SIZE_BRIDGE:
        return sizeof(tactile_bridge_stats_t);
    default:
        return 0u;
    }
}

static uint16_t map_source(uint8_t pad, uint8_t mux_ch, uint8_t col, uint64_t t_ns)
{
    uint8_t row = (uint8_t)(mux_ch - g_cfg.scan.row_mux_offset);
    if (pad >= TACT_N_PADS || row >= g_cfg.scan.rows || col >= g_cfg.scan.cols) {
        return 0u;
    }
    if (g_sampler != NULL) {
        return g_sampler(pad, row, col, t_ns);
    }
    return g_map[pad][(uint16_t)row * g_cfg.scan.cols + col];
}

static void on_frame(const tact_frame_t *f, const tact_proc_t *p)
{
    g_last = *f;
    g_have_last = true;
    if (g_rec_n == TACT_REC_LEN) {
        g_rec_head = (g_rec_head + 1u) % TACT_REC_LEN;
        g_rec_n--;
        g_rec_lost++;
    }
    tfg_fw_tact_record_t *r = &g_rec[(g_rec_head + g_rec_n) % TACT_REC_LEN];
    r->seq = f->seq;
    r->t_start_us = f->t_start_us;
    r->t_end_us = f->t_end_us;
    r->flags = 0u;
    for (uint8_t pad = 0; pad < TACT_N_PADS; pad++) {
        r->feat[pad] = p->feat[pad];
        r->flags |= tact_proc_pad_usable(p, pad) ? (1u << pad) : 0u;
        r->flags |= tact_proc_in_contact(p, pad) ? (1u << (2u + pad)) : 0u;
    }
    g_rec_n++;
}

static void reset_models(const tactile_app_cfg_t *cfg, uint32_t conv_ns)
{
    g_cfg = cfg ? *cfg : tactile_app_default_cfg();
    g_rec_head = 0u;
    g_rec_n = 0u;
    g_rec_lost = 0u;
    g_have_last = false;
    g_steps = 0u;
    host_gpio_reset(g_cfg.scan.col_drive, g_cfg.scan.cols);
    host_adc_reset(conv_ns ? conv_ns : TACT_DEFAULT_CONV_NS, map_source);
}

void host_tact_main_reset(void)
{
    reset_models(NULL, 0u); // fw_main starts tactile_app with the defaults
    for (size_t pad = 0; pad < TACT_N_PADS; pad++) {
        for (size_t k = 0; k < TACT_MAX_TAXELS_PER_PAD; k++) {
            g_map[pad][k] = TFG_FW_TACT_REST_COUNTS;
        }
    }
}

void host_tact_main_started(void)
{
    tactile_app_set_frame_hook(on_frame); // after fw_init, which clears the app
}

uint32_t tfg_fw_tact_start(const tactile_app_cfg_t *cfg, uint32_t conv_ns)
{
    sim_clock_reset();
    memset(g_map, 0, sizeof g_map);
    reset_models(cfg, conv_ns);
    uint32_t err = (uint32_t)tactile_app_init(&g_cfg, hal_time_us());
    tactile_app_set_frame_hook(on_frame); // after init, which clears the app
    return err;
}

static uint64_t next_event_ns(uint64_t now_ns)
{
    uint32_t now_us = (uint32_t)(now_ns / 1000u);
    int32_t ahead_us = (int32_t)(tactile_app_next_wakeup_us() - now_us);
    uint64_t app = ahead_us <= 0 ? now_ns : ((now_ns / 1000u) + (uint64_t)ahead_us) * 1000u;
    uint64_t adc = host_adc_next_event_ns(now_ns);
    return adc < app ? adc : app;
}

void tfg_fw_tact_advance_to(uint64_t t_ns)
{
    unsigned same = 0;
    uint64_t last_ns = sim_clock_now_ns();
    for (;;) {
        uint64_t next = next_event_ns(sim_clock_now_ns());
        if (next <= last_ns && ++same >= TACT_MAX_STEPS_PER_INSTANT) {
            next = last_ns + 1000u; // an app asking for "now" forever: move on
            same = 0;
        } else if (next > last_ns) {
            same = 0;
        }
        if (next > t_ns) {
            break;
        }
        sim_clock_set_ns(next);
        last_ns = next;
        host_adc_service(next);
        tactile_app_step(hal_time_us());
        g_steps++;
    }
    sim_clock_set_ns(t_ns);
    host_adc_service(t_ns);
}

uint64_t tfg_fw_tact_now_ns(void)
{
    return sim_clock_now_ns();
}

void tfg_fw_tact_set_map(uint8_t pad, const uint16_t *counts, size_t n)
{
    if (pad >= TACT_N_PADS || counts == NULL) {
        return;
    }
    size_t max = (size_t)g_cfg.scan.rows * g_cfg.scan.cols;
    memcpy(g_map[pad], counts, (n < max ? n : max) * sizeof(uint16_t));
}

void tfg_fw_tact_set_sampler(tfg_fw_tact_sampler_t fn)
{
    g_sampler = fn;
}

size_t tfg_fw_tact_take_records(tfg_fw_tact_record_t *out, size_t max)
{
    size_t n = 0;
    while (n < max && g_rec_n > 0u) {
        out[n++] = g_rec[g_rec_head];
        g_rec_head = (g_rec_head + 1u) % TACT_REC_LEN;
        g_rec_n--;
    }
    return n;
}

uint32_t tfg_fw_tact_records_lost(void)
{
    return g_rec_lost;
}

bool tfg_fw_tact_last_frame(tact_frame_t *out)
{
    if (g_have_last) {
        *out = g_last;
    }
    return g_have_last;
}

void tfg_fw_tact_processed(int16_t *out)
{
    memcpy(out, tactile_app_proc()->out, sizeof tactile_app_proc()->out);
}

void tfg_fw_tact_proc_copy_out(const tact_proc_t *p, int16_t *out)
{
    memcpy(out, p->out, sizeof p->out);
}

uint64_t tfg_fw_tact_steps(void)
{
    return g_steps;
}

uint32_t tfg_fw_tact_glitches(void)
{
    return host_gpio_glitches();
}

bool tfg_fw_tact_faults(uint8_t pad, tact_pad_faults_t *out)
{
    const tact_pad_faults_t *f = tact_proc_faults(tactile_app_proc(), pad);
    if (f == NULL) {
        return false;
    }
    *out = *f;
    return true;
}

void tfg_fw_tact_bridge_stats(tactile_bridge_stats_t *out)
{
    tactile_bridge_stats(out);
}
