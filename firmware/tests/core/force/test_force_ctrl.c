// SPDX-License-Identifier: Apache-2.0
// Force controller: the 45 N ceiling holds against any input, slew, temperature
// compensation, centring, soft limits, the speed loop, estimates.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "force/force_ctrl.h"

#define TICK_US 1000u

static force_calib_t cal;
static force_ctrl_t ctrl;
static force_ctrl_fb_t fb;
static force_ctrl_out_t out;

// Both fingers at rest at travel_counts from open, copper and housing at 25 degC.
static void fb_at(int32_t travel_counts)
{
    fb = (force_ctrl_fb_t){0};
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        fb.valid[i] = true;
        fb.present_position[i] = cal.pos_open_counts[i] + travel_counts;
        fb.winding_dC[i] = 250;
        fb.sensor_dC[i] = 250;
    }
}

static int setup(void **state)
{
    (void)state;
    cal = *force_calib_default();
    force_ctrl_cfg_t cfg = force_ctrl_default_cfg();
    force_ctrl_init(&ctrl, &cfg, &cal);
    fb_at(2000); // jaw ~44 mm
    return 0;
}

static force_ctrl_cmd_t squeeze(int32_t force_mN, int32_t ceiling_mN)
{
    force_ctrl_cmd_t c = {0};
    c.mode = FORCE_CTRL_SQUEEZE;
    c.force_mN = force_mN;
    c.ceiling_mN = ceiling_mN;
    return c;
}

static void ticks(const force_ctrl_cmd_t *cmd, unsigned n)
{
    for (unsigned i = 0u; i < n; i++) {
        force_ctrl_step(&ctrl, cmd, &fb, TICK_US, &out);
    }
}

static int32_t pwm45(int16_t temp_dC)
{
    int32_t table = (int32_t)((int64_t)force_calib_pwm_q8(&cal, 45000) *
                              force_ctrl_temp_scale_q16(&ctrl, temp_dC) / 65536) >>
                    8;
    int64_t base = cal.calib_id != 0u ? FORCE_PWM_45N_NOMINAL : FORCE_PWM_45N_UNCALIBRATED;
    int32_t nominal =
        (int32_t)(base * 65536 * (10000000 + (temp_dC - FORCE_PWM_45N_REF_dC) * 3900) / 10000000 /
                  65536);
    return table < nominal ? table : nominal;
}

static void test_squeeze_reaches_the_table_pwm_for_the_target(void **state)
{
    (void)state;
    force_ctrl_cmd_t c = squeeze(10000, 45000);
    ticks(&c, 400u);
    assert_int_equal(out.setpoint_mN, 10000);
    int32_t want = (force_calib_pwm_q8(&cal, 10000) + 128) >> 8;
    assert_in_range(out.pwm[0], want - 1, want + 1);
    assert_int_equal(out.pwm[0], out.pwm[1]);
    assert_false(out.limits & FORCE_LIM_SLEW);
}

static void test_setpoint_slews_at_the_configured_rate(void **state)
{
    (void)state;
    force_ctrl_cmd_t c = squeeze(20000, 45000);
    ticks(&c, 10u);
    assert_int_equal(out.setpoint_mN, 10 * ctrl.cfg.slew_mN_per_ms);
    assert_true(out.limits & FORCE_LIM_SLEW);
    ticks(&c, 1000u);
    c.force_mN = 1000;
    ticks(&c, 5u);
    assert_int_equal(out.setpoint_mN, 20000 - 5 * ctrl.cfg.slew_mN_per_ms);
}

static void test_a_lowered_ceiling_bites_at_once(void **state)
{
    (void)state;
    force_ctrl_cmd_t c = squeeze(30000, 45000);
    ticks(&c, 1000u);
    c.ceiling_mN = 5000;
    ticks(&c, 1u);
    assert_int_equal(out.setpoint_mN, 5000);
    assert_true(out.limits & FORCE_LIM_CEILING);
}

static void test_no_request_gets_past_45_N_or_its_pwm(void **state)
{
    (void)state;
    const int32_t asks[] = {45001, 60000, 1000000, INT32_MAX};
    for (unsigned k = 0u; k < 4u; k++) {
        force_ctrl_cmd_t c = squeeze(asks[k], asks[k]);
        ticks(&c, 2000u);
        assert_int_equal(out.setpoint_mN, 45000);
        assert_true(out.limits & FORCE_LIM_CEILING);
        assert_true(out.pwm[0] <= pwm45(250) && out.pwm[1] <= pwm45(250));
    }
}

