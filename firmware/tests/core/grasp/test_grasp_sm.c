// SPDX-License-Identifier: Apache-2.0
// Grasp state machine: every transition, the watchdogs, clamps and the event queue.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "grasp/grasp_sm.h"

#define TICK_US 1000u

static grasp_sm_t sm;
static grasp_in_t in;
static force_ctrl_cmd_t cmd;
static grasp_cfg_t cfg;

// Tick with the present inputs, n times, time advancing by a tick each.
static void tick(unsigned n)
{
    for (unsigned i = 0u; i < n; i++) {
        in.now_us += TICK_US;
        grasp_step(&sm, &in, &cmd);
    }
}

static void fingers(int32_t width_um, int32_t speed_um_s, int32_t load_mN)
{
    in.width_um = width_um;
    int32_t travel = (95000 - width_um) / 2;
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        in.travel_um[i] = travel;
        in.speed_um_s[i] = speed_um_s;
        in.force_load_mN[i] = load_mN;
    }
    in.force_est_mN = load_mN;
}

static int setup(void **state)
{
    (void)state;
    cfg = grasp_default_cfg();
    in = (grasp_in_t){0};
    in.now_us = 1000000u;
    in.bus_running = true;
    in.fb_fresh = true;
    fingers(80000, 0, 0);
    grasp_init(&sm, &cfg, in.now_us);
    tick(1u); // good feedback: ready
    grasp_event_t ev;
    while (grasp_pop_event(&sm, &ev)) {
    }
    return 0;
}

static bool last_state_event(uint8_t from, uint8_t to, uint8_t why, grasp_event_t *out)
{
    grasp_event_t ev;
    bool found = false;
    while (grasp_pop_event(&sm, &ev)) {
        if (ev.type == GRASP_EV_STATE && ev.from == from && ev.to == to && ev.why == why) {
            found = true;
            if (out != NULL) {
                *out = ev;
            }
        }
    }
    return found;
}

// The controller's view as it would report back: the set-point follows the target.
static void ctrl_settled(void)
{
    in.setpoint_mN = cmd.force_mN;
    in.ctrl_limits = 0u;
}

// Close at cruise speed until the fingers press on something.
static void close_and_touch(int32_t force_mN)
{
    assert_int_equal(grasp_cmd_grasp(&sm, in.now_us, force_mN, 0, 0, 0), TFG_OK);
    fingers(60000, cfg.speed_default_um_s / 2, 0);
    tick(200u);                                      // cruising: no new peak for 100 ms
    fingers(59000, cfg.speed_default_um_s / 2, 400); // the load rises: touched
    tick(5u);
}

static void hold(int32_t force_mN)
{
    close_and_touch(force_mN);
    assert_int_equal(sm.state, GRASP_CONTACT);
    fingers(59000, 0, force_mN);
    tick(cfg.contact_relax_us / TICK_US + 1u);
    ctrl_settled();
    tick(cfg.settle_time_us / TICK_US + 2u);
    assert_int_equal(sm.state, GRASP_HOLDING);
}

static void test_commands_are_refused_before_the_servos_ever_ran(void **state)
{
    (void)state;
    grasp_init(&sm, &cfg, 0u);
    in.fb_fresh = false;
    tick(3u);
    assert_int_equal(grasp_cmd_grasp(&sm, in.now_us, 5000, 0, 0, 0), TFG_ERR_GRASP_NOT_READY);
    assert_int_equal(sm.state, GRASP_IDLE); // no FAULT before ever running
    in.fb_fresh = true;
    tick(1u);
    assert_int_equal(grasp_cmd_grasp(&sm, in.now_us, 5000, 0, 0, 0), TFG_OK);
}

static void test_grasp_starts_closing_with_a_stamped_event(void **state)
{
    (void)state;
    uint32_t t = in.now_us + 123u;
    assert_int_equal(grasp_cmd_grasp(&sm, t, 5000, 0, 0, 0), TFG_OK);
    grasp_event_t ev;
    assert_true(last_state_event(GRASP_IDLE, GRASP_CLOSING, GRASP_WHY_COMMAND, &ev));
    assert_int_equal(ev.t_us, t);
    tick(1u);
    assert_int_equal(cmd.mode, FORCE_CTRL_MOVE);
    assert_int_equal(cmd.width_um, cfg.width_min_um);
    assert_int_equal(cmd.cap_mN, cfg.approach_force_mN); // low force on the way
}

