// SPDX-License-Identifier: Apache-2.0
// The link server's tactile commands and frames (link_tactile.c) with fake tactile ops:
// tactile_baseline / tactile_request answered with the ops' verdict, refused without
// pads, and tactile_chunk streaming that never takes state telemetry's last slot.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "link_srv.h"

// ---- fake grip and tactile ops ---------------------------------------------------------
static tfg_err_t fake_baseline_rc;
static uint8_t fake_baseline_n;
static uint8_t fake_requested;
static unsigned fake_chunks_left;
static uint16_t fake_decimation;

static tfg_err_t f_grasp(uint32_t t, int32_t f, int32_t c, int32_t v, int32_t w)
{
    (void)t;
    (void)f;
    (void)c;
    (void)v;
    (void)w;
    return TFG_OK;
}

static tfg_err_t f_set_force(uint32_t t, int32_t f)
{
    (void)t;
    (void)f;
    return TFG_OK;
}

static tfg_err_t f_release(uint32_t t, int32_t w, int32_t v)
{
    (void)t;
    (void)w;
    (void)v;
    return TFG_OK;
}

static tfg_err_t f_stop(uint32_t t, uint8_t mode)
{
    (void)t;
    (void)mode;
    return TFG_OK;
}

static uint8_t f_state(void)
{
    return LINK_GRASP_STATE_IDLE;
}

static void f_sample(link_state_t *out)
{
    memset(out, 0, sizeof(*out));
}

static tfg_err_t f_baseline(uint32_t t, uint8_t n)
{
    (void)t;
    fake_baseline_n = n;
    return fake_baseline_rc;
}

static tfg_err_t f_request(uint32_t t, uint8_t n)
{
    (void)t;
    fake_requested = n;
    return TFG_OK;
}

static bool f_chunk(uint16_t decimation, link_tactile_chunk_t *out)
{
    fake_decimation = decimation;
    if (fake_chunks_left == 0u) {
        return false;
    }
    fake_chunks_left--;
    memset(out, 0, sizeof(*out));
    out->n_rows = 8u;
    out->n_cols = 16u;
    out->n_chunks = 4u;
    out->n_counts = 128u;
    out->counts[0] = 777u;
    return true;
}

static const link_srv_ops_t tact_ops = {
    .grasp = f_grasp,
    .set_force = f_set_force,
    .release = f_release,
    .stop = f_stop,
    .grasp_state = f_state,
    .sample = f_sample,
    .tactile_baseline = f_baseline,
    .tactile_request = f_request,
    .tactile_chunk = f_chunk,
};

static const link_srv_ops_t no_pads_ops = {
    .grasp = f_grasp,
    .set_force = f_set_force,
    .release = f_release,
    .stop = f_stop,
    .grasp_state = f_state,
    .sample = f_sample,
};

// ---- host side --------------------------------------------------------------------------
static link_srv_t srv;
static uint16_t host_seq;
static link_decoder_t host_dec;
static int n_acks;
static link_ack_t last;
static int n_chunk_frames;
static int n_state_frames;

static void reset(const link_srv_ops_t *ops)
{
    fake_baseline_rc = TFG_OK;
    fake_baseline_n = 0u;
    fake_requested = 0u;
    fake_chunks_left = 0u;
    fake_decimation = 0xFFFFu;
    host_seq = 0u;
    n_acks = n_chunk_frames = n_state_frames = 0;
    link_srv_init(&srv, ops);
    link_decoder_init(&host_dec, LINK_DIR_TO_HOST);
}

static void send_msg(const link_msg_t *m)
{
    uint8_t payload[LINK_MAX_PAYLOAD];
    uint8_t wire[LINK_FRAME_MAX_WIRE];
    size_t n = 0u;
    assert_int_equal(link_msg_encode(m, payload, sizeof(payload), &n), TFG_OK);
    uint16_t seq = host_seq++;
    link_hdr_t h = {LINK_PROTO_VERSION, m->id, seq == 0u ? LINK_FLAG_SYNC : 0u, seq, 0u};
    size_t len = link_frame_encode(&h, payload, n, wire, sizeof(wire));
    assert_true(len > 0u);
    assert_int_equal(link_srv_rx(&srv, wire, len, 1000u), len);
}

static void drain(void)
{
    uint8_t buf[64];
    size_t n;
    while ((n = link_srv_pull(&srv, buf, sizeof(buf))) > 0u) {
        for (size_t i = 0u; i < n; i++) {
            link_frame_t f;
            tfg_err_t err;
            if (link_decoder_push(&host_dec, buf[i], &f, &err) != LINK_DEC_FRAME) {
                continue;
            }
            if (f.hdr.msg_id == LINK_MSG_ACK) {
                assert_int_equal(link_ack_decode(&last, f.payload, f.n_payload), TFG_OK);
                n_acks++;
            } else if (f.hdr.msg_id == LINK_MSG_TACTILE_CHUNK) {
                link_tactile_chunk_t c;
                assert_int_equal(link_tactile_chunk_decode(&c, f.payload, f.n_payload), TFG_OK);
                assert_int_equal(c.counts[0], 777u);
                n_chunk_frames++;
            } else if (f.hdr.msg_id == LINK_MSG_STATE) {
                n_state_frames++;
            }
        }
    }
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
    reset(&tact_ops);
    fake_baseline_rc = TFG_ERR_TACT_NOT_AT_REST;
    link_msg_t m = cmd(LINK_MSG_TACTILE_BASELINE, 9u);
    send_msg(&m);
    drain();
    assert_int_equal(n_acks, 1);
    assert_int_equal(last.cmd_id, LINK_MSG_TACTILE_BASELINE);
    assert_int_equal(last.err, TFG_ERR_TACT_NOT_AT_REST);
    assert_int_equal(fake_baseline_n, 9u);
    fake_baseline_rc = TFG_OK;
    send_msg(&m);
    drain();
    assert_int_equal(last.err, TFG_OK);
}

static void test_request_is_handed_to_the_tactile_side(void **state)
{
    (void)state;
    reset(&tact_ops);
    link_msg_t m = cmd(LINK_MSG_TACTILE_REQUEST, 3u);
    send_msg(&m);
    drain();
    assert_int_equal(last.err, TFG_OK);
    assert_int_equal(fake_requested, 3u);
}

static void test_a_build_without_pads_refuses_both_commands(void **state)
{
    (void)state;
    reset(&no_pads_ops);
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
    reset(&tact_ops);
    link_msg_t m;
    memset(&m, 0, sizeof(m));
    m.id = LINK_MSG_TELEMETRY_CONFIG;
    m.u.telemetry_config.state_decimation = 1u;
    m.u.telemetry_config.tactile_decimation = 4u;
    send_msg(&m);
    drain();
    assert_int_equal(last.err, TFG_OK);
    fake_chunks_left = 100u; // more than the queue holds
    link_srv_poll(&srv, 1u, 2000u);
    assert_int_equal(fake_decimation, 4u);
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
