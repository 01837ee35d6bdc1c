// SPDX-License-Identifier: Apache-2.0
#include "pos_ctrl.h"

#include <stddef.h>

pos_ctrl_cfg_t pos_ctrl_default_cfg(void)
{
    pos_ctrl_cfg_t c = {
        // The force controller's soft limits (0.5 / 94 mm) fade the drive over 0.5 mm:
        // targets stay outside that zone so they can be reached.
        .width_min_um = 1000,
        .width_max_um = 93500,
        .speed_default_um_s = 20000,
        .speed_max_um_s = 25000, // ~ what the 45 N PWM clamp lets the motors reach
        // Closing speed: 3/4 of the terminal speed of the ceiling's PWM (the rest is the PD's
        // authority to follow); the fingers cannot run faster than terminal anyway.
        .terminal_frac_q8 = 192,
        .accel_um_s2 = 150000, // 0 -> 20 mm/s in 0.13 s over 1.3 mm
        // 300 counts per mm of a finger's error: ~18 /s position bandwidth through the
        // motor's 61 um/s per count, well under the servo's mechanical pole.
        .kp_q8_per_mm = 300 * 256,
        .kd_q8_per_mm_s = 8 * 256,
        .speed_per_count_um_s = 61, // datasheet: 61 rev/min no load at 885 counts
        .arrive_tol_um = 200,
        .block_err_um = 1000,
        .rest_speed_um_s = 400, // two Present Velocity steps (204 um/s each)
        .settle_us = 30000u,
        .blocked_us = 100000u,
        .relax_us = 300000u, // tau = damping / stiffness is ~0.2 s on a stiff object
        .press_ramp_us = 300000u,
    };
    return c;
}

void pos_ctrl_init(pos_ctrl_t *p, const pos_ctrl_cfg_t *cfg, const force_calib_t *cal)
{
    *p = (pos_ctrl_t){0};
    p->cfg = *cfg;
    p->cal = cal;
    p->state = POS_IDLE;
}

void pos_ctrl_set_calib(pos_ctrl_t *p, const force_calib_t *cal)
{
    p->cal = cal;
}

static int32_t pos_abs(int32_t v)
{
    return v < 0 ? -v : v;
}

static int64_t pos_abs64(int64_t v)
{
    return v < 0 ? -v : v;
}

static int32_t pos_clamp(int32_t v, int32_t lo, int32_t hi)
{
    return v < lo ? lo : (v > hi ? hi : v);
}

tfg_err_t pos_ctrl_move(pos_ctrl_t *p, int32_t width_um, int32_t speed_um_s, int32_t ceiling_mN)
{
    const pos_ctrl_cfg_t *k = &p->cfg;
    if (speed_um_s < 0 || ceiling_mN < 0) {
        return TFG_ERR_GRASP_ARG;
    }
    tfg_err_t rc = TFG_OK;
    int32_t w = pos_clamp(width_um, k->width_min_um, k->width_max_um);
    if (w != width_um) {
        rc = TFG_ERR_LIMIT_WIDTH;
    }
    int32_t v = speed_um_s == 0 ? k->speed_default_um_s : speed_um_s;
    if (v > k->speed_max_um_s) {
        v = k->speed_max_um_s;
        rc = rc == TFG_OK ? TFG_ERR_LIMIT_SPEED : rc;
    }
    int32_t top = force_calib_max_mN(p->cal); // never above FORCE_HARD_CEILING_mN
    int32_t f = ceiling_mN == 0 ? FORCE_HARD_CEILING_mN : ceiling_mN;
    if (f > top) {
        f = top;
        rc = rc == TFG_OK ? TFG_ERR_LIMIT_FORCE : rc;
    }
    p->ceiling_mN = f;
    int32_t v_ceiling = pos_ctrl_ceiling_speed_um_s(p);
    if (v > v_ceiling) {
        v = v_ceiling > 1 ? v_ceiling : 1;
        rc = rc == TFG_OK ? TFG_ERR_LIMIT_SPEED : rc;
    }
    if (p->state == POS_IDLE) {
        p->ref_started = false; // seeded from the measured width at the next tick
        p->ref_v_um_s = 0;
    }
    p->target_um = w;
    p->speed_um_s = v;
    p->ceiling_mN = f;
    p->state = POS_MOVING;
    p->arrive_us = 0u;
    p->block_us = 0u;
    p->relax_left_us = 0u;
    return rc;
}

