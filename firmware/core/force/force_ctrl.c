// SPDX-License-Identifier: Apache-2.0
#include "force_ctrl.h"

#include <stddef.h>

#include "force_ctrl_int.h"

#define CTRL_VEL_RPM_X1000 229 // Present Velocity unit: 0.229 rev/min
#define CTRL_COUNTS_PER_REV 4096
#define CTRL_SCALE_MIN_Q16 52429 // 0.8: winding 50 K below calibration
#define CTRL_SCALE_MAX_Q16 85197 // 1.3: 77 K above; beyond, the estimate is broken

force_ctrl_cfg_t force_ctrl_default_cfg(void)
{
    force_ctrl_cfg_t c = {
        .slew_mN_per_ms = 40,  // 0 -> 45 N in ~1.1 s; gentle on contact
        .width_min_um = 500,   // fingertips 0.5 mm apart: "closed"
        .width_max_um = 94000, // 0.5 mm per finger short of the open stops
        .limit_zone_um = 500,
        .centre_deadband_um = 1500,
        .centre_gain_q8_per_mm = 256, // 1 count per mm beyond the deadband
        .centre_max_q8 = 3 * 256,     // ~0.6 N of differential push at most
        .move_centre_per_s = 2,
        // Datasheet: 61 rev/min no load at 885 counts over 53.4 mm per turn.
        .speed_per_count_um_s = 61,
        // Datasheet: k_t = 1.5 N*m / 1.4 A; at 61 rev/min the back-EMF is 6.84 V of 12 V, so a
        // free-running motor's current (Present Load) is the remaining 43 % of its drive.
        .free_load_permille = 430,
        // Back-EMF and gear losses damp a finger closing on a soft object (~3.3 N*s/mm at
        // the pad): it settles with tau = damping / stiffness, 1 s on a 3 kN/m pad. Giving
        // back a third of the speed's PWM shortens that by a third and stays overdamped up
        // to ~20 kN/m; stiffer objects barely move, so the term vanishes there.
        .squeeze_ff_permille = 350,
        .vel_gain_q8_per_mm_s = 8 * 256,
        .pos_gain_per_s = 4,
        .width_tol_um = 300,
        .stall_speed_um_s = 400, // two Present Velocity steps (204 um/s each)
        .tempco_ppm_per_K = 3900,
        .learn_min_speed_um_s = 1500,
        // Above this speed a squeezing finger is still running in (from a boost): feeding
        // its speed forward would carry it past the target into a stiff object.
        .squeeze_ff_max_um_s = 1000,
        // Boost (force_ctrl_boost.c): press with the target plus twice the way still to go
        // (at least 2.5 N, or four times a smaller step; at most 10 N more) until the moving
        // estimate, looking 15-30 ms ahead along its rise (longer the stiffer the object),
        // is within 3 % (0.1 N) of the target.
        // Under 1.5 N the moving estimate's errors (speed steps, rotor inertia, ~1 N at
        // 1 mm/s) are the size of the target: small targets creep up from below unboosted.
        .boost_min_target_mN = 1500,
        .boost_permille = 2000,
        .boost_min_mN = 2500,
        .boost_max_mN = 10000,
        .boost_stop_permille = 30,
        .boost_stop_min_mN = 100,
        .boost_lead_us = 30000u,
        // Pads (20 kN/m, +30 % on a stiff build) and belts (100 kN/m) in series, both
        // fingers: ~10 N per mm of width on a rigid part. Until the boost has measured the
        // object's stiffness, the look-ahead assumes this.
        .boost_stiff_mN_per_mm = 10000,
        .boost_min_us = 30000u,
        .boost_max_us = 1000000u,
        .dither = true,
    };
    return c;
}

void force_ctrl_init(force_ctrl_t *c, const force_ctrl_cfg_t *cfg, const force_calib_t *cal)
{
    *c = (force_ctrl_t){0};
    c->cfg = *cfg;
    c->cal = cal;
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        c->spc_q8[i] = cfg->speed_per_count_um_s << FORCE_PWM_Q;
    }
}

