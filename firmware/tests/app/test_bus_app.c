// SPDX-License-Identifier: Apache-2.0
// The bus application on the fake wire, run the way the lockstep port runs it:
// step at every wire event and at bus_app_next_wakeup_us(), nothing else.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "bus_app.h"
#include "bus_app_int.h"
#include "dxl/xl430_control_table.h"
#include "fake_uart.h"
#include "hal_uart.h"

#define PERIOD_US 1000u

static uint32_t now;
static uint32_t steps;
static bool check_truth; // after every step: feedback equals what the servos hold
static int32_t truth_pos[BUS_APP_N_SERVOS];
static uint32_t corrupt_accepted; // feedback that differed from the truth (count)

static bool before(uint32_t a, uint32_t b)
{
    return (int32_t)(a - b) < 0;
}

static void check_feedback(void)
{
    for (uint8_t i = 0u; i < BUS_APP_N_SERVOS; i++) {
        bus_feedback_t fb;
        assert_true(bus_app_feedback(i, &fb));
        if (fb.valid && (fb.present_position != truth_pos[i] || fb.present_temp_C != 30u + i)) {
            corrupt_accepted++;
        }
    }
}

// Advance to t_end, stepping the app at each event; returns steps taken.
static void run_until(uint32_t t_end)
{
    unsigned same = 0u;
    for (;;) {
        uint32_t next = bus_app_next_wakeup_us();
        uint32_t t_wire;
        if (fake_uart_next_event_us(&t_wire) && before(t_wire, next)) {
            next = t_wire;
        }
        if (before(t_end, next)) {
            now = t_end;
            fake_uart_set_now_us(now);
            return;
        }
        if (!before(now, next)) {
            assert_true(++same < 64u); // the app must not ask to run "now" forever
            next = now;
        } else {
            same = 0u;
        }
        now = next;
        fake_uart_set_now_us(now);
        bus_app_step(now);
        steps++;
        if (check_truth) {
            check_feedback();
        }
    }
}

static fake_servo_t *add_servo(uint8_t id, uint32_t baud, int32_t pos, uint8_t temp)
{
    fake_servo_t *s = fake_uart_add_servo(id, baud);
    fake_servo_set_feedback(s, 0, 0, 0, pos, temp);
    return s;
}

static int setup(void **state)
{
    (void)state;
    fake_uart_reset();
    now = 0u;
    steps = 0u;
    check_truth = false;
    corrupt_accepted = 0u;
    truth_pos[0] = 1234;
    truth_pos[1] = -5678;
    return 0;
}

// Two servos: ID 1 left at the factory 57600, ID 2 already at 2 Mbps; bring-up, then run.
static void start_two_servos(void)
{
    add_servo(1u, 57600u, truth_pos[0], 30u);
    add_servo(2u, 2000000u, truth_pos[1], 31u);
    bus_app_cfg_t cfg = bus_app_default_cfg();
    bus_app_init(&cfg, now);
    run_until(now + 2000000u);
    assert_int_equal(bus_app_state(), BUS_APP_RUNNING);
}

static uint32_t count_events(bus_event_type_t type, uint8_t id, bus_event_t *last)
{
    uint32_t n = 0u;
    bus_event_t e;
    while (bus_app_pop_event(&e)) {
        if (e.type == type && (id == 0xFFu || e.id == id)) {
            n++;
            if (last != NULL) {
                *last = e;
            }
        }
    }
    return n;
}

