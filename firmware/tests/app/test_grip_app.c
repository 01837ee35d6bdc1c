// SPDX-License-Identifier: Apache-2.0
// The grip application against a fake bus app and a fake flash: calibration load,
// store and refusal, tick scheduling, and the ceiling end to end.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "bus_app.h"
#include "grip_app.h"
#include "hal_nvm.h"

// ---- fake bus app -------------------------------------------------------------------
static bus_feedback_t fake_fb[BUS_APP_N_SERVOS];
static bus_stats_t fake_stats;
static bus_app_state_t fake_state = BUS_APP_RUNNING;
static int16_t fake_goal[BUS_APP_N_SERVOS];
static unsigned fake_goal_writes;

void bus_app_set_goal_pwm(const int16_t pwm[BUS_APP_N_SERVOS])
{
    fake_goal[0] = pwm[0];
    fake_goal[1] = pwm[1];
    fake_goal_writes++;
}

bus_app_state_t bus_app_state(void)
{
    return fake_state;
}

bool bus_app_feedback(uint8_t i, bus_feedback_t *out)
{
    if (i >= BUS_APP_N_SERVOS) {
        return false;
    }
    *out = fake_fb[i];
    return true;
}

void bus_app_stats(bus_stats_t *out)
{
    *out = fake_stats;
}

// ---- fake flash ---------------------------------------------------------------------
static uint8_t flash[1024];
static bool flash_fail_write;

uint32_t hal_nvm_size(void)
{
    return sizeof flash;
}

bool hal_nvm_read(uint32_t offset, uint8_t *buf, uint32_t n)
{
    if (offset + n > sizeof flash) {
        return false;
    }
    memcpy(buf, &flash[offset], n);
    return true;
}

bool hal_nvm_erase(void)
{
    memset(flash, 0xFF, sizeof flash);
    return true;
}

bool hal_nvm_write(uint32_t offset, const uint8_t *buf, uint32_t n)
{
    if (flash_fail_write || offset + n > sizeof flash) {
        return false;
    }
    for (uint32_t i = 0u; i < n; i++) {
        flash[offset + i] &= buf[i];
    }
    return true;
}

// ---- helpers ------------------------------------------------------------------------
static uint32_t now;
static uint8_t rec[FORCE_CALIB_REC_BYTES];

// One bus cycle: feedback at travel_counts from open, at rest, then a grip tick.
static void cycle(int32_t travel_counts)
{
    now += 1000u;
    const force_calib_t *def = force_calib_default();
    for (unsigned i = 0u; i < BUS_APP_N_SERVOS; i++) {
        fake_fb[i].valid = true;
        fake_fb[i].t_us = now;
        fake_fb[i].present_position = def->pos_open_counts[i] + travel_counts;
        fake_fb[i].present_velocity = 0;
        fake_fb[i].present_pwm = fake_goal[i];
        fake_fb[i].present_load = (int16_t)(fake_goal[i] * 1000 / 885);
        fake_fb[i].present_temp_C = 25u;
    }
    fake_stats.cycles++;
    fake_stats.cycles_ok++;
    grip_app_step(now);
}

static int setup(void **state)
{
    (void)state;
    memset(flash, 0xFF, sizeof flash);
    flash_fail_write = false;
    fake_state = BUS_APP_RUNNING;
    memset(fake_fb, 0, sizeof fake_fb);
    memset(&fake_stats, 0, sizeof fake_stats);
    memset(fake_goal, 0, sizeof fake_goal);
    fake_goal_writes = 0u;
    now = 0u;
    return 0;
}

static force_calib_t unit_table(uint32_t unit, uint32_t id)
{
    force_calib_t c = *force_calib_default();
    c.unit_id = unit;
    c.calib_id = id;
    return c;
}

static bool pop_calib_event(uint16_t *code)
{
    grasp_event_t ev;
    bool found = false;
    while (grip_app_pop_event(&ev)) {
        if (ev.type == GRASP_EV_CALIB) {
            *code = ev.code;
            found = true;
        }
    }
    return found;
}

