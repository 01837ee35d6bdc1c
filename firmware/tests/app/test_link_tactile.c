// SPDX-License-Identifier: Apache-2.0
// The link server's tactile commands and frames (link_tactile.c) with the fake tactile ops:
// tactile_baseline / tactile_request answered with the ops' verdict, refused without
// pads, and tactile_chunk streaming that never takes state telemetry's last slot.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "link_srv.h"
#include "link_srv_fakes.h"

// ---- host side (the fake grip and pads are lsf, link_srv_fakes.c) -----------------------
static link_srv_t srv;
static uint16_t host_seq;
static link_decoder_t host_dec;
static int n_acks;
static link_ack_t last;
static int n_chunk_frames;
static int n_state_frames;

static void reset(const link_srv_ops_t *ops)
{
    lsf_reset();
    host_seq = 0u;
    n_acks = n_chunk_frames = n_state_frames = 0;
    link_srv_init(&srv, ops);
    link_decoder_init(&host_dec, LINK_DIR_TO_HOST);
}

static void send_msg(const link_msg_t *m)
{
    assert_true(lsf_send_msg(&srv, m, host_seq++, 1000u));
}

static void count_frame(const link_frame_t *f, void *ctx)
{
    (void)ctx;
    if (f->hdr.msg_id == LINK_MSG_ACK) {
        assert_int_equal(link_ack_decode(&last, f->payload, f->n_payload), TFG_OK);
        n_acks++;
    } else if (f->hdr.msg_id == LINK_MSG_TACTILE_CHUNK) {
        link_tactile_chunk_t c;
        assert_int_equal(link_tactile_chunk_decode(&c, f->payload, f->n_payload), TFG_OK);
        assert_int_equal(c.counts[0], 777u);
        n_chunk_frames++;
    } else if (f->hdr.msg_id == LINK_MSG_STATE) {
        n_state_frames++;
    }
}

static void drain(void)
{
    (void)lsf_drain(&srv, &host_dec, 64u, count_frame, NULL);
}

static link_msg_t cmd(uint8_t id, uint8_t n_frames)
{
    link_msg_t m;
    memset(&m, 0, sizeof(m));
    m.id = id;
    if (id == LINK_MSG_TACTILE_BASELINE) {
        m.u.tactile_baseline.n_frames = n_frames;
    } else {
        m.u.tactile_request.n_frames = n_frames;
    }
    return m;
}

// ---- tests ------------------------------------------------------------------------------
static void test_baseline_is_acked_with_the_tactile_verdict(void **state)
{
    (void)state;
    reset(&lsf_ops);
    lsf.baseline_rc = TFG_ERR_TACT_NOT_AT_REST;
    link_msg_t m = cmd(LINK_MSG_TACTILE_BASELINE, 9u);
    send_msg(&m);
    drain();
    assert_int_equal(n_acks, 1);
    assert_int_equal(last.cmd_id, LINK_MSG_TACTILE_BASELINE);
    assert_int_equal(last.err, TFG_ERR_TACT_NOT_AT_REST);
    assert_int_equal(lsf.baseline_n, 9u);
    lsf.baseline_rc = TFG_OK;
    send_msg(&m);
    drain();
    assert_int_equal(last.err, TFG_OK);
}

static void test_request_is_handed_to_the_tactile_side(void **state)
{
    (void)state;
    reset(&lsf_ops);
    link_msg_t m = cmd(LINK_MSG_TACTILE_REQUEST, 3u);
    send_msg(&m);
    drain();
    assert_int_equal(last.err, TFG_OK);
    assert_int_equal(lsf.requested, 3u);
}

static void test_a_build_without_pads_refuses_both_commands(void **state)
{
    (void)state;
    reset(&lsf_basic_ops);
    link_msg_t m = cmd(LINK_MSG_TACTILE_BASELINE, 1u);
    send_msg(&m);
    drain();
    assert_int_equal(last.err, TFG_ERR_LINK_UNKNOWN_MSG);
    m = cmd(LINK_MSG_TACTILE_REQUEST, 1u);
    send_msg(&m);
    drain();
    assert_int_equal(last.err, TFG_ERR_LINK_UNKNOWN_MSG);
    link_srv_poll(&srv, 1u, 2000u); // and no chunk callback to call: nothing breaks
    drain();
    assert_int_equal(n_chunk_frames, 0);
}

static void test_chunks_leave_with_the_configured_decimation_and_spare_a_state_slot(void **s)
{
    (void)s;
    reset(&lsf_ops);
    link_msg_t m;
    memset(&m, 0, sizeof(m));
    m.id = LINK_MSG_TELEMETRY_CONFIG;
    m.u.telemetry_config.state_decimation = 1u;
    m.u.telemetry_config.tactile_decimation = 4u;
    send_msg(&m);
    drain();
    assert_int_equal(last.err, TFG_OK);
    lsf.chunks_left = 100u; // more than the queue holds
    link_srv_poll(&srv, 1u, 2000u);
    assert_int_equal(lsf.decimation, 4u);
    // The queue is full but for one slot: the next state still fits.
    assert_int_equal(link_txq_room(&srv.txq, LINK_CLASS_TELEMETRY), 1u);
    link_srv_poll(&srv, 2u, 3000u);
    assert_int_equal(link_txq_room(&srv.txq, LINK_CLASS_TELEMETRY), 0u);
    drain();
    assert_int_equal(n_state_frames, 1);
    assert_int_equal(n_chunk_frames, LINK_TXQ_TLM_SLOTS - 1);
    assert_int_equal(srv.txq.st.tlm_dropped, 0u);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_baseline_is_acked_with_the_tactile_verdict),
        cmocka_unit_test(test_request_is_handed_to_the_tactile_side),
        cmocka_unit_test(test_a_build_without_pads_refuses_both_commands),
        cmocka_unit_test(test_chunks_leave_with_the_configured_decimation_and_spare_a_state_slot),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