static void test_bus_app_runs_1khz_cycles_with_good_feedback(void **state)
{
    (void)state;
    start_two_servos();
    bus_event_t e;
    bus_app_pop_event(&e);
    assert_int_equal(e.type, BUS_EV_SERVO_FOUND);
    assert_int_equal(e.id, 1u);
    assert_int_equal(e.value, 57600u);
    assert_int_equal(count_events(BUS_EV_BRINGUP_DONE, 0xFFu, &e), 1u);
    assert_int_equal(e.value, 2000000u);
    bus_stats_t s0;
    bus_app_stats(&s0);
    uint32_t sync_reads0 = fake_uart_count(DXL_INST_SYNC_READ, DXL_BROADCAST_ID);
    check_truth = true;
    run_until(now + 100u * PERIOD_US);
    bus_stats_t s;
    bus_app_stats(&s);
    assert_int_equal(s.cycles - s0.cycles, 100u);
    assert_int_equal(s.cycles_ok - s0.cycles_ok, 100u);
    assert_int_equal(s.cycles_failed, 0u);
    assert_int_equal(s.overruns, 0u);
    assert_int_equal(s.retries, 0u);
    assert_true(s.max_cycle_us < PERIOD_US);
    assert_int_equal(fake_uart_count(DXL_INST_SYNC_READ, DXL_BROADCAST_ID) - sync_reads0, 100u);
    assert_int_equal(corrupt_accepted, 0u);
    bus_feedback_t fb;
    assert_true(bus_app_feedback(1u, &fb));
    assert_true(fb.valid);
    assert_int_equal(fb.present_position, -5678);
    assert_int_equal(fb.present_temp_C, 31u);
    assert_true(now - fb.t_us < PERIOD_US);
    assert_false(bus_app_feedback(BUS_APP_N_SERVOS, &fb));
    // The lockstep cost: a few wake-ups per cycle (tick, TX ends, status bytes), no busy loop.
    assert_true(steps < 2000000u);
}

static void test_bus_app_sends_goal_pwm_clamped_to_the_pwm_limit(void **state)
{
    (void)state;
    start_two_servos();
    fake_servo_put(fake_uart_servo(2u), XL430_ADDR_PWM_LIMIT, 2u, 500u);
    bus_app_init(&(bus_app_cfg_t){.run_baud_bps = 2000000u,
                                  .ids = {1u, 2u},
                                  .mirrored_index = 1u,
                                  .cycle_period_us = PERIOD_US,
                                  .watchdog_20ms = 5u,
                                  .max_retries = 2u},
                 now);
    run_until(now + 500000u);
    assert_int_equal(bus_app_state(), BUS_APP_RUNNING);
    const int16_t goal[BUS_APP_N_SERVOS] = {100, -2000};
    bus_app_set_goal_pwm(goal);
    run_until(now + 5u * PERIOD_US);
    assert_int_equal((int16_t)fake_servo_get(fake_uart_servo(1u), XL430_ADDR_GOAL_PWM, 2u), 100);
    assert_int_equal((int16_t)fake_servo_get(fake_uart_servo(2u), XL430_ADDR_GOAL_PWM, 2u), -500);
    bus_feedback_t fb;
    bus_app_feedback(0u, &fb);
    assert_int_equal(fb.present_pwm, 100); // the fake applies Goal PWM when torque is on
    assert_int_equal(fake_uart_servo(2u)->ct[XL430_ADDR_DRIVE_MODE], 1u); // mirrored finger
    assert_int_equal(fake_uart_servo(1u)->ct[XL430_ADDR_DRIVE_MODE], 0u);
}

static void test_bus_app_wakes_exactly_at_the_next_tick_when_idle(void **state)
{
    (void)state;
    start_two_servos();
    run_until(now + 10u * PERIOD_US);
    run_until(bus_app_g.next_tick_us - 50u); // this cycle's replies are long in
    uint32_t next = bus_app_next_wakeup_us();
    assert_int_equal(next, bus_app_g.next_tick_us);
    uint32_t n_packets = fake_uart_n_packets();
    for (int k = 0; k < 1000; k++) {
        bus_app_step(now); // nothing is due: nothing happens
    }
    assert_int_equal(fake_uart_n_packets(), n_packets);
    assert_int_equal(bus_app_next_wakeup_us(), next);
    now = next;
    fake_uart_set_now_us(now);
    bus_app_step(now);
    assert_int_equal(fake_uart_n_packets(), n_packets + 1u); // the tick's SYNC_WRITE
}

// Run cycles until one is good for every servo; returns how many cycles that took.
static uint32_t cycles_until_good(uint32_t max_cycles)
{
    bus_stats_t s0;
    bus_app_stats(&s0);
    for (uint32_t k = 1u; k <= max_cycles; k++) {
        run_until(now + PERIOD_US);
        bus_stats_t s;
        bus_app_stats(&s);
        if (s.cycles_ok > s0.cycles_ok) {
            return k;
        }
    }
    return UINT32_MAX;
}

