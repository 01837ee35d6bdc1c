// SPDX-License-Identifier: Apache-2.0
#include "grip_app.h"

#include <stddef.h>
#include <string.h>

#include "bus_app.h"
#include "hal_nvm.h"
#include "hal_time.h"

#define GRIP_FALLBACK_US 10000u // tick at least every 10 ms, so faults are seen without a bus

typedef struct {
    grip_app_cfg_t cfg;
    force_calib_t cal;
    uint8_t calib_source;
    uint16_t calib_err;
    force_ctrl_t ctrl;
    grasp_sm_t sm;
    pos_ctrl_t pos;         // position mode (end of this file)
    teleop_leader_t leader; // leader mode (end of this file)
    teleop_out_t lead_out;
    uint8_t mode;       // grip_mode_t
    bool pos_host_lost; // the move was stopped for a silent host
    force_thermal_t th[FORCE_N_FINGERS];
    bus_feedback_t last_fb[FORCE_N_FINGERS]; // last good feedback: SQUEEZE goes on with it
    uint32_t bus_period_us;
    uint32_t last_cycles;
    uint32_t last_tick_us;
    bool ticked;
    bool tactile_contact;
    bool tactile_slip;
    force_ctrl_out_t out;
    uint32_t ticks;
    uint8_t rec[FORCE_CALIB_REC_BYTES];
} grip_app_t;

static grip_app_t grip_g;

static void grip_pos_tick(uint32_t now_us, uint32_t dt_us, const force_ctrl_fb_t *cfb,
                          const force_ctrl_out_t *obs, force_ctrl_cmd_t *cmd);
static void grip_leader_tick(uint32_t dt_us, const force_ctrl_fb_t *cfb,
                             const force_ctrl_out_t *obs, force_ctrl_cmd_t *cmd);

grip_app_cfg_t grip_app_default_cfg(void)
{
    grip_app_cfg_t c = {
        .ctrl = force_ctrl_default_cfg(),
        .grasp = grasp_default_cfg(),
        .thermal = force_thermal_default_cfg(),
        .thermal_mode = FORCE_THERMAL_MODEL,
        .fb_timeout_us = 0u,
        .fallback_period_us = GRIP_FALLBACK_US,
    };
    // One source for the jaw limits: the state machine uses the controller's.
    c.grasp.width_min_um = c.ctrl.width_min_um;
    c.grasp.width_max_um = c.ctrl.width_max_um;
    c.grasp.width_tol_um = c.ctrl.width_tol_um;
    c.grasp.rest_speed_um_s = c.ctrl.stall_speed_um_s;
    return c;
}

static void grip_load_calib(void)
{
    grip_app_t *g = &grip_g;
    tfg_err_t e = TFG_OK;
    if (hal_nvm_size() < FORCE_CALIB_REC_BYTES ||
        !hal_nvm_read(0u, g->rec, FORCE_CALIB_REC_BYTES)) {
        e = TFG_ERR_NVM_IO;
    } else {
        e = force_calib_decode(g->rec, FORCE_CALIB_REC_BYTES, &g->cal);
        if (e == TFG_OK) {
            e = force_calib_check(&g->cal, 0u);
        }
    }
    g->calib_err = (uint16_t)e;
    if (e == TFG_OK) {
        g->calib_source = GRIP_CALIB_STORED;
    } else {
        g->cal = *force_calib_default();
        g->calib_source = GRIP_CALIB_DEFAULT;
    }
}

static void grip_thermal_init(const force_thermal_cfg_t *cfg)
{
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        (void)force_thermal_init(&grip_g.th[i], cfg);
    }
}

void grip_app_init(uint32_t now_us, uint32_t bus_period_us)
{
    grip_app_t *g = &grip_g;
    *g = (grip_app_t){0};
    g->cfg = grip_app_default_cfg();
    g->bus_period_us = bus_period_us > 0u ? bus_period_us : 1000u;
    grip_load_calib();
    force_ctrl_init(&g->ctrl, &g->cfg.ctrl, &g->cal);
    pos_ctrl_cfg_t pos_cfg = pos_ctrl_default_cfg();
    pos_ctrl_init(&g->pos, &pos_cfg, &g->cal);
    teleop_cfg_t lead_cfg = teleop_default_cfg();
    teleop_init(&g->leader, &lead_cfg, &g->cal);
    grasp_init(&g->sm, &g->cfg.grasp, now_us);
    grip_thermal_init(&g->cfg.thermal);
    g->last_tick_us = now_us;
    grasp_event(&g->sm, now_us, GRASP_EV_CALIB, 0u, g->calib_err, (int32_t)g->cal.calib_id);
}

