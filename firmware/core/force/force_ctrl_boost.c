// SPDX-License-Identifier: Apache-2.0
// The fast part of the squeeze: the boost toward a raised target, and the free-running
// speed per PWM count it needs to read the force while the fingers move.
//
// At constant PWM a finger squeezing a soft object is a damper (back-EMF and gear losses,
// ~3.3 N*s/mm at the pad) against a spring: the force creeps to the target with
// tau = damping / stiffness, a second on a tofu cube. Pressing with three times the target
// crosses it in a fraction of tau. While a finger moves, its PWM less what its speed
// takes (force_move_mN) is the force it presses with, but only to the speed reading's
// 0.2 mm/s steps: 0.65 N per finger. The squeeze is read to 13 um, so the boost fits a
// line of force estimate against squeeze as it goes (the object's stiffness) and reads
// the force off the line at the present squeeze. It ends once that, looked ahead along
// its rise (the finger's momentum and the readings' lag), is within the stop margin of
// the target. The ceiling binds the boosted drive too.
#include "force_ctrl_int.h"

// Grip force while moving, both fingers averaged: force_move_mN (PWM less its speed's share).
static int32_t boost_estimate(const force_ctrl_out_t *out)
{
    int32_t sum = 0;
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        sum += out->force_move_mN[i];
    }
    return sum / (int32_t)FORCE_N_FINGERS;
}

// One step of Present Velocity at the pad (0.229 rev/min over 53.4 mm per turn), um/s.
#define BOOST_SPEED_STEP_UM_S 204

// Each sample weighs 16; older ones fade by 1/BOOST_FADE a tick, so the line follows the
// object's stiffness where it is now (a tomato stiffens as it is squeezed, F ~ s^1.5).
#define BOOST_FADE 48
#define BOOST_W 16

static void boost_fit_add(force_ctrl_t *c, int32_t s_um, int32_t f_mN)
{
    c->boost_n += BOOST_W - c->boost_n / BOOST_FADE;
    c->boost_sum_s += BOOST_W * (int64_t)s_um - c->boost_sum_s / BOOST_FADE;
    c->boost_sum_f += BOOST_W * (int64_t)f_mN - c->boost_sum_f / BOOST_FADE;
    c->boost_sum_ss += BOOST_W * (int64_t)s_um * s_um - c->boost_sum_ss / BOOST_FADE;
    c->boost_sum_sf += BOOST_W * (int64_t)s_um * f_mN - c->boost_sum_sf / BOOST_FADE;
}

// The force now (mN) off the fitted line at squeeze s_um, and the line's slope (mN per mm
// of squeeze, into *k); false while the fit has too few samples or too little squeeze.
static bool boost_fit_at(const force_ctrl_t *c, int32_t s_um, int64_t *k_mN_per_mm, int32_t *f_mN)
{
    int64_t n = c->boost_n;
    int64_t den = n * c->boost_sum_ss - c->boost_sum_s * c->boost_sum_s; // n^2 var(s)
    // At least 8 samples with a squeeze spread (standard deviation) over 30 um, ~2 steps.
    if (n < 8 * BOOST_W || den <= 900 * n * n) {
        return false;
    }
    int64_t num = n * c->boost_sum_sf - c->boost_sum_s * c->boost_sum_f;
    *k_mN_per_mm = num * 1000 / den;
    int64_t mean_s = c->boost_sum_s / n;
    int64_t mean_f = c->boost_sum_f / n;
    *f_mN = (int32_t)(mean_f + num * (s_um - mean_s) / den);
    return true;
}

// True when the force, looked ahead along its rise, is within the margin of target.
static bool boost_near(force_ctrl_t *c, const force_ctrl_out_t *out, int32_t est, int32_t target)
{
    const force_ctrl_cfg_t *k = &c->cfg;
    int64_t margin = (int64_t)target * k->boost_stop_permille / 1000;
    margin = margin > k->boost_stop_min_mN ? margin : k->boost_stop_min_mN;
    int32_t s_um = c->boost_w0_um - out->width_um;
    boost_fit_add(c, s_um, est);
    int64_t slope = 0;
    int32_t f = est;
    if (!boost_fit_at(c, s_um, &slope, &f)) {
        slope = k->boost_stiff_mN_per_mm; // not enough squeeze yet to tell: assume rigid
    }
    slope = slope < k->boost_stiff_mN_per_mm ? slope : k->boost_stiff_mN_per_mm;
    int32_t rate_um_s = out->speed_um_s[0] + out->speed_um_s[1];
    int64_t rise_mN_s = slope > 0 && rate_um_s > 0 ? slope * rate_um_s / 1000 : 0;
    // Look further ahead the stiffer the object: its force runs on further for the same
    // momentum, and the speed steps hide more of it (half of boost_lead_us when soft).
    int64_t lead_us = (int64_t)k->boost_lead_us * (k->boost_stiff_mN_per_mm + slope) /
                      (2 * (int64_t)k->boost_stiff_mN_per_mm);
    return f + rise_mN_s * lead_us / 1000000 >= target - margin;
}