static void test_accelerating_is_not_contact(void **state)
{
    (void)state;
    (void)grasp_cmd_grasp(&sm, in.now_us, 5000, 0, 0, 0);
    for (int32_t v = 200; v < 2000; v += 20) { // speed still rising, motor pressing hard
        fingers(70000, v, 900);
        tick(3u);
    }
    assert_int_equal(sm.state, GRASP_CLOSING);
}

static void test_pressing_while_cruising_is_contact(void **state)
{
    (void)state;
    close_and_touch(5000);
    assert_true(last_state_event(GRASP_CLOSING, GRASP_CONTACT, GRASP_WHY_STALL, NULL));
}

static void test_slowing_down_while_pressing_is_contact(void **state)
{
    (void)state;
    (void)grasp_cmd_grasp(&sm, in.now_us, 5000, 0, 0, 0);
    fingers(70000, 2000, 0);
    tick(20u); // top speed just reached: not cruising yet
    fingers(69000, 1200, 400);
    tick(5u);
    assert_int_equal(sm.state, GRASP_CONTACT);
}

static void test_a_finger_blocked_from_the_start_is_contact(void **state)
{
    (void)state;
    (void)grasp_cmd_grasp(&sm, in.now_us, 5000, 0, 0, 0);
    fingers(40000, 0, 600);
    tick(cfg.start_grace_us / TICK_US - 10u);
    assert_int_equal(sm.state, GRASP_CLOSING);
    tick(20u);
    assert_int_equal(sm.state, GRASP_CONTACT);
}

static void test_tactile_onset_is_contact_at_once(void **state)
{
    (void)state;
    (void)grasp_cmd_grasp(&sm, in.now_us, 5000, 0, 0, 0);
    fingers(70000, 1000, 0);
    tick(5u);
    in.tactile_contact = true;
    tick(1u);
    in.tactile_contact = false;
    assert_true(last_state_event(GRASP_CLOSING, GRASP_CONTACT, GRASP_WHY_TACTILE, NULL));
}

static void test_closing_to_the_minimum_width_is_no_part(void **state)
{
    (void)state;
    (void)grasp_cmd_grasp(&sm, in.now_us, 5000, 0, 0, 0);
    fingers(cfg.width_min_um + cfg.width_tol_um, 0, 0);
    tick(1u);
    assert_true(last_state_event(GRASP_CLOSING, GRASP_NO_PART, GRASP_WHY_MIN_WIDTH, NULL));
    tick(1u);
    assert_int_equal(cmd.mode, FORCE_CTRL_OFF);
}

static void test_contact_on_a_small_target_relaxes_then_ramps_then_holds(void **state)
{
    (void)state;
    close_and_touch(1500);
    fingers(59000, 0, 600);
    tick(1u);
    assert_int_equal(cmd.mode, FORCE_CTRL_SQUEEZE);
    assert_int_equal(cmd.force_mN, 0); // relax: the impact's excess bleeds off
    tick(cfg.contact_relax_us / TICK_US);
    assert_int_equal(cmd.force_mN, 1500);
    in.setpoint_mN = 1000; // still ramping
    in.ctrl_limits = FORCE_LIM_SLEW;
    tick(100u);
    assert_int_equal(sm.state, GRASP_CONTACT);
    ctrl_settled();
    tick(cfg.settle_time_us / TICK_US + 2u);
    assert_true(last_state_event(GRASP_CONTACT, GRASP_HOLDING, GRASP_WHY_SETTLED, NULL));
}

static void test_contact_boosts_a_large_target_and_holds_only_once_still(void **state)
{
    (void)state;
    close_and_touch(5000);
    fingers(59000, 0, 600);
    tick(1u);
    assert_int_equal(cmd.force_mN, 5000); // no relax: the boost presses from below
    assert_true(cmd.boost);
    ctrl_settled();
    in.ctrl_limits = FORCE_LIM_BOOST; // the controller is still boosting
    tick(cfg.settle_time_us / TICK_US + 2u);
    assert_int_equal(sm.state, GRASP_CONTACT);
    in.ctrl_limits = 0u;
    // One speed step of creep (0.2 mm/s) is ~0.4 N of damping still short of the target.
    fingers(59000, 204, 4600);
    tick(cfg.settle_time_us / TICK_US + 2u);
    assert_int_equal(sm.state, GRASP_CONTACT);
    fingers(59000, 0, 5000);
    tick(cfg.settle_time_us / TICK_US + 2u);
    assert_true(last_state_event(GRASP_CONTACT, GRASP_HOLDING, GRASP_WHY_SETTLED, NULL));
}

