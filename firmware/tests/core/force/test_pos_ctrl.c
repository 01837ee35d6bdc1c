// SPDX-License-Identifier: Apache-2.0
// Position controller against a small finger model: arrival, speed limit, centring,
// blocked on an object at no more than the ceiling, clamps, stop, temperature, no drive blind.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "force/pos_ctrl.h"

#define TICK_US 1000u
#define TAU_US 15000 // finger speed time constant of the model (us)

static force_calib_t cal;
static pos_ctrl_t pc;

// Two fingers: travel from open (um), closing speed (um/s); an object of obj_um stops them.
typedef struct {
    int32_t travel_um[FORCE_N_FINGERS];
    int32_t speed_um_s[FORCE_N_FINGERS];
    int32_t obj_um;     // object width, 0 = none
    int32_t force_mN;   // force the object feels (from the stalled PWM through the table)
    int32_t peak_speed; // fastest jaw speed seen (um/s)
    int32_t scale_q16;  // winding R(T)/R(T_cal) reported to the controller
    int32_t rem_nm[FORCE_N_FINGERS]; // travel below one um, carried over
} plant_t;

static plant_t pl;

static int32_t plant_width(void)
{
    return (int32_t)cal.width_open_um - pl.travel_um[0] - pl.travel_um[1];
}

static pos_ctrl_in_t plant_in(void)
{
    pos_ctrl_in_t in = {.valid = true, .width_um = plant_width()};
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        in.travel_um[i] = pl.travel_um[i];
        in.speed_um_s[i] = pl.speed_um_s[i];
        in.scale_q16[i] = pl.scale_q16;
    }
    return in;
}

// One ms of the model under pwm_q8: friction (breakaway at rest, running when moving), a
// first-order speed response, the object as a rigid stop that feels the stalled drive.
static void plant_step(const int32_t pwm_q8[FORCE_N_FINGERS])
{
    pl.force_mN = 0;
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        int32_t d = pwm_q8[i];
        int32_t mag = d < 0 ? -d : d;
        int32_t s = pl.speed_um_s[i];
        int32_t thr = (int32_t)(s == 0 ? cal.pwm_breakaway : cal.pwm_running) << FORCE_PWM_Q;
        int32_t v_ss = 0;
        if (mag > thr) {
            int32_t eff = mag - ((int32_t)cal.pwm_running << FORCE_PWM_Q);
            v_ss = (int32_t)((int64_t)eff * 61 / 256);
            v_ss = d < 0 ? -v_ss : v_ss;
        }
        s += (int32_t)((int64_t)(v_ss - s) * (int32_t)TICK_US / TAU_US);
        if (v_ss == 0 && (s < 200 && s > -200)) {
            s = 0; // friction holds a slow finger
        }
        pl.speed_um_s[i] = s;
        int32_t nm = s * (int32_t)TICK_US / 1000 + pl.rem_nm[i];
        pl.travel_um[i] += nm / 1000;
        pl.rem_nm[i] = nm % 1000;
    }
    if (pl.obj_um > 0 && plant_width() <= pl.obj_um) {
        // Rigid object: the fingers stop on it; each presses with its stalled drive.
        int32_t over = pl.obj_um - plant_width();
        pl.travel_um[0] -= over / 2;
        pl.travel_um[1] -= over - over / 2;
        int32_t f = 0;
        for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
            if (pl.speed_um_s[i] > 0) {
                pl.speed_um_s[i] = 0;
            }
            f += force_calib_force_mN(&cal, pwm_q8[i] > 0 ? pwm_q8[i] : 0);
        }
        pl.force_mN = f / 2;
    }
    int32_t jaw = pl.speed_um_s[0] + pl.speed_um_s[1];
    jaw = jaw < 0 ? -jaw : jaw;
    pl.peak_speed = jaw > pl.peak_speed ? jaw : pl.peak_speed;
}

