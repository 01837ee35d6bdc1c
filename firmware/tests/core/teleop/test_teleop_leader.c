// SPDX-License-Identifier: Apache-2.0
// Leader spring: force against squeeze, preload, damping's sign, the push limit under random
// settings and feedback, the estimate inverting the law at rest, the quality flags.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "teleop/teleop_leader.h"

#define TICK_US 1000u
#define REST_UM 60000

static teleop_leader_t tl;
static const force_calib_t *cal;

static int setup(void **state)
{
    (void)state;
    cal = force_calib_default();
    teleop_cfg_t cfg = teleop_default_cfg();
    teleop_init(&tl, &cfg, cal);
    teleop_spring_t s = {.stiffness_mN_per_mm = 500,
                         .preload_mN = 1000,
                         .rest_width_um = REST_UM,
                         .damping_mN_per_mm_s = 0,
                         .push_max_mN = TELEOP_PUSH_LIMIT_mN};
    assert_true(teleop_set_spring(&tl, &s));
    return 0;
}

// Ring travel (um) for a squeeze of d_um past the rest width on that ring.
static int32_t travel_for(int32_t d_um)
{
    return ((int32_t)cal->width_open_um - REST_UM) / 2 + d_um;
}

static teleop_in_t at(int32_t travel_um, int32_t speed_um_s)
{
    teleop_in_t in = {0};
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        in.valid[i] = true;
        in.travel_um[i] = travel_um;
        in.speed_um_s[i] = speed_um_s;
        in.scale_q16[i] = 65536;
    }
    return in;
}

static void test_force_is_preload_plus_stiffness_times_squeeze(void **state)
{
    (void)state;
    assert_int_equal(teleop_spring_force_mN(&tl, travel_for(0), 0), 0);
    assert_int_equal(teleop_spring_force_mN(&tl, travel_for(1), 0), 1000);
    assert_int_equal(teleop_spring_force_mN(&tl, travel_for(4000), 0), 3000);
    assert_int_equal(teleop_spring_force_mN(&tl, travel_for(10000), 0), 6000);
    // Opened past rest the spring pulls back toward rest, without the preload.
    assert_int_equal(teleop_spring_force_mN(&tl, travel_for(-2000), 0), -1000);
    // Stiff enough to pass the limit: flat at 10 N.
    assert_int_equal(teleop_spring_force_mN(&tl, travel_for(30000), 0), TELEOP_PUSH_LIMIT_mN);
}

static void test_damping_resists_motion_both_ways(void **state)
{
    (void)state;
    teleop_spring_t s = tl.spring;
    s.damping_mN_per_mm_s = 50;
    assert_true(teleop_set_spring(&tl, &s));
    int32_t still = teleop_spring_force_mN(&tl, travel_for(4000), 0);
    int32_t closing = teleop_spring_force_mN(&tl, travel_for(4000), 10000);
    int32_t opening = teleop_spring_force_mN(&tl, travel_for(4000), -10000);
    assert_int_equal(closing - still, 500); // squeezing: more push back
    assert_int_equal(still - opening, 500); // letting go: less push
}

static void test_settings_beyond_the_module_are_clamped(void **state)
{
    (void)state;
    teleop_spring_t s = {.stiffness_mN_per_mm = 1000000,
                         .preload_mN = 50000,
                         .rest_width_um = -5,
                         .damping_mN_per_mm_s = -3,
                         .push_max_mN = 45000};
    assert_false(teleop_set_spring(&tl, &s));
    assert_int_equal(tl.spring.push_max_mN, TELEOP_PUSH_LIMIT_mN);
    assert_int_equal(tl.spring.stiffness_mN_per_mm, TELEOP_STIFFNESS_MAX_mN_per_mm);
    assert_int_equal(tl.spring.preload_mN, TELEOP_PUSH_LIMIT_mN);
    assert_int_equal(tl.spring.rest_width_um, 0);
    assert_int_equal(tl.spring.damping_mN_per_mm_s, 0);
}

static uint32_t rng = 12345u;

static int32_t rnd(int32_t lo, int32_t hi)
{
    rng = rng * 1664525u + 1013904223u;
    return lo + (int32_t)((rng >> 8) % (uint32_t)(hi - lo + 1));
}

