// SPDX-License-Identifier: Apache-2.0
// The link server against a fake grip: frames in, frames out, through the
// production decoder, codecs and transmit queue.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "link/link_codec.h"
#include "link/link_crc32.h"
#include "link_srv.h"
#include "link_srv_fakes.h"

// -- host side (the fake grip is lsf, link_srv_fakes.c) ---------------------------------------
static link_srv_t srv;
static uint16_t host_seq;

typedef struct {
    uint8_t id;
    uint16_t seq;
    uint16_t n;
    uint8_t payload[LINK_MAX_PAYLOAD];
} got_frame_t;

#define MAX_GOT 64
static got_frame_t got[MAX_GOT];
static int n_got;
static link_decoder_t host_dec;

static int setup(void **state)
{
    (void)state;
    lsf_reset();
    host_seq = 0;
    n_got = 0;
    link_srv_init(&srv, &lsf_ops);
    link_decoder_init(&host_dec, LINK_DIR_TO_HOST);
    return 0;
}

static size_t frame_raw(uint8_t id, uint16_t seq, const uint8_t *payload, size_t n, uint8_t *out)
{
    size_t len = lsf_frame(id, seq, seq == 0u ? LINK_FLAG_SYNC : 0u, 0u, payload, n, out);
    assert_true(len > 0u);
    return len;
}

// Send message m as the next host frame; returns its sequence number.
static uint16_t send_msg(const link_msg_t *m)
{
    uint16_t seq = host_seq++;
    assert_true(lsf_send_msg(&srv, m, seq, 1000u));
    return seq;
}

static void keep_frame(const link_frame_t *f, void *ctx)
{
    (void)ctx;
    assert_true(n_got < MAX_GOT);
    got[n_got].id = f->hdr.msg_id;
    got[n_got].seq = f->hdr.seq;
    got[n_got].n = f->n_payload;
    memcpy(got[n_got].payload, f->payload, f->n_payload);
    n_got++;
}

// Pull everything queued and decode it into got[].
static void drain(void)
{
    (void)lsf_drain(&srv, &host_dec, 64u, keep_frame, NULL);
}

static link_ack_t last_ack(void)
{
    drain();
    link_ack_t a;
    memset(&a, 0, sizeof(a));
    for (int i = n_got - 1; i >= 0; i--) {
        if (got[i].id == LINK_MSG_ACK) {
            assert_int_equal(link_ack_decode(&a, got[i].payload, got[i].n), TFG_OK);
            return a;
        }
    }
    fail_msg("no ack");
    return a;
}

static link_msg_t grasp_msg(int32_t force, int32_t ceiling)
{
    link_msg_t m;
    memset(&m, 0, sizeof(m));
    m.id = LINK_MSG_GRASP;
    m.u.grasp.force_mN = force;
    m.u.grasp.ceiling_mN = ceiling;
    m.u.grasp.speed_mm_s = 20;
    m.u.grasp.width_hint_um = 30000;
    return m;
}

static int count_id(uint8_t id)
{
    int c = 0;
    for (int i = 0; i < n_got; i++) {
        c += got[i].id == id;
    }
    return c;
}

// -- tests -------------------------------------------------------------------------------------
static void test_hello_is_answered_with_versions_hash_and_identity(void **state)
{
    (void)state;
    link_msg_t m = {.id = LINK_MSG_HELLO};
    m.u.hello.proto_version = LINK_PROTO_VERSION;
    m.u.hello.schema_hash = 0x12345678u; // a host of another schema still learns who we are
    send_msg(&m);
    drain();
    assert_int_equal(n_got, 1);
    assert_int_equal(got[0].id, LINK_MSG_HELLO_REPLY);
    link_hello_reply_t r;
    assert_int_equal(link_hello_reply_decode(&r, got[0].payload, got[0].n), TFG_OK);
    assert_int_equal(r.proto_version, LINK_PROTO_VERSION);
    assert_int_equal(r.schema_hash, LINK_SCHEMA_HASH);
    assert_int_equal(r.fw_version_major, 7);
    assert_int_equal(r.calib_id, 99);
    assert_int_equal(r.max_payload, LINK_MAX_PAYLOAD);
}