static void test_bus_app_detects_every_injected_fault_and_resumes(void **state)
{
    (void)state;
    start_two_servos();
    (void)count_events(BUS_EV_FAULT, 0xFFu, NULL);
    check_truth = true;
    run_until(now + 10u * PERIOD_US);
    fake_fault_t faults[6];
    for (unsigned k = 0u; k < 6u; k++) {
        faults[k] = fake_uart_no_fault();
        faults[k].count = 3u; // three statuses in a row: retries within a cycle cannot hide it
    }
    faults[0].id = 1u, faults[0].flip_index = 12, faults[0].flip_mask = 0x40u;
    faults[1].id = 2u, faults[1].drop_index = 15;
    faults[2].id = 1u, faults[2].delay_us = 600u;
    faults[3].id = 2u, faults[3].swallow = true;
    faults[4].id = 1u, faults[4].flip_index = 8, faults[4].flip_mask = 0x01u; // ERR byte
    faults[5].id = 2u, faults[5].garbage_before = 12u, faults[5].flip_index = 5,
    faults[5].flip_mask = 0x02u; // LEN
    for (unsigned k = 0u; k < 6u; k++) {
        bus_stats_t s0;
        bus_app_stats(&s0);
        uint32_t applied0 = fake_uart_faults_applied();
        fake_uart_inject(&faults[k]);
        while (fake_uart_faults_applied() - applied0 < faults[k].count) {
            run_until(now + PERIOD_US);
        }
        // Fault over: good cycles again within 3 cycles.
        assert_true(cycles_until_good(3u) <= 3u);
        bus_stats_t s;
        bus_app_stats(&s);
        uint32_t detected = (s.rx_errors - s0.rx_errors) + (s.timeouts - s0.timeouts);
        assert_true(detected >= faults[k].count);
        assert_int_equal(corrupt_accepted, 0u);
    }
    assert_true(count_events(BUS_EV_FAULT, 0xFFu, NULL) >= 1u);
    assert_int_equal(bus_app_state(), BUS_APP_RUNNING);
}

static void test_bus_app_charges_a_status_lost_once_to_its_servo_even_when_retried(void **state)
{
    (void)state;
    start_two_servos();
    check_truth = true;
    run_until(now + 10u * PERIOD_US);
    for (uint8_t id = 1u; id <= 2u; id++) {
        (void)count_events(BUS_EV_FAULT, 0xFFu, NULL);
        bus_feedback_t fb1, fb2;
        bus_app_feedback(0u, &fb1);
        bus_app_feedback(1u, &fb2);
        bus_stats_t s0;
        bus_app_stats(&s0);
        fake_fault_t f = fake_uart_no_fault();
        f.id = id;
        f.swallow = true;
        f.count = 1u; // one status only: the retry in the same cycle brings it back
        uint32_t applied0 = fake_uart_faults_applied();
        fake_uart_inject(&f);
        while (fake_uart_faults_applied() == applied0) {
            run_until(now + PERIOD_US);
        }
        run_until(now + 2u * PERIOD_US);
        bus_stats_t s;
        bus_app_stats(&s);
        assert_int_equal(s.cycles_failed, s0.cycles_failed); // the retry hid it from the cycle
        assert_int_equal(count_events(BUS_EV_FAULT, 0xFFu, NULL), 0u);
        bus_feedback_t after1, after2;
        bus_app_feedback(0u, &after1);
        bus_app_feedback(1u, &after2);
        // ...but not from the count of the servo whose status was lost, and only from its.
        assert_int_equal(after1.replies_lost - fb1.replies_lost, id == 1u ? 1u : 0u);
        assert_int_equal(after2.replies_lost - fb2.replies_lost, id == 2u ? 1u : 0u);
    }
    assert_int_equal(corrupt_accepted, 0u);
}

