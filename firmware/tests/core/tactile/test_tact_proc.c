// SPDX-License-Identifier: Apache-2.0
// The signal chain on synthetic frames: baseline first, then onset, release,
// slip, gain, centroid, absolute counts, frame gaps, and the baseline rules.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include <cmocka.h>

#include "tact_test_util.h"
#include "tactile/tact_proc.h"

#define PERIOD_US 2320u

static tact_proc_t proc;
static tact_frame_t fr;
static tact_proc_cfg_t cfg;

static int setup(void **state)
{
    (void)state;
    cfg = tact_proc_default_cfg();
    cfg.steps.xtalk = false; // the synthetic frames have no crosstalk to undo
    memset(&fr, 0, sizeof fr);
    fr.t_start_us = 1000u;
    fr.t_end_us = fr.t_start_us + PERIOD_US;
    tu_rng = 777u;
    assert_true(tact_proc_init(&proc, &cfg, 16u, 16u, TACT_COL_DRIVE_595));
    return 0;
}

static unsigned count_events(tact_event_type_t type, tact_event_t *last)
{
    unsigned n = 0;
    tact_event_t e;
    while (tact_proc_pop_event(&proc, &e)) {
        if (e.type == (uint8_t)type) {
            n++;
            if (last != NULL) {
                *last = e;
            }
        }
    }
    return n;
}

static void rest_frames(unsigned n)
{
    for (unsigned i = 0; i < n; i++) {
        tu_rest(&fr, 16u, 16u, 3);
        tact_proc_frame(&proc, &fr);
        tu_next(&fr, PERIOD_US);
    }
}

static void settle_baseline(void)
{
    rest_frames(40u);
    assert_true(tact_proc_baseline_ready(&proc));
    (void)count_events(TACT_EV_CONTACT_ONSET, NULL);
}

static void press_frame(unsigned pad, int r_q4, int c_q4, int rad_q4, unsigned peak)
{
    tu_rest(&fr, 16u, 16u, 3);
    tu_press(&fr, pad, r_q4, c_q4, rad_q4, peak);
    tact_proc_frame(&proc, &fr);
    tu_next(&fr, PERIOD_US);
}

static void test_press_starts_contact_on_its_first_frame_with_that_frames_time(void **state)
{
    (void)state;
    settle_baseline();
    uint32_t t_expected = fr.t_end_us;
    uint32_t seq_expected = fr.seq;
    press_frame(1u, 8 * 16, 8 * 16, 40, 400u);
    tact_event_t e;
    assert_int_equal(count_events(TACT_EV_CONTACT_ONSET, &e), 1u);
    assert_int_equal(e.pad, 1u);
    assert_int_equal(e.t_us, t_expected);
    assert_int_equal(e.frame_seq, seq_expected);
    assert_true(tact_proc_in_contact(&proc, 1u));
    assert_false(tact_proc_in_contact(&proc, 0u));
}

static void test_no_contact_before_the_baseline_exists(void **state)
{
    (void)state;
    press_frame(0u, 8 * 16, 8 * 16, 40, 800u);
    press_frame(0u, 8 * 16, 8 * 16, 40, 800u);
    assert_false(tact_proc_baseline_ready(&proc));
    assert_int_equal(count_events(TACT_EV_CONTACT_ONSET, NULL), 0u);
}

static void test_lone_one_frame_spike_is_not_a_contact(void **state)
{
    (void)state;
    settle_baseline();
    tu_rest(&fr, 16u, 16u, 3);
    fr.raw[0][5 * 16 + 5] = 900u;
    tact_proc_frame(&proc, &fr);
    tu_next(&fr, PERIOD_US);
    rest_frames(5u);
    assert_int_equal(count_events(TACT_EV_CONTACT_ONSET, NULL), 0u);
}

static void test_single_taxel_press_held_two_frames_is_a_contact(void **state)
{
    (void)state;
    settle_baseline();
    for (int i = 0; i < 2; i++) {
        tu_rest(&fr, 16u, 16u, 3);
        fr.raw[0][5 * 16 + 5] = 400u;
        tact_proc_frame(&proc, &fr);
        tu_next(&fr, PERIOD_US);
    }
    assert_int_equal(count_events(TACT_EV_CONTACT_ONSET, NULL), 1u);
}

static void test_release_ends_contact_after_release_frames(void **state)
{
    (void)state;
    settle_baseline();
    press_frame(0u, 8 * 16, 8 * 16, 40, 500u);
    rest_frames(cfg.release_frames - 1u);
    assert_true(tact_proc_in_contact(&proc, 0u));
    rest_frames(1u);
    assert_false(tact_proc_in_contact(&proc, 0u));
    assert_int_equal(count_events(TACT_EV_CONTACT_END, NULL), 1u);
}