static void test_grasp_reaches_the_grip_with_units_converted(void **state)
{
    (void)state;
    link_msg_t m = grasp_msg(5000, 10000);
    uint16_t seq = send_msg(&m);
    link_ack_t a = last_ack();
    assert_int_equal(a.err, TFG_OK);
    assert_int_equal(a.cmd_id, LINK_MSG_GRASP);
    assert_int_equal(a.cmd_seq, seq);
    assert_int_equal(lsf.n_grasp, 1);
    assert_int_equal(lsf.last_force, 5000);
    assert_int_equal(lsf.last_ceiling, 10000);
    assert_int_equal(lsf.last_speed, 20000); // mm/s on the wire, um/s in the grip
    assert_int_equal(lsf.last_hint, 30000);
    assert_true(lsf.n_alive >= 1);
}

static void test_grasp_above_its_ceiling_is_refused_and_not_obeyed(void **state)
{
    (void)state;
    link_msg_t m = grasp_msg(12000, 10000);
    send_msg(&m);
    link_ack_t a = last_ack();
    assert_int_equal(a.err, TFG_ERR_LIMIT_FORCE);
    assert_int_equal(a.detail, 10000);
    assert_int_equal(lsf.n_grasp, 0);
}

static void test_grasp_ceiling_above_hard_ceiling_is_refused(void **state)
{
    (void)state;
    link_msg_t m = grasp_msg(5000, 60000);
    send_msg(&m);
    // The schema bounds the field by the hard ceiling: refused at decode, never reaching the
    // grasp (the host's encoder refuses it first).
    assert_int_equal(last_ack().err, TFG_ERR_LINK_FIELD_RANGE);
    assert_int_equal(lsf.n_grasp, 0);
}

static void test_grasp_below_force_floor_is_refused(void **state)
{
    (void)state;
    link_msg_t m = grasp_msg(100, 0);
    send_msg(&m);
    assert_int_equal(last_ack().err, TFG_ERR_LIMIT_FORCE_FLOOR);
    assert_int_equal(lsf.n_grasp, 0);
}

static void test_field_outside_schema_range_is_nacked_not_executed(void **state)
{
    (void)state;
    uint8_t p[LINK_GRASP_LEN];
    memset(p, 0, sizeof(p));
    link_put_i32(&p[0], 200000); // force above the schema's 100000 mN
    uint8_t wire[LINK_FRAME_MAX_WIRE];
    size_t len = frame_raw(LINK_MSG_GRASP, 0u, p, sizeof(p), wire);
    assert_int_equal(link_srv_rx(&srv, wire, len, 0u), len);
    assert_int_equal(last_ack().err, TFG_ERR_LINK_FIELD_RANGE);
    assert_int_equal(lsf.n_grasp, 0);
}

static void test_set_force_above_present_ceiling_is_refused(void **state)
{
    (void)state;
    lsf.state = LINK_GRASP_STATE_HOLDING;
    lsf.ceiling_mN = 8000;
    link_msg_t m = {.id = LINK_MSG_SET_FORCE};
    m.u.set_force.force_mN = 9000;
    send_msg(&m);
    link_ack_t a = last_ack();
    assert_int_equal(a.err, TFG_ERR_LIMIT_FORCE);
    assert_int_equal(a.detail, 8000);
    assert_int_equal(lsf.n_set_force, 0);
    m.u.set_force.force_mN = 7000;
    send_msg(&m);
    assert_int_equal(last_ack().err, TFG_OK);
    assert_int_equal(lsf.n_set_force, 1);
}

static void test_grip_refusal_travels_in_the_ack(void **state)
{
    (void)state;
    lsf.rc = TFG_ERR_GRASP_NOT_READY;
    link_msg_t m = grasp_msg(5000, 0);
    send_msg(&m);
    assert_int_equal(last_ack().err, TFG_ERR_GRASP_NOT_READY);
    assert_int_equal(srv.st.refused, 1);
}

static void test_duplicate_command_gets_the_same_ack_and_runs_once(void **state)
{
    (void)state;
    link_msg_t m = grasp_msg(5000, 0);
    uint8_t payload[LINK_MAX_PAYLOAD];
    size_t n = 0u;
    assert_int_equal(link_msg_encode(&m, payload, sizeof(payload), &n), TFG_OK);
    uint8_t wire[LINK_FRAME_MAX_WIRE];
    size_t len = frame_raw(LINK_MSG_GRASP, 0u, payload, n, wire);
    assert_int_equal(link_srv_rx(&srv, wire, len, 0u), len);
    len = frame_raw(LINK_MSG_GRASP, 1u, payload, n, wire);
    assert_int_equal(link_srv_rx(&srv, wire, len, 0u), len);
    assert_int_equal(link_srv_rx(&srv, wire, len, 0u), len); // retransmission of seq 1
    drain();
    assert_int_equal(lsf.n_grasp, 2);
    assert_int_equal(count_id(LINK_MSG_ACK), 3);
    assert_memory_equal(got[1].payload, got[2].payload, LINK_ACK_LEN);
    assert_int_equal(srv.st.dup, 1);
}