static void test_boot_with_empty_flash_uses_the_default_and_says_why(void **state)
{
    (void)state;
    grip_app_init(now, 1000u);
    grip_status_t st;
    grip_app_status(&st);
    assert_int_equal(st.calib_source, GRIP_CALIB_DEFAULT);
    assert_int_equal(st.calib_err, TFG_ERR_CAL_MISSING);
    uint16_t code = 0u;
    assert_true(pop_calib_event(&code));
    assert_int_equal(code, TFG_ERR_CAL_MISSING);
}

static void test_boot_loads_a_stored_calibration(void **state)
{
    (void)state;
    force_calib_t c = unit_table(77u, 1234u);
    (void)force_calib_encode(&c, flash);
    grip_app_init(now, 1000u);
    grip_status_t st;
    grip_app_status(&st);
    assert_int_equal(st.calib_source, GRIP_CALIB_STORED);
    assert_int_equal(st.unit_id, 77u);
    assert_int_equal(st.calib_id, 1234u);
    assert_int_equal(st.calib_err, TFG_OK);
}

static void test_boot_with_a_corrupt_or_invalid_record_falls_back(void **state)
{
    (void)state;
    force_calib_t c = unit_table(77u, 1u);
    (void)force_calib_encode(&c, flash);
    flash[40] ^= 0x10u;
    grip_app_init(now, 1000u);
    grip_status_t st;
    grip_app_status(&st);
    assert_int_equal(st.calib_source, GRIP_CALIB_DEFAULT);
    assert_int_equal(st.calib_err, TFG_ERR_CAL_CORRUPT);
    // Intact framing, impossible content.
    memset(flash, 0xFF, sizeof flash);
    c.pts[3].force_mN = c.pts[2].force_mN;
    (void)force_calib_encode(&c, flash);
    grip_app_init(now, 1000u);
    grip_app_status(&st);
    assert_int_equal(st.calib_source, GRIP_CALIB_DEFAULT);
    assert_int_equal(st.calib_err, TFG_ERR_CAL_NOT_MONOTONE);
}

static void test_put_stores_then_the_next_boot_loads_it(void **state)
{
    (void)state;
    grip_app_init(now, 1000u);
    force_calib_t c = unit_table(5u, 99u);
    uint32_t n = force_calib_encode(&c, rec);
    assert_int_equal(grip_app_calib_put(rec, n), TFG_OK);
    grip_status_t st;
    grip_app_status(&st);
    assert_int_equal(st.calib_source, GRIP_CALIB_HOST);
    assert_memory_equal(flash, rec, n);
    grip_app_init(now, 1000u);
    grip_app_status(&st);
    assert_int_equal(st.calib_source, GRIP_CALIB_STORED);
    assert_int_equal(st.calib_id, 99u);
}

static void test_put_refuses_bad_records_and_keeps_what_was_there(void **state)
{
    (void)state;
    force_calib_t c = unit_table(5u, 1u);
    (void)force_calib_encode(&c, flash);
    grip_app_init(now, 1000u);
    uint8_t before[FORCE_CALIB_REC_BYTES];
    memcpy(before, flash, sizeof before);

    force_calib_t other = unit_table(6u, 2u);
    uint32_t n = force_calib_encode(&other, rec);
    assert_int_equal(grip_app_calib_put(rec, n), TFG_ERR_CAL_UNIT);

    force_calib_t lying = unit_table(5u, 3u); // "45 N at 90 % PWM"
    lying.n_points = 2u;
    lying.pts[0] = (force_calib_point_t){10u, 0u, 500};
    lying.pts[1] = (force_calib_point_t){800u, 0u, 45000};
    n = force_calib_encode(&lying, rec);
    assert_int_equal(grip_app_calib_put(rec, n), TFG_ERR_CAL_RANGE);

    n = force_calib_encode(&c, rec);
    assert_int_equal(grip_app_calib_put(rec, n - 1u), TFG_ERR_CAL_CORRUPT);

    uint16_t code = 0u;
    assert_true(pop_calib_event(&code));
    assert_int_equal(code, TFG_ERR_CAL_CORRUPT);
    assert_memory_equal(flash, before, sizeof before);
    grip_status_t st;
    grip_app_status(&st);
    assert_int_equal(st.calib_id, 1u);
}

