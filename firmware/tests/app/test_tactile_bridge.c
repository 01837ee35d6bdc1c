// SPDX-License-Identifier: Apache-2.0
// The tactile path into the grasp and the link (tactile_bridge.c, tactile_link.c)
// against a fake tactile app and a fake grip app: which events reach the grasp,
// when the baseline is frozen and re-captured, and what the host is told.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "grip_app.h"
#include "tactile_app.h"
#include "tactile_bridge.h"
#include "tactile_link.h"

// ---- fake tactile app -----------------------------------------------------------------
static tact_proc_t fake_proc;
static tact_event_t fake_ev[16];
static unsigned fake_ev_n;
static unsigned fake_ev_head;
static bool fake_frozen;
static unsigned fake_freeze_calls;
static unsigned fake_captures;
static uint8_t fake_capture_n;
static tfg_err_t fake_capture_rc;
static uint32_t fake_seq;
static bool fake_have_frame;

bool tactile_app_running(void)
{
    return true;
}

const tact_proc_t *tactile_app_proc(void)
{
    return &fake_proc;
}

bool tactile_app_pop_event(tact_event_t *out)
{
    if (fake_ev_head == fake_ev_n) {
        return false;
    }
    *out = fake_ev[fake_ev_head++];
    return true;
}

void tactile_app_freeze_baseline(bool frozen)
{
    fake_frozen = frozen;
    fake_freeze_calls++;
}

tfg_err_t tactile_app_capture_baseline_n(uint8_t n_frames)
{
    fake_capture_n = n_frames;
    if (fake_capture_rc == TFG_OK) {
        fake_captures++;
    }
    return fake_capture_rc;
}

tfg_err_t tactile_app_capture_baseline(void)
{
    return tactile_app_capture_baseline_n(0u);
}

bool tactile_app_pad_usable(uint8_t pad)
{
    return tact_proc_pad_usable(&fake_proc, pad);
}

bool tactile_app_last_frame(uint32_t *seq, uint32_t *t_start_us)
{
    *seq = fake_seq;
    *t_start_us = fake_seq * 1000u;
    return fake_have_frame;
}

// ---- fake grip app --------------------------------------------------------------------
static uint8_t fake_state = GRASP_IDLE;
static unsigned fake_contacts;
static unsigned fake_slips;

void grip_app_status(grip_status_t *out)
{
    memset(out, 0, sizeof(*out));
    out->state = fake_state;
}

void grip_app_tactile_contact(void)
{
    fake_contacts++;
}

void grip_app_tactile_slip(void)
{
    fake_slips++;
}

// ---- helpers ----------------------------------------------------------------------------
static int setup(void **state)
{
    (void)state;
    tact_proc_cfg_t cfg = tact_proc_default_cfg();
    assert_true(tact_proc_init(&fake_proc, &cfg, 16u, 16u, TACT_COL_DRIVE_595));
    fake_proc.bl.capturing = false; // a baseline exists: both pads usable
    fake_proc.bl.valid = true;
    fake_ev_n = fake_ev_head = 0u;
    fake_frozen = false;
    fake_freeze_calls = fake_captures = 0u;
    fake_capture_n = 0xAAu;
    fake_capture_rc = TFG_OK;
    fake_state = GRASP_IDLE;
    fake_contacts = fake_slips = 0u;
    fake_seq = 0u;
    fake_have_frame = false;
    tactile_bridge_init();
    tactile_link_init();
    return 0;
}

static void push_event(uint8_t type, uint8_t pad, uint8_t row, uint8_t col, uint16_t code)
{
    tact_event_t e;
    memset(&e, 0, sizeof e);
    e.t_us = 5000u + fake_ev_n;
    e.type = type;
    e.pad = pad;
    e.row = row;
    e.col = col;
    e.code = code;
    fake_ev[fake_ev_n++] = e;
}

// One frame later at now_us: the bridge looks again.
static void frame_at(uint32_t now_us)
{
    fake_proc.stats.frames++;
    tactile_bridge_step(now_us);
}

// ---- the grasp --------------------------------------------------------------------------
static void test_onset_of_a_usable_pad_reaches_the_grasp(void **state)
{
    (void)state;
    push_event(TACT_EV_CONTACT_ONSET, 1u, TACT_EV_LINE_NONE, TACT_EV_LINE_NONE, 0u);
    frame_at(1000u);
    assert_int_equal(fake_contacts, 1);
    tactile_bridge_stats_t st;
    tactile_bridge_stats(&st);
    assert_int_equal(st.onsets_used, 1);
    assert_int_equal(st.last_onset_t_us, 5000u);
    assert_int_equal(st.closing_onset_t_us, 0u); // IDLE: this onset cannot start a grasp
    assert_int_equal(st.usable_mask, 3);
    fake_state = GRASP_CLOSING;
    push_event(TACT_EV_CONTACT_ONSET, 0u, TACT_EV_LINE_NONE, TACT_EV_LINE_NONE, 0u);
    frame_at(2000u);
    tactile_bridge_stats(&st);
    assert_int_equal(st.closing_onset_t_us, 5001u);
    assert_int_equal(fake_contacts, 2);
}