static void test_sliding_press_fires_slip_and_growing_press_does_not(void **state)
{
    (void)state;
    settle_baseline();
    // Load up gradually at a fixed place: the pattern grows and scales.
    for (unsigned i = 1; i <= 30; i++) {
        press_frame(0u, 8 * 16, 6 * 16, 24 + (int)i, 60u + 20u * i);
    }
    for (unsigned i = 0; i < 20; i++) {
        press_frame(0u, 8 * 16, 6 * 16, 54, 660u);
    }
    assert_int_equal(count_events(TACT_EV_SLIP, NULL), 0u);
    // Now slide along the columns at 1/16 taxel per frame (~60 mm/s at 2 mm pitch).
    unsigned frames_to_slip = 0;
    tact_event_t e;
    for (unsigned i = 1; i <= 40 && frames_to_slip == 0; i++) {
        press_frame(0u, 8 * 16, 6 * 16 + (int)i * 2, 54, 660u);
        if (count_events(TACT_EV_SLIP, &e) > 0u) {
            frames_to_slip = i;
        }
    }
    assert_true(frames_to_slip > 0u);
    assert_true(frames_to_slip <= 8u); // before a quarter taxel... x2 = 1 taxel of travel
    assert_int_equal(e.pad, 0u);
}

static void test_gain_scales_each_taxel(void **state)
{
    (void)state;
    uint16_t gain[256];
    for (unsigned k = 0; k < 256u; k++) {
        gain[k] = TACT_GAIN_ONE;
    }
    gain[5 * 16 + 5] = 2u * TACT_GAIN_ONE;
    assert_int_equal(tact_proc_set_gain(&proc, 0u, gain), TFG_OK);
    assert_int_equal(tact_proc_set_gain(&proc, 2u, gain), TFG_ERR_TACT_CFG);
    settle_baseline();
    tu_rest(&fr, 16u, 16u, 0);
    fr.raw[0][5 * 16 + 5] = TU_REST + 300u;
    fr.raw[0][5 * 16 + 6] = TU_REST + 300u;
    tact_proc_frame(&proc, &fr);
    int d55 = proc.out[5 * 16 + 5];
    int d56 = proc.out[5 * 16 + 6];
    assert_true(d55 >= 2 * d56 - 8 && d55 <= 2 * d56 + 8);
}

static void test_features_keep_absolute_counts_and_find_the_centroid(void **state)
{
    (void)state;
    settle_baseline();
    press_frame(0u, 4 * 16, 10 * 16, 40, 300u);
    tact_pad_features_t light = *tact_proc_features(&proc, 0u);
    press_frame(0u, 4 * 16, 10 * 16, 40, 600u);
    tact_pad_features_t hard = *tact_proc_features(&proc, 0u);
    // Twice the press, about twice the total: no per-frame normalisation.
    assert_true(hard.total_counts > light.total_counts * 18u / 10u);
    assert_true(hard.peak_counts > light.peak_counts * 18u / 10u);
    assert_true(abs(hard.centroid_row_q8 - 4 * 256) < 40);
    assert_true(abs(hard.centroid_col_q8 - 10 * 256) < 40);
    assert_true(hard.area_taxels >= 5u);
    assert_int_equal(tact_proc_features(&proc, 1u)->area_taxels, 0u);
}

static void test_skipped_frame_numbers_raise_frames_lost(void **state)
{
    (void)state;
    rest_frames(3u);
    fr.seq += 4u; // the scan dropped four frames
    rest_frames(1u);
    tact_event_t e;
    assert_int_equal(count_events(TACT_EV_FRAMES_LOST, &e), 1u);
    assert_int_equal(e.value, 4u);
    assert_int_equal(proc.stats.frames_lost, 4u);
}

static void test_baseline_capture_refused_while_frozen_or_in_contact(void **state)
{
    (void)state;
    settle_baseline();
    press_frame(0u, 8 * 16, 8 * 16, 40, 500u);
    assert_int_equal(tact_proc_capture_baseline(&proc), TFG_ERR_TACT_NOT_AT_REST);
    tact_proc_freeze_baseline(&proc, true);
    assert_int_equal(tact_proc_capture_baseline(&proc), TFG_ERR_TACT_BASELINE_FROZEN);
}