static void test_put_that_cannot_be_stored_is_not_activated(void **state)
{
    (void)state;
    grip_app_init(now, 1000u);
    flash_fail_write = true;
    force_calib_t c = unit_table(5u, 42u);
    uint32_t n = force_calib_encode(&c, rec);
    assert_int_equal(grip_app_calib_put(rec, n), TFG_ERR_NVM_IO);
    grip_status_t st;
    grip_app_status(&st);
    assert_int_equal(st.calib_source, GRIP_CALIB_DEFAULT);
    assert_int_equal(st.calib_id, 0u);
}

static void hold_at_10mm(int32_t force_mN)
{
    grip_app_init(now, 1000u);
    cycle(3000);
    assert_int_equal(grip_app_grasp(now, force_mN, 0, 0, 0),
                     force_mN > 45000 ? TFG_ERR_LIMIT_FORCE : TFG_OK);
    for (unsigned i = 0u; i < 3000u; i++) {
        cycle(3000); // blocked from the start: contact, relax, ramp, hold
        grip_app_host_alive(now);
    }
}

static void test_calibration_is_refused_while_squeezing(void **state)
{
    (void)state;
    hold_at_10mm(5000);
    grip_status_t st;
    grip_app_status(&st);
    assert_int_equal(st.state, GRASP_HOLDING);
    force_calib_t c = unit_table(5u, 42u);
    uint32_t n = force_calib_encode(&c, rec);
    assert_int_equal(grip_app_calib_put(rec, n), TFG_ERR_GRASP_STATE);
    assert_int_equal(grip_app_calib_erase(), TFG_ERR_GRASP_STATE);
}

static void test_an_excessive_grasp_never_leaves_more_than_the_45_N_pwm(void **state)
{
    (void)state;
    hold_at_10mm(200000);
    grip_status_t st;
    grip_app_status(&st);
    assert_int_equal(st.state, GRASP_HOLDING);
    assert_int_equal(st.setpoint_mN, 45000);
    // Not measured on this unit (the built-in table): the strongest build's 45 N PWM.
    assert_true(fake_goal[0] <= FORCE_PWM_45N_UNCALIBRATED &&
                fake_goal[1] <= FORCE_PWM_45N_UNCALIBRATED);
    assert_true(fake_goal[0] >= FORCE_PWM_45N_UNCALIBRATED - 1);
}

static void test_release_in_position_mode_ends_the_move_and_opens(void **state)
{
    (void)state;
    grip_app_init(now, 1000u);
    cycle(3000);
    assert_int_equal(grip_app_set_mode(now, GRIP_MODE_POSITION), TFG_OK);
    assert_int_equal(grip_app_move_to(now, 10000, 800, 2000), TFG_OK);
    for (unsigned i = 0u; i < 50u; i++) {
        cycle(3000);
        grip_app_host_alive(now);
    }
    // Letting go is never refused: back in force mode, releasing, then opening.
    assert_int_equal(grip_app_release(now, 0, 0), TFG_OK);
    grip_pos_status_t ps;
    grip_app_pos_status(&ps);
    assert_int_equal(ps.mode, GRIP_MODE_FORCE);
    cycle(3000);
    cycle(3000);
    grip_status_t st;
    grip_app_status(&st);
    assert_true(st.state == GRASP_RELEASING || st.state == GRASP_OPENING);
    assert_true(fake_goal[0] <= 0 && fake_goal[1] <= 0); // nothing closes any more
}

static void test_ticks_follow_bus_cycles_with_a_fallback(void **state)
{
    (void)state;
    grip_app_init(now, 1000u);
    cycle(3000);
    unsigned writes = fake_goal_writes;
    grip_app_step(now + 100u); // no new cycle: nothing to do
    assert_int_equal(fake_goal_writes, writes);
    assert_int_equal(grip_app_next_wakeup_us(), now + 10000u);
    uint32_t ticks = grip_app_ticks();
    grip_app_step(now + 10000u); // the bus went quiet: the fallback tick runs
    assert_int_equal(fake_goal_writes, writes + 1u);
    assert_int_equal(grip_app_ticks(), ticks + 1u);
    grip_status_t st;
    grip_app_status(&st);
    assert_int_equal(st.ticks, grip_app_ticks()); // the cheap accessor and the status agree
}