static void test_closing_slows_down_near_the_width_hint(void **state)
{
    (void)state;
    (void)grasp_cmd_grasp(&sm, in.now_us, 5000, 0, 20000, 30000);
    fingers(80000, 0, 0);
    tick(1u);
    assert_int_equal(cmd.speed_um_s, 20000);
    assert_int_equal(cmd.cap_mN, 5000); // far from the object: room to accelerate
    fingers(35000, 0, 0);
    tick(1u);
    assert_true(cmd.speed_um_s < 20000 && cmd.speed_um_s > cfg.approach_speed_um_s);
    fingers(30500, 0, 0);
    tick(1u);
    assert_in_range(cmd.speed_um_s, cfg.approach_speed_um_s, cfg.approach_speed_um_s + 2000);
    assert_int_equal(cmd.cap_mN, cfg.approach_force_mN);
}

static void test_finger_motion_while_holding_is_slip_then_quiet_holds_again(void **state)
{
    (void)state;
    hold(5000);
    in.travel_um[0] += 2000; // object shifted 1.5 mm+ toward finger 2
    in.travel_um[1] -= 2000;
    in.speed_um_s[0] = 800;
    tick(1u);
    assert_true(last_state_event(GRASP_HOLDING, GRASP_SLIP, GRASP_WHY_MOTION, NULL));
    in.speed_um_s[0] = 0;
    tick(cfg.slip_quiet_us / TICK_US + 2u);
    assert_true(last_state_event(GRASP_SLIP, GRASP_HOLDING, GRASP_WHY_QUIET, NULL));
}

static void test_tactile_slip_while_holding_is_slip(void **state)
{
    (void)state;
    hold(5000);
    in.tactile_slip = true;
    tick(1u);
    in.tactile_slip = false;
    assert_true(last_state_event(GRASP_HOLDING, GRASP_SLIP, GRASP_WHY_TACTILE, NULL));
}

static void test_a_sudden_width_drop_after_holding_is_part_lost(void **state)
{
    (void)state;
    hold(5000);
    fingers(59000 - cfg.part_lost_um - 100, 3000, 0);
    tick(1u);
    assert_int_equal(sm.state, GRASP_PART_LOST);
    tick(1u);
    assert_int_equal(cmd.mode, FORCE_CTRL_SQUEEZE); // keeps its force: never dropped silently
}

static void test_slow_creep_of_a_soft_object_is_not_part_lost(void **state)
{
    (void)state;
    hold(3000);
    for (int32_t w = 59000; w > 59000 - 2 * cfg.part_lost_um; w -= 10) {
        fingers(w, 100, 3000); // 0.1 mm/s: at rest by the speed reading
        tick(10u);
    }
    assert_int_equal(sm.state, GRASP_HOLDING);
}

static void test_closing_to_the_minimum_width_while_holding_is_part_lost(void **state)
{
    (void)state;
    hold(5000);
    fingers(cfg.width_min_um, 0, 0);
    tick(1u);
    assert_true(last_state_event(GRASP_HOLDING, GRASP_PART_LOST, GRASP_WHY_MIN_WIDTH, NULL));
}

static void test_release_ramps_down_then_opens_then_idles(void **state)
{
    (void)state;
    hold(5000);
    assert_int_equal(grasp_cmd_release(&sm, in.now_us, 70000, 0), TFG_OK);
    tick(1u);
    assert_int_equal(sm.state, GRASP_RELEASING);
    assert_int_equal(cmd.mode, FORCE_CTRL_SQUEEZE);
    assert_int_equal(cmd.force_mN, 0);
    in.setpoint_mN = 0;
    tick(1u);
    assert_true(last_state_event(GRASP_RELEASING, GRASP_OPENING, GRASP_WHY_RELEASED, NULL));
    tick(1u);
    assert_int_equal(cmd.mode, FORCE_CTRL_MOVE);
    assert_int_equal(cmd.width_um, 70000);
    // Nothing is touched while opening: the default speed is the fastest there is.
    assert_int_equal(cmd.speed_um_s, cfg.speed_max_um_s);
    fingers(70000, 0, 0);
    tick(1u);
    assert_true(last_state_event(GRASP_OPENING, GRASP_IDLE, GRASP_WHY_ARRIVED, NULL));
}