void force_ctrl_set_calib(force_ctrl_t *c, const force_calib_t *cal)
{
    c->cal = cal;
}

// R(T)/R(T_ref) for copper at temp_dC against ref_dC (Q16), bounded like the compensation.
static int64_t ctrl_scale_q16(const force_ctrl_t *c, int16_t temp_dC, int16_t ref_dC)
{
    int64_t s = 65536 + ((int64_t)temp_dC - ref_dC) * c->cfg.tempco_ppm_per_K * 65536 / 10000000;
    return s < CTRL_SCALE_MIN_Q16 ? CTRL_SCALE_MIN_Q16
                                  : (s > CTRL_SCALE_MAX_Q16 ? CTRL_SCALE_MAX_Q16 : s);
}

int32_t force_ctrl_temp_scale_q16(const force_ctrl_t *c, int16_t temp_dC)
{
    return (int32_t)ctrl_scale_q16(c, temp_dC, c->cal->ref_temp_dC);
}

// FORCE_SUPPLY_REF_dV / supply (Q16), the supply bounded to what the servo runs on.
static int64_t ctrl_supply_q16(uint16_t supply_dV)
{
    if (supply_dV == 0u) {
        return 65536;
    }
    int64_t v = supply_dV < FORCE_SUPPLY_MIN_dV   ? FORCE_SUPPLY_MIN_dV
                : supply_dV > FORCE_SUPPLY_MAX_dV ? FORCE_SUPPLY_MAX_dV
                                                  : supply_dV;
    return (int64_t)FORCE_SUPPLY_REF_dV * 65536 / v;
}

int32_t force_ctrl_drive_scale_q16(const force_ctrl_t *c, int16_t temp_dC, uint16_t supply_dV)
{
    return (int32_t)(ctrl_scale_q16(c, temp_dC, c->cal->ref_temp_dC) * ctrl_supply_q16(supply_dV) /
                     65536);
}

static void ctrl_geometry(const force_ctrl_t *c, const force_ctrl_fb_t *fb, force_ctrl_out_t *out)
{
    const force_calib_t *cal = c->cal;
    int64_t per_rev = cal->travel_um_per_rev;
    int32_t closed_um = 0;
    // A finger travels less than one turn (checked with the table), and the encoder is
    // absolute only within one turn: a position read one turn off (after a reboot, or a
    // Drive Mode change after power-up) is the same finger position. Reduce modulo a turn,
    // into a window centred on the unused part of the turn.
    int64_t full = (int64_t)cal->width_open_um * CTRL_COUNTS_PER_REV / 2 / per_rev;
    int64_t margin = (CTRL_COUNTS_PER_REV - full) / 2;
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        int64_t d =
            ((int64_t)fb->present_position[i] - cal->pos_open_counts[i]) % CTRL_COUNTS_PER_REV;
        d = d < 0 ? d + CTRL_COUNTS_PER_REV : d;
        if (d >= CTRL_COUNTS_PER_REV - margin) {
            d -= CTRL_COUNTS_PER_REV;
        }
        out->travel_um[i] = (int32_t)(d * per_rev / CTRL_COUNTS_PER_REV);
        out->speed_um_s[i] =
            (int32_t)((int64_t)fb->present_velocity[i] * CTRL_VEL_RPM_X1000 * per_rev / 60000);
        closed_um += out->travel_um[i];
    }
    out->width_um = (int32_t)cal->width_open_um - closed_um;
}