static uint32_t grip_fb_timeout_us(void)
{
    const grip_app_t *g = &grip_g;
    return g->cfg.fb_timeout_us != 0u ? g->cfg.fb_timeout_us : 3u * g->bus_period_us + 2000u;
}

static uint32_t grip_fallback_us(void)
{
    const grip_app_t *g = &grip_g;
    uint32_t f = g->cfg.fallback_period_us > 0u ? g->cfg.fallback_period_us : GRIP_FALLBACK_US;
    // Slow bus (long tests): wait for its cycles instead of ticking in between.
    uint32_t two = 2u * g->bus_period_us;
    return f > two ? f : two;
}

// Feedback of this tick into the controller's form; stale servos keep their last values.
static void grip_feedback(uint32_t now_us, uint32_t dt_us, force_ctrl_fb_t *cfb, uint8_t *hw_error)
{
    grip_app_t *g = &grip_g;
    *hw_error = 0u;
    for (uint8_t i = 0u; i < FORCE_N_FINGERS; i++) {
        bus_feedback_t fb;
        bool have = bus_app_feedback(i, &fb) && fb.valid;
        bool fresh = have && now_us - fb.t_us <= grip_fb_timeout_us();
        if (have) {
            g->last_fb[i] = fb;
            *hw_error |= fb.hw_error_status;
        }
        const bus_feedback_t *f = &g->last_fb[i];
        force_thermal_step(&g->th[i], dt_us, f->present_pwm, f->present_velocity, f->present_temp_C,
                           f->valid);
        cfb->valid[i] = fresh;
        cfb->present_pwm[i] = f->present_pwm;
        cfb->present_load[i] = f->present_load;
        cfb->present_velocity[i] = f->present_velocity;
        cfb->present_position[i] = f->present_position;
        cfb->supply_dV[i] = f->valid ? f->supply_dV : 0u;
        int16_t sensor_dC = f->valid ? (int16_t)(f->present_temp_C * 10) : g->cal.ref_temp_dC;
        cfb->sensor_dC[i] = sensor_dC;
        cfb->winding_dC[i] =
            force_thermal_temp_dC(&g->th[i], (force_thermal_mode_t)g->cfg.thermal_mode,
                                  g->cal.ref_temp_dC, f->present_temp_C);
        if (!f->valid) {
            cfb->winding_dC[i] = g->cal.ref_temp_dC;
        }
    }
}

static void grip_tick(uint32_t now_us)
{
    grip_app_t *g = &grip_g;
    uint32_t dt_us = g->ticked ? now_us - g->last_tick_us : 0u;
    g->ticked = true;
    g->last_tick_us = now_us;
    force_ctrl_fb_t cfb;
    uint8_t hw_error;
    grip_feedback(now_us, dt_us, &cfb, &hw_error);

    force_ctrl_out_t obs;
    force_ctrl_observe(&g->ctrl, &cfb, &obs);
    grasp_in_t in = {
        .now_us = now_us,
        .bus_running = bus_app_state() == BUS_APP_RUNNING,
        .fb_fresh = cfb.valid[0] && cfb.valid[1],
        .hw_error = hw_error,
        .width_um = obs.width_um,
        .force_est_mN = obs.force_est_mN,
        .setpoint_mN = g->out.setpoint_mN,
        .ctrl_limits = g->out.limits,
        .tactile_contact = g->tactile_contact,
        .tactile_slip = g->tactile_slip,
    };
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        in.travel_um[i] = obs.travel_um[i];
        in.speed_um_s[i] = obs.speed_um_s[i];
        in.force_load_mN[i] = obs.force_load_mN[i];
    }
    g->tactile_contact = false;
    g->tactile_slip = false;
    force_ctrl_cmd_t cmd;
    grasp_step(&g->sm, &in, &cmd);
    grip_pos_tick(now_us, dt_us, &cfb, &obs, &cmd);
    grip_leader_tick(dt_us, &cfb, &obs, &cmd);
    force_ctrl_step(&g->ctrl, &cmd, &cfb, dt_us, &g->out);
    bus_app_set_goal_pwm(g->out.pwm);
    g->ticks++;
}

