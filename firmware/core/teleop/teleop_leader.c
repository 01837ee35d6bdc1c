// SPDX-License-Identifier: Apache-2.0
// Leader spring law and operator-force estimate; see teleop_leader.h for the frames.
//
// The calibration table is the pressing branch of a stalled finger: force = motor force
// minus running friction, zero at pwm_running. The motor's own force for a stall PWM p is
// therefore the table's force at p + pwm_running, and the PWM for a motor force M the
// table's PWM for M less pwm_running (both odd functions here: a ring is driven both ways).
// Friction sides with the motor against a squeezing operator (operator = motor +
// friction) and with the operator against an opening ring (operator = motor - friction);
// at rest it takes whatever side holds, up to the breakaway friction, so a resting ring
// tells the operator's force only within +-breakaway friction of the motor's. After a
// motion the friction is most likely still on the side it was on while moving (the ring
// stopped because the forces came within friction of balance from that side), so the
// estimate and the friction make-up keep the last motion's direction.
#include "teleop/teleop_leader.h"

#include <stddef.h>

#define TELEOP_REST_OFFSET_um 10000 // default rest: each ring 5 mm into its travel

static int32_t tl_abs(int32_t v)
{
    return v < 0 ? -v : v;
}

static int64_t tl_clamp64(int64_t v, int64_t lo, int64_t hi)
{
    return v < lo ? lo : (v > hi ? hi : v);
}

// floor(a / b) for b > 0.
static int64_t tl_floor_div(int64_t a, int64_t b)
{
    int64_t q = a / b;
    return (a % b != 0 && a < 0) ? q - 1 : q;
}

teleop_cfg_t teleop_default_cfg(void)
{
    teleop_cfg_t c = {
        .stall_speed_um_s = 400, // two Present Velocity steps (204 um/s each), as force_ctrl
        .settle_us = 30000,
        // One Present Velocity step (204 um/s) within a 1 ms tick is quantisation; more is
        // the ring being pushed about.
        .accel_max_um_s2 = 300000,
        .speed_per_count_um_s = 61, // datasheet: 61 rev/min at 885 counts, 53.4 mm per turn
        // Back-EMF and gear losses damp a ring ~3.3 N per mm/s at the ring. Made up in full,
        // the ~46 kg the rotor reflects to the ring swings on the operator's fingertip
        // compliance and comes to rest on either side of friction, which the estimate then
        // cannot tell; a quarter left (~0.8 N per mm/s) lets it settle from the side it
        // came (leader_spring scenario: stiffness within 4 %, held estimate within 0.12 N
        // RMS). The price: the operator pushes through that quarter while squeezing.
        .bemf_permille = 750,
        .bemf_max_um_s = 60000, // the free ring's speed at full drive: never more to make up
        .fric_permille = 1000,
        .dither = true,
    };
    return c;
}

teleop_spring_t teleop_default_spring(int32_t rest_width_um)
{
    teleop_spring_t s = {
        .stiffness_mN_per_mm = 200,
        .preload_mN = 0,
        .rest_width_um = rest_width_um,
        .damping_mN_per_mm_s = 0,
        .push_max_mN = TELEOP_PUSH_LIMIT_mN,
    };
    return s;
}

void teleop_reset(teleop_leader_t *t)
{
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        t->dither_q8[i] = 0;
        t->last_speed_um_s[i] = 0;
        t->dir[i] = 0;
        t->rest_us[i] = 0u;
        t->last_op_mN[i] = 0;
    }
}

void teleop_init(teleop_leader_t *t, const teleop_cfg_t *cfg, const force_calib_t *cal)
{
    *t = (teleop_leader_t){0};
    t->cfg = *cfg;
    t->cal = cal;
    int32_t rest = (int32_t)cal->width_open_um - TELEOP_REST_OFFSET_um;
    t->spring = teleop_default_spring(rest > 0 ? rest : 0);
}