// Force estimates. At stall (a held grasp) the force follows the applied PWM through the
// table, once the winding's resistance rise is divided out: force_pwm. Present Load is the
// servo's own inference of the current from PWM and speed (nominal resistance): the torque
// the motor makes, net of back-EMF. A finger running free already shows a load (gearbox
// losses grow with speed: free_load_permille of the PWM that speed takes), which is not
// pressing on anything; with that removed, through the table, it is the force pressed
// while the finger still moves (closing on a soft object): force_load (the grasp state
// machine's contact test uses it). The same from the applied PWM, less the PWM the
// measured speed takes at the finger's own learnt speed per count (ctrl_learn_speed), is
// force_move: its bias is the speed reading's own, learnt with it. The grip estimate takes
// force_pwm for a finger at rest and force_move for a moving one, and averages the
// fingers: both push on the same object, their difference only moves it sideways.
static void ctrl_estimate(const force_ctrl_t *c, const force_ctrl_fb_t *fb,
                          const int32_t scale_q16[FORCE_N_FINGERS], force_ctrl_out_t *out)
{
    int32_t sum = 0;
    int32_t n = 0;
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        int64_t pwm_q8 = (int64_t)fb->present_pwm[i] * (1 << FORCE_PWM_Q) * 65536 / scale_q16[i];
        int64_t load_q8 = (int64_t)fb->present_load[i] * FORCE_PWM_FULL_SCALE * (1 << FORCE_PWM_Q) /
                          1000 * 65536 / scale_q16[i];
        out->force_pwm_mN[i] = force_calib_force_mN(c->cal, (int32_t)pwm_q8);
        int32_t v = out->speed_um_s[i];
        int64_t free_q8 = ((int64_t)ctrl_abs(v) << FORCE_PWM_Q) * c->cfg.free_load_permille / 1000 /
                          c->cfg.speed_per_count_um_s;
        load_q8 -= v > 0 ? free_q8 : -free_q8;
        out->force_load_mN[i] = force_calib_force_mN(c->cal, (int32_t)load_q8);
        // The same from the PWM applied: less what the measured speed takes at this
        // finger's own (learnt) speed per count, then through the table.
        int64_t bemf_q8 = (int64_t)v * (1 << (2 * FORCE_PWM_Q)) / c->spc_q8[i];
        int64_t move_q8 =
            ((int64_t)fb->present_pwm[i] * (1 << FORCE_PWM_Q) - bemf_q8) * 65536 / scale_q16[i];
        out->force_move_mN[i] = force_calib_force_mN(c->cal, (int32_t)move_q8);
        if (!fb->valid[i]) {
            continue;
        }
        bool at_rest = ctrl_abs(out->speed_um_s[i]) < c->cfg.stall_speed_um_s;
        sum += at_rest ? out->force_pwm_mN[i] : out->force_move_mN[i];
        n++;
    }
    out->force_est_mN = n > 0 ? sum / n : 0;
}

void force_ctrl_observe(const force_ctrl_t *c, const force_ctrl_fb_t *fb, force_ctrl_out_t *out)
{
    *out = (force_ctrl_out_t){0};
    ctrl_geometry(c, fb, out);
    int32_t scale_q16[FORCE_N_FINGERS];
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        scale_q16[i] = force_ctrl_drive_scale_q16(c, fb->winding_dC[i], fb->supply_dV[i]);
    }
    ctrl_estimate(c, fb, scale_q16, out);
}

static int32_t ctrl_hard_q8(const force_ctrl_t *c, const force_ctrl_fb_t *fb, unsigned i,
                            uint8_t mode)
{
    // The winding is never cooler than the housing it heats, so the sensor (or the
    // compensation temperature, if lower) gives the least PWM per newton: the safe bound.
    int16_t t = fb->winding_dC[i] < fb->sensor_dC[i] ? fb->winding_dC[i] : fb->sensor_dC[i];
    // A table without a calib_id was not measured on this unit: its motors may be the
    // strongest the build allows.
    bool measured = c->cal->calib_id != 0u;
    int64_t base = measured ? FORCE_PWM_45N_NOMINAL : FORCE_PWM_45N_UNCALIBRATED;
    int64_t q8 = (base << FORCE_PWM_Q) * ctrl_scale_q16(c, t, FORCE_PWM_45N_REF_dC) / 65536;
    // The calibration drive of a measured unit stays under its own table's 45 N too.
    if (mode != FORCE_CTRL_RAW || measured) {
        int64_t table_q8 = (int64_t)force_calib_pwm_q8(c->cal, force_calib_max_mN(c->cal)) *
                           ctrl_scale_q16(c, t, c->cal->ref_temp_dC) / 65536;
        q8 = table_q8 < q8 ? table_q8 : q8;
    }
    int64_t supply_q16 = ctrl_supply_q16(fb->supply_dV[i]);
    if (supply_q16 < 65536) {
        q8 = q8 * supply_q16 / 65536; // above 12 V each count presses more
    }
    int64_t abs_q8 = (int64_t)FORCE_PWM_ABS_MAX << FORCE_PWM_Q;
    return (int32_t)(q8 < abs_q8 ? q8 : abs_q8);
}