static void test_stale_feedback_turns_into_a_fault(void **state)
{
    (void)state;
    hold_at_10mm(5000);
    now += 20000u; // feedback stops; the fallback ticks see it age
    grip_app_step(now);
    grip_status_t st;
    grip_app_status(&st);
    assert_int_equal(st.state, GRASP_FAULT);
    assert_true(st.flags & GRIP_FLAG_FROZEN);
    assert_true(fake_goal[0] > 0); // still squeezing with what it had
}

static bool pop_move_event(uint16_t *code)
{
    grasp_event_t ev;
    bool found = false;
    while (grip_app_pop_event(&ev)) {
        if (ev.type == GRASP_EV_MOVE) {
            *code = ev.code;
            found = true;
        }
    }
    return found;
}

static void test_position_mode_refuses_force_commands_and_reports_a_blocked_move(void **state)
{
    (void)state;
    grip_app_init(now, 1000u);
    cycle(3000); // jaw ~16.8 mm, and it never moves: something is in the way
    assert_int_equal(grip_app_move_to(now, 10000, 5000, 2000), TFG_ERR_GRASP_MODE);
    assert_int_equal(grip_app_set_mode(now, 7u), TFG_ERR_GRASP_ARG);
    assert_int_equal(grip_app_set_mode(now, GRIP_MODE_POSITION), TFG_OK);
    assert_int_equal(grip_app_grasp(now, 5000, 0, 0, 0), TFG_ERR_GRASP_MODE);
    assert_int_equal(grip_app_move_to(now, 10000, 800, 2000), TFG_OK);
    // 0.8 mm/s (under the 2 N limit): blocked after ~1.35 s, pressing again from ~1.65 s
    for (unsigned i = 0u; i < 2500u; i++) {
        cycle(3000);
        grip_app_host_alive(now);
    }
    uint16_t code = 0u;
    assert_true(pop_move_event(&code));
    assert_int_equal(code, TFG_ERR_GRASP_BLOCKED);
    grip_pos_status_t ps;
    grip_app_pos_status(&ps);
    assert_int_equal(ps.mode, GRIP_MODE_POSITION);
    assert_int_equal(ps.move_state, POS_BLOCKED);
    int32_t cap = force_calib_pwm_q8(force_calib_default(), 2000) >> 8;
    assert_true(fake_goal[0] > 0 && fake_goal[0] <= cap); // holding, at most the ceiling
    assert_true(fake_goal[1] > 0 && fake_goal[1] <= cap);
    assert_int_equal(grip_app_set_mode(now, GRIP_MODE_FORCE), TFG_OK); // ends the move
    cycle(3000);
    assert_int_equal(fake_goal[0], 0);
    assert_int_equal(fake_goal[1], 0);
}

static void test_configuration_changes_only_while_idle(void **state)
{
    (void)state;
    grip_app_init(now, 1000u);
    grip_app_cfg_t c;
    grip_app_get_cfg(&c);
    c.thermal_mode = FORCE_THERMAL_SENSOR;
    assert_int_equal(grip_app_set_cfg(&c), TFG_OK);
    c.thermal.c_winding_J_per_K = -1.0f;
    assert_int_equal(grip_app_set_cfg(&c), TFG_ERR_GRASP_ARG);
    assert_int_equal(grip_app_set_thermal_mode(7u), TFG_ERR_GRASP_ARG);
    hold_at_10mm(5000);
    grip_app_get_cfg(&c);
    assert_int_equal(grip_app_set_cfg(&c), TFG_ERR_GRASP_STATE);
}

static grip_status_t status_now(void)
{
    grip_status_t st;
    grip_app_status(&st);
    return st;
}