static void test_baseline_of_n_frames_takes_an_odd_median_within_the_buffer(void **state)
{
    (void)state;
    settle_baseline(); // 9 frames x 4 chunks of 128 taxels
    assert_int_equal(tact_proc_capture_baseline_n(&proc, 4u), TFG_OK);
    assert_int_equal(proc.bl.n, 5u); // an even count takes one more: a median needs the middle
    rest_frames(4u * 5u - 1u);
    assert_false(tact_proc_baseline_ready(&proc));
    rest_frames(1u);
    assert_true(tact_proc_baseline_ready(&proc));
    assert_int_equal(tact_proc_capture_baseline_n(&proc, 200u), TFG_OK);
    assert_int_equal(proc.bl.n, TACT_BASELINE_MAX_N);
    assert_int_equal(tact_proc_capture_baseline(&proc), TFG_OK);
    assert_int_equal(proc.bl.n, cfg.baseline_n); // the plain call goes back to the configured
    tact_proc_freeze_baseline(&proc, true);
    assert_int_equal(tact_proc_capture_baseline_n(&proc, 3u), TFG_ERR_TACT_BASELINE_FROZEN);
}

static void test_frozen_baseline_keeps_a_held_press_constant(void **state)
{
    (void)state;
    settle_baseline();
    press_frame(0u, 8 * 16, 8 * 16, 48, 500u);
    tact_proc_freeze_baseline(&proc, true);
    uint32_t first = tact_proc_features(&proc, 0u)->total_counts;
    for (unsigned i = 0; i < 3000u; i++) {
        press_frame(0u, 8 * 16, 8 * 16, 48, 500u);
    }
    uint32_t last = tact_proc_features(&proc, 0u)->total_counts;
    assert_true(last * 100u > first * 97u && last * 100u < first * 103u);
    // and a refused re-capture did not zero it
    assert_int_equal(tact_proc_capture_baseline(&proc), TFG_ERR_TACT_BASELINE_FROZEN);
    press_frame(0u, 8 * 16, 8 * 16, 48, 500u);
    assert_true(tact_proc_features(&proc, 0u)->total_counts * 100u > first * 97u);
}

static unsigned drift_onsets(void)
{
    // +1 count every 400 frames on every taxel (~70 counts/min, 100x the sim pad's
    // drift): +40 counts after 16000 frames.
    unsigned n = 0;
    for (unsigned i = 0; i < 16000u; i++) {
        tu_rest(&fr, 16u, 16u, 3);
        for (unsigned p = 0; p < TACT_N_PADS; p++) {
            for (unsigned k = 0; k < 256u; k++) {
                fr.raw[p][k] = (uint16_t)(fr.raw[p][k] + i / 400u);
            }
        }
        tact_proc_frame(&proc, &fr);
        tu_next(&fr, PERIOD_US);
        n += count_events(TACT_EV_CONTACT_ONSET, NULL);
    }
    return n;
}

static void test_tracking_follows_rest_drift_so_it_is_no_contact(void **state)
{
    (void)state;
    settle_baseline();
    assert_int_equal(drift_onsets(), 0u);
}

static void test_without_tracking_rest_drift_becomes_a_contact(void **state)
{
    (void)state;
    cfg.steps.track = false;
    assert_true(tact_proc_init(&proc, &cfg, 16u, 16u, TACT_COL_DRIVE_595));
    settle_baseline();
    assert_true(drift_onsets() > 0u);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_press_starts_contact_on_its_first_frame_with_that_frames_time,
                               setup),
        cmocka_unit_test_setup(test_no_contact_before_the_baseline_exists, setup),
        cmocka_unit_test_setup(test_lone_one_frame_spike_is_not_a_contact, setup),
        cmocka_unit_test_setup(test_single_taxel_press_held_two_frames_is_a_contact, setup),
        cmocka_unit_test_setup(test_release_ends_contact_after_release_frames, setup),
        cmocka_unit_test_setup(test_sliding_press_fires_slip_and_growing_press_does_not, setup),
        cmocka_unit_test_setup(test_gain_scales_each_taxel, setup),
        cmocka_unit_test_setup(test_features_keep_absolute_counts_and_find_the_centroid, setup),
        cmocka_unit_test_setup(test_skipped_frame_numbers_raise_frames_lost, setup),
        cmocka_unit_test_setup(test_baseline_capture_refused_while_frozen_or_in_contact, setup),
        cmocka_unit_test_setup(test_baseline_of_n_frames_takes_an_odd_median_within_the_buffer,
                               setup),
        cmocka_unit_test_setup(test_frozen_baseline_keeps_a_held_press_constant, setup),
        cmocka_unit_test_setup(test_tracking_follows_rest_drift_so_it_is_no_contact, setup),
        cmocka_unit_test_setup(test_without_tracking_rest_drift_becomes_a_contact, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