void teleop_set_calib(teleop_leader_t *t, const force_calib_t *cal)
{
    t->cal = cal;
}

static int32_t tl_fit(int32_t v, int32_t lo, int32_t hi, bool *ok)
{
    if (v < lo || v > hi) {
        *ok = false;
        return v < lo ? lo : hi;
    }
    return v;
}

bool teleop_set_spring(teleop_leader_t *t, const teleop_spring_t *s)
{
    bool ok = true;
    teleop_spring_t n;
    n.stiffness_mN_per_mm = tl_fit(s->stiffness_mN_per_mm, 0, TELEOP_STIFFNESS_MAX_mN_per_mm, &ok);
    n.push_max_mN = tl_fit(s->push_max_mN, 0, TELEOP_PUSH_LIMIT_mN, &ok);
    n.preload_mN = tl_fit(s->preload_mN, 0, n.push_max_mN, &ok);
    n.rest_width_um = tl_fit(s->rest_width_um, 0, (int32_t)t->cal->width_open_um, &ok);
    n.damping_mN_per_mm_s = tl_fit(s->damping_mN_per_mm_s, 0, TELEOP_DAMPING_MAX_mN_per_mm_s, &ok);
    t->spring = n;
    return ok;
}

int32_t teleop_spring_force_mN(const teleop_leader_t *t, int32_t travel_um, int32_t speed_um_s)
{
    const teleop_spring_t *s = &t->spring;
    // Each ring travels half the squeeze of the opening.
    int64_t rest_travel = ((int64_t)t->cal->width_open_um - s->rest_width_um) / 2;
    int64_t d = (int64_t)travel_um - rest_travel;
    int64_t f = (int64_t)s->stiffness_mN_per_mm * d / 1000;
    if (d > 0) {
        f += s->preload_mN; // a preloaded spring: the preload only once squeezed past rest
    }
    f += (int64_t)s->damping_mN_per_mm_s * speed_um_s / 1000;
    return (int32_t)tl_clamp64(f, -s->push_max_mN, s->push_max_mN);
}

// Stall PWM (Q8, calibration temperature) for a motor force (mN), odd.
static int32_t tl_pwm_for_q8(const force_calib_t *cal, int32_t motor_mN)
{
    int32_t run_q8 = (int32_t)cal->pwm_running << FORCE_PWM_Q;
    int32_t p = force_calib_pwm_q8(cal, tl_abs(motor_mN));
    p = p > run_q8 ? p - run_q8 : 0;
    return motor_mN < 0 ? -p : p;
}

// Motor force (mN) of a stall PWM (Q8, calibration temperature), odd.
static int32_t tl_force_of_q8(const force_calib_t *cal, int64_t pwm_q8)
{
    int64_t run_q8 = (int64_t)cal->pwm_running << FORCE_PWM_Q;
    int64_t a = pwm_q8 < 0 ? -pwm_q8 : pwm_q8;
    int64_t top = (int64_t)FORCE_PWM_ABS_MAX << FORCE_PWM_Q;
    int32_t f = force_calib_force_mN(cal, (int32_t)tl_clamp64(a + run_q8, 0, top + run_q8));
    return pwm_q8 < 0 ? -f : f;
}

static int32_t tl_scale_q8(int64_t q8, int32_t scale_q16)
{
    return (int32_t)(q8 * scale_q16 / 65536);
}

// PWM (Q8, closing positive) permille/1000 of the ring's back-EMF takes at its speed.
static int32_t tl_bemf_q8(const teleop_leader_t *t, int32_t speed_um_s, int32_t permille)
{
    const teleop_cfg_t *k = &t->cfg;
    int64_t v = tl_clamp64(speed_um_s, -k->bemf_max_um_s, k->bemf_max_um_s);
    return (int32_t)(v * (1 << FORCE_PWM_Q) * permille / 1000 / k->speed_per_count_um_s);
}

