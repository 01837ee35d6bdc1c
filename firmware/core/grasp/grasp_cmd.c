// SPDX-License-Identifier: Apache-2.0
// Host commands. A request outside what is allowed is clamped, used and
// reported (GRASP_EV_LIMIT, and its code returned); a command that cannot be
// obeyed in the present state is refused (GRASP_EV_REFUSED) and changes nothing.
#include "grasp_int.h"

#define GRASP_SPEED_MIN_um_s 1000 // slower would look like a hang

void grasp_host_alive(grasp_sm_t *sm, uint32_t now_us)
{
    if (sm->host_lost) {
        sm->host_lost = false;
        grasp_event(sm, now_us, GRASP_EV_HOST_BACK, GRASP_WHY_HOST, 0u,
                    (int32_t)((now_us - sm->host_last_us) / 1000u));
    }
    sm->host_seen = true;
    sm->host_last_us = now_us;
}

// Start of every command: the host spoke; events carry the command's time.
static void grasp_cmd_begin(grasp_sm_t *sm, uint32_t now_us)
{
    if ((int32_t)(now_us - sm->now_us) > 0) {
        sm->now_us = now_us;
    }
    grasp_host_alive(sm, now_us);
}

static tfg_err_t first_err(tfg_err_t a, tfg_err_t b)
{
    return a != TFG_OK ? a : b;
}

// Force within [FORCE_MIN_mN, ceiling]; a clamp is reported.
static tfg_err_t grasp_clamp_force(grasp_sm_t *sm, int32_t *force_mN, int32_t ceiling_mN)
{
    if (*force_mN > ceiling_mN) {
        *force_mN = ceiling_mN;
        return grasp_limit(sm, TFG_ERR_LIMIT_FORCE, *force_mN);
    }
    if (*force_mN < FORCE_MIN_mN) {
        *force_mN = FORCE_MIN_mN;
        return grasp_limit(sm, TFG_ERR_LIMIT_FORCE_FLOOR, *force_mN);
    }
    return TFG_OK;
}

static tfg_err_t grasp_clamp_ceiling(grasp_sm_t *sm, int32_t *ceiling_mN)
{
    if (*ceiling_mN <= 0) {
        *ceiling_mN = FORCE_HARD_CEILING_mN; // "no ceiling of my own"
        return TFG_OK;
    }
    if (*ceiling_mN > FORCE_HARD_CEILING_mN) {
        *ceiling_mN = FORCE_HARD_CEILING_mN;
        return grasp_limit(sm, TFG_ERR_LIMIT_FORCE, *ceiling_mN);
    }
    if (*ceiling_mN < FORCE_MIN_mN) {
        *ceiling_mN = FORCE_MIN_mN;
        return grasp_limit(sm, TFG_ERR_LIMIT_FORCE_FLOOR, *ceiling_mN);
    }
    return TFG_OK;
}

static tfg_err_t grasp_clamp_speed(grasp_sm_t *sm, int32_t *speed_um_s, int32_t default_um_s)
{
    if (*speed_um_s == 0) {
        *speed_um_s = default_um_s;
        return TFG_OK;
    }
    int32_t lo = GRASP_SPEED_MIN_um_s;
    int32_t hi = sm->cfg.speed_max_um_s;
    if (*speed_um_s < lo || *speed_um_s > hi) {
        *speed_um_s = *speed_um_s < lo ? lo : hi;
        return grasp_limit(sm, TFG_ERR_LIMIT_SPEED, *speed_um_s);
    }
    return TFG_OK;
}

static tfg_err_t grasp_clamp_width(grasp_sm_t *sm, int32_t *width_um)
{
    int32_t lo = sm->cfg.width_min_um;
    int32_t hi = sm->cfg.width_max_um;
    if (*width_um < lo || *width_um > hi) {
        *width_um = *width_um < lo ? lo : hi;
        return grasp_limit(sm, TFG_ERR_LIMIT_WIDTH, *width_um);
    }
    return TFG_OK;
}

tfg_err_t grasp_cmd_grasp(grasp_sm_t *sm, uint32_t now_us, int32_t force_mN, int32_t ceiling_mN,
                          int32_t speed_um_s, int32_t width_hint_um)
{
    grasp_cmd_begin(sm, now_us);
    if (!sm->ready) {
        return grasp_refuse(sm, TFG_ERR_GRASP_NOT_READY, GRASP_CMD_GRASP);
    }
    if (sm->state == GRASP_FAULT || sm->state == GRASP_CALIBRATING) {
        return grasp_refuse(sm, TFG_ERR_GRASP_STATE, GRASP_CMD_GRASP);
    }
    if (speed_um_s < 0 || width_hint_um < 0) {
        return grasp_refuse(sm, TFG_ERR_GRASP_ARG, GRASP_CMD_GRASP);
    }
    tfg_err_t rc = grasp_clamp_ceiling(sm, &ceiling_mN);
    rc = first_err(rc, grasp_clamp_force(sm, &force_mN, ceiling_mN));
    rc = first_err(rc, grasp_clamp_speed(sm, &speed_um_s, sm->cfg.speed_default_um_s));
    if (width_hint_um != 0) {
        rc = first_err(rc, grasp_clamp_width(sm, &width_hint_um));
    }
    sm->target_mN = force_mN;
    sm->ceiling_mN = ceiling_mN;
    sm->speed_um_s = speed_um_s;
    sm->hint_um = width_hint_um;
    sm->frozen = false;
    if (sm->state == GRASP_CONTACT || sm->state == GRASP_HOLDING || sm->state == GRASP_SLIP) {
        return rc; // already on the object: a new force and ceiling, nothing else
    }
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        sm->peak_um_s[i] = 0;
        sm->peak_t_us[i] = now_us;
    }
    grasp_enter(sm, GRASP_CLOSING, GRASP_WHY_COMMAND, 0u);
    return rc;
}

