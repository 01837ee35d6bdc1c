// SPDX-License-Identifier: Apache-2.0
// The boot-time image check: a stamped image passes; a flipped byte, a cut-short image, a
// missing trailer and a wrong length are each refused with their own verdict.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "image/image_check.h"

// The body is the CRC-32 check string, so the stored CRC is the published check value
// (0xCBF43926), not one this test computes with the code under test.
static const uint8_t k_body[] = "123456789";
enum { BODY_B = 9, IMAGE_B = BODY_B + IMAGE_TRAILER_B };

static void put_le32(uint8_t *p, uint32_t v)
{
    for (int i = 0; i < 4; i++) {
        p[i] = (uint8_t)(v >> (8 * i));
    }
}

static void make_image(uint8_t out[IMAGE_B])
{
    memcpy(out, k_body, BODY_B);
    put_le32(out + BODY_B, IMAGE_TRAILER_MAGIC);
    put_le32(out + BODY_B + 4, BODY_B);
    put_le32(out + BODY_B + 8, 0xCBF43926u);
}

static void test_stamped_image_passes(void **state)
{
    (void)state;
    uint8_t img[IMAGE_B];
    make_image(img);
    image_report_t r = image_check(img, IMAGE_B);
    assert_int_equal(r.status, IMAGE_OK);
    assert_int_equal(r.length_B, BODY_B);
    assert_int_equal(r.actual_crc, 0xCBF43926u);
}

static void test_every_flipped_body_byte_is_refused(void **state)
{
    (void)state;
    for (size_t i = 0; i < BODY_B; i++) {
        uint8_t img[IMAGE_B];
        make_image(img);
        img[i] ^= 0x01u;
        image_report_t r = image_check(img, IMAGE_B);
        assert_int_equal(r.status, IMAGE_BAD_CRC);
        assert_int_not_equal(r.actual_crc, r.stored_crc);
    }
}

static void test_flipped_stored_crc_is_refused(void **state)
{
    (void)state;
    uint8_t img[IMAGE_B];
    make_image(img);
    img[IMAGE_B - 1] ^= 0x80u;
    assert_int_equal(image_check(img, IMAGE_B).status, IMAGE_BAD_CRC);
}

static void test_truncated_image_is_refused(void **state)
{
    (void)state;
    uint8_t img[IMAGE_B];
    make_image(img);
    // Cut anywhere: the last 12 bytes are then no trailer at all, or a trailer whose
    // length no longer matches; never a pass.
    for (size_t n = 0; n < IMAGE_B; n++) {
        assert_int_not_equal(image_check(img, n).status, IMAGE_OK);
    }
    assert_int_equal(image_check(img, IMAGE_TRAILER_B - 1u).status, IMAGE_TOO_SHORT);
    assert_int_equal(image_check(img, IMAGE_B - 1u).status, IMAGE_NO_TRAILER);
}

static void test_wrong_length_is_refused(void **state)
{
    (void)state;
    uint8_t img[IMAGE_B];
    make_image(img);
    put_le32(img + BODY_B + 4, BODY_B + 1u);
    assert_int_equal(image_check(img, IMAGE_B).status, IMAGE_BAD_LENGTH);
}

static void test_unstamped_image_is_refused(void **state)
{
    (void)state;
    uint8_t img[IMAGE_B];
    make_image(img);
    memset(img + BODY_B, 0, IMAGE_TRAILER_B);
    assert_int_equal(image_check(img, IMAGE_B).status, IMAGE_NO_TRAILER);
    assert_int_equal(image_check(NULL, IMAGE_B).status, IMAGE_TOO_SHORT);
    assert_string_equal(image_status_text(IMAGE_BAD_CRC), "CRC-32 mismatch (corrupted)");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_stamped_image_passes),
        cmocka_unit_test(test_every_flipped_body_byte_is_refused),
        cmocka_unit_test(test_flipped_stored_crc_is_refused),
        cmocka_unit_test(test_truncated_image_is_refused),
        cmocka_unit_test(test_wrong_length_is_refused),
        cmocka_unit_test(test_unstamped_image_is_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
