// SPDX-License-Identifier: Apache-2.0
// The drive laws behind force_ctrl_step: squeeze, move, soft limits.
#include "force_ctrl_int.h"

static int32_t ctrl_scale(int32_t q8, int32_t scale_q16)
{
    return (int32_t)((int64_t)q8 * scale_q16 / 65536);
}

void ctrl_squeeze(force_ctrl_t *c, const force_ctrl_cmd_t *cmd, force_ctrl_out_t *out,
                  const int32_t scale_q16[FORCE_N_FINGERS], uint32_t dt_us,
                  int32_t pwm_q8[FORCE_N_FINGERS])
{
    const force_ctrl_cfg_t *k = &c->cfg;
    int32_t top = force_calib_max_mN(c->cal);
    int32_t ceiling = ctrl_clamp(cmd->ceiling_mN, 0, top);
    int32_t target = cmd->force_mN;
    if (target > ceiling) {
        out->limits |= FORCE_LIM_CEILING;
        target = ceiling;
    }
    if (target < 0) {
        target = 0;
    }
    if (cmd->seed) {
        c->setpoint_mN = ctrl_clamp(cmd->seed_mN, 0, ceiling);
    }
    if (cmd->freeze_up && target > c->setpoint_mN) {
        target = c->setpoint_mN;
    }
    // A lowered ceiling bites at once; only the way to a new target is slewed.
    int32_t sp = c->setpoint_mN < ceiling ? c->setpoint_mN : ceiling;
    int64_t step = (int64_t)k->slew_mN_per_ms * dt_us / 1000;
    if (step < 1) {
        step = 1;
    }
    if (sp < target) {
        sp = (int64_t)target - sp > step ? sp + (int32_t)step : target;
    } else if (sp > target) {
        sp = (int64_t)sp - target > step ? sp - (int32_t)step : target;
    }
    if (sp != target) {
        out->limits |= FORCE_LIM_SLEW;
    }
    c->setpoint_mN = sp;
    if (sp <= 0) {
        c->boosting = false;
        return;
    }
    int32_t drive = ctrl_boost(c, cmd, out, target, ceiling, dt_us);
    if (drive > 0) {
        out->limits |= FORCE_LIM_BOOST;
    }
    int32_t base_q8 = force_calib_pwm_q8(c->cal, drive > sp ? drive : sp);
    // The table is the pressing branch: motor minus friction. A finger the object pushes
    // open has friction on its side: it yields at motor plus friction, so drop two
    // friction's worth or it would give way only well above the set-point.
    int32_t yield_q8 = 2 * ((int32_t)c->cal->pwm_running << FORCE_PWM_Q);
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        int32_t p = ctrl_scale(base_q8, scale_q16[i]);
        int32_t v = out->speed_um_s[i];
        if (v <= -k->stall_speed_um_s) {
            p = p > yield_q8 ? p - yield_q8 : 0;
        } else if (v > 0) {
            int32_t creep = v < k->squeeze_ff_max_um_s ? v : k->squeeze_ff_max_um_s;
            p += (int32_t)(((int64_t)creep << FORCE_PWM_Q) * k->squeeze_ff_permille / 1000 /
                           k->speed_per_count_um_s);
        }
        pwm_q8[i] = p;
    }
    // Centring: the fingers share the squeeze, so a differential push (one more, one less)
    // moves the object toward the middle without changing the grip force. Kept small and
    // behind a deadband: an object fixed off-centre (a tomato on its vine) is left there.
    int32_t imb = out->travel_um[0] - out->travel_um[1];
    int32_t excess = ctrl_abs(imb) - k->centre_deadband_um;
    if (excess > 0) {
        int32_t d = (int32_t)((int64_t)excess * k->centre_gain_q8_per_mm / 1000);
        d = d < k->centre_max_q8 ? d : k->centre_max_q8;
        d = imb > 0 ? d : -d;
        pwm_q8[0] -= d;
        pwm_q8[1] += d;
    }
}

static int32_t ctrl_sign(int32_t v)
{
    return v > 0 ? 1 : (v < 0 ? -1 : 0);
}