// A host that lost the port re-sends its last command after a new hello (same numbering): the
// command's first answer comes back, and the grip does not run it again.
static void test_a_command_resent_after_a_hello_gets_its_first_answer_and_runs_once(void **state)
{
    (void)state;
    link_msg_t m = grasp_msg(5000, 0);
    uint8_t payload[LINK_MAX_PAYLOAD];
    size_t n = 0u;
    assert_int_equal(link_msg_encode(&m, payload, sizeof(payload), &n), TFG_OK);
    link_msg_t h;
    memset(&h, 0, sizeof(h));
    h.id = LINK_MSG_HELLO;
    h.u.hello.proto_version = LINK_PROTO_VERSION;
    (void)send_msg(&h); // seq 0, SYNC: the session starts
    uint8_t wire[LINK_FRAME_MAX_WIRE];
    size_t len = frame_raw(LINK_MSG_GRASP, 1u, payload, n, wire);
    assert_int_equal(link_srv_rx(&srv, wire, len, 0u), len);
    uint8_t hp[LINK_MAX_PAYLOAD];
    size_t hn = 0u;
    assert_int_equal(link_msg_encode(&h, hp, sizeof(hp), &hn), TFG_OK);
    uint8_t hw[LINK_FRAME_MAX_WIRE];
    size_t hlen = frame_raw(LINK_MSG_HELLO, 2u, hp, hn, hw); // no SYNC: the session goes on
    assert_int_equal(link_srv_rx(&srv, hw, hlen, 0u), hlen);
    assert_int_equal(link_srv_rx(&srv, hw, hlen, 0u), hlen); // a repeated hello: answered again
    assert_int_equal(link_srv_rx(&srv, wire, len, 0u), len); // the grasp, re-sent
    drain();
    assert_int_equal(lsf.n_grasp, 1);
    assert_int_equal(count_id(LINK_MSG_HELLO_REPLY), 3);
    assert_int_equal(count_id(LINK_MSG_ACK), 2);
    assert_int_equal(got[1].id, LINK_MSG_ACK);
    assert_int_equal(got[n_got - 1].id, LINK_MSG_ACK);
    assert_memory_equal(got[1].payload, got[n_got - 1].payload, LINK_ACK_LEN); // first answer
}

static void test_ping_is_answered_with_its_nonce(void **state)
{
    (void)state;
    link_msg_t m = {.id = LINK_MSG_PING};
    m.u.ping.nonce = 0xCAFEF00Du;
    send_msg(&m);
    drain();
    assert_int_equal(got[0].id, LINK_MSG_PONG);
    link_pong_t p;
    assert_int_equal(link_pong_decode(&p, got[0].payload, got[0].n), TFG_OK);
    assert_int_equal(p.nonce, 0xCAFEF00Du);
    assert_int_equal(p.rx_t_us, 1000u);
}

static void test_commands_a_grip_does_not_offer_are_refused_as_unsupported(void **state)
{
    (void)state;
    link_srv_init(&srv, &lsf_basic_ops);
    link_msg_t m = {.id = LINK_MSG_REBOOT};
    m.u.reboot.magic = 0x52424F54u;
    send_msg(&m);
    assert_int_equal(last_ack().err, TFG_ERR_LINK_UNSUPPORTED);
    link_msg_t g = {.id = LINK_MSG_CALIB_GET};
    send_msg(&g);
    assert_int_equal(last_ack().err, TFG_ERR_LINK_UNSUPPORTED);
    link_msg_t mv = {.id = LINK_MSG_MOVE_TO};
    mv.u.move_to.width_um = 1000u;
    send_msg(&mv);
    assert_int_equal(last_ack().err, TFG_ERR_GRASP_MODE);
}