void grip_app_step(uint32_t now_us)
{
    grip_app_t *g = &grip_g;
    bus_stats_t bs;
    bus_app_stats(&bs);
    uint32_t done = bs.cycles_ok + bs.cycles_failed;
    bool cycle = done != g->last_cycles;
    bool due = hal_time_after(now_us, g->last_tick_us + grip_fallback_us());
    if (!cycle && !due && g->ticked) {
        return;
    }
    g->last_cycles = done;
    grip_tick(now_us);
}

uint32_t grip_app_next_wakeup_us(void)
{
    return grip_g.last_tick_us + grip_fallback_us();
}

static bool grip_cfg_ok(const grip_app_cfg_t *c)
{
    const force_ctrl_cfg_t *k = &c->ctrl;
    return c->thermal_mode <= FORCE_THERMAL_MODEL && k->slew_mN_per_ms > 0 &&
           k->width_min_um >= 0 && k->width_max_um > k->width_min_um &&
           k->speed_per_count_um_s > 0 && k->tempco_ppm_per_K >= 0 && k->tempco_ppm_per_K < 20000 &&
           k->centre_max_q8 >= 0 && k->centre_max_q8 <= (FORCE_PWM_ABS_MAX << FORCE_PWM_Q) &&
           c->grasp.speed_max_um_s > 0 && c->grasp.approach_zone_um > 0;
}

tfg_err_t grip_app_set_cfg(const grip_app_cfg_t *cfg)
{
    grip_app_t *g = &grip_g;
    if (cfg == NULL || !grip_cfg_ok(cfg)) {
        return TFG_ERR_GRASP_ARG;
    }
    if (g->sm.state != GRASP_IDLE) {
        return TFG_ERR_GRASP_STATE;
    }
    force_thermal_t probe;
    if (force_thermal_init(&probe, &cfg->thermal) != TFG_OK) {
        return TFG_ERR_GRASP_ARG;
    }
    g->cfg = *cfg;
    g->ctrl.cfg = cfg->ctrl;
    g->sm.cfg = cfg->grasp;
    // New model constants, same temperatures: the servos did not cool down.
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        force_thermal_t old = g->th[i];
        (void)force_thermal_init(&g->th[i], &cfg->thermal);
        g->th[i].started = old.started;
        g->th[i].ambient_C = old.ambient_C;
        g->th[i].rise_w_K = old.rise_w_K;
        g->th[i].rise_h_K = old.rise_h_K;
    }
    return TFG_OK;
}

void grip_app_get_cfg(grip_app_cfg_t *out)
{
    *out = grip_g.cfg;
}

tfg_err_t grip_app_set_thermal_mode(uint8_t mode)
{
    if (mode > FORCE_THERMAL_MODEL) {
        return TFG_ERR_GRASP_ARG;
    }
    grip_g.cfg.thermal_mode = mode;
    return TFG_OK;
}

tfg_err_t grip_app_grasp(uint32_t now_us, int32_t force_mN, int32_t ceiling_mN, int32_t speed_um_s,
                         int32_t width_hint_um)
{
    if (grip_g.mode != GRIP_MODE_FORCE) {
        return TFG_ERR_GRASP_MODE;
    }
    return grasp_cmd_grasp(&grip_g.sm, now_us, force_mN, ceiling_mN, speed_um_s, width_hint_um);
}

tfg_err_t grip_app_set_force(uint32_t now_us, int32_t force_mN)
{
    return grasp_cmd_set_force(&grip_g.sm, now_us, force_mN);
}

tfg_err_t grip_app_adapt_force(int32_t force_mN)
{
    grasp_sm_t *sm = &grip_g.sm;
    // Not a host command: the host watchdog keeps counting, and a grip frozen for a silent
    // host or a fault stays frozen until the host itself speaks. No events either: the
    // network calls this at its inference rate, the caller counts its own refusals.
    if (sm->frozen || sm->host_lost || sm->state == GRASP_FAULT ||
        !grasp_is_force_state(sm->state)) {
        return TFG_ERR_GRASP_STATE;
    }
    int32_t hi = FORCE_HARD_CEILING_mN;
    if (sm->ceiling_mN > 0 && sm->ceiling_mN < hi) {
        hi = sm->ceiling_mN;
    }
    tfg_err_t rc = TFG_OK;
    if (force_mN > hi) {
        force_mN = hi;
        rc = TFG_ERR_LIMIT_FORCE;
    } else if (force_mN < FORCE_MIN_mN) {
        force_mN = FORCE_MIN_mN;
        rc = TFG_ERR_LIMIT_FORCE_FLOOR;
    }
    sm->target_mN = force_mN;
    return rc;
}

