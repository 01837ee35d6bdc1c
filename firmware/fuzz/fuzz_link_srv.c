// SPDX-License-Identifier: Apache-2.0
// Fuzz target for the link server's command handling (firmware/app/link_srv*.c): every
// command the host can send, with any payload, sequence number and grip state, against a
// fake grip that checks what reaches it. Input: a few bytes of grip state, then records
// [msg_id][ctl][len][len payload bytes], each sent as one valid frame (so the fuzzer spends
// its time past the CRC; fuzz_link_frame covers broken framing). ctl picks the sequence
// number (next, repeat, jump), the SYNC flag, whether telemetry ticks run, and how big the
// pieces are that the host pulls. Invariants:
//   - no force request reaching the grip exceeds its ceiling or the hard ceiling, nor goes
//     below the floor; move_to only in POSITION mode, within the hard ceiling;
//   - a record handed to calib_put fits the staging buffer and carries the CRC-32 the
//     host committed;
//   - every frame the server accepts is answered by exactly one reply (or the retained
//     reply of a duplicate), and everything queued comes out as valid frames.
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "link/link_codec.h"
#include "link/link_crc32.h"
#include "link_srv.h"

#define FUZZ_CHECK(cond)                                                                           \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "%s:%d: invariant failed: %s\n", __FILE__, __LINE__, #cond);           \
            abort();                                                                               \
        }                                                                                          \
    } while (0)

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static struct {
    uint8_t state;
    uint8_t mode;
    uint32_t faults;
    int32_t ceiling_mN;
    uint32_t last_commit_crc; // CRC-32 of the last calib_commit frame the host sent
} fake;

static tfg_err_t f_grasp(uint32_t t, int32_t f, int32_t c, int32_t v, int32_t w)
{
    (void)t;
    (void)v;
    (void)w;
    FUZZ_CHECK(c > 0 && c <= LINK_SRV_HARD_CEILING_mN);
    FUZZ_CHECK(f >= LINK_SRV_FORCE_MIN_mN && f <= c);
    fake.ceiling_mN = c;
    return (f & 1) ? TFG_ERR_LIMIT_FORCE : TFG_OK; // some clamps, to cover that path
}

static tfg_err_t f_set_force(uint32_t t, int32_t f)
{
    (void)t;
    FUZZ_CHECK(f >= LINK_SRV_FORCE_MIN_mN && f <= LINK_SRV_HARD_CEILING_mN);
    FUZZ_CHECK(fake.ceiling_mN <= 0 || f <= fake.ceiling_mN);
    return TFG_OK;
}

static tfg_err_t f_release(uint32_t t, int32_t w, int32_t v)
{
    (void)t;
    FUZZ_CHECK(w >= 0 && v >= 0);
    return TFG_OK;
}

static tfg_err_t f_stop(uint32_t t, uint8_t m)
{
    (void)t;
    FUZZ_CHECK(m < LINK_STOP_MODE_COUNT);
    return TFG_OK;
}

static uint8_t f_state(void)
{
    return fake.state;
}

static void f_sample(link_state_t *out)
{
    out->grasp_state = fake.state;
    out->mode = fake.mode;
    out->fault_flags = fake.faults;
    out->ceiling_mN = fake.ceiling_mN;
}

static void f_identify(link_hello_reply_t *out)
{
    out->calib_id = 1u;
}

static tfg_err_t f_move_to(uint32_t t, int32_t w, int32_t v, int32_t c)
{
    (void)t;
    FUZZ_CHECK(fake.mode == LINK_MODE_POSITION);
    FUZZ_CHECK(w >= 0 && w <= 200000 && v >= 0);
    FUZZ_CHECK(c > 0 && c <= LINK_SRV_HARD_CEILING_mN);
    return TFG_OK;
}

static uint8_t stored[LINK_SRV_CALIB_MAX_BYTES];
static uint16_t stored_n;

static uint16_t f_calib_get(uint8_t *out, uint32_t *id)
{
    memcpy(out, stored, stored_n);
    *id = 7u;
    return stored_n;
}

static tfg_err_t f_calib_put(uint32_t t, const uint8_t *rec, uint16_t n, uint32_t id)
{
    (void)t;
    FUZZ_CHECK(n >= 1u && n <= LINK_SRV_CALIB_MAX_BYTES);
    FUZZ_CHECK(link_crc32(0u, rec, n) == fake.last_commit_crc);
    if (id & 1u) {
        return TFG_ERR_CAL_STAGE_ID;
    }
    memcpy(stored, rec, n);
    stored_n = n;
    return TFG_OK;
}

static tfg_err_t f_reboot(uint32_t t, bool boot)
{
    (void)t;
    return boot ? TFG_ERR_LINK_UNSUPPORTED : TFG_OK;
}