// The spec of the back-EMF share (teleop_cfg_t): speed, clamped, per count, times the share.
static int32_t bemf_q8(int32_t v)
{
    const teleop_cfg_t *k = &tl.cfg;
    int64_t c =
        v < -k->bemf_max_um_s ? -k->bemf_max_um_s : (v > k->bemf_max_um_s ? k->bemf_max_um_s : v);
    return (int32_t)(c * (1 << FORCE_PWM_Q) * k->bemf_permille / 1000 / k->speed_per_count_um_s);
}

static void test_push_never_exceeds_10N_for_any_input(void **state)
{
    (void)state;
    for (int n = 0; n < 20000; n++) {
        teleop_spring_t s = {.stiffness_mN_per_mm = rnd(-100, 200000),
                             .preload_mN = rnd(-1000, 60000),
                             .rest_width_um = rnd(-1000, 100000),
                             .damping_mN_per_mm_s = rnd(-10, 5000),
                             .push_max_mN = rnd(-10, 80000)};
        (void)teleop_set_spring(&tl, &s);
        assert_true(tl.spring.push_max_mN <= TELEOP_PUSH_LIMIT_mN);
        teleop_in_t in = at(rnd(-20000, 120000), rnd(-200000, 200000));
        in.speed_um_s[1] = rnd(-200000, 200000);
        in.travel_um[1] = rnd(-20000, 120000);
        for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
            in.scale_q16[i] = rnd(52429, 85197);
            in.present_pwm[i] = (int16_t)rnd(-885, 885);
        }
        teleop_out_t out;
        teleop_step(&tl, &in, (uint32_t)rnd(0, 5000), &out);
        for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
            int32_t f = teleop_spring_force_mN(&tl, in.travel_um[i], in.speed_um_s[i]);
            assert_true(f >= -TELEOP_PUSH_LIMIT_mN && f <= TELEOP_PUSH_LIMIT_mN);
            // The motor's force of the whole counts sent, the back-EMF share taken off and
            // the temperature divided out, through the table (motor = table at p + running).
            int64_t stall = (int64_t)out.pwm[i] * 256 - bemf_q8(in.speed_um_s[i]);
            stall = stall < 0 ? -stall : stall;
            int64_t at_cal = stall * 65536 / in.scale_q16[i] + ((int64_t)cal->pwm_running << 8);
            int32_t motor = force_calib_force_mN(cal, (int32_t)at_cal);
            assert_true(motor <= TELEOP_PUSH_LIMIT_mN + 5); // +5: Q8 and Q16 rounding
        }
    }
}

// Holds the rings at travel_um, speed 0, feeding each tick's PWM back as Present PWM.
static teleop_out_t hold(int32_t travel_um, int32_t scale_q16, int ticks)
{
    teleop_in_t in = at(travel_um, 0);
    teleop_out_t out = {0};
    int64_t sum = 0;
    for (int n = 0; n < ticks; n++) {
        for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
            in.present_pwm[i] = out.pwm[i];
            in.scale_q16[i] = scale_q16;
        }
        teleop_step(&tl, &in, TICK_US, &out);
        if (n >= ticks / 2) {
            sum += out.op_force_mN;
        }
    }
    out.op_force_mN = (int32_t)(sum / (ticks - ticks / 2)); // the dither averaged out
    return out;
}

static void test_estimate_inverts_the_law_at_rest(void **state)
{
    (void)state;
    for (int32_t d = 2000; d <= 16000; d += 2000) {
        int32_t f = teleop_spring_force_mN(&tl, travel_for(d), 0);
        teleop_out_t out = hold(travel_for(d), 65536, 200);
        assert_true(out.pwm[0] < 0); // pushes open
        assert_in_range(out.op_force_mN, f - 40, f + 40);
        // A hot winding takes more PWM for the same force; the estimate divides it out.
        out = hold(travel_for(d), 78643, 200);
        assert_in_range(out.op_force_mN, f - 40, f + 40);
    }
}

static void test_after_a_squeeze_friction_is_on_the_operators_side(void **state)
{
    (void)state;
    int32_t d = 6000;
    teleop_in_t in = at(travel_for(d), 3000); // squeezing in
    teleop_out_t out;
    teleop_step(&tl, &in, TICK_US, &out);
    teleop_out_t still = hold(travel_for(d), 65536, 200);
    int32_t f = teleop_spring_force_mN(&tl, travel_for(d), 0);
    int32_t fric = still.op_force_mN - still.motor_mN[0];
    assert_true(fric > 100); // the default table's running friction, ~0.45 N
    assert_in_range(still.op_force_mN, f - 40, f + 40);
    assert_in_range(still.motor_mN[0], f - fric - 250, f - fric + 250); // one count of dither
}

