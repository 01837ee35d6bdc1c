// SPDX-License-Identifier: Apache-2.0
// Fuzz target for the boot-time image check (bytes read from flash, written by whoever
// flashed the board). Invariants checked:
//   - any input gets a verdict without reading outside it;
//   - a pass means the last 12 bytes are a trailer naming exactly the bytes before it,
//     and one flipped bit anywhere in those bytes turns the pass into a refusal;
//   - the input stamped with its own trailer passes.
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "image/image_check.h"
#include "link/link_crc32.h"
#include "fuzz_check.h"

/// Largest input the target stamps and re-checks (bytes); longer inputs are only checked.
#define FUZZ_IMAGE_MAX_B 4096u

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static uint8_t g_copy[FUZZ_IMAGE_MAX_B + IMAGE_TRAILER_B];

static void put_le32(uint8_t *p, uint32_t v)
{
    for (unsigned i = 0; i < 4u; i++) {
        p[i] = (uint8_t)(v >> (8u * i));
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    image_report_t r = image_check(data, size);
    FUZZ_CHECK(image_status_text(r.status) != NULL);
    if (size > FUZZ_IMAGE_MAX_B) {
        return 0;
    }
    if (r.status == IMAGE_OK) {
        FUZZ_CHECK((size_t)r.length_B + IMAGE_TRAILER_B == size);
        FUZZ_CHECK(r.actual_crc == r.stored_crc);
        memcpy(g_copy, data, size);
        size_t at = r.length_B > 0u ? (size_t)(r.stored_crc % r.length_B) : 0u;
        if (r.length_B > 0u) {
            g_copy[at] ^= 0x10u;
            FUZZ_CHECK(image_check(g_copy, size).status == IMAGE_BAD_CRC);
        }
    }
    memcpy(g_copy, data, size);
    put_le32(g_copy + size, IMAGE_TRAILER_MAGIC);
    put_le32(g_copy + size + 4u, (uint32_t)size);
    put_le32(g_copy + size + 8u, link_crc32(0u, data, size));
    FUZZ_CHECK(image_check(g_copy, size + IMAGE_TRAILER_B).status == IMAGE_OK);
    return 0;
}