tfg_err_t grip_app_release(uint32_t now_us, int32_t width_um, int32_t speed_um_s)
{
    grip_app_t *g = &grip_g;
    // Letting go is never refused: in position mode (a move pressing on a part, or done) the
    // move ends and the gripper is back in force mode, opening.
    if (g->mode != GRIP_MODE_FORCE) {
        pos_ctrl_halt(&g->pos);
        g->mode = GRIP_MODE_FORCE;
    }
    return grasp_cmd_release(&g->sm, now_us, width_um, speed_um_s);
}

tfg_err_t grip_app_stop(uint32_t now_us)
{
    pos_ctrl_halt(&grip_g.pos); // position mode too: no drive
    return grasp_cmd_stop(&grip_g.sm, now_us);
}

tfg_err_t grip_app_calib_drive(uint32_t now_us, const int16_t pwm[FORCE_N_FINGERS])
{
    return grasp_cmd_calib_drive(&grip_g.sm, now_us, pwm);
}

void grip_app_host_alive(uint32_t now_us)
{
    grasp_host_alive(&grip_g.sm, now_us);
}

void grip_app_tactile_contact(void)
{
    grip_g.tactile_contact = true;
}

void grip_app_tactile_slip(void)
{
    grip_g.tactile_slip = true;
}

static bool grip_squeezing(void)
{
    uint8_t s = grip_g.sm.state;
    if (s == GRASP_FAULT) {
        s = grip_g.sm.fault_from;
    }
    return grasp_is_force_state(s) || s == GRASP_CLOSING || s == GRASP_RELEASING;
}

static tfg_err_t grip_store(const force_calib_t *c)
{
    grip_app_t *g = &grip_g;
    uint32_t n = force_calib_encode(c, g->rec);
    if (hal_nvm_size() < n || !hal_nvm_erase() || !hal_nvm_write(0u, g->rec, n)) {
        return TFG_ERR_NVM_IO;
    }
    // Read back: a record that would not load at the next boot is not "stored".
    uint8_t back[FORCE_CALIB_REC_BYTES];
    if (!hal_nvm_read(0u, back, n) || memcmp(back, g->rec, n) != 0) {
        return TFG_ERR_NVM_IO;
    }
    return TFG_OK;
}

tfg_err_t grip_app_calib_put(const uint8_t *rec, uint32_t n)
{
    grip_app_t *g = &grip_g;
    force_calib_t next = {0}; // reported (calib_id 0) even when it does not decode
    tfg_err_t e = grip_squeezing() ? TFG_ERR_GRASP_STATE : force_calib_decode(rec, n, &next);
    if (e == TFG_OK) {
        e = force_calib_check(&next, g->cal.unit_id);
    }
    if (e == TFG_OK) {
        e = grip_store(&next);
    }
    if (e == TFG_OK) {
        e = force_calib_put(&g->cal, &next);
    }
    if (e == TFG_OK) {
        g->calib_source = GRIP_CALIB_HOST;
        g->calib_err = TFG_OK;
    }
    grasp_event(&g->sm, g->sm.now_us, GRASP_EV_CALIB, GRASP_WHY_COMMAND, (uint16_t)e,
                (int32_t)next.calib_id);
    return e;
}

tfg_err_t grip_app_calib_erase(void)
{
    grip_app_t *g = &grip_g;
    if (grip_squeezing()) {
        return TFG_ERR_GRASP_STATE;
    }
    if (!hal_nvm_erase()) {
        return TFG_ERR_NVM_IO;
    }
    g->cal = *force_calib_default();
    g->calib_source = GRIP_CALIB_DEFAULT;
    g->calib_err = TFG_ERR_CAL_MISSING;
    grasp_event(&g->sm, g->sm.now_us, GRASP_EV_CALIB, GRASP_WHY_COMMAND, TFG_ERR_CAL_MISSING, 0);
    return TFG_OK;
}

uint32_t grip_app_calib_get(uint8_t out[FORCE_CALIB_REC_BYTES])
{
    return force_calib_encode(&grip_g.cal, out);
}

static int16_t grip_dC(float c)
{
    float d = c * 10.0f;
    d = d > 2000.0f ? 2000.0f : (d < -500.0f ? -500.0f : d);
    return (int16_t)(d >= 0.0f ? d + 0.5f : d - 0.5f);
}

uint32_t grip_app_ticks(void)
{
    return grip_g.ticks;
}

