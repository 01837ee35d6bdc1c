// SPDX-License-Identifier: Apache-2.0
// Bus application, cyclic part: SYNC_WRITE Goal PWM, SYNC_READ feedback, and
// what a good or a failed reply means for each servo.
#include <string.h>

#include "bus/dxl_servo_cfg.h"
#include "bus_app_int.h"
#include "dxl/xl430_control_table.h"

static int16_t bus_clamp_pwm(const bus_srv_t *s)
{
    int32_t lim = s->pwm_limit < BUS_APP_PWM_MAX ? s->pwm_limit : BUS_APP_PWM_MAX;
    int32_t v = s->goal_pwm;
    if (v > lim) {
        v = lim;
    } else if (v < -lim) {
        v = -lim;
    }
    return (int16_t)v;
}

// SYNC_READ list: active servos, those that answered last time first: a silent
// servo listed early would silence the others (see the ASSUMPTION in bus_app.c).
static uint8_t bus_cycle_list(uint8_t *ids)
{
    bus_app_t *a = &bus_app_g;
    uint8_t n = 0u;
    for (unsigned pass = 0u; pass < 2u; pass++) {
        for (uint8_t i = 0u; i < BUS_APP_N_SERVOS; i++) {
            const bus_srv_t *s = &a->srv[i];
            bool late = s->fail_streak > 0u;
            if (s->mode == BUS_SRV_ACTIVE && late == (pass == 1u)) {
                ids[n] = s->id;
                n++;
            }
        }
    }
    return n;
}

static void bus_cycle_account(bool all_ok)
{
    bus_app_t *a = &bus_app_g;
    if (all_ok) {
        a->stats.cycles_ok++;
    } else {
        a->stats.cycles_failed++;
    }
    for (uint8_t i = 0u; i < BUS_APP_N_SERVOS; i++) {
        if (a->srv[i].mode != BUS_SRV_ACTIVE && a->srv[i].faulted) {
            a->srv[i].lost_cycles++;
        }
    }
}

void bus_cycle_start(uint32_t now_us)
{
    bus_app_t *a = &bus_app_g;
    uint32_t period = a->cfg.cycle_period_us;
    uint32_t late = now_us - a->next_tick_us;
    if (late >= period) {
        uint32_t skipped = late / period;
        a->stats.overruns += skipped;
        a->next_tick_us += skipped * period;
    }
    a->next_tick_us += period;
    a->cycle_t0_us = now_us;
    a->stats.cycles++;
    if (a->bg_pending && a->bg_wait_ticks < UINT8_MAX) {
        a->bg_wait_ticks++;
    }
    a->cyc_n = bus_cycle_list(a->cyc_ids);
    // Goal PWM goes to every servo not in recovery, dropped ones included: one that only
    // lost its way back to us still gets the latest command (its Bus Watchdog covers the rest).
    uint8_t ids[BUS_APP_N_SERVOS];
    uint8_t data[BUS_APP_N_SERVOS * XL430_SIZE_GOAL_PWM];
    uint8_t n = 0u;
    for (uint8_t i = 0u; i < BUS_APP_N_SERVOS; i++) {
        const bus_srv_t *s = &a->srv[i];
        if (s->mode == BUS_SRV_RECOVER) {
            continue;
        }
        ids[n] = s->id;
        dxl_put_u16(&data[n * XL430_SIZE_GOAL_PWM], (uint16_t)bus_clamp_pwm(s));
        n++;
    }
    if (n == 0u || dxl_master_sync_write(&a->m, XL430_ADDR_GOAL_PWM, XL430_SIZE_GOAL_PWM, ids, data,
                                         n, now_us) != TFG_OK) {
        bus_cycle_read(now_us);
        return;
    }
    a->owner = BUS_OWN_CYC_WRITE;
}

void bus_cycle_read(uint32_t now_us)
{
    bus_app_t *a = &bus_app_g;
    if (a->cyc_n == 0u || dxl_master_sync_read(&a->m, XL430_ADDR_INDIRECT_DATA_1, DXL_FB_N_BYTES,
                                               a->cyc_ids, a->cyc_n, now_us) != TFG_OK) {
        a->owner = BUS_OWN_NONE;
        bus_cycle_account(false);
        return;
    }
    // Retries of lost replies only while they cannot delay the next tick.
    dxl_master_limit_retries(&a->m, a->next_tick_us - BUS_APP_GUARD_US);
    a->owner = BUS_OWN_CYC_READ;
}