static void test_set_mode_refused_outside_idle_and_for_other_modes(void **state)
{
    (void)state;
    link_msg_t m = {.id = LINK_MSG_SET_MODE};
    m.u.set_mode.mode = LINK_MODE_FORCE;
    send_msg(&m);
    assert_int_equal(last_ack().err, TFG_OK);
    m.u.set_mode.mode = LINK_MODE_POSITION;
    send_msg(&m);
    assert_int_equal(last_ack().err, TFG_ERR_GRASP_ARG);
    lsf.state = LINK_GRASP_STATE_HOLDING;
    m.u.set_mode.mode = LINK_MODE_FORCE;
    send_msg(&m);
    assert_int_equal(last_ack().err, TFG_ERR_GRASP_STATE);
}

static void run_ticks(uint32_t from, uint32_t n)
{
    for (uint32_t t = from; t < from + n; t++) {
        link_srv_poll(&srv, t, t * 1000u);
        drain();
    }
}

static void test_state_telemetry_follows_the_decimation(void **state)
{
    (void)state;
    run_ticks(0u, 101u); // default: every 10th tick
    assert_int_equal(count_id(LINK_MSG_STATE), 10);
    link_msg_t m = {.id = LINK_MSG_TELEMETRY_CONFIG};
    m.u.telemetry_config.state_decimation = 1u;
    send_msg(&m);
    n_got = 0;
    run_ticks(101u, 50u);
    assert_int_equal(count_id(LINK_MSG_STATE), 50);
    link_state_t s;
    assert_int_equal(link_state_decode(&s, got[n_got - 1].payload, got[n_got - 1].n), TFG_OK);
    assert_int_equal(s.est_force_mN, 1234);
    assert_int_equal(s.last_cmd_seq, 0u);
}

static void test_telemetry_is_dropped_and_counted_when_the_queue_is_full(void **state)
{
    (void)state;
    link_msg_t m = {.id = LINK_MSG_TELEMETRY_CONFIG};
    m.u.telemetry_config.state_decimation = 1u;
    send_msg(&m);
    for (uint32_t t = 0u; t < 40u; t++) { // nobody pulls: the queue fills
        link_srv_poll(&srv, t, t * 1000u);
    }
    assert_int_equal(srv.txq.st.tlm_queued + srv.txq.st.tlm_dropped, 39u);
    assert_true(srv.txq.st.tlm_dropped >= 39u - LINK_TXQ_TLM_SLOTS);
    link_msg_t p = {.id = LINK_MSG_PING}; // a command is still answered
    send_msg(&p);
    drain();
    assert_int_equal(count_id(LINK_MSG_PONG), 1);
    uint32_t dropped = srv.txq.st.tlm_dropped;
    n_got = 0;
    link_srv_poll(&srv, 40u, 40000u); // the next sample after the queue drained
    drain();
    link_state_t s;
    int last = -1;
    for (int i = 0; i < n_got; i++) {
        if (got[i].id == LINK_MSG_STATE) {
            last = i;
        }
    }
    assert_true(last >= 0);
    assert_int_equal(link_state_decode(&s, got[last].payload, got[last].n), TFG_OK);
    assert_int_equal(s.tlm_dropped, dropped); // the host sees the count
}

static void test_reading_stops_while_the_reply_queue_is_full(void **state)
{
    (void)state;
    uint8_t wire[(LINK_TXQ_PRIO_SLOTS + 2u) * 32u];
    size_t len = 0u;
    uint8_t p[4] = {1, 2, 3, 4};
    for (uint16_t i = 0u; i < LINK_TXQ_PRIO_SLOTS + 2u; i++) {
        len += frame_raw(LINK_MSG_PING, i, p, sizeof(p), &wire[len]);
    }
    size_t used = link_srv_rx(&srv, wire, len, 0u);
    assert_true(used < len); // held back, not dropped
    assert_true(srv.st.rx_held >= 1u);
    drain();
    assert_int_equal(count_id(LINK_MSG_PONG), LINK_TXQ_PRIO_SLOTS);
    assert_int_equal(link_srv_rx(&srv, &wire[used], len - used, 0u), len - used);
    drain();
    assert_int_equal(count_id(LINK_MSG_PONG), LINK_TXQ_PRIO_SLOTS + 2u);
}

