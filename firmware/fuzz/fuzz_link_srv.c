// SPDX-License-Identifier: Apache-2.0
// Fuzz target for the link server's command handling (firmware/app/link_srv*.c): every
// command the host can send, with any payload, sequence number and grip state, against a
// fake grip that fills every op of link_srv_ops_t and checks what reaches it (a broken bound
// aborts). Input: a few bytes of grip state, then records
// [msg_id][ctl][len][len payload bytes], each sent as one valid frame (so the fuzzer spends
// its time past the CRC; fuzz_link_frame covers broken framing). ctl picks the sequence
// number (next, repeat, jump), the SYNC flag, whether telemetry ticks run, and how big the
// pieces are that the host pulls. Invariants:
//   - every op gets the firmware time of the call that caused it;
//   - no force request reaching the grip exceeds its ceiling or the hard ceiling, nor goes
//     below the floor; move_to only in POSITION mode, within the hard ceiling;
//   - set_mode only while IDLE, modes, stop modes and thermal modes within their enums;
//     calib_drive PWM within the schema's -300..300; tactile frame counts 1..255 and the
//     tactile decimation within 0..1000;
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
#include "link_srv_fakes.h"
#include "fuzz_check.h"

#define FUZZ_PWM_MAX TFG_LIMIT_PWM_ABS_MAX // calib_drive pwm schema bound (counts)
#define FUZZ_DECIMATION_MAX 1000u          // telemetry_config schema bound (count)
#define FUZZ_WIDTH_MAX_um 200000           // move_to width schema bound (um)

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

// The grip's state, events, tactile chunks and calibration store are the shared fake's (lsf);
// what is checked here is only what the server hands to the grip.
static struct {
    uint32_t now_us;          // the time of the server call in progress
    uint32_t last_commit_crc; // CRC-32 of the last calib_commit frame the host sent
} fake;

static tfg_err_t f_grasp(uint32_t t, int32_t f, int32_t c, int32_t v, int32_t w)
{
    (void)v;
    (void)w;
    FUZZ_CHECK(t == fake.now_us);
    FUZZ_CHECK(c > 0 && c <= LINK_SRV_HARD_CEILING_mN);
    FUZZ_CHECK(f >= LINK_SRV_FORCE_MIN_mN && f <= c);
    lsf.ceiling_mN = c;
    return (f & 1) ? TFG_ERR_LIMIT_FORCE : TFG_OK; // some clamps, to cover that path
}

static tfg_err_t f_set_force(uint32_t t, int32_t f)
{
    FUZZ_CHECK(t == fake.now_us);
    FUZZ_CHECK(f >= LINK_SRV_FORCE_MIN_mN && f <= LINK_SRV_HARD_CEILING_mN);
    FUZZ_CHECK(lsf.ceiling_mN <= 0 || f <= lsf.ceiling_mN);
    return TFG_OK;
}

static tfg_err_t f_release(uint32_t t, int32_t w, int32_t v)
{
    FUZZ_CHECK(t == fake.now_us);
    FUZZ_CHECK(w >= 0 && v >= 0);
    return TFG_OK;
}

static tfg_err_t f_stop(uint32_t t, uint8_t m)
{
    FUZZ_CHECK(t == fake.now_us);
    FUZZ_CHECK(m < LINK_STOP_MODE_COUNT);
    return TFG_OK;
}

static void f_alive(uint32_t t)
{
    FUZZ_CHECK(t == fake.now_us);
}

static tfg_err_t f_move_to(uint32_t t, int32_t w, int32_t v, int32_t c)
{
    FUZZ_CHECK(t == fake.now_us);
    FUZZ_CHECK(lsf.mode == LINK_MODE_POSITION);
    FUZZ_CHECK(w >= 0 && w <= FUZZ_WIDTH_MAX_um && v >= 0);
    FUZZ_CHECK(c > 0 && c <= LINK_SRV_HARD_CEILING_mN);
    return TFG_OK;
}

static tfg_err_t f_set_mode(uint32_t t, uint8_t m)
{
    FUZZ_CHECK(t == fake.now_us);
    FUZZ_CHECK(lsf.state == LINK_GRASP_STATE_IDLE);
    FUZZ_CHECK(m < LINK_MODE_COUNT);
    if (m == LINK_MODE_ADAPTIVE) {
        return TFG_ERR_LINK_UNSUPPORTED; // no network here: covers the refusal
    }
    lsf.mode = m; // so move_to can run in position mode
    return TFG_OK;
}

static tfg_err_t f_calib_put(uint32_t t, const uint8_t *rec, uint16_t n, uint32_t id)
{
    FUZZ_CHECK(t == fake.now_us);
    FUZZ_CHECK(n >= 1u && n <= LINK_SRV_CALIB_MAX_BYTES);
    FUZZ_CHECK(link_crc32(0u, rec, n) == fake.last_commit_crc);
    lsf.calib_rc = (id & 1u) ? TFG_ERR_CAL_STAGE_ID : TFG_OK; // some refusals
    return lsf_ops.calib_put(t, rec, n, id);
}

static tfg_err_t f_reboot(uint32_t t, bool boot)
{
    FUZZ_CHECK(t == fake.now_us);
    return boot ? TFG_ERR_LINK_UNSUPPORTED : TFG_OK;
}

static tfg_err_t f_clear(uint32_t t, uint32_t mask, uint32_t *still)
{
    FUZZ_CHECK(t == fake.now_us);
    *still = lsf.faults & mask; // the server turns what is left into the refusal
    return TFG_OK;
}

