// SPDX-License-Identifier: Apache-2.0
// Bus application, background part: alert recovery, rejoin of servos that
// came back, and PINGs of dropped servos, fitted into the gap before the next
// tick so the servos that still work keep their 1 kHz cycle.
#include <string.h>

#include "bus_app_int.h"
#include "dxl/xl430_control_table.h"

void bus_bg_alert_seen(uint8_t i, uint32_t now_us)
{
    bus_app_t *a = &bus_app_g;
    bus_srv_t *s = &a->srv[i];
    if (s->mode != BUS_SRV_ACTIVE) {
        return;
    }
    if (s->holdoff && !bus_after(now_us, s->holdoff_until_us)) {
        return; // recovered a moment ago: do not reboot in a loop, keep reading it
    }
    s->mode = BUS_SRV_RECOVER;
    s->rejoin = false;
    s->wdt_step = 0u; // the restore re-arms the watchdog too
    a->stats.alerts++;
    (void)dxl_alert_start(&a->al[i], s->id, now_us);
}

static bool bus_bg_fits(const dxl_req_t *req, uint32_t now_us)
{
    bus_app_t *a = &bus_app_g;
    if (a->bg_wait_ticks >= BUS_APP_STARVE_TICKS) {
        return true;
    }
    uint32_t need = dxl_master_req_us(&a->m, req) + BUS_APP_GUARD_US;
    return bus_after(a->next_tick_us, now_us + need);
}

// A periodic READ as the pending background request; the next period is its retry.
static void bus_bg_read(uint8_t id, uint16_t addr, uint8_t len, bus_bg_kind_t kind)
{
    bus_app_t *a = &bus_app_g;
    memset(&a->bg_req, 0, sizeof(a->bg_req));
    a->bg_req.kind = DXL_REQ_READ;
    a->bg_req.id = id;
    a->bg_req.addr = addr;
    a->bg_req.len = len;
    a->bg_req.no_retry = true;
    a->bg_pending_kind = (uint8_t)kind;
}

// Find the next background request, round robin over the servos.
static bool bus_bg_pick(uint32_t now_us)
{
    bus_app_t *a = &bus_app_g;
    for (uint8_t k = 0u; k < BUS_APP_N_SERVOS; k++) {
        uint8_t i = (uint8_t)((a->rr + k) % BUS_APP_N_SERVOS);
        bus_srv_t *s = &a->srv[i];
        bool got = false;
        if (s->mode == BUS_SRV_RECOVER) {
            got = dxl_alert_poll(&a->al[i], now_us, &a->bg_req);
            a->bg_pending_kind = BUS_BG_ALERT;
        } else if (s->mode == BUS_SRV_ACTIVE && s->wdt_step != 0u) {
            memset(&a->bg_req, 0, sizeof(a->bg_req));
            a->bg_req.kind = DXL_REQ_WRITE;
            a->bg_req.id = s->id;
            a->bg_req.addr = XL430_ADDR_BUS_WATCHDOG;
            a->bg_req.len = XL430_SIZE_BUS_WATCHDOG;
            // Writing 0 clears the trip; then the configured value arms it again.
            a->bg_req.data[0] = s->wdt_step == 1u ? 0u : a->cfg.watchdog_20ms;
            a->bg_pending_kind = BUS_BG_WDT;
            got = true;
        } else if (s->mode == BUS_SRV_ACTIVE && a->cfg.watchdog_20ms != 0u &&
                   bus_after(now_us, s->wdt_check_us)) {
            bus_bg_read(s->id, XL430_ADDR_BUS_WATCHDOG, XL430_SIZE_BUS_WATCHDOG, BUS_BG_WDT_CHECK);
            s->wdt_check_us = now_us + BUS_APP_WDT_CHECK_US;
            got = true;
        } else if (s->mode == BUS_SRV_ACTIVE && bus_after(now_us, s->supply_us)) {
            bus_bg_read(s->id, XL430_ADDR_PRESENT_INPUT_VOLTAGE, XL430_SIZE_PRESENT_INPUT_VOLTAGE,
                        BUS_BG_SUPPLY);
            s->supply_us = now_us + BUS_APP_SUPPLY_READ_US;
            got = true;
        } else if (s->mode == BUS_SRV_DROPPED && bus_after(now_us, s->probe_at_us)) {
            memset(&a->bg_req, 0, sizeof(a->bg_req));
            a->bg_req.kind = DXL_REQ_PING;
            a->bg_req.id = s->id;
            // A servo we never configured may still answer with the factory delay.
            a->bg_req.extra_wait_us = s->configured ? 0u : (uint16_t)DXL_RDT_MAX_US;
            a->bg_req.no_retry = true; // the next probe is the retry
            a->bg_pending_kind = BUS_BG_PROBE;
            got = true;
        }
        if (got) {
            a->bg_pending = true;
            a->bg_pending_servo = i;
            a->bg_wait_ticks = 0u;
            a->rr = (uint8_t)((i + 1u) % BUS_APP_N_SERVOS);
            return true;
        }
    }
    return false;
}

bool bus_bg_schedule(uint32_t now_us)
{
    bus_app_t *a = &bus_app_g;
    if (!a->bg_pending && !bus_bg_pick(now_us)) {
        return false;
    }
    if (!bus_bg_fits(&a->bg_req, now_us)) {
        return false; // waits for the next gap
    }
    a->bg_pending = false;
    a->bg_wait_ticks = 0u;
    a->bg_servo = a->bg_pending_servo;
    a->bg_kind = a->bg_pending_kind;
    bus_app_exec(&a->bg_req, BUS_OWN_BG, now_us);
    return true;
}