void pos_ctrl_halt(pos_ctrl_t *p)
{
    p->state = POS_IDLE;
    p->ref_started = false;
    p->ref_v_um_s = 0;
    p->arrive_us = 0u;
    p->block_us = 0u;
}

void pos_ctrl_stop_here(pos_ctrl_t *p)
{
    if (p->state == POS_IDLE || !p->ref_started) {
        return;
    }
    // Where the reference comes to rest when it brakes now: v^2 / 2a further on.
    int64_t v = p->ref_v_um_s;
    int64_t a = p->cfg.accel_um_s2 > 0 ? p->cfg.accel_um_s2 : 1;
    int64_t brake_nm = v * pos_abs64(v) * 1000 / (2 * a);
    p->target_um = (int32_t)((p->ref_nm + brake_nm) / 1000);
    p->state = POS_MOVING;
    p->arrive_us = 0u;
    p->block_us = 0u;
}

static uint32_t pos_isqrt(uint64_t x)
{
    uint64_t r = 0u;
    uint64_t bit = (uint64_t)1 << 62;
    while (bit > x) {
        bit >>= 2;
    }
    while (bit != 0u) {
        if (x >= r + bit) {
            x -= r + bit;
            r = (r >> 1) + bit;
        } else {
            r >>= 1;
        }
        bit >>= 2;
    }
    return (uint32_t)r;
}

// Trapezoid: accelerate toward the cruise speed, never faster than lets it brake to rest
// exactly at the target (v <= sqrt(2 a d)), snap onto the target in the last step.
static void pos_reference(pos_ctrl_t *p, uint32_t dt_us)
{
    int64_t a = p->cfg.accel_um_s2 > 0 ? p->cfg.accel_um_s2 : 1;
    int64_t dist_nm = (int64_t)p->target_um * 1000 - p->ref_nm;
    int64_t dir = dist_nm > 0 ? 1 : (dist_nm < 0 ? -1 : 0);
    int64_t brake = pos_isqrt((uint64_t)(2 * a * pos_abs64(dist_nm) / 1000));
    int64_t want = dir * (brake < p->speed_um_s ? brake : p->speed_um_s);
    int64_t dv = a * dt_us / 1000000;
    dv = dv < 1 ? 1 : dv;
    int64_t v = p->ref_v_um_s;
    v = want > v ? (want - v > dv ? v + dv : want) : (v - want > dv ? v - dv : want);
    int64_t step_nm = v * (int64_t)dt_us / 1000;
    if (dir == 0 || (dir > 0 ? step_nm >= dist_nm : step_nm <= dist_nm)) {
        p->ref_nm = (int64_t)p->target_um * 1000;
        p->ref_v_um_s = 0;
        return;
    }
    p->ref_nm += step_nm;
    p->ref_v_um_s = (int32_t)v;
}

int32_t pos_ctrl_cap_q8(const pos_ctrl_t *p)
{
    return force_calib_pwm_q8(p->cal, p->ceiling_mN);
}

int32_t pos_ctrl_ceiling_speed_um_s(const pos_ctrl_t *p)
{
    // Both fingers at the terminal speed of the PWM left over the running friction.
    int64_t left_q8 = (int64_t)pos_ctrl_cap_q8(p) - ((int64_t)p->cal->pwm_running << FORCE_PWM_Q);
    left_q8 = left_q8 > 0 ? left_q8 : 0;
    int64_t v =
        2 * left_q8 * p->cfg.speed_per_count_um_s * p->cfg.terminal_frac_q8 >> (FORCE_PWM_Q + 8);
    return v < INT32_MAX ? (int32_t)v : INT32_MAX;
}

// Feed-forward PWM (Q8) for a finger to run at v_um_s (closing positive): the free-running
// speed per count plus the running friction.
static int64_t pos_ff_q8(const pos_ctrl_t *p, int32_t v_um_s)
{
    if (v_um_s == 0) {
        return 0;
    }
    int64_t ff = ((int64_t)pos_abs(v_um_s) << FORCE_PWM_Q) / p->cfg.speed_per_count_um_s +
                 ((int64_t)p->cal->pwm_running << FORCE_PWM_Q);
    return v_um_s > 0 ? ff : -ff;
}