static tfg_err_t f_baseline(uint32_t t, uint8_t n)
{
    FUZZ_CHECK(t == fake.now_us);
    FUZZ_CHECK(n >= 1u);
    return lsf.state == LINK_GRASP_STATE_IDLE ? TFG_OK : TFG_ERR_TACT_NOT_AT_REST;
}

static tfg_err_t f_request(uint32_t t, uint8_t n)
{
    FUZZ_CHECK(t == fake.now_us);
    FUZZ_CHECK(n >= 1u);
    lsf.chunks_left += n & 7u;
    return TFG_OK;
}

static bool f_chunk(uint16_t decimation, link_tactile_chunk_t *out)
{
    FUZZ_CHECK(decimation <= FUZZ_DECIMATION_MAX);
    return lsf_ops.tactile_chunk(decimation, out);
}

static tfg_err_t f_calib_drive(uint32_t t, const int16_t pwm[2])
{
    FUZZ_CHECK(t == fake.now_us);
    for (int i = 0; i < 2; i++) {
        FUZZ_CHECK(pwm[i] >= -FUZZ_PWM_MAX && pwm[i] <= FUZZ_PWM_MAX);
    }
    return pwm[0] > 232 ? TFG_ERR_LIMIT_PWM : TFG_OK; // a clamp: still driven
}

static tfg_err_t f_thermal(uint32_t t, uint8_t m)
{
    FUZZ_CHECK(t == fake.now_us);
    FUZZ_CHECK(m < LINK_THERMAL_MODE_COUNT);
    return TFG_OK;
}

// Every op of link_srv_ops_t, none left NULL, so every command reaches a fake: the checking
// ones above, and for what only reports (state, sample, events, identity, calib_get) the shared
// fake's. Built at run time since another table's members are no constant initialisers.
static link_srv_ops_t fuzz_ops;

static void fuzz_ops_init(void)
{
    fuzz_ops = lsf_ops;
    fuzz_ops.grasp = f_grasp;
    fuzz_ops.set_force = f_set_force;
    fuzz_ops.release = f_release;
    fuzz_ops.stop = f_stop;
    fuzz_ops.host_alive = f_alive;
    fuzz_ops.move_to = f_move_to;
    fuzz_ops.set_mode = f_set_mode;
    fuzz_ops.calib_put = f_calib_put;
    fuzz_ops.reboot = f_reboot;
    fuzz_ops.clear_faults = f_clear;
    fuzz_ops.tactile_baseline = f_baseline;
    fuzz_ops.tactile_request = f_request;
    fuzz_ops.tactile_chunk = f_chunk;
    fuzz_ops.calib_drive = f_calib_drive;
    fuzz_ops.set_thermal_mode = f_thermal;
}

static link_srv_t srv;
static link_decoder_t host_dec;

static bool is_reply(uint8_t id)
{
    return id == LINK_MSG_ACK || id == LINK_MSG_HELLO_REPLY || id == LINK_MSG_CALIB_CHUNK ||
           id == LINK_MSG_PONG;
}

// What the device sends must decode as its message; replies are counted into *ctx.
static void check_frame(const link_frame_t *f, void *ctx)
{
    static link_msg_t m;
    FUZZ_CHECK(link_msg_decode(&m, f->hdr.msg_id, f->payload, f->n_payload) == TFG_OK);
    *(uint32_t *)ctx += is_reply(f->hdr.msg_id) ? 1u : 0u;
}

// Pull everything in pieces of `piece` bytes; returns the replies seen (count).
static uint32_t fuzz_drain(size_t piece)
{
    uint32_t replies = 0u;
    FUZZ_CHECK(lsf_drain(&srv, &host_dec, piece, check_frame, &replies) >= 0);
    FUZZ_CHECK(!link_srv_tx_pending(&srv));
    return replies;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    memset(&fake, 0, sizeof(fake));
    lsf_reset();
    fuzz_ops_init();
    size_t i = 0u;
    if (size >= 3u) {
        lsf.state = (uint8_t)(data[0] % LINK_GRASP_STATE_COUNT);
        lsf.mode = (uint8_t)(data[1] % LINK_MODE_COUNT);
        lsf.faults = (uint32_t)data[2] & LINK_FAULT_ALL;
        lsf.ceiling_mN = (int32_t)(data[2] >> 3) * 2000;
        lsf.events_left = data[0] >> 4;
        i = 3u;
    }
    link_srv_init(&srv, &fuzz_ops);
    link_decoder_init(&host_dec, LINK_DIR_TO_HOST);
    uint16_t seq = 0u;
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
        uint8_t wire[LINK_FRAME_MAX_WIRE];
        size_t n = lsf_frame(id, seq, (ctl & 0x40u) ? LINK_FLAG_SYNC : 0u, fake.now_us, &data[i],
                             len, wire);
        i += len;
        uint32_t frames_before = srv.dec.st.frames;
        size_t used = n > 0u ? link_srv_rx(&srv, wire, n, fake.now_us) : 0u;
        FUZZ_CHECK(used == n); // drained after every frame: the reply queue always has room
        uint32_t accepted = srv.dec.st.frames - frames_before;
        if (ctl & 0x20u) {
            ticks += 1u + (ctl >> 2 & 0x7u);
            link_srv_poll(&srv, ticks, fake.now_us);
        }
        uint32_t replies = fuzz_drain(1u + (size_t)(ctl % 67u));
        FUZZ_CHECK(replies == accepted);
        fake.now_us += 1000u * (1u + (ctl & 0xFu));
    }
    return 0;
}
