// SPDX-License-Identifier: Apache-2.0
// Glue between the tactile core and the HAL. The core decides, this file
// only moves pins, starts ADC bursts and hands results back.
#include "tactile_app.h"

#include <string.h>

#include "hal_adc.h"
#include "hal_gpio.h"

typedef struct {
    bool running;
    tact_scan_t scan;
    tact_proc_t proc;
    uint32_t wake_us;
    tactile_app_frame_hook_t hook;
    bool have_frame;          // a frame was processed since init
    uint32_t last_seq;        // its number
    uint32_t last_t_start_us; // its first column drive (us)
} tactile_app_t;

static tactile_app_t g_tact;

// tact_pin_t -> board pin; the same order by design, but kept explicit.
static const hal_gpio_pin_t k_pin_map[TACT_PIN_COUNT] = {
    HAL_GPIO_TACT_PAD0_EN_N,
    HAL_GPIO_TACT_PAD1_EN_N,
    HAL_GPIO_TACT_SR_DATA,
    HAL_GPIO_TACT_SR_CLK,
    HAL_GPIO_TACT_SR_LATCH,
    HAL_GPIO_TACT_SR_CLEAR_N,
    HAL_GPIO_TACT_COL_A0,
    (hal_gpio_pin_t)(HAL_GPIO_TACT_COL_A0 + 1),
    (hal_gpio_pin_t)(HAL_GPIO_TACT_COL_A0 + 2),
    (hal_gpio_pin_t)(HAL_GPIO_TACT_COL_A0 + 3),
    (hal_gpio_pin_t)(HAL_GPIO_TACT_COL_A0 + 4),
};

_Static_assert(HAL_ADC_SEQ_MAX >= TACT_MAX_ROWS, "one ADC sequence covers a column");

tactile_app_cfg_t tactile_app_default_cfg(void)
{
    tactile_app_cfg_t c = {.scan = tact_scan_default_cfg(), .proc = tact_proc_default_cfg()};
    return c;
}

static void apply_ops(const tact_pin_op_t *ops, uint8_t n)
{
    for (uint8_t i = 0; i < n; i++) {
        if (ops[i].pin < TACT_PIN_COUNT) {
            hal_gpio_write(k_pin_map[ops[i].pin], ops[i].level != 0u);
        }
    }
}

tfg_err_t tactile_app_init(const tactile_app_cfg_t *cfg, uint32_t now_us)
{
    memset(&g_tact, 0, sizeof g_tact);
    if (!tact_scan_init(&g_tact.scan, &cfg->scan, now_us) ||
        !tact_proc_init(&g_tact.proc, &cfg->proc, cfg->scan.rows, cfg->scan.cols,
                        cfg->scan.col_drive)) {
        return TFG_ERR_TACT_CFG;
    }
    hal_gpio_init();
    hal_adc_init();
    tact_pin_op_t ops[TACT_DRIVE_MAX_OPS];
    uint8_t n_ops = tact_drive_park(ops);
    apply_ops(ops, n_ops);
    g_tact.running = true;
    g_tact.wake_us = now_us;
    return TFG_OK;
}

static void scan_timeout_event(uint32_t now_us)
{
    tact_event_t e;
    memset(&e, 0, sizeof e);
    e.t_us = now_us;
    e.frame_seq = g_tact.scan.cur_seq;
    e.type = (uint8_t)TACT_EV_FAULT;
    e.pad = 0xFFu;
    e.row = TACT_EV_LINE_NONE;
    e.col = TACT_EV_LINE_NONE;
    e.code = (uint16_t)TFG_ERR_TACT_SCAN_TIMEOUT;
    tact_evq_push(&g_tact.proc.evq, &e);
}

void tactile_app_step(uint32_t now_us)
{
    if (!g_tact.running) {
        return;
    }
    uint16_t samples[HAL_ADC_SEQ_MAX];
    uint32_t t_done_us = 0u;
    uint8_t n = hal_adc_seq_take(samples, (uint8_t)HAL_ADC_SEQ_MAX, &t_done_us);
    tact_burst_t burst = {samples, n, t_done_us};

    tact_scan_out_t out;
    tact_scan_step(&g_tact.scan, now_us, n ? &burst : NULL, &out);
    if (out.abort_burst) {
        hal_adc_seq_abort();
        scan_timeout_event(now_us);
    }
    // Process before moving on: the frame buffer is refilled by later bursts.
    if (out.frame_ready) {
        tact_proc_frame(&g_tact.proc, &g_tact.scan.frame);
        g_tact.have_frame = true;
        g_tact.last_seq = g_tact.scan.frame.seq;
        g_tact.last_t_start_us = g_tact.scan.frame.t_start_us;
        if (g_tact.hook != NULL) {
            g_tact.hook(&g_tact.scan.frame, &g_tact.proc);
        }
    }
    apply_ops(out.ops, out.n_ops);
    if (out.start_burst && !hal_adc_seq_start(out.mux_addr, out.n_rows, out.settle_row_us)) {
        hal_adc_seq_abort(); // left busy by an aborted run: the scan's timeout recovers
    }
    g_tact.wake_us = out.wake_us;
}

uint32_t tactile_app_next_wakeup_us(void)
{
    return g_tact.wake_us;
}

const tact_proc_t *tactile_app_proc(void)
{
    return &g_tact.proc;
}

bool tactile_app_pop_event(tact_event_t *out)
{
    return tact_proc_pop_event(&g_tact.proc, out);
}

void tactile_app_freeze_baseline(bool frozen)
{
    tact_proc_freeze_baseline(&g_tact.proc, frozen);
}

tfg_err_t tactile_app_capture_baseline(void)
{
    return tact_proc_capture_baseline(&g_tact.proc);
}

tfg_err_t tactile_app_capture_baseline_n(uint8_t n_frames)
{
    return tact_proc_capture_baseline_n(&g_tact.proc, n_frames);
}

bool tactile_app_running(void)
{
    return g_tact.running;
}

bool tactile_app_last_frame(uint32_t *seq, uint32_t *t_start_us)
{
    *seq = g_tact.last_seq;
    *t_start_us = g_tact.last_t_start_us;
    return g_tact.have_frame;
}

bool tactile_app_pad_usable(uint8_t pad)
{
    return g_tact.running && tact_proc_pad_usable(&g_tact.proc, pad);
}

void tactile_app_scan_stats(tact_scan_stats_t *out)
{
    *out = g_tact.scan.stats;
}

void tactile_app_set_frame_hook(tactile_app_frame_hook_t hook)
{
    g_tact.hook = hook;
}
