// SPDX-License-Identifier: Apache-2.0
#include "image/image_check.h"

#include "link/link_crc32.h"

// Byte by byte: the trailer follows whatever the linker placed before it, so it may sit at
// any alignment in a test buffer, and a byte read has no alignment or aliasing rules.
static uint32_t image_le32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

image_report_t image_check(const uint8_t *image, size_t n)
{
    image_report_t r = {IMAGE_TOO_SHORT, 0u, 0u, 0u};
    if (image == NULL || n < IMAGE_TRAILER_B) {
        return r;
    }
    const uint8_t *trailer = image + (n - IMAGE_TRAILER_B);
    size_t body_B = n - IMAGE_TRAILER_B;
    r.length_B = image_le32(trailer + 4);
    r.stored_crc = image_le32(trailer + 8);
    if (image_le32(trailer) != IMAGE_TRAILER_MAGIC) {
        r.status = IMAGE_NO_TRAILER;
        return r;
    }
    if ((size_t)r.length_B != body_B) {
        r.status = IMAGE_BAD_LENGTH;
        return r;
    }
    r.actual_crc = link_crc32(0u, image, body_B);
    r.status = r.actual_crc == r.stored_crc ? IMAGE_OK : IMAGE_BAD_CRC;
    return r;
}

const char *image_status_text(image_status_t status)
{
    switch (status) {
    case IMAGE_OK:
        return "ok";
    case IMAGE_TOO_SHORT:
        return "too short for a trailer";
    case IMAGE_NO_TRAILER:
        return "no trailer (not stamped, or truncated)";
    case IMAGE_BAD_LENGTH:
        return "length does not match (truncated or padded)";
    case IMAGE_BAD_CRC:
        return "CRC-32 mismatch (corrupted)";
    }
    return "unknown";
}