static int16_t tl_quantise(teleop_leader_t *t, unsigned i, int32_t pwm_q8)
{
    int32_t v = pwm_q8;
    if (t->cfg.dither && pwm_q8 != 0) {
        v += t->dither_q8[i];
    } else {
        t->dither_q8[i] = 0;
    }
    int32_t out = (int32_t)tl_floor_div((int64_t)v + (1 << (FORCE_PWM_Q - 1)), 1 << FORCE_PWM_Q);
    if (t->cfg.dither && pwm_q8 != 0) {
        t->dither_q8[i] = v - out * (1 << FORCE_PWM_Q);
    }
    return (int16_t)tl_clamp64(out, -FORCE_PWM_FULL_SCALE, FORCE_PWM_FULL_SCALE);
}

static void tl_track_motion(teleop_leader_t *t, unsigned i, int32_t v, uint32_t dt_us)
{
    int32_t stall = t->cfg.stall_speed_um_s;
    if (v >= stall) {
        t->dir[i] = 1;
    } else if (v <= -stall) {
        t->dir[i] = -1;
    }
    bool at_rest = tl_abs(v) < stall;
    uint32_t r = t->rest_us[i] + dt_us;
    t->rest_us[i] = at_rest ? (r < t->rest_us[i] ? UINT32_MAX : r) : 0u;
}

static bool tl_accelerating(const teleop_leader_t *t, unsigned i, int32_t v, uint32_t dt_us)
{
    if (dt_us == 0u) {
        return false;
    }
    int64_t dv = (int64_t)v - t->last_speed_um_s[i];
    dv = dv < 0 ? -dv : dv;
    return dv * 1000000 > (int64_t)t->cfg.accel_max_um_s2 * dt_us;
}

// One ring's drive: Goal PWM (counts), spring force and whether the limit acted.
static int16_t tl_drive(teleop_leader_t *t, unsigned i, const teleop_in_t *in, teleop_out_t *out)
{
    const force_calib_t *cal = t->cal;
    int32_t limit = t->spring.push_max_mN;
    int32_t v = in->speed_um_s[i];
    int64_t rest_travel = ((int64_t)cal->width_open_um - t->spring.rest_width_um) / 2;
    int64_t d = (int64_t)in->travel_um[i] - rest_travel;
    int64_t raw = (int64_t)t->spring.stiffness_mN_per_mm * d / 1000 +
                  (d > 0 ? t->spring.preload_mN : 0) +
                  (int64_t)t->spring.damping_mN_per_mm_s * v / 1000;
    int32_t f = teleop_spring_force_mN(t, in->travel_um[i], v);
    out->spring_mN[i] = f;
    out->limited |= raw != f;
    // Friction make-up: a squeezing operator has friction helping the motor, so the motor
    // gives that much less; an opening ring drags friction, so the motor gives more.
    int32_t fric = tl_force_of_q8(cal, (int64_t)cal->pwm_running << FORCE_PWM_Q);
    int64_t motor = (int64_t)f - (int64_t)t->dir[i] * fric * t->cfg.fric_permille / 1000;
    motor = tl_clamp64(motor, -limit, limit);
    int32_t open_q8 = tl_scale_q8(tl_pwm_for_q8(cal, (int32_t)motor), in->scale_q16[i]);
    int32_t bemf_q8 = tl_bemf_q8(t, v, t->cfg.bemf_permille);
    int16_t pwm = tl_quantise(t, i, bemf_q8 - open_q8);
    // Last: the stall part of the whole counts sent (the PWM less the back-EMF share)
    // never asks the motor for more than the limit, either way.
    int64_t lim_q8 = tl_scale_q8(tl_pwm_for_q8(cal, limit), in->scale_q16[i]);
    int64_t hi = tl_floor_div(bemf_q8 + lim_q8, 1 << FORCE_PWM_Q);
    int64_t lo = -tl_floor_div(lim_q8 - bemf_q8, 1 << FORCE_PWM_Q);
    int64_t p = tl_clamp64(pwm, lo, hi);
    if (p != pwm) {
        out->limited = true;
        t->dither_q8[i] = 0;
    }
    return (int16_t)p;
}