static void test_events_leave_a_slot_for_replies(void **state)
{
    (void)state;
    lsf.events_left = 20;
    link_srv_poll(&srv, 0u, 0u);
    assert_int_equal(link_txq_room(&srv.txq, LINK_CLASS_REPLY), 1u);
    link_msg_t p = {.id = LINK_MSG_PING};
    send_msg(&p);
    drain();
    assert_int_equal(count_id(LINK_MSG_PONG), 1);
    assert_int_equal(count_id(LINK_MSG_EVENT), LINK_TXQ_PRIO_SLOTS - 1u);
}

static void test_move_to_is_refused_outside_position_mode_with_the_mode(void **state)
{
    (void)state;
    link_msg_t m = {.id = LINK_MSG_MOVE_TO};
    m.u.move_to.width_um = 40000u;
    send_msg(&m);
    link_ack_t a = last_ack();
    assert_int_equal(a.err, TFG_ERR_GRASP_MODE);
    assert_int_equal(a.detail, LINK_MODE_FORCE);
    assert_int_equal(lsf.n_move, 0);
    lsf.mode = LINK_MODE_POSITION;
    send_msg(&m);
    assert_int_equal(last_ack().err, TFG_OK);
    assert_int_equal(lsf.n_move, 1);
    assert_int_equal(lsf.last_width, 40000);
    assert_int_equal(lsf.last_move_ceiling, LINK_SRV_HARD_CEILING_mN); // 0 = the hard ceiling
}

static void test_move_to_ceiling_above_hard_ceiling_is_refused(void **state)
{
    (void)state;
    lsf.mode = LINK_MODE_POSITION;
    link_msg_t m = {.id = LINK_MSG_MOVE_TO};
    m.u.move_to.ceiling_mN = LINK_SRV_HARD_CEILING_mN + 1;
    send_msg(&m);
    link_ack_t a = last_ack();
    assert_int_equal(a.err, TFG_ERR_LINK_FIELD_RANGE); // the schema's bound, at decode
    assert_int_equal(lsf.n_move, 0);
}

static uint8_t blob[300];

static void fill_blob(void)
{
    for (size_t i = 0u; i < sizeof(blob); i++) {
        blob[i] = (uint8_t)(i * 7u + 3u);
    }
}

static link_ack_t put_chunk(uint16_t total, uint16_t offset, uint16_t n)
{
    link_msg_t m = {.id = LINK_MSG_CALIB_PUT};
    m.u.calib_put.total_len = total;
    m.u.calib_put.offset = offset;
    m.u.calib_put.n_data = n;
    memcpy(m.u.calib_put.data, &blob[offset], n);
    send_msg(&m);
    return last_ack();
}

static link_ack_t commit(uint16_t total, uint32_t crc, uint32_t id)
{
    link_msg_t m = {.id = LINK_MSG_CALIB_COMMIT};
    m.u.calib_commit.total_len = total;
    m.u.calib_commit.blob_crc32 = crc;
    m.u.calib_commit.calib_id = id;
    send_msg(&m);
    return last_ack();
}

static void test_calib_put_in_chunks_then_commit_stores_the_blob(void **state)
{
    (void)state;
    fill_blob();
    link_ack_t a = put_chunk(300u, 0u, 256u);
    assert_int_equal(a.err, TFG_OK);
    assert_int_equal(a.detail, 256); // bytes staged so far
    assert_int_equal(put_chunk(300u, 256u, 44u).err, TFG_OK);
    assert_int_equal(lsf.n_calib_put, 0); // nothing is stored before the commit
    assert_int_equal(commit(300u, link_crc32(0u, blob, 300u), 77u).err, TFG_OK);
    assert_int_equal(lsf.n_calib_put, 1);
    assert_int_equal(lsf.calib_len, 300u);
    assert_memory_equal(lsf.calib_store, blob, 300u);
    assert_int_equal(lsf.calib_stored_id, 77u);
}

static void test_calib_commit_with_a_wrong_crc_is_refused_and_stores_nothing(void **state)
{
    (void)state;
    fill_blob();
    put_chunk(100u, 0u, 100u);
    link_ack_t a = commit(100u, link_crc32(0u, blob, 100u) ^ 1u, 5u);
    assert_int_equal(a.err, TFG_ERR_CAL_STAGE_CRC);
    assert_int_equal(lsf.n_calib_put, 0);
    // The staging is spent: a second commit has nothing to store.
    assert_int_equal(commit(100u, link_crc32(0u, blob, 100u), 5u).err, TFG_ERR_CAL_STAGE_LENGTH);
}