static void test_bus_app_drops_a_silent_servo_and_takes_it_back(void **state)
{
    (void)state;
    start_two_servos();
    (void)count_events(BUS_EV_FAULT, 0xFFu, NULL);
    check_truth = true;
    fake_uart_servo(1u)->present = false; // unplugged: first in the list, so it would mute ID 2
    run_until(now + 20u * PERIOD_US);
    bus_event_t e;
    assert_int_equal(count_events(BUS_EV_FAULT, 1u, &e), 1u);
    assert_int_equal(e.code, TFG_ERR_DXL_TIMEOUT);
    assert_int_equal(bus_app_g.srv[0].mode, BUS_SRV_DROPPED);
    // The other servo kept its feedback fresh all along.
    bus_feedback_t fb;
    bus_app_feedback(1u, &fb);
    assert_true(now - fb.t_us < PERIOD_US);
    uint32_t pings0 = fake_uart_count(DXL_INST_PING, 1u);
    run_until(now + 10u * PERIOD_US);
    assert_true(fake_uart_count(DXL_INST_PING, 1u) - pings0 >= 9u); // probed every cycle
    // Out of the SYNC_READ, still in the SYNC_WRITE: it keeps getting the latest command.
    const dxl_packet_t *sw = NULL;
    const dxl_packet_t *sr = NULL;
    for (uint32_t k = 0u; k < FAKE_LOG_PACKETS && fake_uart_packet(k) != NULL; k++) {
        const dxl_packet_t *p = fake_uart_packet(k);
        sw = (p->inst == DXL_INST_SYNC_WRITE) ? p : sw;
        sr = (p->inst == DXL_INST_SYNC_READ) ? p : sr;
    }
    assert_non_null(sw);
    assert_non_null(sr);
    assert_int_equal(sw->n_params, 4u + 2u * 3u);
    assert_int_equal(sr->n_params, 4u + 1u);
    assert_int_equal(sr->params[4], 2u);
    fake_uart_servo(1u)->present = true;
    assert_true(cycles_until_good(3u) <= 3u);
    assert_int_equal(count_events(BUS_EV_RESUMED, 1u, &e), 1u);
    assert_true(e.value >= 20u);
    assert_int_equal(corrupt_accepted, 0u);
}

static void test_bus_app_recovers_an_alert_while_the_other_servo_keeps_cycling(void **state)
{
    (void)state;
    start_two_servos();
    (void)count_events(BUS_EV_FAULT, 0xFFu, NULL);
    fake_servo_t *s2 = fake_uart_servo(2u);
    s2->reboot_us = 60000u;
    fake_servo_trip(s2, 0x20u); // overload shutdown while holding
    run_until(now + 3u * PERIOD_US);
    assert_int_equal(bus_app_state(), BUS_APP_RECOVERING);
    bus_stats_t s0;
    bus_app_stats(&s0);
    uint32_t late = 0u;
    for (int k = 0; k < 200; k++) {
        run_until(now + PERIOD_US);
        bus_feedback_t fb;
        bus_app_feedback(0u, &fb);
        if (now - fb.t_us >= PERIOD_US) {
            late++;
        }
    }
    assert_int_equal(late, 0u); // servo 1 never missed a cycle
    assert_int_equal(bus_app_state(), BUS_APP_RUNNING);
    bus_event_t e;
    assert_int_equal(count_events(BUS_EV_ALERT, 2u, &e), 1u);
    assert_int_equal(e.value, 0x20u);
    bus_stats_t s;
    bus_app_stats(&s);
    assert_int_equal(s.alerts, 1u);
    assert_int_equal(s.recoveries, 1u);
    assert_int_equal(s.overruns, s0.overruns);
    assert_int_equal(s2->n_reboots, 1u);
    assert_int_equal(s2->ct[XL430_ADDR_TORQUE_ENABLE], 1u);
    assert_int_equal(s2->ct[XL430_ADDR_OPERATING_MODE], 16u);
    bus_feedback_t fb;
    bus_app_feedback(1u, &fb);
    assert_true(now - fb.t_us < PERIOD_US);
}