static void test_opening_that_stalls_short_of_the_target_ends_blocked(void **state)
{
    (void)state;
    assert_int_equal(grasp_cmd_release(&sm, in.now_us, 90000, 0), TFG_OK);
    fingers(85000, 0, 0);
    tick((cfg.start_grace_us + cfg.open_blocked_us) / TICK_US + 2u);
    assert_true(last_state_event(GRASP_OPENING, GRASP_IDLE, GRASP_WHY_BLOCKED, NULL));
}

static void test_bus_fault_while_holding_keeps_the_force_frozen_then_resumes(void **state)
{
    (void)state;
    hold(5000);
    in.bus_running = false;
    tick(1u);
    grasp_event_t ev;
    assert_true(last_state_event(GRASP_HOLDING, GRASP_FAULT, GRASP_WHY_FAULT, &ev));
    assert_int_equal(ev.code, TFG_ERR_GRIP_FEEDBACK);
    assert_int_equal(cmd.mode, FORCE_CTRL_SQUEEZE);
    assert_true(cmd.freeze_up);
    assert_int_equal(grasp_cmd_grasp(&sm, in.now_us, 9000, 0, 0, 0), TFG_ERR_GRASP_STATE);
    in.bus_running = true;
    tick(cfg.fault_clear_us / TICK_US - 5u);
    assert_int_equal(sm.state, GRASP_FAULT);
    tick(10u);
    assert_true(last_state_event(GRASP_FAULT, GRASP_HOLDING, GRASP_WHY_RECOVERED, NULL));
    assert_false(cmd.freeze_up);
}

static void test_servo_alert_while_closing_stops_and_ends_idle(void **state)
{
    (void)state;
    (void)grasp_cmd_grasp(&sm, in.now_us, 5000, 0, 0, 0);
    tick(5u);
    in.hw_error = 0x20u; // overload
    tick(1u);
    grasp_event_t ev;
    assert_true(last_state_event(GRASP_CLOSING, GRASP_FAULT, GRASP_WHY_FAULT, &ev));
    assert_int_equal(ev.code, TFG_ERR_DEV_ALERT);
    assert_int_equal(cmd.mode, FORCE_CTRL_OFF);
    in.hw_error = 0u;
    tick(cfg.fault_clear_us / TICK_US + 2u);
    assert_int_equal(sm.state, GRASP_IDLE); // a move is not resumed unattended
}

static void test_stale_feedback_is_a_fault_and_stop_or_release_still_work(void **state)
{
    (void)state;
    hold(5000);
    in.fb_fresh = false;
    tick(1u);
    assert_int_equal(sm.state, GRASP_FAULT);
    assert_int_equal(grasp_cmd_release(&sm, in.now_us, 0, 0), TFG_OK);
    tick(1u);
    assert_int_equal(cmd.mode, FORCE_CTRL_SQUEEZE);
    assert_int_equal(cmd.force_mN, 0); // letting go is always allowed
    assert_int_equal(grasp_cmd_stop(&sm, in.now_us), TFG_OK);
    tick(1u);
    assert_int_equal(cmd.mode, FORCE_CTRL_OFF);
    in.fb_fresh = true;
    tick(cfg.fault_clear_us / TICK_US + 2u);
    assert_int_equal(sm.state, GRASP_IDLE);
}