static void test_calib_chunks_out_of_order_or_short_are_refused_with_the_offset(void **state)
{
    (void)state;
    fill_blob();
    put_chunk(300u, 0u, 100u);
    link_ack_t a = put_chunk(300u, 200u, 50u); // a gap: 100..199 never came
    assert_int_equal(a.err, TFG_ERR_CAL_STAGE_LENGTH);
    assert_int_equal(a.detail, 100); // the offset the device expects next
    a = commit(300u, link_crc32(0u, blob, 300u), 1u);
    assert_int_equal(a.err, TFG_ERR_CAL_STAGE_LENGTH);
    assert_int_equal(a.detail, 100); // staged bytes
    assert_int_equal(lsf.n_calib_put, 0);
}

static void test_calib_chunk_beyond_its_blob_or_the_buffer_is_refused(void **state)
{
    (void)state;
    fill_blob();
    assert_int_equal(put_chunk(50u, 0u, 60u).err, TFG_ERR_LINK_FIELD_RANGE);
    link_ack_t a = put_chunk(LINK_SRV_CALIB_MAX_BYTES + 1u, 0u, 10u);
    assert_int_equal(a.err, TFG_ERR_CAL_STAGE_LENGTH);
    assert_int_equal(a.detail, LINK_SRV_CALIB_MAX_BYTES);
}

static void test_calib_refused_by_the_grip_travels_in_the_ack(void **state)
{
    (void)state;
    fill_blob();
    lsf.calib_rc = TFG_ERR_CAL_UNIT;
    put_chunk(40u, 0u, 40u);
    assert_int_equal(commit(40u, link_crc32(0u, blob, 40u), 1u).err, TFG_ERR_CAL_UNIT);
}

static link_calib_chunk_t get_chunk(uint16_t offset)
{
    link_msg_t m = {.id = LINK_MSG_CALIB_GET};
    m.u.calib_get.offset = offset;
    send_msg(&m);
    drain();
    link_calib_chunk_t c;
    memset(&c, 0, sizeof(c));
    assert_int_equal(got[n_got - 1].id, LINK_MSG_CALIB_CHUNK);
    assert_int_equal(link_calib_chunk_decode(&c, got[n_got - 1].payload, got[n_got - 1].n), TFG_OK);
    return c;
}

static void test_calib_get_reads_the_record_in_chunks_with_its_crc(void **state)
{
    (void)state;
    fill_blob();
    memcpy(lsf.calib_store, blob, 300u);
    lsf.calib_len = 300u;
    lsf.calib_stored_id = 42u;
    link_calib_chunk_t c = get_chunk(0u);
    assert_int_equal(c.total_len, 300u);
    assert_int_equal(c.calib_id, 42u);
    assert_int_equal(c.n_data, LINK_CALIB_CHUNK_DATA_MAX);
    assert_int_equal(c.blob_crc32, link_crc32(0u, blob, 300u));
    assert_memory_equal(c.data, blob, c.n_data);
    c = get_chunk(256u);
    assert_int_equal(c.n_data, 44u);
    assert_memory_equal(c.data, &blob[256], 44u);
    c = get_chunk(300u);
    assert_int_equal(c.n_data, 0u); // past the end: empty
}

static void test_reboot_needs_its_magic_and_reaches_the_grip(void **state)
{
    (void)state;
    link_msg_t m = {.id = LINK_MSG_REBOOT};
    m.u.reboot.magic = 0x52424F54u;
    uint8_t p[4];
    link_put_u32(p, 0x52424F55u); // one off: a stray frame
    uint8_t wire[LINK_FRAME_MAX_WIRE];
    size_t len = frame_raw(LINK_MSG_REBOOT, host_seq++, p, sizeof(p), wire);
    assert_int_equal(link_srv_rx(&srv, wire, len, 0u), len);
    assert_int_equal(last_ack().err, TFG_ERR_LINK_FIELD_RANGE);
    assert_int_equal(lsf.n_reboot, 0);
    send_msg(&m);
    assert_int_equal(last_ack().err, TFG_OK);
    assert_int_equal(lsf.n_reboot, 1);
    link_msg_t b = {.id = LINK_MSG_BOOTLOADER};
    b.u.bootloader.magic = 0x44465521u;
    send_msg(&b);
    assert_int_equal(last_ack().err, TFG_OK);
    assert_int_equal(lsf.n_boot, 1);
    assert_int_equal(lsf.n_reboot, 1);
}