// Run n ticks; returns the tick (1-based) at which the state changed last, 0 if it did not.
static unsigned run(unsigned n, int32_t pwm_out[FORCE_N_FINGERS])
{
    unsigned changed = 0u;
    int32_t pwm[FORCE_N_FINGERS] = {0, 0};
    for (unsigned t = 1u; t <= n; t++) {
        pos_ctrl_in_t in = plant_in();
        if (pos_ctrl_step(&pc, &in, TICK_US, pwm)) {
            changed = t;
        }
        plant_step(pwm);
    }
    if (pwm_out != NULL) {
        pwm_out[0] = pwm[0];
        pwm_out[1] = pwm[1];
    }
    return changed;
}

static int setup(void **state)
{
    (void)state;
    cal = *force_calib_default();
    pos_ctrl_cfg_t cfg = pos_ctrl_default_cfg();
    pos_ctrl_init(&pc, &cfg, &cal);
    pl = (plant_t){.travel_um = {10000, 10000}, .scale_q16 = 65536}; // jaw 75 mm
    return 0;
}

static void test_closing_move_arrives_within_the_tolerance_and_holds(void **state)
{
    (void)state;
    assert_int_equal(pos_ctrl_move(&pc, 40000, 20000, 0), TFG_OK);
    assert_int_equal(pc.state, POS_MOVING);
    unsigned t = run(4000u, NULL);
    assert_int_equal(pc.state, POS_ARRIVED);
    assert_true(t > 0u && t < 3000u); // 35 mm at 20 mm/s: ~1.8 s plus settling
    assert_in_range(plant_width(), 40000 - 200, 40000 + 200);
    run(500u, NULL); // holds there
    assert_int_equal(pc.state, POS_ARRIVED);
    assert_in_range(plant_width(), 40000 - 200, 40000 + 200);
}

static void test_opening_move_arrives_too(void **state)
{
    (void)state;
    pl.travel_um[0] = pl.travel_um[1] = 35000; // jaw 25 mm
    assert_int_equal(pos_ctrl_move(&pc, 60000, 15000, 0), TFG_OK);
    run(5000u, NULL);
    assert_int_equal(pc.state, POS_ARRIVED);
    assert_in_range(plant_width(), 60000 - 200, 60000 + 200);
}

static void test_the_jaw_never_runs_much_faster_than_commanded(void **state)
{
    (void)state;
    assert_int_equal(pos_ctrl_move(&pc, 20000, 8000, 0), TFG_OK);
    unsigned steps = 0u;
    while (pc.state == POS_MOVING && steps < 20000u) {
        run(1u, NULL);
        assert_true(pc.ref_v_um_s >= -8000 && pc.ref_v_um_s <= 0); // reference: limited
        steps++;
    }
    assert_int_equal(pc.state, POS_ARRIVED);
    assert_true(steps > 6000u);                   // 55 mm at 8 mm/s is 6.9 s
    assert_true(pl.peak_speed <= 8000 * 11 / 10); // the fingers follow within 10 %
}

static void test_off_centre_fingers_end_centred(void **state)
{
    (void)state;
    pl.travel_um[0] = 4000;
    pl.travel_um[1] = 16000; // 12 mm apart in travel
    assert_int_equal(pos_ctrl_move(&pc, 50000, 20000, 0), TFG_OK);
    run(4000u, NULL);
    assert_int_equal(pc.state, POS_ARRIVED);
    int32_t imb = pl.travel_um[0] - pl.travel_um[1];
    assert_true(imb >= -400 && imb <= 400);
}

