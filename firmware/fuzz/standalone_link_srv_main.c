// SPDX-License-Identifier: Apache-2.0
// Generator of the link server fuzz target's replay (see fuzz_replay.h): records of every
// command with payloads that mostly decode (schema lengths, values near the limits), whole
// calibration transfers (chunks in and out of order, right and wrong CRC), magics, and
// sequence-number games.
#include <string.h>

#include "fuzz_replay.h"

#include "link/link_codec.h"
#include "link/link_crc32.h"
#include "link/link_frame.h"
#include "link/link_msgs.h"

#define REPLAY_MAX_INPUT 4096u

static uint8_t input[REPLAY_MAX_INPUT];
static uint8_t blob[340]; // a little beyond the staging buffer, to be refused

static size_t put_record(size_t n, uint8_t id, uint8_t ctl, const uint8_t *p, size_t len)
{
    if (n + 3u + len > sizeof(input)) {
        return n;
    }
    input[n] = id;
    input[n + 1u] = (uint8_t)(ctl | (len > 255u ? 0x80u : 0u));
    input[n + 2u] = (uint8_t)(len > 255u ? len - 256u : len);
    memcpy(&input[n + 3u], p, len);
    return n + 3u + len;
}

// A value near one of the interesting limits of force fields (mN).
static int32_t near_limit(uint32_t r)
{
    static const int32_t v[] = {0, 449, 450, 451, 10000, 44999, 45000, 45001, 100000, 100001};
    return v[r % (sizeof(v) / sizeof(v[0]))] + (int32_t)(r >> 28) - 8;
}

static size_t add_calib_transfer(uint32_t *rng, size_t n)
{
    uint16_t total = (uint16_t)(1u + fuzz_replay_rand(rng) % 330u);
    for (size_t i = 0u; i < total; i++) {
        blob[i] = (uint8_t)fuzz_replay_rand(rng);
    }
    uint8_t p[4u + LINK_CHUNK_BYTES];
    uint16_t off = 0u;
    while (off < total) {
        uint16_t k = (uint16_t)(total - off);
        k = k < LINK_CHUNK_BYTES ? k : (uint16_t)LINK_CHUNK_BYTES;
        uint16_t at = (fuzz_replay_rand(rng) % 8u) == 0u ? (uint16_t)(off + 5u) : off;
        link_put_u16(&p[0], total);
        link_put_u16(&p[2], at);
        memcpy(&p[4], &blob[off], k);
        n = put_record(n, LINK_MSG_CALIB_PUT, (uint8_t)(fuzz_replay_rand(rng) & 0x60u), p, 4u + k);
        off = (uint16_t)(off + k);
    }
    uint8_t c[LINK_CALIB_COMMIT_LEN];
    uint32_t crc = link_crc32(0u, blob, total);
    link_put_u16(&c[0], total);
    link_put_u32(&c[2], (fuzz_replay_rand(rng) % 4u) == 0u ? crc ^ 1u : crc);
    link_put_u32(&c[6], fuzz_replay_rand(rng) % 4u);
    n = put_record(n, LINK_MSG_CALIB_COMMIT, 0u, c, sizeof(c));
    uint8_t g[2] = {0u, 0u};
    n = put_record(n, LINK_MSG_CALIB_GET, 0u, g, sizeof(g));
    link_put_u16(g, 256u);
    return put_record(n, LINK_MSG_CALIB_GET, 0u, g, sizeof(g));
}

static size_t add_command(uint32_t *rng, size_t n)
{
    uint32_t r = fuzz_replay_rand(rng);
    const link_msg_info_t *info = NULL;
    while (info == NULL) {
        info = link_msg_find((uint8_t)(fuzz_replay_rand(rng) % 0x20u));
    }
    uint8_t p[LINK_MAX_PAYLOAD];
    size_t len = info->min_len;
    if (info->tail_elem != 0u) {
        len += info->tail_elem * (fuzz_replay_rand(rng) % 8u);
    }
    if ((r & 15u) == 0u) {
        len = fuzz_replay_rand(rng) % 24u; // wrong length
    }
    for (size_t i = 0u; i < len; i++) {
        p[i] = (uint8_t)((r & 16u) ? 0u : fuzz_replay_rand(rng));
    }
    if (info->id == LINK_MSG_GRASP || info->id == LINK_MSG_SET_FORCE ||
        info->id == LINK_MSG_MOVE_TO) {
        size_t at = info->id == LINK_MSG_MOVE_TO ? 6u : 0u;
        if (len >= at + 4u) {
            link_put_i32(&p[at], near_limit(fuzz_replay_rand(rng)));
        }
        if (info->id == LINK_MSG_GRASP && len >= 8u) {
            link_put_i32(&p[4], near_limit(fuzz_replay_rand(rng)));
        }
    } else if (info->id == LINK_MSG_REBOOT && len >= 4u) {
        link_put_u32(p, 0x52424F54u + (r >> 31));
    } else if (info->id == LINK_MSG_BOOTLOADER && len >= 4u) {
        link_put_u32(p, 0x44465521u - (r >> 31));
    } else if ((info->id == LINK_MSG_SET_MODE || info->id == LINK_MSG_STOP) && len >= 1u) {
        p[0] = (uint8_t)(r >> 24) % 5u;
    }
    return put_record(n, info->id, (uint8_t)(fuzz_replay_rand(rng) & 0x7Fu), p, len);
}

static size_t replay_fill(uint32_t *rng)
{
    size_t n = 0u;
    input[n++] = (uint8_t)fuzz_replay_rand(rng);
    input[n++] = (uint8_t)fuzz_replay_rand(rng);
    input[n++] = (uint8_t)fuzz_replay_rand(rng);
    size_t target = 16u + fuzz_replay_rand(rng) % (sizeof(input) - 16u);
    while (n + 2u * LINK_FRAME_MAX_WIRE < target) {
        if (fuzz_replay_rand(rng) % 6u == 0u) {
            n = add_calib_transfer(rng, n);
        } else {
            n = add_command(rng, n);
        }
    }
    return n;
}

const uint32_t fuzz_replay_seed = 0x5EC7u;
const char fuzz_replay_name[] = "link server fuzz replay";

const uint8_t *fuzz_replay_generate(uint32_t *rng, size_t *n)
{
    *n = replay_fill(rng);
    return input;
}