static void test_calib_drive_needs_its_magic_and_reaches_the_grip_with_both_pwms(void **state)
{
    (void)state;
    lsf.n_calib_drive = 0;
    uint8_t p[8];
    link_put_u16(p, 40u);
    link_put_u16(&p[2], (uint16_t)-12);
    link_put_u32(&p[4], 0x43414C45u); // one off: a stray frame
    uint8_t wire[LINK_FRAME_MAX_WIRE];
    size_t len = frame_raw(LINK_MSG_CALIB_DRIVE, host_seq++, p, sizeof(p), wire);
    assert_int_equal(link_srv_rx(&srv, wire, len, 0u), len);
    assert_int_equal(last_ack().err, TFG_ERR_LINK_FIELD_RANGE);
    assert_int_equal(lsf.n_calib_drive, 0);
    link_msg_t m = {.id = LINK_MSG_CALIB_DRIVE};
    m.u.calib_drive.magic = 0x43414C44u;
    m.u.calib_drive.pwm[0] = 40;
    m.u.calib_drive.pwm[1] = -12;
    send_msg(&m);
    assert_int_equal(last_ack().err, TFG_OK);
    assert_int_equal(lsf.n_calib_drive, 1);
    assert_int_equal(lsf.last_pwm[0], 40);
    assert_int_equal(lsf.last_pwm[1], -12);
    m.u.calib_drive.pwm[0] = 300; // clamped by the grip: still an OK ack, detail the clamp
    send_msg(&m);
    link_ack_t a = last_ack();
    assert_int_equal(a.err, TFG_OK);
    assert_int_equal(a.detail, TFG_ERR_LIMIT_PWM);
    link_msg_t t = {.id = LINK_MSG_SET_THERMAL_MODE};
    t.u.set_thermal_mode.thermal_mode = LINK_THERMAL_MODE_SENSOR;
    send_msg(&t);
    assert_int_equal(last_ack().err, TFG_OK);
    assert_int_equal(lsf.last_thermal_mode, LINK_THERMAL_MODE_SENSOR);
    link_srv_init(&srv, &lsf_basic_ops); // a grip without them: refused, never driven
    send_msg(&m);
    assert_int_equal(last_ack().err, TFG_ERR_LINK_UNSUPPORTED);
    send_msg(&t);
    assert_int_equal(last_ack().err, TFG_ERR_LINK_UNSUPPORTED);
    assert_int_equal(lsf.n_calib_drive, 2);
}

static void
test_leader_spring_reaches_the_grip_within_the_schema_and_its_clamp_is_said(void **state)
{
    (void)state;
    link_msg_t m = {.id = LINK_MSG_SET_LEADER_SPRING};
    m.u.set_leader_spring.stiffness_mN_per_mm = 500u;
    m.u.set_leader_spring.preload_mN = 1000u;
    m.u.set_leader_spring.rest_width_um = 70000u;
    m.u.set_leader_spring.damping_mN_per_mm_s = 20u;
    m.u.set_leader_spring.push_max_mN = 8000u;
    send_msg(&m);
    assert_int_equal(last_ack().err, TFG_OK);
    assert_int_equal(lsf.n_leader_spring, 1);
    assert_int_equal(lsf.last_spring.rest_width_um, 70000u);
    assert_int_equal(lsf.last_spring.push_max_mN, 8000u);
    m.u.set_leader_spring.stiffness_mN_per_mm = 4000u; // the fake grip clamps this
    send_msg(&m);
    link_ack_t a = last_ack();
    assert_int_equal(a.err, TFG_OK);
    assert_int_equal(a.detail, TFG_ERR_LIMIT_FORCE);
    // A push over the schema's 10 N never reaches the grip.
    uint8_t p[LINK_SET_LEADER_SPRING_LEN];
    size_t n = 0u;
    assert_int_equal(link_set_leader_spring_encode(&m.u.set_leader_spring, p, sizeof(p), &n),
                     TFG_OK);
    link_put_u16(&p[10], 10001u);
    uint8_t wire[LINK_FRAME_MAX_WIRE];
    size_t len = frame_raw(LINK_MSG_SET_LEADER_SPRING, host_seq++, p, n, wire);
    assert_int_equal(link_srv_rx(&srv, wire, len, 0u), len);
    assert_int_equal(last_ack().err, TFG_ERR_LINK_FIELD_RANGE);
    assert_int_equal(lsf.n_leader_spring, 2);
    link_srv_init(&srv, &lsf_basic_ops); // no leader on this grip: refused
    send_msg(&m);
    assert_int_equal(last_ack().err, TFG_ERR_LINK_UNSUPPORTED);
    assert_int_equal(lsf.n_leader_spring, 2);
}