static void test_host_silence_freezes_the_held_force_and_reports(void **state)
{
    (void)state;
    hold(5000);
    grasp_host_alive(&sm, in.now_us);
    tick(cfg.host_timeout_us / TICK_US + 2u);
    grasp_event_t ev;
    bool timeout = false;
    while (grasp_pop_event(&sm, &ev)) {
        timeout =
            timeout || (ev.type == GRASP_EV_HOST_TIMEOUT && ev.code == TFG_ERR_GRIP_HOST_TIMEOUT);
    }
    assert_true(timeout);
    assert_int_equal(sm.state, GRASP_HOLDING);
    assert_int_equal(cmd.mode, FORCE_CTRL_SQUEEZE); // never zero ...
    assert_int_equal(cmd.force_mN, 5000);
    assert_true(cmd.freeze_up); // ... never more
    grasp_host_alive(&sm, in.now_us);
    assert_true(grasp_pop_event(&sm, &ev));
    assert_int_equal(ev.type, GRASP_EV_HOST_BACK);
    tick(1u);
    assert_true(cmd.freeze_up); // still frozen until the host commands again
    assert_int_equal(grasp_cmd_set_force(&sm, in.now_us, 6000), TFG_OK);
    tick(1u);
    assert_false(cmd.freeze_up);
    assert_int_equal(cmd.force_mN, 6000);
}

static void test_host_silence_while_closing_stops_the_motion(void **state)
{
    (void)state;
    (void)grasp_cmd_grasp(&sm, in.now_us, 5000, 0, 0, 0);
    fingers(70000, 2000, 0);
    tick(cfg.host_timeout_us / TICK_US + 2u);
    assert_true(last_state_event(GRASP_CLOSING, GRASP_IDLE, GRASP_WHY_HOST, NULL));
    assert_int_equal(cmd.mode, FORCE_CTRL_OFF);
}

static void test_host_watchdog_is_off_with_zero_timeout(void **state)
{
    (void)state;
    cfg.host_timeout_us = 0u;
    grasp_init(&sm, &cfg, in.now_us);
    tick(1u);
    hold(5000);
    tick(5000u);
    assert_false(sm.host_lost);
    assert_false(cmd.freeze_up);
}

static void test_requests_outside_the_limits_are_clamped_and_reported(void **state)
{
    (void)state;
    assert_int_equal(grasp_cmd_grasp(&sm, in.now_us, 60000, 0, 0, 0), TFG_ERR_LIMIT_FORCE);
    assert_int_equal(sm.target_mN, FORCE_HARD_CEILING_mN);
    assert_int_equal(grasp_cmd_grasp(&sm, in.now_us, 20000, 10000, 0, 0), TFG_ERR_LIMIT_FORCE);
    assert_int_equal(sm.target_mN, 10000);
    assert_int_equal(grasp_cmd_grasp(&sm, in.now_us, 100, 0, 0, 0), TFG_ERR_LIMIT_FORCE_FLOOR);
    assert_int_equal(sm.target_mN, FORCE_MIN_mN);
    assert_int_equal(grasp_cmd_grasp(&sm, in.now_us, 5000, 90000, 0, 0), TFG_ERR_LIMIT_FORCE);
    assert_int_equal(sm.ceiling_mN, FORCE_HARD_CEILING_mN);
    assert_int_equal(grasp_cmd_grasp(&sm, in.now_us, 5000, 0, 999999, 0), TFG_ERR_LIMIT_SPEED);
    assert_int_equal(sm.speed_um_s, cfg.speed_max_um_s);
    assert_int_equal(grasp_cmd_grasp(&sm, in.now_us, 5000, 0, 0, 200000), TFG_ERR_LIMIT_WIDTH);
    assert_int_equal(grasp_cmd_grasp(&sm, in.now_us, 5000, 0, -1, 0), TFG_ERR_GRASP_ARG);
    grasp_event_t ev;
    unsigned limits = 0u, refused = 0u;
    while (grasp_pop_event(&sm, &ev)) {
        limits += ev.type == GRASP_EV_LIMIT;
        refused += ev.type == GRASP_EV_REFUSED;
    }
    assert_int_equal(limits, 6u);
    assert_int_equal(refused, 1u);
    hold(5000);
    assert_int_equal(grasp_cmd_set_force(&sm, in.now_us, 99000), TFG_ERR_LIMIT_FORCE);
    assert_int_equal(sm.target_mN, FORCE_HARD_CEILING_mN);
}

static void test_set_force_is_refused_when_nothing_is_held(void **state)
{
    (void)state;
    assert_int_equal(grasp_cmd_set_force(&sm, in.now_us, 5000), TFG_ERR_GRASP_STATE);
}