static void bus_bg_alert_finished(uint8_t i, uint32_t now_us)
{
    bus_app_t *a = &bus_app_g;
    bus_srv_t *s = &a->srv[i];
    const dxl_alert_report_t *r = dxl_alert_report(&a->al[i]);
    if (r->pwm_limit != 0u) {
        s->pwm_limit = r->pwm_limit;
    }
    s->holdoff = true;
    s->holdoff_until_us = now_us + BUS_APP_ALERT_HOLDOFF_US;
    s->fail_streak = 0u;
    if (dxl_alert_state(&a->al[i]) == DXL_ALERT_DONE) {
        s->mode = BUS_SRV_ACTIVE;
        s->configured = s->configured || r->restored || r->rejoin;
        if (!s->rejoin) {
            a->stats.recoveries++;
            bus_app_event(now_us, BUS_EV_RECOVERED, s->id, 0u, r->t_done_us - r->t_start_us);
        }
        return;
    }
    // Gave up (no restart, or a restore the servo refuses, e.g. still overheated): try
    // again later rather than every cycle.
    s->mode = BUS_SRV_DROPPED;
    s->probe_at_us = now_us + BUS_APP_PROBE_SLOW_US;
    if (!s->faulted) {
        s->faulted = true;
        bus_app_event(now_us, BUS_EV_FAULT, s->id, (uint16_t)r->err, 0u);
    }
}

void bus_bg_done(const dxl_result_t *res, uint32_t now_us)
{
    bus_app_t *a = &bus_app_g;
    uint8_t i = a->bg_servo;
    bus_srv_t *s = &a->srv[i];
    // Every background request asks this one servo: a lost status is its own.
    const dxl_reply_t *own = dxl_result_reply(res, s->id);
    if (own != NULL && bus_reply_lost(own) && s->fb.replies_lost < UINT32_MAX) {
        s->fb.replies_lost++;
    }
    if (a->bg_kind == BUS_BG_WDT_CHECK) {
        const dxl_reply_t *r = dxl_result_reply(res, s->id);
        bool tripped = r != NULL && r->state == DXL_REPLY_OK && r->err == TFG_OK &&
                       r->n_data == 1u && r->data[0] == 0xFFu;
        if (tripped && s->wdt_step == 0u) {
            // We went quiet longer than the watchdog (a stall): the servo now
            // ignores Goal PWM until the register is rewritten.
            s->wdt_step = 1u;
            bus_app_event(now_us, BUS_EV_WATCHDOG, s->id, 0u, 0u);
        }
        return;
    }
    if (a->bg_kind == BUS_BG_SUPPLY) {
        const dxl_reply_t *r = dxl_result_reply(res, s->id);
        if (r != NULL && r->state == DXL_REPLY_OK && r->err == TFG_OK &&
            r->n_data == XL430_SIZE_PRESENT_INPUT_VOLTAGE) {
            s->fb.supply_dV = dxl_get_u16(r->data);
        }
        return;
    }
    if (a->bg_kind == BUS_BG_WDT) {
        const dxl_reply_t *r = dxl_result_reply(res, s->id);
        if (r != NULL && r->state == DXL_REPLY_OK && r->err == TFG_OK) {
            s->wdt_step = s->wdt_step == 1u ? 2u : 0u;
        }
        return; // on failure the same write goes out in the next gap
    }
    if (a->bg_kind == BUS_BG_PROBE) {
        const dxl_reply_t *r = dxl_result_reply(res, s->id);
        if (s->mode != BUS_SRV_DROPPED) {
            return;
        }
        if (r != NULL && r->state == DXL_REPLY_OK) {
            // Back: check whether it kept its RAM before it rejoins the cycle.
            s->mode = BUS_SRV_RECOVER;
            s->rejoin = true;
            (void)dxl_alert_start_rejoin(&a->al[i], s->id, s->configured, now_us);
        } else {
            // Once per cycle gap for a servo we know; rarely for one never configured,
            // since its PING must allow for the 500 us factory delay.
            s->probe_at_us = s->configured ? a->next_tick_us : now_us + BUS_APP_PROBE_SLOW_US;
        }
        return;
    }
    dxl_alert_t *al = &a->al[i];
    dxl_alert_on_result(al, res, now_us);
    uint8_t hw = 0u;
    bool known = false;
    if (dxl_alert_take_cause(al, &hw, &known)) {
        s->fb.hw_error_status = hw;
        bus_app_event(now_us, BUS_EV_ALERT, s->id, (uint16_t)TFG_ERR_DEV_ALERT,
                      known ? hw : BUS_APP_HW_UNKNOWN);
    }
    if (!dxl_alert_active(al)) {
        bus_bg_alert_finished(i, now_us);
    }
}

bool bus_bg_wake_us(uint32_t now_us, uint32_t *t_us)
{
    bus_app_t *a = &bus_app_g;
    bool have = false;
    uint32_t best = 0u;
    for (uint8_t i = 0u; i < BUS_APP_N_SERVOS; i++) {
        uint32_t t;
        bool got = false;
        if (a->srv[i].mode == BUS_SRV_RECOVER) {
            got = dxl_alert_wake_us(&a->al[i], &t);
        } else if (a->srv[i].mode == BUS_SRV_DROPPED) {
            t = a->srv[i].probe_at_us;
            got = true;
        }
        if (got && (int32_t)(t - now_us) > 0 && (!have || (int32_t)(t - best) < 0)) {
            best = t;
            have = true;
        }
    }
    *t_us = best;
    return have;
}