void grip_app_status(grip_status_t *out)
{
    const grip_app_t *g = &grip_g;
    const grasp_sm_t *sm = &g->sm;
    *out = (grip_status_t){0};
    out->t_us = g->last_tick_us;
    out->ticks = g->ticks;
    out->state = sm->state;
    out->thermal_mode = g->cfg.thermal_mode;
    out->calib_source = g->calib_source;
    out->flags =
        (uint8_t)((sm->ready ? GRIP_FLAG_READY : 0u) | (sm->host_lost ? GRIP_FLAG_HOST_LOST : 0u) |
                  (sm->frozen || sm->state == GRASP_FAULT ? GRIP_FLAG_FROZEN : 0u));
    out->calib_err = g->calib_err;
    out->limits = g->out.limits;
    out->unit_id = g->cal.unit_id;
    out->calib_id = g->cal.calib_id;
    out->target_mN = sm->target_mN;
    out->ceiling_mN = sm->ceiling_mN;
    out->setpoint_mN = g->out.setpoint_mN;
    out->force_est_mN = g->out.force_est_mN;
    out->width_um = g->out.width_um;
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        out->force_pwm_mN[i] = g->out.force_pwm_mN[i];
        out->force_load_mN[i] = g->out.force_load_mN[i];
        out->travel_um[i] = g->out.travel_um[i];
        out->speed_um_s[i] = g->out.speed_um_s[i];
        out->pwm[i] = g->out.pwm[i];
        out->comp_temp_dC[i] =
            force_thermal_temp_dC(&g->th[i], (force_thermal_mode_t)g->cfg.thermal_mode,
                                  g->cal.ref_temp_dC, g->last_fb[i].present_temp_C);
        out->model_winding_dC[i] = grip_dC(force_thermal_winding_C(&g->th[i]));
        out->model_housing_dC[i] = grip_dC(force_thermal_housing_C(&g->th[i]));
        out->sensor_C[i] = g->last_fb[i].present_temp_C;
    }
    out->events_dropped = sm->ev_dropped;
    if (g->mode == GRIP_MODE_TELEOP_LEADER) {
        out->op_force_mN = g->lead_out.op_force_mN;
        out->op_band_mN = g->lead_out.band_mN;
        out->op_quality = g->lead_out.op_quality;
        // The state telemetry's force estimate: on a leader, the operator's squeeze.
        out->force_est_mN = g->lead_out.op_force_mN;
    }
}

bool grip_app_pop_event(grasp_event_t *out)
{
    return grasp_pop_event(&grip_g.sm, out);
}

// Position mode. The grasp state machine stays IDLE (it still watches faults and the host);
// with a move commanded, the position controller's PWM goes to the force controller as a RAW
// drive, so its soft jaw limits and its 45 N hard PWM clamp still come last.
static void grip_pos_tick(uint32_t now_us, uint32_t dt_us, const force_ctrl_fb_t *cfb,
                          const force_ctrl_out_t *obs, force_ctrl_cmd_t *cmd)
{
    grip_app_t *g = &grip_g;
    if (g->mode != GRIP_MODE_POSITION || g->pos.state == POS_IDLE) {
        return;
    }
    if (g->sm.state != GRASP_IDLE) {
        pos_ctrl_halt(&g->pos); // a fault: the state machine reports it and drives nothing
        return;
    }
    if (g->sm.host_lost && !g->pos_host_lost) {
        pos_ctrl_stop_here(&g->pos); // host silent: stop moving, keep what is held
    }
    g->pos_host_lost = g->sm.host_lost;
    pos_ctrl_in_t in = {.valid = cfb->valid[0] && cfb->valid[1], .width_um = obs->width_um};
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        in.travel_um[i] = obs->travel_um[i];
        in.speed_um_s[i] = obs->speed_um_s[i];
        // The cooler of model and sensor: least PWM per newton, so the cap errs low.
        int16_t t = cfb->winding_dC[i] < cfb->sensor_dC[i] ? cfb->winding_dC[i] : cfb->sensor_dC[i];
        in.scale_q16[i] = force_ctrl_drive_scale_q16(&g->ctrl, t, cfb->supply_dV[i]);
    }
    int32_t pwm_q8[FORCE_N_FINGERS];
    if (pos_ctrl_step(&g->pos, &in, dt_us, pwm_q8)) {
        uint16_t code = g->pos.state == POS_BLOCKED ? (uint16_t)TFG_ERR_GRASP_BLOCKED : 0u;
        uint8_t why = g->pos.state == POS_BLOCKED ? GRASP_WHY_BLOCKED : GRASP_WHY_ARRIVED;
        grasp_event(&g->sm, now_us, GRASP_EV_MOVE, why, code, obs->width_um);
    }
    cmd->mode = FORCE_CTRL_RAW;
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        // Round to whole counts toward zero: never above the ceiling's PWM.
        cmd->raw_pwm[i] = (int16_t)(pwm_q8[i] / (1 << FORCE_PWM_Q));
    }
}

