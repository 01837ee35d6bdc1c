// SPDX-License-Identifier: Apache-2.0
// The squeeze boost and the learnt speed per count (force_ctrl_boost.c): a raised target is
// driven past, never past the ceiling, and let go of once the moving estimate nears it.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "force/force_ctrl.h"

#define TICK_US 1000u

static force_calib_t cal;
static force_ctrl_cfg_t cfg;
static force_ctrl_t ctrl;
static force_ctrl_fb_t fb;
static force_ctrl_out_t out;

// Both fingers at rest 2000 counts from open (jaw ~44 mm), Present PWM pwm, 25 degC.
static void fb_at(int16_t pwm, int32_t velocity)
{
    fb = (force_ctrl_fb_t){0};
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        fb.valid[i] = true;
        fb.present_position[i] = cal.pos_open_counts[i] + 2000;
        fb.present_pwm[i] = pwm;
        fb.present_velocity[i] = velocity;
        fb.winding_dC[i] = 250;
        fb.sensor_dC[i] = 250;
    }
}

static int setup(void **state)
{
    (void)state;
    cal = *force_calib_default();
    cfg = force_ctrl_default_cfg();
    cfg.dither = false; // whole counts: the PWM compares with the table directly
    force_ctrl_init(&ctrl, &cfg, &cal);
    fb_at(0, 0);
    return 0;
}

static force_ctrl_cmd_t squeeze(int32_t force_mN, int32_t ceiling_mN, bool boost)
{
    force_ctrl_cmd_t c = {0};
    c.mode = FORCE_CTRL_SQUEEZE;
    c.force_mN = force_mN;
    c.ceiling_mN = ceiling_mN;
    c.boost = boost;
    return c;
}

static void ticks(const force_ctrl_cmd_t *cmd, unsigned n)
{
    for (unsigned i = 0u; i < n; i++) {
        force_ctrl_step(&ctrl, cmd, &fb, TICK_US, &out);
    }
}

static int16_t table_pwm(int32_t force_mN)
{
    return (int16_t)((force_calib_pwm_q8(&cal, force_mN) + 128) >> 8);
}

static void test_a_raised_target_is_driven_past_until_the_estimate_nears_it(void **state)
{
    (void)state;
    force_ctrl_cmd_t c = squeeze(4000, 45000, true);
    ticks(&c, 200); // the set-point slews up; the fingers read no force yet
    assert_true(out.limits & FORCE_LIM_BOOST);
    assert_true(ctrl.boosting);
    // Three times the target (4 N plus twice 4 N): the drive's PWM, not the target's.
    assert_int_equal(out.pwm[0], table_pwm(12000));
    // The fingers come to rest pressing the target: the boost is over at once.
    fb_at(table_pwm(4000), 0);
    ticks(&c, 1);
    assert_false(ctrl.boosting);
    assert_false(out.limits & FORCE_LIM_BOOST);
    assert_int_equal(out.pwm[0], table_pwm(4000));
    // The same target again is not boosted anew; a raised one is.
    ticks(&c, 50);
    assert_false(ctrl.boosting);
    c.force_mN = 4800;
    ticks(&c, 1);
    assert_true(ctrl.boosting);
}

static void test_the_boost_never_drives_past_the_grasp_ceiling(void **state)
{
    (void)state;
    force_ctrl_cmd_t c = squeeze(4000, 5000, true);
    ticks(&c, 200);
    assert_true(ctrl.boosting);
    assert_int_equal(out.pwm[0], table_pwm(5000));
    assert_int_equal(out.pwm[1], table_pwm(5000));
}

static void test_small_frozen_or_unasked_targets_are_not_boosted(void **state)
{
    (void)state;
    force_ctrl_cmd_t small = squeeze(cfg.boost_min_target_mN - 100, 45000, true);
    ticks(&small, 100);
    assert_false(ctrl.boosting);
    force_ctrl_cmd_t frozen = squeeze(4000, 45000, true);
    frozen.freeze_up = true; // host lost: the force may not rise
    ticks(&frozen, 10);
    assert_false(ctrl.boosting);
    force_ctrl_cmd_t plain = squeeze(6000, 45000, false);
    ticks(&plain, 300);
    assert_false(ctrl.boosting);
    assert_int_equal(out.pwm[0], table_pwm(6000));
}

static void test_a_boost_that_never_nears_its_target_ends_after_boost_max_us(void **state)
{
    (void)state;
    force_ctrl_cmd_t c = squeeze(4000, 45000, true);
    ticks(&c, cfg.boost_max_us / TICK_US - 1u);
    assert_true(ctrl.boosting);
    ticks(&c, 2);
    assert_false(ctrl.boosting);
}

static void test_fingers_still_closing_fast_end_the_boost_early(void **state)
{
    (void)state;
    force_ctrl_cmd_t c = squeeze(4000, 45000, true);
    ticks(&c, 100);
    // Both fingers at ~2 mm/s (10 speed steps) with the PWM that presses 3.4 N at that
    // speed: 0.6 N short of the target, but a rigid part's force would run on by
    // 10 N/mm x 4 mm/s x 20 ms = 0.8 N after the drive falls: the boost ends now.
    int32_t spc = cfg.speed_per_count_um_s;
    int16_t pwm = (int16_t)(table_pwm(3400) + (2038 + spc / 2) / spc);
    fb_at(pwm, 10);
    ticks(&c, 1);
    assert_true(ctrl.boosting); // speeding up: part of the drive still accelerates the rotors
    ticks(&c, 30);              // the speed has settled: the look-ahead ends it
    assert_false(ctrl.boosting);
}

static void test_free_running_closing_teaches_the_speed_per_count(void **state)
{
    (void)state;
    force_ctrl_cmd_t move = {0};
    move.mode = FORCE_CTRL_MOVE;
    move.width_um = 1000;   // far away: the fingers run at the commanded speed
    move.speed_um_s = 4076; // 2038 um/s per finger: 10 Present Velocity steps
    move.cap_mN = 45000;
    fb_at(36, 10); // 34 counts above the 2 of running friction for 2038 um/s: 59.9 um/s/count
    ticks(&move, 400);
    int32_t expect_q8 = (2038 << 16) / ((36 - (int32_t)cal.pwm_running) << 8);
    assert_in_range(ctrl.spc_q8[0], expect_q8 - 32, expect_q8 + 32); // 1/8 um/s per count
    assert_in_range(ctrl.spc_q8[1], expect_q8 - 32, expect_q8 + 32);
    // A finger held back (slower than commanded by more than 1/8) teaches nothing.
    force_ctrl_init(&ctrl, &cfg, &cal);
    fb_at(36, 7);
    ticks(&move, 400);
    assert_int_equal(ctrl.spc_q8[0], cfg.speed_per_count_um_s << 8);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_a_raised_target_is_driven_past_until_the_estimate_nears_it,
                               setup),
        cmocka_unit_test_setup(test_the_boost_never_drives_past_the_grasp_ceiling, setup),
        cmocka_unit_test_setup(test_small_frozen_or_unasked_targets_are_not_boosted, setup),
        cmocka_unit_test_setup(test_a_boost_that_never_nears_its_target_ends_after_boost_max_us,
                               setup),
        cmocka_unit_test_setup(test_fingers_still_closing_fast_end_the_boost_early, setup),
        cmocka_unit_test_setup(test_free_running_closing_teaches_the_speed_per_count, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