static void test_calibration_drive_only_from_idle_and_clamped(void **state)
{
    (void)state;
    const int16_t pwm[2] = {400, -20};
    assert_int_equal(grasp_cmd_calib_drive(&sm, in.now_us, pwm), TFG_ERR_LIMIT_PWM);
    tick(1u);
    assert_int_equal(sm.state, GRASP_CALIBRATING);
    assert_int_equal(cmd.mode, FORCE_CTRL_RAW);
    assert_int_equal(cmd.raw_pwm[0], FORCE_PWM_ABS_MAX);
    assert_int_equal(cmd.raw_pwm[1], -20);
    (void)grasp_cmd_stop(&sm, in.now_us);
    hold(5000);
    assert_int_equal(grasp_cmd_calib_drive(&sm, in.now_us, pwm), TFG_ERR_GRASP_STATE);
}

static void test_controller_limits_are_reported_once_per_onset(void **state)
{
    (void)state;
    in.ctrl_limits = FORCE_LIM_CEILING | FORCE_LIM_PWM;
    tick(5u);
    grasp_event_t ev;
    unsigned n = 0u;
    while (grasp_pop_event(&sm, &ev)) {
        n += ev.type == GRASP_EV_LIMIT;
    }
    assert_int_equal(n, 2u);
}

static void test_full_event_queue_keeps_the_newest(void **state)
{
    (void)state;
    for (int32_t i = 0; i < 40; i++) {
        grasp_event(&sm, (uint32_t)i, GRASP_EV_LIMIT, 0u, 0u, i);
    }
    assert_int_equal(sm.ev_dropped, 8u);
    grasp_event_t ev;
    assert_true(grasp_pop_event(&sm, &ev));
    assert_int_equal(ev.value, 8);
    int32_t last = 0;
    while (grasp_pop_event(&sm, &ev)) {
        last = ev.value;
    }
    assert_int_equal(last, 39);
}

static void test_state_names(void **state)
{
    (void)state;
    assert_string_equal(grasp_state_name(GRASP_HOLDING), "HOLDING");
    assert_string_equal(grasp_state_name(GRASP_CALIBRATING), "CALIBRATING");
    assert_string_equal(grasp_state_name(200u), "?");
}

#define T(fn) cmocka_unit_test_setup(fn, setup)

int main(void)
{
    const struct CMUnitTest tests[] = {
        T(test_commands_are_refused_before_the_servos_ever_ran),
        T(test_grasp_starts_closing_with_a_stamped_event),
        T(test_accelerating_is_not_contact),
        T(test_pressing_while_cruising_is_contact),
        T(test_slowing_down_while_pressing_is_contact),
        T(test_a_finger_blocked_from_the_start_is_contact),
        T(test_tactile_onset_is_contact_at_once),
        T(test_closing_to_the_minimum_width_is_no_part),
        T(test_contact_on_a_small_target_relaxes_then_ramps_then_holds),
        T(test_contact_boosts_a_large_target_and_holds_only_once_still),
        T(test_closing_slows_down_near_the_width_hint),
        T(test_finger_motion_while_holding_is_slip_then_quiet_holds_again),
        T(test_tactile_slip_while_holding_is_slip),
        T(test_a_sudden_width_drop_after_holding_is_part_lost),
        T(test_slow_creep_of_a_soft_object_is_not_part_lost),
        T(test_closing_to_the_minimum_width_while_holding_is_part_lost),
        T(test_release_ramps_down_then_opens_then_idles),
        T(test_opening_that_stalls_short_of_the_target_ends_blocked),
        T(test_bus_fault_while_holding_keeps_the_force_frozen_then_resumes),
        T(test_servo_alert_while_closing_stops_and_ends_idle),
        T(test_stale_feedback_is_a_fault_and_stop_or_release_still_work),
        T(test_host_silence_freezes_the_held_force_and_reports),
        T(test_host_silence_while_closing_stops_the_motion),
        T(test_host_watchdog_is_off_with_zero_timeout),
        T(test_requests_outside_the_limits_are_clamped_and_reported),
        T(test_set_force_is_refused_when_nothing_is_held),
        T(test_calibration_drive_only_from_idle_and_clamped),
        T(test_controller_limits_are_reported_once_per_onset),
        T(test_full_event_queue_keeps_the_newest),
        T(test_state_names),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