tfg_err_t grasp_cmd_set_force(grasp_sm_t *sm, uint32_t now_us, int32_t force_mN)
{
    grasp_cmd_begin(sm, now_us);
    uint8_t s = sm->state;
    if (s != GRASP_CLOSING && !grasp_is_force_state(s)) {
        return grasp_refuse(sm, TFG_ERR_GRASP_STATE, GRASP_CMD_SET_FORCE);
    }
    tfg_err_t rc = grasp_clamp_force(sm, &force_mN, sm->ceiling_mN);
    sm->target_mN = force_mN;
    sm->frozen = false;
    return rc;
}

tfg_err_t grasp_cmd_release(grasp_sm_t *sm, uint32_t now_us, int32_t width_um, int32_t speed_um_s)
{
    grasp_cmd_begin(sm, now_us);
    if (!sm->ready) {
        return grasp_refuse(sm, TFG_ERR_GRASP_NOT_READY, GRASP_CMD_RELEASE);
    }
    if (speed_um_s < 0 || width_um < 0) {
        return grasp_refuse(sm, TFG_ERR_GRASP_ARG, GRASP_CMD_RELEASE);
    }
    if (width_um == 0) {
        width_um = sm->cfg.width_max_um;
    }
    tfg_err_t rc = grasp_clamp_width(sm, &width_um);
    // Nothing is touched while opening: as fast as the fingers go, unless asked otherwise.
    rc = first_err(rc, grasp_clamp_speed(sm, &speed_um_s, sm->cfg.speed_max_um_s));
    sm->goal_width_um = width_um;
    sm->speed_um_s = speed_um_s;
    sm->frozen = false;
    uint8_t s = sm->state;
    if (s == GRASP_FAULT) {
        // Ramping down is always safe; motion waits until the fault clears.
        sm->fault_from = grasp_is_force_state(sm->fault_from) ? GRASP_RELEASING : GRASP_IDLE;
    } else if (grasp_is_force_state(s) || s == GRASP_CLOSING) {
        grasp_enter(sm, GRASP_RELEASING, GRASP_WHY_COMMAND, 0u);
    } else if (s != GRASP_RELEASING) {
        grasp_enter(sm, GRASP_OPENING, GRASP_WHY_COMMAND, 0u);
    }
    return rc;
}

tfg_err_t grasp_cmd_stop(grasp_sm_t *sm, uint32_t now_us)
{
    grasp_cmd_begin(sm, now_us);
    sm->frozen = false;
    if (sm->state == GRASP_FAULT) {
        sm->fault_from = GRASP_IDLE;
    } else if (sm->state != GRASP_IDLE) {
        grasp_enter(sm, GRASP_IDLE, GRASP_WHY_COMMAND, 0u);
    }
    return TFG_OK;
}

tfg_err_t grasp_cmd_calib_drive(grasp_sm_t *sm, uint32_t now_us, const int16_t pwm[FORCE_N_FINGERS])
{
    grasp_cmd_begin(sm, now_us);
    if (!sm->ready) {
        return grasp_refuse(sm, TFG_ERR_GRASP_NOT_READY, GRASP_CMD_CALIB_DRIVE);
    }
    if (sm->state != GRASP_IDLE && sm->state != GRASP_CALIBRATING) {
        return grasp_refuse(sm, TFG_ERR_GRASP_STATE, GRASP_CMD_CALIB_DRIVE);
    }
    tfg_err_t rc = TFG_OK;
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        int32_t v = pwm[i];
        if (v > FORCE_PWM_ABS_MAX || v < -FORCE_PWM_ABS_MAX) { // the controller clamps further
            v = v > 0 ? FORCE_PWM_ABS_MAX : -FORCE_PWM_ABS_MAX;
            rc = first_err(rc, grasp_limit(sm, TFG_ERR_LIMIT_PWM, v));
        }
        sm->raw_pwm[i] = (int16_t)v;
    }
    if (sm->state != GRASP_CALIBRATING) {
        grasp_enter(sm, GRASP_CALIBRATING, GRASP_WHY_COMMAND, 0u);
    }
    return rc;
}
