// SPDX-License-Identifier: Apache-2.0
// Shared fixtures for the Dynamixel wire tests: e-manual vectors, a fixed-seed PRNG, and a
// helper that runs bytes through a decoder and records every result in order.
#ifndef DXL_TEST_UTIL_H
#define DXL_TEST_UTIL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "dxl/dxl_packet.h"

/// One packet from the ROBOTIS e-manual (Protocol 2.0 page), unstuffed fields and wire bytes.
typedef struct {
    const char *what;   ///< what the e-manual example does
    uint8_t id;         ///< packet ID
    uint8_t inst;       ///< instruction (0x55 for status)
    uint8_t err;        ///< status ERR byte
    uint8_t params[16]; ///< parameters
    size_t n_params;    ///< parameter bytes (bytes)
    uint8_t wire[32];   ///< encoded packet
    size_t n_wire;      ///< encoded length (bytes)
} dxl_vector_t;

// Note: a widely copied reference labels the PING status "model 1060", but its bytes 06 04 say
// 1030: the e-manual example answers from an XM430-W210. The bytes are what we test.
static const dxl_vector_t dxl_vectors[] = {
    {"PING id1",
     1,
     0x01,
     0,
     {0},
     0,
     {0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x03, 0x00, 0x01, 0x19, 0x4E},
     10},
    {"PING status",
     1,
     0x55,
     0,
     {0x06, 0x04, 0x26},
     3,
     {0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x07, 0x00, 0x55, 0x00, 0x06, 0x04, 0x26, 0x65, 0x5D},
     14},
    {"PING broadcast",
     0xFE,
     0x01,
     0,
     {0},
     0,
     {0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x03, 0x00, 0x01, 0x31, 0x42},
     10},
    {"READ 132 len 4",
     1,
     0x02,
     0,
     {0x84, 0x00, 0x04, 0x00},
     4,
     {0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x07, 0x00, 0x02, 0x84, 0x00, 0x04, 0x00, 0x1D, 0x15},
     14},
    {"READ status",
     1,
     0x55,
     0,
     {0xA6, 0x00, 0x00, 0x00},
     4,
     {0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x08, 0x00, 0x55, 0x00, 0xA6, 0x00, 0x00, 0x00, 0x8C, 0xC0},
     15},
    {"WRITE 116 = 512",
     1,
     0x03,
     0,
     {0x74, 0x00, 0x00, 0x02, 0x00, 0x00},
     6,
     {0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x09, 0x00, 0x03, 0x74, 0x00, 0x00, 0x02, 0x00, 0x00, 0xCA,
      0x89},
     16},
    {"WRITE status",
     1,
     0x55,
     0,
     {0},
     0,
     {0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x04, 0x00, 0x55, 0x00, 0xA1, 0x0C},
     11},
    {"REBOOT id1",
     1,
     0x08,
     0,
     {0},
     0,
     {0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x03, 0x00, 0x08, 0x2F, 0x4E},
     10},
    {"SYNC_READ 132x4 ids 1,2",
     0xFE,
     0x82,
     0,
     {0x84, 0x00, 0x04, 0x00, 0x01, 0x02},
     6,
     {0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x09, 0x00, 0x82, 0x84, 0x00, 0x04, 0x00, 0x01, 0x02, 0xCE,
      0xFA},
     16},
    {"SYNC_WRITE 116x4",
     0xFE,
     0x83,
     0,
     {0x74, 0x00, 0x04, 0x00, 0x01, 0x96, 0x00, 0x00, 0x00, 0x02, 0xAA, 0x00, 0x00, 0x00},
     14,
     {0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x11, 0x00, 0x83, 0x74, 0x00, 0x04, 0x00,
      0x01, 0x96, 0x00, 0x00, 0x00, 0x02, 0xAA, 0x00, 0x00, 0x00, 0x82, 0x87},
     24},
    {"BULK_READ",
     0xFE,
     0x92,
     0,
     {0x01, 0x90, 0x00, 0x02, 0x00, 0x02, 0x92, 0x00, 0x01, 0x00},
     10,
     {0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x0D, 0x00, 0x92, 0x01, 0x90,
      0x00, 0x02, 0x00, 0x02, 0x92, 0x00, 0x01, 0x00, 0x1A, 0x05},
     20},
};

#define DXL_N_VECTORS (sizeof(dxl_vectors) / sizeof(dxl_vectors[0]))