static int16_t ctrl_quantise(force_ctrl_t *c, unsigned i, int32_t pwm_q8, int32_t hard_q8)
{
    int32_t v = pwm_q8;
    if (c->cfg.dither && pwm_q8 != 0) {
        v += c->dither_q8[i];
    } else {
        c->dither_q8[i] = 0;
    }
    int32_t out = ctrl_div_round(v, 1 << FORCE_PWM_Q);
    if (c->cfg.dither && pwm_q8 != 0) {
        c->dither_q8[i] = v - out * (1 << FORCE_PWM_Q);
    }
    // Whole counts never above the clamp: round the limit down.
    int32_t hard = hard_q8 >> FORCE_PWM_Q;
    return (int16_t)ctrl_clamp(out, -hard, hard);
}

void force_ctrl_step(force_ctrl_t *c, const force_ctrl_cmd_t *cmd, const force_ctrl_fb_t *fb,
                     uint32_t dt_us, force_ctrl_out_t *out)
{
    force_ctrl_observe(c, fb, out);
    int32_t scale_q16[FORCE_N_FINGERS];
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        scale_q16[i] = force_ctrl_drive_scale_q16(c, fb->winding_dC[i], fb->supply_dV[i]);
    }

    uint8_t mode = cmd->mode;
    bool blind = !fb->valid[0] || !fb->valid[1];
    if (blind && (mode == FORCE_CTRL_MOVE || mode == FORCE_CTRL_RAW)) {
        mode = FORCE_CTRL_OFF; // never move blind: the state machine reports the fault
    }
    if (mode != c->last_mode) {
        c->dither_q8[0] = 0;
        c->dither_q8[1] = 0;
    }
    c->last_mode = mode;

    int32_t pwm_q8[FORCE_N_FINGERS] = {0, 0};
    switch (mode) {
    case FORCE_CTRL_SQUEEZE:
        ctrl_squeeze(c, cmd, out, scale_q16, dt_us, pwm_q8);
        break;
    case FORCE_CTRL_MOVE:
        c->setpoint_mN = 0;
        ctrl_move(c, cmd, fb, out, scale_q16, pwm_q8);
        break;
    case FORCE_CTRL_RAW:
        c->setpoint_mN = 0;
        for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
            pwm_q8[i] = (int32_t)cmd->raw_pwm[i] * (1 << FORCE_PWM_Q);
        }
        break;
    case FORCE_CTRL_OFF:
    default:
        c->setpoint_mN = 0;
        break;
    }
    out->setpoint_mN = c->setpoint_mN;
    if (mode != FORCE_CTRL_OFF) {
        ctrl_soft_limits(c, out, pwm_q8);
    }
    // Last step before the bus: nothing above the hard clamp leaves this function.
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        int32_t hard_q8 = ctrl_hard_q8(c, fb, i, mode);
        out->pwm_hard_q8[i] = hard_q8;
        if (ctrl_abs(pwm_q8[i]) > hard_q8) {
            out->limits |= FORCE_LIM_PWM;
            pwm_q8[i] = ctrl_clamp(pwm_q8[i], -hard_q8, hard_q8);
        }
        out->pwm[i] = ctrl_quantise(c, i, pwm_q8[i], hard_q8);
    }
}