static void test_network_force_is_refused_unless_squeezing_and_not_frozen(void **state)
{
    (void)state;
    grip_app_init(now, 1000u);
    cycle(3000);
    assert_int_equal(grip_app_adapt_force(3000), TFG_ERR_GRASP_STATE); // IDLE: no grasp
    hold_at_10mm(5000);
    assert_int_equal(grip_app_adapt_force(6000), TFG_OK);
    assert_int_equal(status_now().target_mN, 6000);
    now += 20000u; // feedback stops: a fault, the grip freezes
    grip_app_step(now);
    assert_int_equal(status_now().state, GRASP_FAULT);
    assert_int_equal(grip_app_adapt_force(7000), TFG_ERR_GRASP_STATE);
    assert_int_equal(status_now().target_mN, 6000);
}

static void test_network_force_is_clamped_to_the_grasp_ceiling_and_the_floor(void **state)
{
    (void)state;
    hold_at_10mm(5000); // no ceiling of its own: the 45 N hard ceiling
    assert_int_equal(grip_app_adapt_force(200000), TFG_ERR_LIMIT_FORCE);
    assert_int_equal(status_now().target_mN, 45000);
    assert_int_equal(grip_app_adapt_force(100), TFG_ERR_LIMIT_FORCE_FLOOR);
    assert_int_equal(status_now().target_mN, 450);
    assert_int_equal(grip_app_grasp(now, 5000, 8000, 0, 0), TFG_OK); // the host's new ceiling
    assert_int_equal(grip_app_adapt_force(9000), TFG_ERR_LIMIT_FORCE);
    assert_int_equal(status_now().target_mN, 8000);
}

static void test_host_watchdog_expires_when_only_the_network_sets_forces(void **state)
{
    (void)state;
    hold_at_10mm(5000);
    unsigned taken = 0u, refused = 0u;
    for (unsigned i = 0u; i < 1500u; i++) { // 1.5 s of network forces at 1 kHz, host silent
        cycle(3000);
        if (grip_app_adapt_force(5000 + (int32_t)(i % 2u) * 100) == TFG_OK) {
            taken++;
        } else {
            refused++;
        }
    }
    grip_status_t st = status_now();
    assert_true(st.flags & GRIP_FLAG_HOST_LOST);
    assert_true(st.flags & GRIP_FLAG_FROZEN);
    assert_true(taken > 900u && taken < 1100u); // until the 1 s watchdog fired, then none
    assert_int_equal(taken + refused, 1500u);
    grip_app_host_alive(now); // the host speaks again; only its own set_force unfreezes
    assert_int_equal(grip_app_adapt_force(5200), TFG_ERR_GRASP_STATE);
    assert_int_equal(grip_app_set_force(now, 5200), TFG_OK);
    assert_int_equal(grip_app_adapt_force(5300), TFG_OK);
}

#define T(fn) cmocka_unit_test_setup(fn, setup)

int main(void)
{
    const struct CMUnitTest tests[] = {
        T(test_boot_with_empty_flash_uses_the_default_and_says_why),
        T(test_boot_loads_a_stored_calibration),
        T(test_boot_with_a_corrupt_or_invalid_record_falls_back),
        T(test_put_stores_then_the_next_boot_loads_it),
        T(test_put_refuses_bad_records_and_keeps_what_was_there),
        T(test_put_that_cannot_be_stored_is_not_activated),
        T(test_calibration_is_refused_while_squeezing),
        T(test_an_excessive_grasp_never_leaves_more_than_the_45_N_pwm),
        T(test_release_in_position_mode_ends_the_move_and_opens),
        T(test_ticks_follow_bus_cycles_with_a_fallback),
        T(test_stale_feedback_turns_into_a_fault),
        T(test_configuration_changes_only_while_idle),
        T(test_position_mode_refuses_force_commands_and_reports_a_blocked_move),
        T(test_network_force_is_refused_unless_squeezing_and_not_frozen),
        T(test_network_force_is_clamped_to_the_grasp_ceiling_and_the_floor),
        T(test_host_watchdog_expires_when_only_the_network_sets_forces),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