// PWM (Q8) for one finger to run at v_um_s: feed-forward from the free-running speed per
// count plus running friction (or the breakaway PWM while it still rests), plus a
// proportional correction on the measured speed.
static int32_t ctrl_speed_pwm(const force_ctrl_t *c, int32_t v_um_s, int32_t meas_um_s)
{
    const force_ctrl_cfg_t *k = &c->cfg;
    if (v_um_s == 0) {
        return 0;
    }
    int32_t ff = (int32_t)(((int64_t)ctrl_abs(v_um_s) << FORCE_PWM_Q) / k->speed_per_count_um_s) +
                 ((int32_t)c->cal->pwm_running << FORCE_PWM_Q);
    bool at_rest = ctrl_abs(meas_um_s) < k->stall_speed_um_s;
    int32_t kick = (int32_t)c->cal->pwm_breakaway << FORCE_PWM_Q;
    if (at_rest && ff < kick) {
        ff = kick;
    }
    int32_t fb = (int32_t)((int64_t)(v_um_s - meas_um_s) * k->vel_gain_q8_per_mm_s / 1000);
    return ctrl_sign(v_um_s) * ff + fb;
}

void ctrl_move(force_ctrl_t *c, const force_ctrl_cmd_t *cmd, const force_ctrl_fb_t *fb,
               force_ctrl_out_t *out, const int32_t scale_q16[FORCE_N_FINGERS],
               int32_t pwm_q8[FORCE_N_FINGERS])
{
    const force_ctrl_cfg_t *k = &c->cfg;
    int32_t goal = ctrl_clamp(cmd->width_um, k->width_min_um, k->width_max_um);
    int32_t dist = out->width_um - goal; // > 0: close
    int32_t speed = cmd->speed_um_s > 0 ? cmd->speed_um_s : 0;
    int32_t v_w = 0;
    if (ctrl_abs(dist) > k->width_tol_um) {
        int64_t slow = (int64_t)k->pos_gain_per_s * ctrl_abs(dist);
        v_w = ctrl_sign(dist) * (slow < speed ? (int32_t)slow : speed);
    }
    // Equal travel: the finger ahead slows, the one behind speeds up, never reversing.
    int32_t imb = out->travel_um[0] - out->travel_um[1];
    int32_t half = v_w / 2;
    int32_t corr =
        ctrl_clamp((int32_t)((int64_t)k->move_centre_per_s * imb), -ctrl_abs(half), ctrl_abs(half));
    int32_t v[FORCE_N_FINGERS] = {half - corr, half + corr};
    int32_t cap_base_q8 = force_calib_pwm_q8(c->cal, cmd->cap_mN > 0 ? cmd->cap_mN : 0);
    int32_t kick_q8 = ((int32_t)c->cal->pwm_breakaway + 1) << FORCE_PWM_Q;
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        int32_t meas = out->speed_um_s[i];
        int32_t p = ctrl_speed_pwm(c, v[i], meas);
        if (p > 0) {
            // Software current limit: at stall this presses with cap_mN at most; while the
            // finger runs, its back-EMF takes up the extra PWM, which falls away as it stops.
            int32_t bemf_q8 =
                meas > 0 ? (int32_t)(((int64_t)meas << FORCE_PWM_Q) / k->speed_per_count_um_s) : 0;
            int32_t cap = ctrl_scale(cap_base_q8, scale_q16[i]) + bemf_q8;
            bool at_rest = ctrl_abs(meas) < k->stall_speed_um_s;
            if (at_rest && cap < kick_q8) {
                cap = kick_q8; // friction decides the floor, not the cap
            }
            if (p < cap) {
                ctrl_learn_speed(c, fb, out, i, v[i]); // running free, not held at the cap
            } else {
                p = cap;
            }
        }
        pwm_q8[i] = p;
    }
}

void ctrl_soft_limits(const force_ctrl_t *c, force_ctrl_out_t *out, int32_t pwm_q8[FORCE_N_FINGERS])
{
    const force_ctrl_cfg_t *k = &c->cfg;
    int32_t zone = k->limit_zone_um > 0 ? k->limit_zone_um : 1;
    // Closing: the fingers meet, so the jaw width is the limit for both.
    int32_t room = out->width_um - k->width_min_um;
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        if (pwm_q8[i] > 0 && room < zone) {
            int32_t r = room > 0 ? room : 0;
            pwm_q8[i] = (int32_t)((int64_t)pwm_q8[i] * r / zone);
            out->limits |= FORCE_LIM_WIDTH;
        }
    }
    // Opening: each finger has its own end stop.
    int32_t open_travel = ((int32_t)c->cal->width_open_um - k->width_max_um) / 2;
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        int32_t r = out->travel_um[i] - open_travel;
        if (pwm_q8[i] < 0 && r < zone) {
            r = r > 0 ? r : 0;
            pwm_q8[i] = (int32_t)((int64_t)pwm_q8[i] * r / zone);
            out->limits |= FORCE_LIM_WIDTH;
        }
    }
}
