// SPDX-License-Identifier: Apache-2.0
// Integrity of the firmware image in flash. The build (firmware/tools/image_stamp.py) ends
// the image with a 12-byte trailer: magic, the length of everything before the trailer and
// the CRC-32 (IEEE, as zlib.crc32) of those bytes, each little-endian. The board checks it
// before it starts anything; `tfg flash` checks the same trailer before it writes an image.
#ifndef IMAGE_CHECK_H
#define IMAGE_CHECK_H

#include <stddef.h>
#include <stdint.h>

/// Bytes of the trailer at the end of the image (bytes).
#define IMAGE_TRAILER_B 12u
/// First trailer word, "TFGI" read little-endian (unitless).
#define IMAGE_TRAILER_MAGIC 0x49474654u

/// The verdict on an image.
typedef enum {
    IMAGE_OK = 0,         ///< trailer found, length and CRC-32 match
    IMAGE_TOO_SHORT = 1,  ///< fewer bytes than a trailer
    IMAGE_NO_TRAILER = 2, ///< the last 12 bytes do not start with the magic
    IMAGE_BAD_LENGTH = 3, ///< the trailer's length is not the bytes before it
    IMAGE_BAD_CRC = 4,    ///< the CRC-32 of the bytes before the trailer differs
} image_status_t;

/// What the check found: the verdict and the two CRC-32 values it compared.
typedef struct {
    image_status_t status; ///< the verdict
    uint32_t length_B;     ///< length the trailer claims (bytes)
    uint32_t stored_crc;   ///< CRC-32 in the trailer
    uint32_t actual_crc;   ///< CRC-32 of the bytes before the trailer (0 when not computed)
} image_report_t;

/// Check n bytes that end with the trailer (the whole image including it, n in bytes).
image_report_t image_check(const uint8_t *image, size_t n);

/// A short fixed text naming a verdict, for the console.
const char *image_status_text(image_status_t status);

#endif