/// xorshift32 PRNG: fixed seeds make every randomized test replayable.
static inline uint32_t dxl_test_rand(uint32_t *state)
{
    uint32_t x = *state;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    *state = x;
    return x;
}

/// A byte biased towards 0xFF and 0xFD so that stuffing patterns are frequent.
static inline uint8_t dxl_test_rand_byte(uint32_t *state)
{
    uint32_t r = dxl_test_rand(state);
    switch (r & 3u) {
    case 0u:
        return 0xFFu;
    case 1u:
        return 0xFDu;
    default:
        return (uint8_t)(r >> 8);
    }
}

#define DXL_COLLECT_MAX 64u

/// Everything a decoder said about a stream, in order.
typedef struct {
    dxl_packet_t pkts[DXL_COLLECT_MAX]; ///< packets returned
    size_t n_pkts;                      ///< packets returned (count)
    tfg_err_t errs[DXL_COLLECT_MAX];    ///< rejection reasons
    size_t n_errs;                      ///< rejections (count)
    size_t packet_bytes;                ///< wire bytes of returned and wrong-ID packets (bytes)
    size_t n_wrong_id;                  ///< TFG_ERR_DXL_WRONG_ID rejections (count)
} dxl_collect_t;

static inline void dxl_collect_one(dxl_collect_t *c, dxl_dec_result_t r, const dxl_packet_t *p,
                                   tfg_err_t e)
{
    uint8_t wire[DXL_MAX_PACKET];
    if (r == DXL_DEC_PACKET && c->n_pkts < DXL_COLLECT_MAX) {
        c->pkts[c->n_pkts++] = *p;
        c->packet_bytes += dxl_encode_packet(p, wire, sizeof(wire));
    } else if (r == DXL_DEC_ERROR && c->n_errs < DXL_COLLECT_MAX) {
        c->errs[c->n_errs++] = e;
        if (e == TFG_ERR_DXL_WRONG_ID) {
            c->n_wrong_id++;
            c->packet_bytes += dxl_encode_packet(p, wire, sizeof(wire));
        }
    }
}

/// Push n bytes, draining dxl_decoder_next after every result.
static inline void dxl_collect(dxl_decoder_t *dec, const uint8_t *buf, size_t n, dxl_collect_t *c)
{
    for (size_t i = 0; i < n; i++) {
        dxl_packet_t p;
        tfg_err_t e = TFG_OK;
        dxl_dec_result_t r = dxl_decoder_push(dec, buf[i], &p, &e);
        while (r != DXL_DEC_MORE) {
            dxl_collect_one(c, r, &p, e);
            r = dxl_decoder_next(dec, &p, &e);
        }
    }
}

/// True if two decoded packets carry the same fields and parameter bytes.
static inline bool dxl_packet_equal(const dxl_packet_t *a, const dxl_packet_t *b)
{
    return a->id == b->id && a->inst == b->inst && a->err == b->err && a->n_params == b->n_params &&
           memcmp(a->params, b->params, a->n_params) == 0;
}

/// Fill a dxl_packet_t from loose fields.
static inline dxl_packet_t dxl_make_packet(uint8_t id, uint8_t inst, uint8_t err,
                                           const uint8_t *params, size_t n_params)
{
    dxl_packet_t p;
    memset(&p, 0, sizeof(p));
    p.id = id;
    p.inst = inst;
    p.err = (inst == DXL_INST_STATUS) ? err : 0u;
    p.n_params = (uint16_t)n_params;
    if (n_params > 0u) {
        memcpy(p.params, params, n_params);
    }
    return p;
}

/// Build a raw packet around an arbitrary (possibly badly stuffed) region with a correct CRC.
static inline size_t dxl_build_raw(uint8_t id, const uint8_t *region, size_t n_region, uint8_t *out)
{
    size_t len = n_region + 2u;
    out[0] = 0xFF;
    out[1] = 0xFF;
    out[2] = 0xFD;
    out[3] = 0x00;
    out[4] = id;
    out[5] = (uint8_t)(len & 0xFFu);
    out[6] = (uint8_t)(len >> 8);
    memcpy(&out[7], region, n_region);
    uint16_t crc = dxl_crc16(0, out, 7u + n_region);
    out[7u + n_region] = (uint8_t)(crc & 0xFFu);
    out[8u + n_region] = (uint8_t)(crc >> 8);
    return 9u + n_region;
}

#endif