static void test_grasp_ceiling_below_45_N_is_obeyed(void **state)
{
    (void)state;
    force_ctrl_cmd_t c = squeeze(30000, 8000);
    ticks(&c, 1000u);
    assert_int_equal(out.setpoint_mN, 8000);
    assert_int_equal(out.pwm[0], (force_calib_pwm_q8(&cal, 8000) + 128) >> 8);
}

// Deterministic pseudo-random numbers for the fuzz-style property test.
static uint32_t lcg = 12345u;
static int32_t rnd(int32_t lo, int32_t hi)
{
    lcg = lcg * 1664525u + 1013904223u;
    return lo + (int32_t)((lcg >> 8) % (uint32_t)(hi - lo + 1));
}

static void test_random_commands_and_feedback_never_exceed_the_hard_pwm(void **state)
{
    (void)state;
    for (unsigned k = 0u; k < 20000u; k++) {
        force_ctrl_cmd_t c = {0};
        c.mode = (uint8_t)rnd(0, 4);
        c.force_mN = rnd(-100000, 200000);
        c.ceiling_mN = rnd(-100000, 200000);
        c.width_um = rnd(-200000, 200000);
        c.speed_um_s = rnd(-1000000, 1000000);
        c.cap_mN = rnd(-100000, 200000);
        c.raw_pwm[0] = (int16_t)rnd(-885, 885);
        c.raw_pwm[1] = (int16_t)rnd(-885, 885);
        c.freeze_up = rnd(0, 1);
        c.seed = rnd(0, 3) == 0;
        c.seed_mN = rnd(-100000, 200000);
        for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
            fb.valid[i] = rnd(0, 9) != 0;
            fb.present_position[i] = rnd(-10000, 10000);
            fb.present_velocity[i] = rnd(-1023, 1023);
            fb.present_load[i] = (int16_t)rnd(-1000, 1000);
            fb.present_pwm[i] = (int16_t)rnd(-885, 885);
            fb.winding_dC[i] = (int16_t)rnd(-500, 2000);
            fb.sensor_dC[i] = (int16_t)rnd(-500, 2000);
        }
        force_ctrl_step(&ctrl, &c, &fb, (uint32_t)rnd(0, 200000), &out);
        for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
            int16_t t = fb.winding_dC[i] < fb.sensor_dC[i] ? fb.winding_dC[i] : fb.sensor_dC[i];
            int32_t hard = out.pwm_hard_q8[i] >> 8;
            assert_true(out.pwm[i] <= hard && out.pwm[i] >= -hard);
            // Never above 45 N on a nominal unit, whatever the table: 232 counts at 25 degC,
            // scaled by the housing sensor's temperature only (bounded to 1.3x).
            int64_t scale_ppm = 1000000LL + (t - 250) * 390LL; // 3900 ppm/K per 0.1 degC
            scale_ppm = scale_ppm < 800000 ? 800000 : (scale_ppm > 1300000 ? 1300000 : scale_ppm);
            int32_t cap = (int32_t)(FORCE_PWM_45N_NOMINAL * scale_ppm / 1000000LL);
            assert_true(out.pwm[i] <= cap + 1 && out.pwm[i] >= -(cap + 1));
            assert_true(out.setpoint_mN <= FORCE_HARD_CEILING_mN);
        }
    }
}

static void test_a_table_that_under_reports_force_cannot_lead_past_45_N(void **state)
{
    (void)state;
    // Valid by every rule (slope 110 mN/count), but the unit really gives ~200 mN/count.
    cal.n_points = 2u;
    cal.pts[0] = (force_calib_point_t){10u, 0u, 800};
    cal.pts[1] = (force_calib_point_t){290u, 0u, 31600};
    assert_int_equal(force_calib_check(&cal, 0u), TFG_OK);
    force_ctrl_cmd_t c = squeeze(45000, 45000);
    ticks(&c, 2000u);
    assert_true(out.pwm[0] <= FORCE_PWM_45N_NOMINAL && out.pwm[1] <= FORCE_PWM_45N_NOMINAL);
    assert_true(out.limits & FORCE_LIM_PWM);
    force_ctrl_cmd_t raw = {0};
    raw.mode = FORCE_CTRL_RAW;
    raw.raw_pwm[0] = 885;
    raw.raw_pwm[1] = 885;
    ticks(&raw, 3u);
    assert_true(out.pwm[0] <= FORCE_PWM_45N_NOMINAL && out.pwm[1] <= FORCE_PWM_45N_NOMINAL);
}