static void test_move_onto_an_object_reports_blocked_and_presses_at_most_the_ceiling(void **state)
{
    (void)state;
    pl.obj_um = 30000;
    pl.travel_um[0] = pl.travel_um[1] = 31500; // jaw 32 mm: 2 mm before the object
    assert_int_equal(pos_ctrl_move(&pc, 10000, 5000, 2000), TFG_ERR_LIMIT_SPEED);
    int32_t peak = 0;
    int32_t pwm[FORCE_N_FINGERS];
    unsigned touching = 0u;
    for (unsigned t = 0u; t < 12000u && pc.state == POS_MOVING; t++) {
        run(1u, pwm);
        touching = pl.force_mN > 0 ? touching + 1u : 0u;
        // From the tick of the impact on: no back-EMF allowance carries the speed into it.
        if (touching > 0u) {
            peak = pl.force_mN > peak ? pl.force_mN : peak;
        }
    }
    assert_true(peak > 0);
    assert_int_equal(pc.state, POS_BLOCKED);
    run(1000u, pwm); // the hold goes on at the ceiling, not harder
    assert_int_equal(pc.state, POS_BLOCKED);
    assert_in_range(plant_width(), 30000 - 100, 30000 + 100);
    assert_true(pl.force_mN <= 2000);
    assert_true(pl.force_mN >= 1500); // it does press: a hold, not a stop
    assert_true(peak <= 2000);
    assert_true(pwm[0] <= pos_ctrl_cap_q8(&pc) && pwm[1] <= pos_ctrl_cap_q8(&pc));
}

static void test_blocked_move_released_by_the_obstacle_arrives(void **state)
{
    (void)state;
    pl.obj_um = 30000;
    pl.travel_um[0] = pl.travel_um[1] = 31500; // jaw 32 mm
    assert_int_equal(pos_ctrl_move(&pc, 20000, 7000, 3000), TFG_ERR_LIMIT_SPEED);
    run(9000u, NULL);
    assert_int_equal(pc.state, POS_BLOCKED);
    pl.obj_um = 0; // the object is taken away: the hold creeps on to the target
    run(12000u, NULL);
    assert_int_equal(pc.state, POS_ARRIVED);
    assert_in_range(plant_width(), 20000 - 200, 20000 + 200);
}

static void test_a_low_ceiling_limits_the_speed(void **state)
{
    (void)state;
    // 2 N: 12 counts, 10 over the running friction, 61 um/s each, both fingers, 3/4: 915 um/s.
    assert_int_equal(pos_ctrl_move(&pc, 10000, 20000, 2000), TFG_ERR_LIMIT_SPEED);
    assert_int_equal(pc.speed_um_s, pos_ctrl_ceiling_speed_um_s(&pc));
    assert_in_range(pc.speed_um_s, 850, 950);
    assert_int_equal(pos_ctrl_move(&pc, 10000, 15000, 0), TFG_OK); // 45 N: ~20 mm/s allowed
    assert_int_equal(pc.speed_um_s, 15000);
    assert_int_equal(pos_ctrl_move(&pc, 10000, 25000, 45000), TFG_ERR_LIMIT_SPEED);
    assert_in_range(pc.speed_um_s, 19000, 22000);
}

static void test_blocked_lets_go_before_pressing_again(void **state)
{
    (void)state;
    pl.obj_um = 50000;
    pl.travel_um[0] = pl.travel_um[1] = 21500; // jaw 52 mm
    assert_int_equal(pos_ctrl_move(&pc, 20000, 5000, 2000), TFG_ERR_LIMIT_SPEED);
    int32_t pwm[FORCE_N_FINGERS];
    unsigned t = 0u;
    while (pc.state == POS_MOVING && t++ < 10000u) {
        run(1u, pwm);
    }
    assert_int_equal(pc.state, POS_BLOCKED);
    run(pc.cfg.relax_us / TICK_US - 1u, pwm);
    assert_int_equal(pwm[0], 0); // relaxing: no drive
    assert_int_equal(pwm[1], 0);
    run(200u, pwm);
    assert_true(pwm[0] > 0 && pwm[1] > 0); // pressing again, from below
    assert_true(pwm[0] <= pos_ctrl_cap_q8(&pc));
}