int32_t ctrl_boost(force_ctrl_t *c, const force_ctrl_cmd_t *cmd, const force_ctrl_out_t *out,
                   int32_t target, int32_t ceiling, uint32_t dt_us)
{
    const force_ctrl_cfg_t *k = &c->cfg;
    if (!cmd->boost || cmd->freeze_up || target < k->boost_min_target_mN) {
        c->boosting = false;
        c->boost_for_mN = target;
        return 0;
    }
    if (target > c->boost_for_mN && !c->boosting) {
        c->boosting = true;
        c->boost_us = 0u;
        c->boost_w0_um = out->width_um;
        c->boost_from_mN = c->boost_for_mN > 0 ? c->boost_for_mN : 0;
        c->boost_n = 0;
        c->boost_v_slow_um_s = out->speed_um_s[0] + out->speed_um_s[1];
        c->boost_sum_s = c->boost_sum_f = c->boost_sum_ss = c->boost_sum_sf = 0;
    }
    c->boost_for_mN = target;
    if (!c->boosting) {
        return 0;
    }
    c->boost_us += dt_us;
    int32_t est = boost_estimate(out);
    // While the fingers still speed up, part of the drive accelerates the rotors (~46 kg at
    // the pad): the estimate is high. Nothing is fitted or tested until the closing speed
    // has stopped rising (within a speed step of its ~8 ms average) and boost_min_us passed.
    int32_t v = out->speed_um_s[0] + out->speed_um_s[1];
    c->boost_v_slow_um_s += (v - c->boost_v_slow_um_s) / 8;
    bool speeding_up = v > c->boost_v_slow_um_s + BOOST_SPEED_STEP_UM_S;
    bool near = c->boost_us >= k->boost_min_us && !speeding_up && boost_near(c, out, est, target);
    if (near || c->boost_us >= k->boost_max_us) {
        c->boosting = false;
        return 0;
    }
    // The extra scales with the way still to go (all of the target on contact, the step
    // while holding), at least boost_min_mN (or four times the step, if less: a small
    // step on a stiff object must not be overrun in the first boost_min_us).
    int64_t step = (int64_t)target - c->boost_from_mN;
    int64_t extra = step * k->boost_permille / 1000;
    int64_t least = 4 * step < k->boost_min_mN ? 4 * step : k->boost_min_mN;
    extra = extra > least ? extra : least;
    extra = extra < k->boost_max_mN ? extra : k->boost_max_mN;
    int64_t drive = (int64_t)target + extra;
    return (int32_t)(drive < ceiling ? drive : ceiling);
}

void ctrl_learn_speed(force_ctrl_t *c, const force_ctrl_fb_t *fb, const force_ctrl_out_t *out,
                      unsigned i, int32_t v_cmd_um_s)
{
    // A finger running free and steady at a commanded closing speed: its PWM above the
    // running friction all goes into its speed. The speed reading's own bias is learnt with
    // it, so the squeeze estimate subtracts the same bias it reads.
    int32_t meas = out->speed_um_s[i];
    if (!fb->valid[i] || v_cmd_um_s < c->cfg.learn_min_speed_um_s ||
        ctrl_abs(meas - v_cmd_um_s) > v_cmd_um_s / 8) {
        return;
    }
    int32_t drive_q8 =
        ((int32_t)fb->present_pwm[i] - (int32_t)c->cal->pwm_running) * (1 << FORCE_PWM_Q);
    if (drive_q8 < (4 << FORCE_PWM_Q)) {
        return;
    }
    int64_t sample = (int64_t)meas * (1 << (2 * FORCE_PWM_Q)) / drive_q8;
    int32_t nominal = c->cfg.speed_per_count_um_s << FORCE_PWM_Q;
    sample = sample < nominal / 2 ? nominal / 2 : (sample > 2 * nominal ? 2 * nominal : sample);
    c->spc_q8[i] += (int32_t)((sample - c->spc_q8[i]) / 32);
}