static void test_a_table_not_measured_on_the_unit_clamps_at_the_strongest_builds_45_N(void **state)
{
    (void)state;
    force_ctrl_cmd_t raw = {0};
    raw.mode = FORCE_CTRL_RAW;
    raw.raw_pwm[0] = 885;
    raw.raw_pwm[1] = 885;
    force_ctrl_cmd_t c = squeeze(45000, 45000);
    // The built-in table (calib_id 0): a strong motor presses 45 N at 171 counts.
    ticks(&raw, 3u);
    assert_int_equal(out.pwm[0], FORCE_PWM_45N_UNCALIBRATED);
    ticks(&c, 2000u);
    assert_int_equal(out.pwm[0], FORCE_PWM_45N_UNCALIBRATED);
    assert_true(out.limits & FORCE_LIM_PWM);
    // The same table measured on this unit: every mode up to its own 45 N PWM.
    cal.calib_id = 7u;
    int32_t own = force_calib_pwm_q8(&cal, 45000) >> 8;
    assert_true(own > FORCE_PWM_45N_UNCALIBRATED && own <= FORCE_PWM_45N_NOMINAL);
    ticks(&c, 2000u);
    assert_int_equal(out.pwm[0], own);
    ticks(&raw, 3u);
    assert_int_equal(out.pwm[0], own);
    // A measured table that tops out early bounds the calibration drive too.
    cal.n_points = 2u;
    cal.pts[0] = (force_calib_point_t){10u, 0u, 1500};
    cal.pts[1] = (force_calib_point_t){150u, 0u, 29500};
    ticks(&raw, 3u);
    assert_int_equal(out.pwm[0], 150);
}

static void test_the_supply_scales_every_pwm_and_only_lowers_the_clamp(void **state)
{
    (void)state;
    cal.calib_id = 7u; // measured: the table's own 45 N PWM clamps
    force_ctrl_cmd_t c = squeeze(20000, 45000);
    ticks(&c, 1000u);
    int32_t at_12V = out.pwm[0];
    fb.supply_dV[0] = 140; // the Max Voltage Limit: each count presses 14/12 as much
    fb.supply_dV[1] = 90;  // a flat battery: 9/12
    ticks(&c, 50u);
    assert_in_range(out.pwm[0], at_12V * 12 / 14 - 1, at_12V * 12 / 14 + 1);
    assert_in_range(out.pwm[1], at_12V * 12 / 9 - 1, at_12V * 12 / 9 + 1);
    int32_t own = force_calib_pwm_q8(&cal, 45000) >> 8;
    c.force_mN = 45000;
    ticks(&c, 2000u);
    assert_true(out.limits & FORCE_LIM_PWM);
    assert_in_range(out.pwm[0], own * 12 / 14 - 1, own * 12 / 14); // lowered ...
    assert_int_equal(out.pwm[1], own);                             // ... never raised
    fb.supply_dV[0] = 0u;                                          // not read yet: the reference
    ticks(&c, 50u);
    assert_int_equal(out.pwm[0], own);
}

static void test_hot_winding_raises_the_pwm_by_the_copper_resistance(void **state)
{
    (void)state;
    force_ctrl_cmd_t c = squeeze(20000, 45000);
    ticks(&c, 1000u);
    int32_t cold = out.pwm[0];
    fb.winding_dC[0] = 250 + 256; // +25.6 K: R up 10 %
    fb.sensor_dC[0] = 400;
    ticks(&c, 50u);
    int32_t want = (cold * 110 + 50) / 100;
    assert_in_range(out.pwm[0], want - 1, want + 1);
    assert_int_equal(out.pwm[1], cold);
}

static void test_the_hard_clamp_trusts_the_cooler_of_sensor_and_estimate(void **state)
{
    (void)state;
    force_ctrl_cmd_t c = squeeze(45000, 45000);
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        fb.winding_dC[i] = 650; // the model says 65 degC ...
        fb.sensor_dC[i] = 300;  // ... the housing only 30: bound by 30
    }
    ticks(&c, 2000u);
    assert_true(out.limits & FORCE_LIM_PWM);
    assert_true(out.pwm[0] <= pwm45(300));
}

static void test_centring_pushes_differentially_beyond_the_deadband(void **state)
{
    (void)state;
    force_ctrl_cmd_t c = squeeze(10000, 45000);
    ticks(&c, 1000u);
    int32_t even = out.pwm[0];
    fb.present_position[0] += 200; // finger 0 ~2.6 mm further than finger 1: beyond 1.5 mm
    ticks(&c, 50u);
    assert_true(out.pwm[0] < even);
    assert_true(out.pwm[1] > even);
    assert_in_range(out.pwm[0] + out.pwm[1], 2 * even - 1, 2 * even + 1);
    fb.present_position[0] += 1200; // 18 mm off: the push is capped
    ticks(&c, 50u);
    assert_in_range(out.pwm[1] - out.pwm[0], 1, 2 * (ctrl.cfg.centre_max_q8 >> 8) + 1);
}