tfg_err_t grip_app_set_mode(uint32_t now_us, uint8_t mode)
{
    grip_app_t *g = &grip_g;
    (void)now_us;
    if (mode != GRIP_MODE_FORCE && mode != GRIP_MODE_POSITION && mode != GRIP_MODE_TELEOP_LEADER) {
        return TFG_ERR_GRASP_ARG;
    }
    if (g->sm.state != GRASP_IDLE) {
        return TFG_ERR_GRASP_STATE; // a grasp, release or fault is in progress
    }
    if (mode != g->mode) {
        pos_ctrl_halt(&g->pos);
        teleop_reset(&g->leader);
        g->lead_out = (teleop_out_t){0};
        g->mode = mode;
    }
    return TFG_OK;
}

uint8_t grip_app_mode(void)
{
    return grip_g.mode;
}

tfg_err_t grip_app_move_to(uint32_t now_us, int32_t width_um, int32_t speed_um_s,
                           int32_t ceiling_mN)
{
    grip_app_t *g = &grip_g;
    grasp_host_alive(&g->sm, now_us);
    if (g->mode != GRIP_MODE_POSITION) {
        return TFG_ERR_GRASP_MODE;
    }
    if (g->sm.state != GRASP_IDLE) {
        return TFG_ERR_GRASP_STATE;
    }
    if (!g->sm.ready) {
        return TFG_ERR_GRASP_NOT_READY;
    }
    g->pos_host_lost = false;
    return pos_ctrl_move(&g->pos, width_um, speed_um_s, ceiling_mN);
}

void grip_app_pos_status(grip_pos_status_t *out)
{
    const grip_app_t *g = &grip_g;
    *out = (grip_pos_status_t){
        .mode = g->mode,
        .move_state = g->pos.state,
        .target_um = g->pos.target_um,
        .ceiling_mN = g->pos.ceiling_mN,
    };
}

// Leader mode. The grasp state machine stays IDLE (it still watches faults; a grasp is
// refused in this mode); each tick the spring law's PWM goes to the force controller as a
// RAW drive, so its soft jaw limits and its 45 N hard PWM clamp still come last. The spring
// is the device's own haptics, at most TELEOP_PUSH_LIMIT_mN, so it goes on while the host
// is silent; a fault (state machine out of IDLE) drives nothing.
static void grip_leader_tick(uint32_t dt_us, const force_ctrl_fb_t *cfb,
                             const force_ctrl_out_t *obs, force_ctrl_cmd_t *cmd)
{
    grip_app_t *g = &grip_g;
    if (g->mode != GRIP_MODE_TELEOP_LEADER) {
        return;
    }
    teleop_in_t in = {0};
    bool idle = g->sm.state == GRASP_IDLE;
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        in.valid[i] = idle && cfb->valid[i];
        in.travel_um[i] = obs->travel_um[i];
        in.speed_um_s[i] = obs->speed_um_s[i];
        in.present_pwm[i] = cfb->present_pwm[i];
        // The cooler of model and sensor: least PWM per newton, so the push errs low (and
        // the estimate high, by the same 0.39 % per K the winding is warmer).
        int16_t t = cfb->winding_dC[i] < cfb->sensor_dC[i] ? cfb->winding_dC[i] : cfb->sensor_dC[i];
        in.scale_q16[i] = force_ctrl_drive_scale_q16(&g->ctrl, t, cfb->supply_dV[i]);
    }
    teleop_step(&g->leader, &in, dt_us, &g->lead_out);
    if (!idle) {
        return;
    }
    cmd->mode = FORCE_CTRL_RAW;
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        cmd->raw_pwm[i] = g->lead_out.pwm[i];
    }
}

tfg_err_t grip_app_set_leader_spring(const teleop_spring_t *spring)
{
    if (spring == NULL) {
        return TFG_ERR_GRASP_ARG;
    }
    return teleop_set_spring(&grip_g.leader, spring) ? TFG_OK : TFG_ERR_LIMIT_FORCE;
}

void grip_app_leader_spring(teleop_spring_t *out)
{
    *out = grip_g.leader.spring;
}