static void test_events_of_a_disconnected_pad_are_ignored_and_force_control_carries_on(void **s)
{
    (void)s;
    fake_proc.flt[0].rep.disconnected = true;
    push_event(TACT_EV_CONTACT_ONSET, 0u, TACT_EV_LINE_NONE, TACT_EV_LINE_NONE, 0u);
    push_event(TACT_EV_SLIP, 0u, TACT_EV_LINE_NONE, TACT_EV_LINE_NONE, 0u);
    push_event(TACT_EV_SLIP, 1u, TACT_EV_LINE_NONE, TACT_EV_LINE_NONE, 0u); // pad 1 is fine
    frame_at(1000u);
    assert_int_equal(fake_contacts, 0);
    assert_int_equal(fake_slips, 1);
    tactile_bridge_stats_t st;
    tactile_bridge_stats(&st);
    assert_int_equal(st.onsets_ignored, 1);
    assert_int_equal(st.slips_ignored, 1);
    assert_int_equal(st.usable_mask, 2);
    assert_int_equal(st.fault_mask, 1);
}

static void test_a_shorted_column_makes_the_pad_unusable_too(void **state)
{
    (void)state;
    fake_proc.flt[1].rep.shorted_cols = 1u << 4;
    push_event(TACT_EV_CONTACT_ONSET, 1u, TACT_EV_LINE_NONE, TACT_EV_LINE_NONE, 0u);
    frame_at(1000u);
    assert_int_equal(fake_contacts, 0);
}

// ---- the baseline -----------------------------------------------------------------------
static void test_baseline_is_frozen_while_the_grasp_squeezes(void **state)
{
    (void)state;
    static const uint8_t squeeze[] = {GRASP_CONTACT, GRASP_HOLDING, GRASP_SLIP, GRASP_RELEASING};
    for (unsigned i = 0u; i < sizeof squeeze; i++) {
        fake_state = squeeze[i];
        frame_at(1000u * (i + 1u));
        assert_true(fake_frozen);
    }
    fake_state = GRASP_FAULT; // a fault in the middle of a hold keeps the freeze
    frame_at(9000u);
    assert_true(fake_frozen);
    fake_state = GRASP_OPENING;
    frame_at(10000u);
    assert_false(fake_frozen);
    assert_int_equal(fake_captures, 0); // not yet: the fingers may still touch
}

static void test_closing_and_idle_never_freeze(void **state)
{
    (void)state;
    fake_state = GRASP_CLOSING;
    frame_at(1000u);
    fake_state = GRASP_IDLE;
    frame_at(2000u);
    assert_false(fake_frozen);
    assert_int_equal(fake_freeze_calls, 0);
    assert_int_equal(fake_captures, 0); // no grasp happened: the boot baseline stays
}

static void test_baseline_is_recaptured_after_the_grasp_once_idle_and_at_rest(void **state)
{
    (void)state;
    fake_state = GRASP_HOLDING;
    frame_at(1000u);
    fake_state = GRASP_IDLE;
    fake_proc.det[0].in_contact = true; // the film still presses after the release
    frame_at(2000u);
    frame_at(2000u + TACTILE_BRIDGE_REST_US * 2u);
    assert_int_equal(fake_captures, 0);
    fake_proc.det[0].in_contact = false;
    frame_at(500000u);
    frame_at(500000u + TACTILE_BRIDGE_REST_US - 1u);
    assert_int_equal(fake_captures, 0); // not at rest for long enough yet
    frame_at(500000u + TACTILE_BRIDGE_REST_US);
    assert_int_equal(fake_captures, 1);
    assert_int_equal(fake_capture_n, 0u); // the configured frame count
    frame_at(900000u);
    assert_int_equal(fake_captures, 1); // once per grasp
    tactile_bridge_stats_t st;
    tactile_bridge_stats(&st);
    assert_int_equal(st.recaptures, 1);
    assert_int_equal(st.recapture_due, 0);
}