static void bus_srv_good(bus_srv_t *s, const dxl_reply_t *r, uint32_t now_us)
{
    dxl_fb_t fb;
    dxl_fb_decode(r->data, &fb);
    s->fb.valid = true;
    s->fb.t_us = r->t_us;
    s->fb.present_pwm = fb.pwm;
    s->fb.present_load = fb.load;
    s->fb.present_velocity = fb.velocity;
    s->fb.present_position = fb.position;
    s->fb.present_temp_C = fb.temp_C;
    if (s->faulted) {
        bus_app_event(now_us, BUS_EV_RESUMED, s->id, 0u, s->lost_cycles);
        s->faulted = false;
    }
    s->fail_streak = 0u;
    s->lost_cycles = 0u;
}

static void bus_srv_failed(bus_srv_t *s, tfg_err_t err, uint32_t now_us)
{
    if (s->fail_streak < UINT8_MAX) {
        s->fail_streak++;
    }
    s->lost_cycles++;
    if (!s->faulted) {
        s->faulted = true;
        bus_app_event(now_us, BUS_EV_FAULT, s->id, (uint16_t)err, 0u);
    }
    if (s->fail_streak >= BUS_APP_DROP_AFTER) {
        s->mode = BUS_SRV_DROPPED;
        s->probe_at_us = now_us; // first PING in this very gap
    }
}

bool bus_reply_lost(const dxl_reply_t *r)
{
    return r->attempts > 0u || r->state != DXL_REPLY_OK || r->err == TFG_ERR_DEV_CRC;
}

// Charge each lost status to its servo. In a SYNC_READ the first silent servo mutes those
// listed after it (ASSUMPTION in bus_app.c), so among the slots that lost a status only the
// first one is charged for a loss its retry repaired; a later one is charged only if its
// own retry failed too. A servo off the bus for less than a cycle is counted this way even
// when the retries save the cycle.
static void bus_cycle_count_lost(const dxl_result_t *res)
{
    bus_app_t *a = &bus_app_g;
    bool culprit_seen = false;
    for (uint8_t k = 0u; k < res->n_replies; k++) {
        const dxl_reply_t *r = &res->replies[k];
        if (!bus_reply_lost(r)) {
            continue;
        }
        bool still_bad = r->state != DXL_REPLY_OK || r->err != TFG_OK;
        for (uint8_t i = 0u; i < BUS_APP_N_SERVOS; i++) {
            bus_srv_t *s = &a->srv[i];
            if (s->id == r->id && (!culprit_seen || still_bad) && s->fb.replies_lost < UINT32_MAX) {
                s->fb.replies_lost++;
            }
        }
        culprit_seen = true;
    }
}

void bus_cycle_done(const dxl_result_t *res, uint32_t now_us)
{
    bus_app_t *a = &bus_app_g;
    bus_cycle_count_lost(res);
    uint8_t n_good = 0u;
    for (uint8_t i = 0u; i < BUS_APP_N_SERVOS; i++) {
        bus_srv_t *s = &a->srv[i];
        if (s->mode != BUS_SRV_ACTIVE) {
            continue;
        }
        const dxl_reply_t *r = dxl_result_reply(res, s->id);
        if (r == NULL) {
            continue; // joined after this cycle was listed
        }
        // Only a complete, error-free status of the right size is feedback.
        bool good = r->state == DXL_REPLY_OK && r->err == TFG_OK && r->n_data == DXL_FB_N_BYTES;
        if (good) {
            bus_srv_good(s, r, now_us);
            n_good++;
        } else {
            bus_srv_failed(s, r->err != TFG_OK ? r->err : TFG_ERR_DXL_TIMEOUT, now_us);
        }
        if (r->alert) {
            bus_bg_alert_seen(i, now_us);
        }
    }
    bus_cycle_account(n_good == BUS_APP_N_SERVOS);
    uint32_t took = res->t_end_us - a->cycle_t0_us;
    a->stats.last_cycle_us = took;
    if (took > a->stats.max_cycle_us) {
        a->stats.max_cycle_us = took;
    }
}