static void test_bus_app_reports_failed_bringup_then_finds_servos_later(void **state)
{
    (void)state;
    bus_app_cfg_t cfg = bus_app_default_cfg();
    bus_app_init(&cfg, now);
    run_until(now + 900000u);
    assert_int_equal(bus_app_state(), BUS_APP_FAULT);
    bus_event_t e;
    assert_int_equal(count_events(BUS_EV_BRINGUP_FAILED, 0xFFu, &e), 1u);
    assert_int_equal(e.code, TFG_ERR_DXL_NO_SERVO);
    assert_int_equal(e.value, 0xFFu); // every Baud Rate index tried
    add_servo(1u, 1000000u, truth_pos[0], 30u);
    add_servo(2u, 57600u, truth_pos[1], 31u);
    run_until(now + 3000000u);
    assert_int_equal(bus_app_state(), BUS_APP_RUNNING);
    assert_int_equal(fake_uart_servo(1u)->baud_bps, 2000000u);
    assert_int_equal(fake_uart_servo(2u)->baud_bps, 2000000u);
}

static void test_bus_app_finds_a_servo_plugged_in_after_bringup(void **state)
{
    (void)state;
    add_servo(1u, 2000000u, truth_pos[0], 30u);
    bus_app_cfg_t cfg = bus_app_default_cfg();
    bus_app_init(&cfg, now);
    run_until(now + 2000000u);
    assert_int_equal(bus_app_state(), BUS_APP_RUNNING);
    bus_event_t e;
    assert_int_equal(count_events(BUS_EV_FAULT, 2u, &e), 1u);
    assert_int_equal(e.code, TFG_ERR_DXL_NO_SERVO);
    add_servo(2u, 2000000u, truth_pos[1], 31u); // factory RDT 500 us, position mode
    run_until(now + 300000u);
    assert_int_equal(count_events(BUS_EV_RESUMED, 2u, NULL), 1u);
    assert_int_equal(fake_uart_servo(2u)->ct[XL430_ADDR_OPERATING_MODE], 16u);
    assert_int_equal(fake_uart_servo(2u)->ct[XL430_ADDR_RETURN_DELAY_TIME], 0u);
    bus_feedback_t fb;
    bus_app_feedback(1u, &fb);
    assert_true(fb.valid);
    assert_int_equal(fb.present_position, truth_pos[1]);
}

static void test_bus_app_event_queue_keeps_the_newest(void **state)
{
    (void)state;
    bus_app_cfg_t cfg = bus_app_default_cfg();
    bus_app_init(&cfg, now);
    bus_event_t e;
    while (bus_app_pop_event(&e)) {
    }
    for (uint32_t k = 0u; k < BUS_APP_EVQ_LEN + 5u; k++) {
        bus_app_event(k, BUS_EV_FAULT, 1u, 100u, k);
    }
    assert_true(bus_app_pop_event(&e));
    assert_int_equal(e.value, 5u);
    assert_int_equal(e.t_us, 5u);
    uint32_t n = 1u;
    while (bus_app_pop_event(&e)) {
        n++;
    }
    assert_int_equal(n, BUS_APP_EVQ_LEN);
    assert_int_equal(e.value, BUS_APP_EVQ_LEN + 4u);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_bus_app_runs_1khz_cycles_with_good_feedback, setup),
        cmocka_unit_test_setup(test_bus_app_sends_goal_pwm_clamped_to_the_pwm_limit, setup),
        cmocka_unit_test_setup(test_bus_app_wakes_exactly_at_the_next_tick_when_idle, setup),
        cmocka_unit_test_setup(test_bus_app_detects_every_injected_fault_and_resumes, setup),
        cmocka_unit_test_setup(
            test_bus_app_charges_a_status_lost_once_to_its_servo_even_when_retried, setup),
        cmocka_unit_test_setup(test_bus_app_drops_a_silent_servo_and_takes_it_back, setup),
        cmocka_unit_test_setup(test_bus_app_recovers_an_alert_while_the_other_servo_keeps_cycling,
                               setup),
        cmocka_unit_test_setup(test_bus_app_reports_failed_bringup_then_finds_servos_later, setup),
        cmocka_unit_test_setup(test_bus_app_finds_a_servo_plugged_in_after_bringup, setup),
        cmocka_unit_test_setup(test_bus_app_event_queue_keeps_the_newest, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
