// SPDX-License-Identifier: Apache-2.0
// Fuzz target for the host-link frame decoder and message codecs (outside bytes from the USB
// or UART link). Built with libFuzzer (TFG_FUZZ=ON, clang) and, with standalone_link_main.c,
// in every normal build. Invariants checked:
//   - every accepted frame re-encodes to bytes found verbatim in the input;
//   - an accepted frame's payload either decodes as its message and re-encodes to the same
//     bytes, or fails only on a field value (lengths and IDs were the framing's job);
//   - every delimited candidate ends in exactly one counter, and the decoder never holds more
//     than a frame;
//   - feeding in random-sized chunks gives exactly the results of byte-at-a-time pushing;
//   - the accepted payloads, queued for transmit and pulled in odd-sized pieces, come out as
//     frames again, and every message is either sent or counted as dropped/refused.
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "link/link_frame.h"
#include "link/link_msgs.h"
#include "link/link_seq.h"
#include "link/link_txq.h"
#include "fuzz_check.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static bool fuzz_contains(const uint8_t *hay, size_t n_hay, const uint8_t *needle, size_t n)
{
    for (size_t i = 0; n <= n_hay && i <= n_hay - n; i++) {
        if (memcmp(&hay[i], needle, n) == 0) {
            return true;
        }
    }
    return false;
}

static uint32_t fuzz_mix(uint32_t h, uint32_t v)
{
    return (h ^ v) * 16777619u;
}

static void fuzz_check_message(const link_frame_t *f)
{
    static link_msg_t m;
    tfg_err_t e = link_msg_decode(&m, f->hdr.msg_id, f->payload, f->n_payload);
    if (e != TFG_OK) {
        FUZZ_CHECK(e == TFG_ERR_LINK_FIELD_RANGE);
        return;
    }
    uint8_t again[LINK_MAX_PAYLOAD];
    size_t n = 0u;
    FUZZ_CHECK(link_msg_encode(&m, again, sizeof(again), &n) == TFG_OK);
    const link_msg_info_t *info = link_msg_find(f->hdr.msg_id);
    FUZZ_CHECK(info != NULL);
    FUZZ_CHECK(info->extensible ? n <= f->n_payload : n == f->n_payload);
    FUZZ_CHECK(memcmp(again, f->payload, n) == 0);
}

static void fuzz_check_frame(const link_frame_t *f, const uint8_t *data, size_t size)
{
    FUZZ_CHECK(f->n_payload <= LINK_MAX_PAYLOAD);
    uint8_t wire[LINK_FRAME_MAX_WIRE];
    size_t n = link_frame_encode(&f->hdr, f->payload, f->n_payload, wire, sizeof(wire));
    FUZZ_CHECK(n > 0u && wire[n - 1u] == LINK_DELIM);
    FUZZ_CHECK(fuzz_contains(data, size, wire, n));
    fuzz_check_message(f);
}

// Candidates: runs of non-zero bytes that a delimiter ends, plus an overflowed unfinished one.
static uint32_t fuzz_candidates(const uint8_t *data, size_t size, bool discarding)
{
    uint32_t n = 0u;
    for (size_t i = 0; i < size; i++) {
        if (data[i] == LINK_DELIM && i > 0u && data[i - 1u] != LINK_DELIM) {
            n++;
        }
    }
    return n + (discarding ? 1u : 0u);
}

static link_txq_t fuzz_q;

static void fuzz_queue(const link_frame_t *f, uint32_t *offered)
{
    (*offered)++;
    (void)link_txq_send(&fuzz_q, f->hdr.msg_id, f->payload, f->n_payload, f->hdr.t_us);
}