static void test_centring_leaves_an_offset_inside_the_deadband_alone(void **state)
{
    (void)state;
    force_ctrl_cmd_t c = squeeze(10000, 45000);
    fb.present_position[0] += 50; // 0.65 mm
    ticks(&c, 1000u);
    assert_int_equal(out.pwm[0], out.pwm[1]);
}

static void test_closing_drive_fades_out_at_the_minimum_width(void **state)
{
    (void)state;
    force_ctrl_cmd_t c = squeeze(10000, 45000);
    // Half the jaw per finger, less the soft limit: fingers at 0.5 mm width.
    int32_t counts =
        (int32_t)((int64_t)(cal.width_open_um - 500) / 2 * 4096 / cal.travel_um_per_rev);
    fb_at(counts + 1); // rounding: just inside the limit
    ticks(&c, 1000u);
    assert_true(out.limits & FORCE_LIM_WIDTH);
    assert_int_equal(out.pwm[0], 0);
    assert_int_equal(out.pwm[1], 0);
}

static void test_opening_drive_fades_out_at_the_open_stop(void **state)
{
    (void)state;
    force_ctrl_cmd_t c = {0};
    c.mode = FORCE_CTRL_MOVE;
    c.width_um = 200000; // wider than the jaw: clamped to the soft limit
    c.speed_um_s = 20000;
    fb_at(0);
    ticks(&c, 5u);
    assert_true(out.pwm[0] >= 0 && out.pwm[1] >= 0); // never pushes into the open stop
}

static void test_move_kicks_out_of_stiction_then_runs_on_feedforward(void **state)
{
    (void)state;
    force_ctrl_cmd_t c = {0};
    c.mode = FORCE_CTRL_MOVE;
    c.width_um = 10000;
    c.speed_um_s = 200; // 0.1 mm/s per finger: feed-forward below the breakaway PWM
    c.cap_mN = 45000;
    ticks(&c, 1u);
    assert_true(out.pwm[0] >= cal.pwm_breakaway);
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        fb.present_velocity[i] = 1; // 204 um/s: both moving (a little fast)
    }
    ticks(&c, 1u);
    assert_true(out.pwm[0] < cal.pwm_breakaway);
    assert_true(out.pwm[0] >= cal.pwm_running);
}

static void test_move_caps_the_stall_force_while_closing(void **state)
{
    (void)state;
    force_ctrl_cmd_t c = {0};
    c.mode = FORCE_CTRL_MOVE;
    c.width_um = 1000;
    c.speed_um_s = 25000;
    c.cap_mN = 3000;
    ticks(&c, 3u); // at rest: the fast speed loop would ask for far more
    int32_t cap = (force_calib_pwm_q8(&cal, 3000) + 255) >> 8;
    assert_true(out.pwm[0] <= cap && out.pwm[1] <= cap);
    assert_true(out.pwm[0] > 0);
}

static void test_move_needs_fresh_feedback_squeeze_does_not(void **state)
{
    (void)state;
    fb.valid[1] = false;
    force_ctrl_cmd_t c = {0};
    c.mode = FORCE_CTRL_MOVE;
    c.width_um = 1000;
    c.speed_um_s = 10000;
    c.cap_mN = 3000;
    ticks(&c, 3u);
    assert_int_equal(out.pwm[0], 0);
    assert_int_equal(out.pwm[1], 0);
    force_ctrl_cmd_t s = squeeze(5000, 45000);
    ticks(&s, 500u);
    assert_true(out.pwm[0] > 0 && out.pwm[1] > 0);
}

static void test_dither_carries_the_sub_count_pwm(void **state)
{
    (void)state;
    force_ctrl_cmd_t c = squeeze(5100, 45000); // between whole counts
    ticks(&c, 500u);
    int32_t sum = 0;
    for (unsigned i = 0u; i < 256u; i++) {
        ticks(&c, 1u);
        sum += out.pwm[0];
    }
    int32_t want_q8 = force_calib_pwm_q8(&cal, 5100);
    assert_in_range(sum, want_q8 - 2, want_q8 + 2); // mean of 256 ticks in Q8
}