static void test_ceiling_above_the_table_or_45_N_is_clamped(void **state)
{
    (void)state;
    assert_int_equal(pos_ctrl_move(&pc, 30000, 0, 90000), TFG_ERR_LIMIT_FORCE);
    assert_true(pc.ceiling_mN <= FORCE_HARD_CEILING_mN);
    assert_int_equal(pc.ceiling_mN, force_calib_max_mN(&cal));
    assert_int_equal(pos_ctrl_move(&pc, 30000, 0, 0), TFG_OK); // 0 = 45 N (or the table top)
    assert_true(pc.ceiling_mN <= FORCE_HARD_CEILING_mN);
    assert_true(pos_ctrl_cap_q8(&pc) <= force_calib_pwm_q8(&cal, FORCE_HARD_CEILING_mN));
    // At stall against an object, no finger's PWM goes above the 45 N one.
    pl.obj_um = 50000;
    int32_t pwm[FORCE_N_FINGERS];
    run(4000u, pwm);
    assert_int_equal(pc.state, POS_BLOCKED);
    assert_true(pwm[0] <= force_calib_pwm_q8(&cal, FORCE_HARD_CEILING_mN));
    assert_true(pwm[1] <= force_calib_pwm_q8(&cal, FORCE_HARD_CEILING_mN));
}

static void test_bad_arguments_are_refused_and_limits_clamped(void **state)
{
    (void)state;
    assert_int_equal(pos_ctrl_move(&pc, 30000, -1, 0), TFG_ERR_GRASP_ARG);
    assert_int_equal(pos_ctrl_move(&pc, 30000, 0, -5), TFG_ERR_GRASP_ARG);
    assert_int_equal(pc.state, POS_IDLE); // refused: nothing started
    assert_int_equal(pos_ctrl_move(&pc, 200000, 0, 0), TFG_ERR_LIMIT_WIDTH);
    assert_int_equal(pc.target_um, pc.cfg.width_max_um);
    assert_int_equal(pos_ctrl_move(&pc, 0, 0, 0), TFG_ERR_LIMIT_WIDTH);
    assert_int_equal(pc.target_um, pc.cfg.width_min_um);
    assert_int_equal(pos_ctrl_move(&pc, 30000, 99000, 0), TFG_ERR_LIMIT_SPEED);
    int32_t v45 = pos_ctrl_ceiling_speed_um_s(&pc);
    assert_int_equal(pc.speed_um_s, v45 < pc.cfg.speed_max_um_s ? v45 : pc.cfg.speed_max_um_s);
    assert_int_equal(pos_ctrl_move(&pc, 30000, 0, 0), TFG_OK);
    assert_int_equal(pc.speed_um_s, pc.cfg.speed_default_um_s);
}

static void test_no_drive_while_idle_or_blind(void **state)
{
    (void)state;
    int32_t pwm[FORCE_N_FINGERS] = {7, 7};
    pos_ctrl_in_t in = plant_in();
    assert_false(pos_ctrl_step(&pc, &in, TICK_US, pwm));
    assert_int_equal(pwm[0], 0);
    assert_int_equal(pwm[1], 0);
    assert_int_equal(pos_ctrl_move(&pc, 20000, 0, 0), TFG_OK);
    in.valid = false;
    pwm[0] = pwm[1] = 7;
    assert_false(pos_ctrl_step(&pc, &in, TICK_US, pwm));
    assert_int_equal(pwm[0], 0);
    assert_int_equal(pwm[1], 0);
    pos_ctrl_halt(&pc);
    in.valid = true;
    assert_false(pos_ctrl_step(&pc, &in, TICK_US, pwm));
    assert_int_equal(pwm[0], 0);
    assert_int_equal(pc.state, POS_IDLE);
}

static void test_stop_here_brakes_and_settles_short_of_the_old_target(void **state)
{
    (void)state;
    assert_int_equal(pos_ctrl_move(&pc, 10000, 20000, 0), TFG_OK);
    run(1000u, NULL);
    int32_t w = plant_width();
    assert_true(w < 70000 && w > 30000);
    pos_ctrl_stop_here(&pc);
    run(2000u, NULL);
    assert_int_equal(pc.state, POS_ARRIVED);
    assert_true(plant_width() > 10000 + 5000);
    assert_in_range(plant_width(), w - 3000, w); // braked within ~1.3 mm of the reference
}