// The operator's squeeze on ring i (mN) from the PWM the servo applied. The motor's torque
// is what that PWM makes less all of the back-EMF of the ring's speed (the drive makes up
// only a share), so a ring squeezed fast reads the damping the operator pushes through.
// Below the stall speed the reading is one or two Present Velocity steps (204 um/s each)
// on a creep of tens of um/s, as large as its own error: there the estimate takes off only
// the share the drive made up, which leaves the law's force, and the unseen rest of the
// drag (a quarter of one step, ~0.17 N) is inside the band.
static int32_t tl_estimate(const teleop_leader_t *t, unsigned i, const teleop_in_t *in,
                           teleop_out_t *out)
{
    const force_calib_t *cal = t->cal;
    bool creeping = tl_abs(in->speed_um_s[i]) < t->cfg.stall_speed_um_s;
    int64_t stall_q8 = ((int64_t)in->present_pwm[i] * (1 << FORCE_PWM_Q)) -
                       tl_bemf_q8(t, in->speed_um_s[i], creeping ? t->cfg.bemf_permille : 1000);
    int32_t scale = in->scale_q16[i] > 0 ? in->scale_q16[i] : 65536;
    int32_t motor_open = -tl_force_of_q8(cal, stall_q8 * 65536 / scale);
    out->motor_mN[i] = motor_open;
    int32_t fric = tl_force_of_q8(cal, (int64_t)cal->pwm_running << FORCE_PWM_Q);
    return motor_open + t->dir[i] * fric;
}

void teleop_step(teleop_leader_t *t, const teleop_in_t *in, uint32_t dt_us, teleop_out_t *out)
{
    *out = (teleop_out_t){0};
    const force_calib_t *cal = t->cal;
    out->band_mN = tl_force_of_q8(cal, (int64_t)cal->pwm_breakaway << FORCE_PWM_Q);
    int64_t sum = 0;
    int32_t n = 0;
    uint8_t worst = TELEOP_Q_GOOD;
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        if (!in->valid[i]) {
            // No feedback, no drive: a ring that cannot be seen is not pushed.
            t->dither_q8[i] = 0;
            t->rest_us[i] = 0u;
            out->pwm[i] = 0;
            out->op_mN[i] = t->last_op_mN[i];
            out->quality[i] = TELEOP_Q_BAD;
            worst = TELEOP_Q_BAD;
            continue;
        }
        int32_t v = in->speed_um_s[i];
        bool accel = tl_accelerating(t, i, v, dt_us);
        tl_track_motion(t, i, v, dt_us);
        t->last_speed_um_s[i] = v;
        out->pwm[i] = tl_drive(t, i, in, out);
        int32_t op = tl_estimate(t, i, in, out);
        out->op_mN[i] = op;
        t->last_op_mN[i] = op;
        bool settled = t->rest_us[i] >= (uint32_t)t->cfg.settle_us && !accel;
        // Inside the band a resting ring may be pressed by no one at all.
        bool clear = op > out->band_mN;
        // At the push limit the spring gives no more: an operator pressing harder closes the
        // ring onto its stop, which takes the rest unseen, so the estimate is a floor.
        bool saturated = out->limited;
        uint8_t q = settled && clear && !saturated ? TELEOP_Q_GOOD : TELEOP_Q_DEGRADED;
        out->quality[i] = q;
        worst = q < worst ? q : worst;
        sum += op;
        n++;
    }
    out->op_force_mN = n > 0 ? (int32_t)(sum / n) : (t->last_op_mN[0] + t->last_op_mN[1]) / 2;
    out->op_quality = worst;
}
