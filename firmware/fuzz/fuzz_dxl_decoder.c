// SPDX-License-Identifier: Apache-2.0
// Fuzz target for the Protocol 2.0 streaming decoder (outside bytes from the servo bus).
// Built with libFuzzer (TFG_FUZZ=ON, clang) and, with standalone_main.c, in every normal build.
//
// The input is run three ways: no ID filter draining every result, an ID filter taken from the
// first byte, and no filter without draining until the end. Invariants checked:
//   - every packet re-encodes to bytes found verbatim in the input, and those bytes decode,
//     alone, to the same packet with no rejection or garbage;
//   - every pushed byte is accounted for exactly once (garbage, first byte of a rejected
//     candidate, inside a packet, or still held), and the decoder never holds a full buffer;
//   - rejection reasons are transport errors, WRONG_ID only with a filter and a mismatching ID;
//   - draining late yields exactly the results of draining at once.
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dxl/dxl_packet.h"
#include "fuzz_check.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

typedef struct {
    uint8_t filter;      // expect_id the decoder was reset with
    size_t pushed;       // bytes pushed so far
    size_t packet_bytes; // wire bytes of packets and wrong-ID packets
    uint32_t n_wrong_id; // WRONG_ID rejections
    uint32_t n_results;  // results seen
    uint32_t digest;     // order-sensitive hash of every result
} fuzz_run_t;

static bool fuzz_contains(const uint8_t *hay, size_t n_hay, const uint8_t *needle, size_t n)
{
    for (size_t i = 0; n <= n_hay && i <= n_hay - n; i++) {
        if (memcmp(&hay[i], needle, n) == 0) {
            return true;
        }
    }
    return false;
}

static void fuzz_digest(fuzz_run_t *run, uint32_t v)
{
    run->digest = (run->digest ^ v) * 16777619u;
}

// The packet must be a verbatim piece of the input and decode to itself in isolation.
static size_t fuzz_check_packet(const dxl_packet_t *p, const uint8_t *data, size_t size)
{
    FUZZ_CHECK(p->n_params <= DXL_MAX_PARAMS);
    FUZZ_CHECK(p->inst == DXL_INST_STATUS || p->err == 0u);
    uint8_t wire[DXL_MAX_PACKET];
    size_t n = dxl_encode_packet(p, wire, sizeof(wire));
    FUZZ_CHECK(n >= DXL_HEADER_LEN + 3u && n <= DXL_MAX_PACKET);
    FUZZ_CHECK(fuzz_contains(data, size, wire, n));

    static dxl_decoder_t again;
    dxl_decoder_reset(&again, DXL_ANY_ID);
    dxl_packet_t q;
    tfg_err_t e = TFG_OK;
    for (size_t i = 0; i < n; i++) {
        dxl_dec_result_t r = dxl_decoder_push(&again, wire[i], &q, &e);
        FUZZ_CHECK(r == (i + 1u == n ? DXL_DEC_PACKET : DXL_DEC_MORE));
    }
    FUZZ_CHECK(q.id == p->id && q.inst == p->inst && q.err == p->err);
    FUZZ_CHECK(q.n_params == p->n_params && memcmp(q.params, p->params, p->n_params) == 0);
    FUZZ_CHECK(again.n_rejected == 0u && again.n_garbage == 0u);
    FUZZ_CHECK(dxl_decoder_held(&again) == 0u);
    return n;
}

static void fuzz_check_result(fuzz_run_t *run, dxl_dec_result_t r, const dxl_packet_t *p,
                              tfg_err_t e, const uint8_t *data, size_t size)
{
    run->n_results++;
    fuzz_digest(run, (uint32_t)r);
    if (r == DXL_DEC_PACKET) {
        FUZZ_CHECK(run->filter == DXL_ANY_ID || p->id == run->filter);
        run->packet_bytes += fuzz_check_packet(p, data, size);
        fuzz_digest(run, (uint32_t)p->id << 16 | (uint32_t)p->inst << 8 | p->n_params);
        return;
    }
    FUZZ_CHECK(r == DXL_DEC_ERROR);
    fuzz_digest(run, (uint32_t)e);
    switch (e) {
    case TFG_ERR_DXL_CRC:
    case TFG_ERR_DXL_LENGTH:
    case TFG_ERR_DXL_RESERVED:
    case TFG_ERR_DXL_STUFFING:
        break;
    case TFG_ERR_DXL_WRONG_ID:
        FUZZ_CHECK(run->filter != DXL_ANY_ID && p->id != run->filter);
        run->n_wrong_id++;
        run->packet_bytes += fuzz_check_packet(p, data, size);
        break;
    default:
        fprintf(stderr, "unexpected rejection reason %d\n", (int)e);
        abort();
    }
}

static void fuzz_check_accounting(const dxl_decoder_t *dec, const fuzz_run_t *run)
{
    FUZZ_CHECK(dec->n_rejected >= run->n_wrong_id);
    size_t accounted = (size_t)dec->n_garbage + (size_t)(dec->n_rejected - run->n_wrong_id) +
                       run->packet_bytes + dxl_decoder_held(dec);
    FUZZ_CHECK(accounted == run->pushed);
    FUZZ_CHECK(dxl_decoder_held(dec) < DXL_MAX_PACKET);
    FUZZ_CHECK(dec->n_raw <= DXL_MAX_PACKET && dec->pend_end <= DXL_MAX_PACKET);
}

static void fuzz_run(dxl_decoder_t *dec, fuzz_run_t *run, bool drain, const uint8_t *data,
                     size_t size)
{
    dxl_decoder_reset(dec, run->filter);
    dxl_packet_t p;
    tfg_err_t e = TFG_OK;
    for (size_t i = 0; i < size; i++) {
        dxl_dec_result_t r = dxl_decoder_push(dec, data[i], &p, &e);
        run->pushed++;
        while (r != DXL_DEC_MORE) {
            fuzz_check_result(run, r, &p, e, data, size);
            r = drain ? dxl_decoder_next(dec, &p, &e) : DXL_DEC_MORE;
        }
        fuzz_check_accounting(dec, run);
    }
    dxl_dec_result_t r;
    while ((r = dxl_decoder_next(dec, &p, &e)) != DXL_DEC_MORE) {
        fuzz_check_result(run, r, &p, e, data, size);
    }
    fuzz_check_accounting(dec, run);
    // Every result consumes at least one byte.
    FUZZ_CHECK(run->n_results <= size);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static dxl_decoder_t dec;

    fuzz_run_t eager = {.filter = DXL_ANY_ID};
    fuzz_run(&dec, &eager, true, data, size);
    FUZZ_CHECK(dec.n_rejected == 0u || size >= 4u); // FF FF FD x is the shortest rejection

    fuzz_run_t filtered = {.filter = (uint8_t)(size > 0u ? data[0] % (DXL_MAX_ID + 1u) : 1u)};
    fuzz_run(&dec, &filtered, true, data, size);

    fuzz_run_t late = {.filter = DXL_ANY_ID};
    fuzz_run(&dec, &late, false, data, size);
    FUZZ_CHECK(late.n_results == eager.n_results && late.digest == eager.digest);
    return 0;
}