static void test_a_refused_recapture_is_tried_again(void **state)
{
    (void)state;
    fake_state = GRASP_HOLDING;
    frame_at(1000u);
    fake_state = GRASP_IDLE;
    frame_at(2000u);
    fake_capture_rc = TFG_ERR_TACT_NOT_AT_REST;
    frame_at(2000u + TACTILE_BRIDGE_REST_US);
    fake_capture_rc = TFG_OK;
    frame_at(3000u + TACTILE_BRIDGE_REST_US);
    assert_int_equal(fake_captures, 1);
}

static void test_nothing_is_decided_without_a_new_frame_or_event(void **state)
{
    (void)state;
    fake_state = GRASP_HOLDING;
    tactile_bridge_step(1000u); // the app woke for a scan line: no frame finished
    assert_false(fake_frozen);
    frame_at(2000u);
    assert_true(fake_frozen);
}

// ---- the host link ----------------------------------------------------------------------
static void test_a_dead_row_is_reported_to_the_host_naming_pad_and_row(void **state)
{
    (void)state;
    fake_proc.flt[1].rep.dead_rows = 1u << 7;
    push_event(TACT_EV_FAULT, 1u, 7u, TACT_EV_LINE_NONE, TFG_ERR_TACT_DEAD_ROW);
    frame_at(1000u);
    link_event_t ev;
    assert_true(tactile_link_pop_event(&ev));
    assert_int_equal(ev.kind, LINK_EVENT_KIND_FAULT_SET);
    assert_int_equal(ev.code, TFG_ERR_TACT_DEAD_ROW);
    assert_int_equal(ev.value, (1 << 16) | (7 << 8) | 0xFF);
    assert_true(ev.fault_flags & LINK_FAULT_TACTILE);
    assert_false(tactile_link_pop_event(&ev));
    link_state_t st;
    memset(&st, 0, sizeof st);
    tactile_link_fill_state(&st);
    assert_true(st.fault_flags & LINK_FAULT_TACTILE);
    assert_int_equal(fake_contacts, 0); // a fault is never a contact
}

static void test_fault_cleared_and_baseline_done_are_reported_too(void **state)
{
    (void)state;
    push_event(TACT_EV_FAULT_CLEARED, 0u, TACT_EV_LINE_NONE, TACT_EV_LINE_NONE,
               TFG_ERR_TACT_PAD_DISCONNECTED);
    push_event(TACT_EV_BASELINE_DONE, 0xFFu, TACT_EV_LINE_NONE, TACT_EV_LINE_NONE, 0u);
    fake_ev[1].value = 3u;
    push_event(TACT_EV_CONTACT_END, 0u, TACT_EV_LINE_NONE, TACT_EV_LINE_NONE, 0u);
    frame_at(1000u);
    link_event_t ev;
    assert_true(tactile_link_pop_event(&ev));
    assert_int_equal(ev.kind, LINK_EVENT_KIND_FAULT_CLEARED);
    assert_int_equal(ev.fault_flags, 0u);
    assert_true(tactile_link_pop_event(&ev));
    assert_int_equal(ev.kind, LINK_EVENT_KIND_BASELINE_DONE);
    assert_int_equal(ev.value, 3);
    assert_false(tactile_link_pop_event(&ev)); // contact end is nothing for the host
}

static void test_state_carries_sums_areas_centroids_and_the_slip_of_a_pad_in_contact(void **s)
{
    (void)s;
    fake_proc.feat[0].total_counts = 12345u;
    fake_proc.feat[0].area_taxels = 21u;
    fake_proc.feat[0].centroid_row_q8 = 7 * 256 + 128;
    fake_proc.feat[0].centroid_col_q8 = 3 * 256;
    fake_proc.feat[0].slip_permille = 60u;
    fake_proc.feat[1].centroid_row_q8 = TACT_CENTROID_NONE;
    fake_proc.feat[1].centroid_col_q8 = TACT_CENTROID_NONE;
    fake_proc.feat[1].slip_permille = 900u; // noise on an empty pad: not a slip
    link_state_t st;
    memset(&st, 0, sizeof st);
    tactile_link_fill_state(&st);
    assert_int_equal(st.tact_sum[0], 12345u);
    assert_int_equal(st.tact_contact_taxels[0], 21u);
    assert_int_equal(st.tact_centroid_row_q8[0], 7 * 256 + 128);
    assert_int_equal(st.tact_centroid_col_q8[0], 3 * 256);
    assert_int_equal(st.tact_centroid_row_q8[1], TACTILE_LINK_CENTROID_NONE);
    assert_int_equal(st.slip_score_permille, 0u); // pad 0 is not in contact either
    fake_proc.det[0].in_contact = true;
    tactile_link_fill_state(&st);
    assert_int_equal(st.slip_score_permille, 60u);
    assert_false(st.fault_flags & LINK_FAULT_TACTILE);
}