static void test_clear_faults_is_refused_while_their_cause_is_present(void **state)
{
    (void)state;
    lsf.faults = LINK_FAULT_BUS | LINK_FAULT_OVERHEAT;
    link_msg_t m = {.id = LINK_MSG_CLEAR_FAULTS};
    m.u.clear_faults.fault_mask = LINK_FAULT_BUS | LINK_FAULT_LINK_TIMEOUT;
    send_msg(&m);
    link_ack_t a = last_ack();
    assert_int_equal(a.err, TFG_ERR_GRIP_FAULT_ACTIVE);
    assert_int_equal(a.detail, LINK_FAULT_BUS);
    lsf.faults = LINK_FAULT_OVERHEAT; // the bus came back
    send_msg(&m);
    assert_int_equal(last_ack().err, TFG_OK);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_hello_is_answered_with_versions_hash_and_identity, setup),
        cmocka_unit_test_setup(test_grasp_reaches_the_grip_with_units_converted, setup),
        cmocka_unit_test_setup(test_grasp_above_its_ceiling_is_refused_and_not_obeyed, setup),
        cmocka_unit_test_setup(test_grasp_ceiling_above_hard_ceiling_is_refused, setup),
        cmocka_unit_test_setup(test_grasp_below_force_floor_is_refused, setup),
        cmocka_unit_test_setup(test_field_outside_schema_range_is_nacked_not_executed, setup),
        cmocka_unit_test_setup(test_set_force_above_present_ceiling_is_refused, setup),
        cmocka_unit_test_setup(test_grip_refusal_travels_in_the_ack, setup),
        cmocka_unit_test_setup(test_duplicate_command_gets_the_same_ack_and_runs_once, setup),
        cmocka_unit_test_setup(
            test_a_command_resent_after_a_hello_gets_its_first_answer_and_runs_once, setup),
        cmocka_unit_test_setup(test_ping_is_answered_with_its_nonce, setup),
        cmocka_unit_test_setup(test_commands_a_grip_does_not_offer_are_refused_as_unsupported,
                               setup),
        cmocka_unit_test_setup(test_set_mode_refused_outside_idle_and_for_other_modes, setup),
        cmocka_unit_test_setup(test_state_telemetry_follows_the_decimation, setup),
        cmocka_unit_test_setup(test_telemetry_is_dropped_and_counted_when_the_queue_is_full, setup),
        cmocka_unit_test_setup(test_reading_stops_while_the_reply_queue_is_full, setup),
        cmocka_unit_test_setup(test_events_leave_a_slot_for_replies, setup),
        cmocka_unit_test_setup(test_move_to_is_refused_outside_position_mode_with_the_mode, setup),
        cmocka_unit_test_setup(test_move_to_ceiling_above_hard_ceiling_is_refused, setup),
        cmocka_unit_test_setup(test_calib_put_in_chunks_then_commit_stores_the_blob, setup),
        cmocka_unit_test_setup(test_calib_commit_with_a_wrong_crc_is_refused_and_stores_nothing,
                               setup),
        cmocka_unit_test_setup(test_calib_chunks_out_of_order_or_short_are_refused_with_the_offset,
                               setup),
        cmocka_unit_test_setup(test_calib_chunk_beyond_its_blob_or_the_buffer_is_refused, setup),
        cmocka_unit_test_setup(test_calib_refused_by_the_grip_travels_in_the_ack, setup),
        cmocka_unit_test_setup(test_calib_get_reads_the_record_in_chunks_with_its_crc, setup),
        cmocka_unit_test_setup(test_reboot_needs_its_magic_and_reaches_the_grip, setup),
        cmocka_unit_test_setup(
            test_leader_spring_reaches_the_grip_within_the_schema_and_its_clamp_is_said, setup),
        cmocka_unit_test_setup(test_calib_drive_needs_its_magic_and_reaches_the_grip_with_both_pwms,
                               setup),
        cmocka_unit_test_setup(test_clear_faults_is_refused_while_their_cause_is_present, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