static tfg_err_t f_clear(uint32_t t, uint32_t mask, uint32_t *still)
{
    (void)t;
    *still = fake.faults & mask;
    return TFG_OK;
}

static const link_srv_ops_t fuzz_ops = {
    .grasp = f_grasp,
    .set_force = f_set_force,
    .release = f_release,
    .stop = f_stop,
    .grasp_state = f_state,
    .sample = f_sample,
    .identify = f_identify,
    .move_to = f_move_to,
    .calib_get = f_calib_get,
    .calib_put = f_calib_put,
    .reboot = f_reboot,
    .clear_faults = f_clear,
};

static link_srv_t srv;
static link_decoder_t host_dec;

static bool is_reply(uint8_t id)
{
    return id == LINK_MSG_ACK || id == LINK_MSG_HELLO_REPLY || id == LINK_MSG_CALIB_CHUNK ||
           id == LINK_MSG_PONG;
}

// Pull everything in pieces of `piece` bytes; returns the replies seen (count).
static uint32_t fuzz_drain(size_t piece)
{
    uint8_t buf[LINK_FRAME_MAX_WIRE];
    uint32_t replies = 0u;
    size_t n;
    while ((n = link_srv_pull(&srv, buf, piece)) > 0u) {
        for (size_t i = 0u; i < n; i++) {
            link_frame_t f;
            tfg_err_t e = TFG_OK;
            link_dec_result_t r = link_decoder_push(&host_dec, buf[i], &f, &e);
            FUZZ_CHECK(r != LINK_DEC_ERROR);
            if (r == LINK_DEC_FRAME) {
                static link_msg_t m; // what the device sends must decode as its message
                FUZZ_CHECK(link_msg_decode(&m, f.hdr.msg_id, f.payload, f.n_payload) == TFG_OK);
                replies += is_reply(f.hdr.msg_id) ? 1u : 0u;
            }
        }
    }
    FUZZ_CHECK(!link_srv_tx_pending(&srv));
    return replies;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    memset(&fake, 0, sizeof(fake));
    stored_n = 0u;
    size_t i = 0u;
    if (size >= 3u) {
        fake.state = (uint8_t)(data[0] % LINK_GRASP_STATE_COUNT);
        fake.mode = (uint8_t)(data[1] % LINK_MODE_COUNT);
        fake.faults = (uint32_t)data[2] & LINK_FAULT_ALL;
        fake.ceiling_mN = (int32_t)(data[2] >> 3) * 2000;
        i = 3u;
    }
    link_srv_init(&srv, &fuzz_ops);
    link_decoder_init(&host_dec, LINK_DIR_TO_HOST);
    uint16_t seq = 0u;
    uint32_t now_us = 0u;
    uint32_t ticks = 0u;
    while (i + 3u <= size) {
        uint8_t id = data[i];
        uint8_t ctl = data[i + 1u];
        size_t len = data[i + 2u];
        i += 3u;
        if (ctl & 0x80u) {
            len += 256u; // room for full calibration chunks
        }
        len = len < size - i ? len : size - i;
        len = len < LINK_MAX_PAYLOAD ? len : LINK_MAX_PAYLOAD;
        switch (ctl & 3u) {
        case 0u:
            seq++;
            break;
        case 1u:
            break; // same number again: a retransmission
        case 2u:
            seq = (uint16_t)(seq + 1u + (ctl >> 2 & 0x1Fu) * 97u); // a jump (lost frames, stale)
            break;
        default:
            seq = (uint16_t)(seq - (ctl >> 2 & 0x7u)); // older
            break;
        }
        if (id == LINK_MSG_CALIB_COMMIT && len >= LINK_CALIB_COMMIT_LEN) {
            fake.last_commit_crc = link_get_u32(&data[i + 2u]);
        }
        link_hdr_t h = {LINK_PROTO_VERSION, id, (ctl & 0x40u) ? LINK_FLAG_SYNC : 0u, seq, now_us};
        uint8_t wire[LINK_FRAME_MAX_WIRE];
        size_t n = link_frame_encode(&h, &data[i], len, wire, sizeof(wire));
        i += len;
        uint32_t frames_before = srv.dec.st.frames;
        size_t used = n > 0u ? link_srv_rx(&srv, wire, n, now_us) : 0u;
        FUZZ_CHECK(used == n); // drained after every frame: the reply queue always has room
        uint32_t accepted = srv.dec.st.frames - frames_before;
        if (ctl & 0x20u) {
            ticks += 1u + (ctl >> 2 & 0x7u);
            link_srv_poll(&srv, ticks, now_us);
        }
        uint32_t replies = fuzz_drain(1u + (size_t)(ctl % 67u));
        FUZZ_CHECK(replies == accepted);
        now_us += 1000u * (1u + (ctl & 0xFu));
    }
    return 0;
}