static void test_force_estimates_at_rest_and_while_moving(void **state)
{
    (void)state;
    fb.present_pwm[0] = fb.present_pwm[1] = 100;
    fb.present_load[0] = fb.present_load[1] = (int16_t)(100 * 1000 / 885); // stall: load = PWM
    force_ctrl_observe(&ctrl, &fb, &out);
    int32_t table = force_calib_force_mN(&cal, 100 << 8);
    assert_in_range(out.force_pwm_mN[0], table - 1, table + 1);
    assert_in_range(out.force_est_mN, table - 300, table + 300);
    // Hot copper: the same PWM presses less.
    fb.winding_dC[0] = fb.winding_dC[1] = 250 + 256;
    force_ctrl_observe(&ctrl, &fb, &out);
    assert_true(out.force_pwm_mN[0] < table * 93 / 100);
    // Running free at 5 mm/s: the load shows gear losses, not a grip.
    fb_at(2000);
    fb.present_velocity[0] = fb.present_velocity[1] = 25; // 5.1 mm/s
    fb.present_pwm[0] = fb.present_pwm[1] = 90;
    fb.present_load[0] = fb.present_load[1] = 45; // 4.5 % of stall, as a free finger shows
    force_ctrl_observe(&ctrl, &fb, &out);
    assert_true(out.force_load_mN[0] < 1000);
    assert_true(out.force_est_mN < 1000);
}

static void test_a_position_read_one_turn_off_is_the_same_finger_position(void **state)
{
    (void)state;
    fb_at(1000);
    force_ctrl_observe(&ctrl, &fb, &out);
    int32_t w = out.width_um;
    fb.present_position[1] += 4096;
    force_ctrl_observe(&ctrl, &fb, &out);
    assert_int_equal(out.width_um, w);
    fb.present_position[0] -= 4096;
    force_ctrl_observe(&ctrl, &fb, &out);
    assert_int_equal(out.width_um, w);
    assert_in_range(w, 95000 - 2 * 13039 - 2, 95000 - 2 * 13039 + 2); // 1000 counts each
}

static void test_a_finger_pushed_open_yields_at_the_target(void **state)
{
    (void)state;
    force_ctrl_cmd_t c = squeeze(10000, 45000);
    ticks(&c, 1000u);
    int32_t pressing = out.pwm[0];
    fb.present_velocity[0] = -5; // the object pushes finger 0 open at 1 mm/s
    ticks(&c, 1u);
    int32_t drop = 2 * cal.pwm_running;
    assert_in_range(out.pwm[0], pressing - drop - 1, pressing - drop + 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_squeeze_reaches_the_table_pwm_for_the_target, setup),
        cmocka_unit_test_setup(test_setpoint_slews_at_the_configured_rate, setup),
        cmocka_unit_test_setup(test_a_lowered_ceiling_bites_at_once, setup),
        cmocka_unit_test_setup(test_no_request_gets_past_45_N_or_its_pwm, setup),
        cmocka_unit_test_setup(test_grasp_ceiling_below_45_N_is_obeyed, setup),
        cmocka_unit_test_setup(test_random_commands_and_feedback_never_exceed_the_hard_pwm, setup),
        cmocka_unit_test_setup(test_a_table_that_under_reports_force_cannot_lead_past_45_N, setup),
        cmocka_unit_test_setup(
            test_a_table_not_measured_on_the_unit_clamps_at_the_strongest_builds_45_N, setup),
        cmocka_unit_test_setup(test_the_supply_scales_every_pwm_and_only_lowers_the_clamp, setup),
        cmocka_unit_test_setup(test_hot_winding_raises_the_pwm_by_the_copper_resistance, setup),
        cmocka_unit_test_setup(test_the_hard_clamp_trusts_the_cooler_of_sensor_and_estimate, setup),
        cmocka_unit_test_setup(test_centring_pushes_differentially_beyond_the_deadband, setup),
        cmocka_unit_test_setup(test_centring_leaves_an_offset_inside_the_deadband_alone, setup),
        cmocka_unit_test_setup(test_closing_drive_fades_out_at_the_minimum_width, setup),
        cmocka_unit_test_setup(test_opening_drive_fades_out_at_the_open_stop, setup),
        cmocka_unit_test_setup(test_move_kicks_out_of_stiction_then_runs_on_feedforward, setup),
        cmocka_unit_test_setup(test_move_caps_the_stall_force_while_closing, setup),
        cmocka_unit_test_setup(test_move_needs_fresh_feedback_squeeze_does_not, setup),
        cmocka_unit_test_setup(test_dither_carries_the_sub_count_pwm, setup),
        cmocka_unit_test_setup(test_force_estimates_at_rest_and_while_moving, setup),
        cmocka_unit_test_setup(test_a_position_read_one_turn_off_is_the_same_finger_position,
                               setup),
        cmocka_unit_test_setup(test_a_finger_pushed_open_yields_at_the_target, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