// Squeezes the rings at 20 mm/s for 100 ticks, Present PWM the PWM sent; the mean estimate
// over the second half (mN) and the last PWM (counts).
static int32_t squeeze_fast(int32_t travel_um, int16_t *pwm_out)
{
    teleop_in_t in = at(travel_um, 20000);
    teleop_out_t out = {0};
    int64_t sum = 0;
    for (int n = 0; n < 100; n++) {
        in.present_pwm[0] = out.pwm[0];
        in.present_pwm[1] = out.pwm[1];
        teleop_step(&tl, &in, TICK_US, &out);
        sum += n >= 50 ? out.op_force_mN : 0;
        assert_int_equal(out.op_quality, TELEOP_Q_DEGRADED);
    }
    *pwm_out = out.pwm[0];
    return (int32_t)(sum / 50);
}

static void test_moving_ring_estimate_takes_the_back_emf_off(void **state)
{
    (void)state;
    int32_t f = teleop_spring_force_mN(&tl, travel_for(8000), 0);
    int16_t pwm;
    // The drive makes up the whole back-EMF: the operator pushes just the spring.
    tl.cfg.bemf_permille = 1000;
    int32_t op = squeeze_fast(travel_for(8000), &pwm);
    assert_true(pwm > 300); // 20 mm/s alone is ~330 counts of back-EMF
    assert_in_range(op, f - 40, f + 40);
    // A quarter left: the operator pushes through that quarter too (~82 counts at ~0.2 N per
    // count, the datasheet's slope within 25 %), and the estimate says so.
    tl.cfg.bemf_permille = 750;
    op = squeeze_fast(travel_for(8000), &pwm);
    int32_t left_counts = 20000 / tl.cfg.speed_per_count_um_s / 4;
    assert_in_range(op - f, left_counts * 150, left_counts * 250);
}

static void test_quality_flags(void **state)
{
    (void)state;
    teleop_out_t out = hold(travel_for(8000), 65536, 10);
    assert_int_equal(out.op_quality, TELEOP_Q_DEGRADED); // at rest, not yet settled
    out = hold(travel_for(8000), 65536, 100);
    assert_int_equal(out.op_quality, TELEOP_Q_GOOD);
    assert_true(out.band_mN > 0);
    teleop_spring_t soft = tl.spring;
    soft.preload_mN = 0;
    assert_true(teleop_set_spring(&tl, &soft));
    out = hold(travel_for(600), 65536, 100); // 0.3 N: inside the breakaway friction
    assert_true(out.op_force_mN < out.band_mN);
    assert_int_equal(out.op_quality, TELEOP_Q_DEGRADED);
    out = hold(travel_for(30000), 65536, 100); // the spring asks 16 N: held at 10 N
    assert_true(out.limited);
    assert_int_equal(out.op_quality, TELEOP_Q_DEGRADED);
    teleop_in_t in = at(travel_for(8000), 0);
    in.valid[1] = false;
    teleop_step(&tl, &in, TICK_US, &out);
    assert_int_equal(out.quality[1], TELEOP_Q_BAD);
    assert_int_equal(out.op_quality, TELEOP_Q_BAD);
    assert_int_equal(out.pwm[1], 0);
    in = at(travel_for(8000), 5000);
    teleop_step(&tl, &in, TICK_US, &out);
    assert_int_equal(out.op_quality, TELEOP_Q_DEGRADED); // moving
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_force_is_preload_plus_stiffness_times_squeeze, setup),
        cmocka_unit_test_setup(test_damping_resists_motion_both_ways, setup),
        cmocka_unit_test_setup(test_settings_beyond_the_module_are_clamped, setup),
        cmocka_unit_test_setup(test_push_never_exceeds_10N_for_any_input, setup),
        cmocka_unit_test_setup(test_estimate_inverts_the_law_at_rest, setup),
        cmocka_unit_test_setup(test_after_a_squeeze_friction_is_on_the_operators_side, setup),
        cmocka_unit_test_setup(test_moving_ring_estimate_takes_the_back_emf_off, setup),
        cmocka_unit_test_setup(test_quality_flags, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