static void pos_drive(const pos_ctrl_t *p, const pos_ctrl_in_t *in, int32_t pwm_q8[FORCE_N_FINGERS])
{
    const pos_ctrl_cfg_t *k = &p->cfg;
    int32_t ref_um = (int32_t)(p->ref_nm / 1000);
    int64_t e_w = (int64_t)in->width_um - ref_um; // > 0: the jaw must close
    int64_t imb = (int64_t)in->travel_um[0] - in->travel_um[1];
    // Each finger closes half the width error; the one ahead takes the imbalance back.
    int64_t e[FORCE_N_FINGERS] = {(e_w - imb) / 2, (e_w + imb) / 2};
    int32_t v_ref = -p->ref_v_um_s / 2; // per finger, closing positive
    int64_t cap_base = pos_ctrl_cap_q8(p);
    if (p->state == POS_BLOCKED && p->press_us < k->press_ramp_us) {
        cap_base = cap_base * p->press_us / k->press_ramp_us;
    }
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        int32_t s = in->speed_um_s[i];
        int64_t u = pos_ff_q8(p, v_ref) + e[i] * k->kp_q8_per_mm / 1000 +
                    ((int64_t)v_ref - s) * k->kd_q8_per_mm_s / 1000;
        // A fixed voltage, never a back-EMF allowance: the motor's own torque-speed slope
        // is then the contact's damper (see the header); opening keeps the same bound.
        int64_t scale = in->scale_q16[i] > 0 ? in->scale_q16[i] : 65536;
        int64_t cap = cap_base * scale / 65536;
        u = u > cap ? cap : (u < -cap ? -cap : u);
        pwm_q8[i] = (int32_t)u;
    }
}

// Arrival and blocking, timed over dt_us; true when the state changed.
static bool pos_judge(pos_ctrl_t *p, const pos_ctrl_in_t *in, uint32_t dt_us)
{
    const pos_ctrl_cfg_t *k = &p->cfg;
    bool rest = pos_abs(in->speed_um_s[0]) < k->rest_speed_um_s &&
                pos_abs(in->speed_um_s[1]) < k->rest_speed_um_s;
    bool ref_done = p->ref_v_um_s == 0 && p->ref_nm == (int64_t)p->target_um * 1000;
    bool at = ref_done && rest && pos_abs(in->width_um - p->target_um) <= k->arrive_tol_um;
    int32_t lag = pos_abs(in->width_um - (int32_t)(p->ref_nm / 1000));
    bool stuck = rest && lag > k->block_err_um;
    p->arrive_us = at ? p->arrive_us + dt_us : 0u;
    p->block_us = stuck ? p->block_us + dt_us : 0u;
    uint8_t before = p->state;
    if (p->state != POS_ARRIVED && at && p->arrive_us >= k->settle_us) {
        p->state = POS_ARRIVED; // also from BLOCKED: the obstacle gave way
    } else if (p->state == POS_MOVING && stuck && p->block_us >= k->blocked_us) {
        p->state = POS_BLOCKED;
        p->relax_left_us = k->relax_us;
        p->press_us = 0u;
    }
    return p->state != before;
}

bool pos_ctrl_step(pos_ctrl_t *p, const pos_ctrl_in_t *in, uint32_t dt_us,
                   int32_t pwm_q8[FORCE_N_FINGERS])
{
    pwm_q8[0] = 0;
    pwm_q8[1] = 0;
    if (p->state == POS_IDLE || !in->valid) {
        return false; // never move blind; the caller reports the fault
    }
    if (!p->ref_started) {
        p->ref_nm = (int64_t)in->width_um * 1000;
        p->ref_v_um_s = 0;
        p->ref_started = true;
    }
    pos_reference(p, dt_us);
    if (p->state == POS_BLOCKED && p->relax_left_us > 0u) {
        p->relax_left_us = p->relax_left_us > dt_us ? p->relax_left_us - dt_us : 0u;
        p->block_us = 0u;
        return false; // letting go: the object pushes the fingers back
    }
    if (p->state == POS_BLOCKED && p->press_us < p->cfg.press_ramp_us) {
        p->press_us += dt_us;
    }
    pos_drive(p, in, pwm_q8);
    return pos_judge(p, in, dt_us);
}

const char *pos_state_name(uint8_t state)
{
    static const char *const names[] = {"IDLE", "MOVING", "ARRIVED", "BLOCKED"};
    return state < sizeof(names) / sizeof(names[0]) ? names[state] : "?";
}