static void fuzz_drain_queue(const uint8_t *data, size_t size, uint32_t offered)
{
    const link_txq_stats_t *st = &fuzz_q.st;
    FUZZ_CHECK(st->tlm_queued + st->tlm_dropped + st->prio_queued + st->prio_refused == offered);
    static link_decoder_t d2;
    link_decoder_init(&d2, LINK_DIR_ANY);
    uint8_t piece[97];
    size_t k = 0u;
    uint32_t frames = 0u;
    for (;;) {
        size_t cap = 1u + (size > 0u ? data[k++ % size] : 0u) % sizeof(piece);
        size_t n = link_txq_pull(&fuzz_q, piece, cap);
        if (n == 0u) {
            break;
        }
        for (size_t i = 0; i < n; i++) {
            link_frame_t f;
            tfg_err_t e = TFG_OK;
            link_dec_result_t r = link_decoder_push(&d2, piece[i], &f, &e);
            FUZZ_CHECK(r != LINK_DEC_ERROR);
            frames += r == LINK_DEC_FRAME ? 1u : 0u;
        }
    }
    FUZZ_CHECK(link_txq_idle(&fuzz_q));
    FUZZ_CHECK(frames == st->tlm_queued + st->prio_queued && frames == st->frames_sent);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static link_decoder_t dec;
    static link_seq_t seq;
    link_decoder_init(&dec, LINK_DIR_ANY);
    link_seq_init(&seq);
    link_txq_init(&fuzz_q, size > 1u ? (uint16_t)(data[0] | data[1] << 8) : 0u);
    uint32_t digest = 2166136261u;
    uint32_t offered = 0u;
    for (size_t i = 0; i < size; i++) {
        link_frame_t f;
        tfg_err_t e = TFG_OK;
        link_dec_result_t r = link_decoder_push(&dec, data[i], &f, &e);
        FUZZ_CHECK(link_decoder_held(&dec) <= LINK_FRAME_MAX_RAW);
        digest = fuzz_mix(digest, (uint32_t)r);
        if (r == LINK_DEC_FRAME) {
            fuzz_check_frame(&f, data, size);
            (void)link_seq_check(&seq, f.hdr.seq, f.hdr.flags);
            digest = fuzz_mix(digest, f.crc);
            fuzz_queue(&f, &offered);
        } else if (r == LINK_DEC_ERROR) {
            FUZZ_CHECK(e >= TFG_ERR_LINK_COBS && e <= TFG_ERR_LINK_PAYLOAD_LONG);
            digest = fuzz_mix(digest, (uint32_t)e);
        }
    }
    FUZZ_CHECK(dec.st.bytes == size);
    FUZZ_CHECK(dec.st.frames + link_rx_stats_dropped(&dec.st) ==
               fuzz_candidates(data, size, dec.discarding));
    FUZZ_CHECK(seq.st.accepted + seq.st.dup + seq.st.stale == dec.st.frames);
    fuzz_drain_queue(data, size, offered);

    // The same bytes in chunks whose sizes come from the data itself.
    static link_decoder_t chunked;
    link_decoder_init(&chunked, LINK_DIR_ANY);
    uint32_t digest2 = 2166136261u;
    size_t pos = 0u;
    while (pos < size) {
        size_t want = 1u + data[pos] % 64u;
        size_t room = size - pos < want ? size - pos : want;
        size_t used = 0u;
        link_frame_t f;
        tfg_err_t e = TFG_OK;
        link_dec_result_t r = link_decoder_feed(&chunked, &data[pos], room, &used, &f, &e);
        FUZZ_CHECK(used >= 1u && used <= room);
        // MORE results of the bytes before the last one were not reported: mix them in.
        for (size_t k = 1u; k < used; k++) {
            digest2 = fuzz_mix(digest2, (uint32_t)LINK_DEC_MORE);
        }
        digest2 = fuzz_mix(digest2, (uint32_t)r);
        if (r == LINK_DEC_FRAME) {
            digest2 = fuzz_mix(digest2, f.crc);
        } else if (r == LINK_DEC_ERROR) {
            digest2 = fuzz_mix(digest2, (uint32_t)e);
        }
        pos += used;
    }
    FUZZ_CHECK(digest2 == digest);
    FUZZ_CHECK(memcmp(&chunked.st, &dec.st, sizeof(dec.st)) == 0);
    return 0;
}