static void set_out(int16_t base)
{
    for (unsigned pad = 0u; pad < TACT_N_PADS; pad++) {
        for (unsigned k = 0u; k < 256u; k++) {
            fake_proc.out[pad * TACT_MAX_TAXELS_PER_PAD + k] = (int16_t)(base + pad * 1000 + k);
        }
    }
    fake_proc.out[5] = -7; // noise below the baseline
}

static void test_a_requested_frame_leaves_as_four_chunks_of_eight_rows(void **state)
{
    (void)state;
    link_tactile_chunk_t c;
    assert_false(tactile_link_chunk(0u, &c)); // no frame yet
    assert_int_equal(tactile_link_request(0u, 1u), TFG_OK);
    fake_have_frame = true;
    fake_seq = 41u;
    set_out(100);
    for (unsigned i = 0u; i < 4u; i++) {
        assert_true(tactile_link_chunk(0u, &c));
        assert_int_equal(c.chunk_index, i);
        assert_int_equal(c.n_chunks, 4);
        assert_int_equal(c.pad, i / 2u);
        assert_int_equal(c.row0, (i % 2u) * 8u);
        assert_int_equal(c.n_rows, 8);
        assert_int_equal(c.n_cols, 16);
        assert_int_equal(c.n_counts, 128);
        assert_int_equal(c.frame_id, 41);
        assert_int_equal(c.t_scan_us, 41000u);
        unsigned k0 = c.row0 * 16u;
        assert_int_equal(c.counts[1], 100 + c.pad * 1000 + k0 + 1u);
        if (i == 0u) {
            assert_int_equal(c.counts[5], 0); // negative noise is sent as 0
        }
        set_out(2000); // the next frame's data must not leak into this one
    }
    assert_false(tactile_link_chunk(0u, &c));
    fake_seq = 42u;
    assert_false(tactile_link_chunk(0u, &c)); // one frame was asked for
    tactile_link_stats_t st;
    tactile_link_stats(&st);
    assert_int_equal(st.frames_sent, 1);
}

static void test_frames_stream_every_decimation_th_scan(void **state)
{
    (void)state;
    fake_have_frame = true;
    link_tactile_chunk_t c;
    unsigned frames = 0u;
    for (fake_seq = 10u; fake_seq < 30u; fake_seq++) {
        unsigned chunks = 0u;
        while (tactile_link_chunk(5u, &c)) {
            chunks++;
        }
        if (chunks != 0u) {
            assert_int_equal(chunks, 4);
            frames++;
        }
    }
    assert_int_equal(frames, 1u + 3u); // the first frame seen (10), then 15, 20 and 25
}

static void test_baseline_command_refused_in_contact_with_its_reason(void **state)
{
    (void)state;
    fake_capture_rc = TFG_ERR_TACT_NOT_AT_REST;
    assert_int_equal(tactile_link_baseline(0u, 9u), TFG_ERR_TACT_NOT_AT_REST);
    assert_int_equal(fake_capture_n, 9u);
    fake_capture_rc = TFG_OK;
    assert_int_equal(tactile_link_baseline(0u, 5u), TFG_OK);
    assert_int_equal(fake_captures, 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_onset_of_a_usable_pad_reaches_the_grasp, setup),
        cmocka_unit_test_setup(
            test_events_of_a_disconnected_pad_are_ignored_and_force_control_carries_on, setup),
        cmocka_unit_test_setup(test_a_shorted_column_makes_the_pad_unusable_too, setup),
        cmocka_unit_test_setup(test_baseline_is_frozen_while_the_grasp_squeezes, setup),
        cmocka_unit_test_setup(test_closing_and_idle_never_freeze, setup),
        cmocka_unit_test_setup(test_baseline_is_recaptured_after_the_grasp_once_idle_and_at_rest,
                               setup),
        cmocka_unit_test_setup(test_a_refused_recapture_is_tried_again, setup),
        cmocka_unit_test_setup(test_nothing_is_decided_without_a_new_frame_or_event, setup),
        cmocka_unit_test_setup(test_a_dead_row_is_reported_to_the_host_naming_pad_and_row, setup),
        cmocka_unit_test_setup(test_fault_cleared_and_baseline_done_are_reported_too, setup),
        cmocka_unit_test_setup(
            test_state_carries_sums_areas_centroids_and_the_slip_of_a_pad_in_contact, setup),
        cmocka_unit_test_setup(test_a_requested_frame_leaves_as_four_chunks_of_eight_rows, setup),
        cmocka_unit_test_setup(test_frames_stream_every_decimation_th_scan, setup),
        cmocka_unit_test_setup(test_baseline_command_refused_in_contact_with_its_reason, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