static void test_a_new_target_mid_move_continues_without_a_jump(void **state)
{
    (void)state;
    assert_int_equal(pos_ctrl_move(&pc, 10000, 20000, 0), TFG_OK);
    run(800u, NULL);
    int64_t ref = pc.ref_nm;
    int32_t v = pc.ref_v_um_s;
    assert_true(v < 0);
    assert_int_equal(pos_ctrl_move(&pc, 70000, 20000, 0), TFG_OK);
    int32_t pwm[FORCE_N_FINGERS];
    pos_ctrl_in_t in = plant_in();
    (void)pos_ctrl_step(&pc, &in, TICK_US, pwm);
    int64_t jump = pc.ref_nm - ref;
    assert_true(jump > -40000 && jump < 40000); // one ms at <= 20 mm/s: at most 20 um
    run(6000u, NULL);
    assert_int_equal(pc.state, POS_ARRIVED);
    assert_in_range(plant_width(), 70000 - 200, 70000 + 200);
}

static void test_a_cooler_winding_lowers_the_pressing_pwm(void **state)
{
    (void)state;
    pl.obj_um = 40000;
    pl.scale_q16 = 65536 * 9 / 10; // copper 25 K below the calibration: more current per PWM
    pl.travel_um[0] = pl.travel_um[1] = 26500; // jaw 42 mm
    assert_int_equal(pos_ctrl_move(&pc, 20000, 10000, 5000), TFG_ERR_LIMIT_SPEED);
    int32_t pwm[FORCE_N_FINGERS];
    run(5000u, pwm);
    assert_int_equal(pc.state, POS_BLOCKED);
    int32_t cap = (int32_t)((int64_t)pos_ctrl_cap_q8(&pc) * pl.scale_q16 / 65536);
    assert_true(pwm[0] <= cap && pwm[1] <= cap);
    assert_true(pwm[0] < pos_ctrl_cap_q8(&pc));
}

static void test_state_names(void **state)
{
    (void)state;
    assert_string_equal(pos_state_name(POS_BLOCKED), "BLOCKED");
    assert_string_equal(pos_state_name(POS_ARRIVED), "ARRIVED");
    assert_string_equal(pos_state_name(42u), "?");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_closing_move_arrives_within_the_tolerance_and_holds, setup),
        cmocka_unit_test_setup(test_opening_move_arrives_too, setup),
        cmocka_unit_test_setup(test_the_jaw_never_runs_much_faster_than_commanded, setup),
        cmocka_unit_test_setup(test_off_centre_fingers_end_centred, setup),
        cmocka_unit_test_setup(
            test_move_onto_an_object_reports_blocked_and_presses_at_most_the_ceiling, setup),
        cmocka_unit_test_setup(test_blocked_move_released_by_the_obstacle_arrives, setup),
        cmocka_unit_test_setup(test_a_low_ceiling_limits_the_speed, setup),
        cmocka_unit_test_setup(test_blocked_lets_go_before_pressing_again, setup),
        cmocka_unit_test_setup(test_ceiling_above_the_table_or_45_N_is_clamped, setup),
        cmocka_unit_test_setup(test_bad_arguments_are_refused_and_limits_clamped, setup),
        cmocka_unit_test_setup(test_no_drive_while_idle_or_blind, setup),
        cmocka_unit_test_setup(test_stop_here_brakes_and_settles_short_of_the_old_target, setup),
        cmocka_unit_test_setup(test_a_new_target_mid_move_continues_without_a_jump, setup),
        cmocka_unit_test_setup(test_a_cooler_winding_lowers_the_pressing_pwm, setup),
        cmocka_unit_test_setup(test_state_names, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
