// SPDX-License-Identifier: Apache-2.0
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "nn/nn_fixed.h"
#include "nn/nn_kernels.h"
#include "nn_test_util.h"

#define ONE_M 1073741824
#define ONE_S 1

static const int32_t k_one_m[1] = {ONE_M};
static const int8_t k_one_s[1] = {ONE_S};

static nn_conv_t box3x3(const int8_t *w, uint8_t stride, uint8_t pad, int32_t zp)
{
    const nn_conv_t p = {.in_c = 1,
                         .in_h = 3,
                         .in_w = 3,
                         .out_c = 1,
                         .k_h = 3,
                         .k_w = 3,
                         .stride_h = stride,
                         .stride_w = stride,
                         .pad_h = pad,
                         .pad_w = pad,
                         .in_zp = zp,
                         .out_zp = 0,
                         .act_min = -128,
                         .act_max = 127,
                         .weights = w,
                         .multiplier = k_one_m,
                         .shift = k_one_s};
    return p;
}

static void test_conv_sums_neighbourhoods_with_zero_padding(void **state)
{
    (void)state;
    const int8_t x[9] = {1, 2, 3, 4, 5, 6, 7, 8, 9};
    const int8_t ones[9] = {1, 1, 1, 1, 1, 1, 1, 1, 1};
    const nn_conv_t p = box3x3(ones, 1u, 1u, 0);
    assert_int_equal(nn_conv_out_h(&p), 3);
    int8_t y[9];
    assert_int_equal(nn_conv2d(&p, x, y, NN_PATH_C, NULL), TFG_OK);
    const int8_t want[9] = {12, 21, 16, 27, 45, 33, 24, 39, 28};
    assert_memory_equal(y, want, sizeof want);
    assert_int_equal(nn_conv2d(&p, x, y, NN_PATH_SIMD, NULL), TFG_OK);
    assert_memory_equal(y, want, sizeof want);
}

static void test_conv_stride_two_keeps_every_other_position(void **state)
{
    (void)state;
    const int8_t x[9] = {1, 2, 3, 4, 5, 6, 7, 8, 9};
    const int8_t ones[9] = {1, 1, 1, 1, 1, 1, 1, 1, 1};
    const nn_conv_t p = box3x3(ones, 2u, 1u, 0);
    assert_int_equal(nn_conv_out_w(&p), 2);
    int8_t y[4];
    assert_int_equal(nn_conv2d(&p, x, y, NN_PATH_AUTO, NULL), TFG_OK);
    const int8_t want[4] = {12, 16, 24, 28};
    assert_memory_equal(y, want, sizeof want);
}

static void test_conv_padding_is_the_input_zero_point(void **state)
{
    (void)state;
    // Every pixel at the zero point but the centre: padding must add nothing either.
    const int8_t x[9] = {-7, -7, -7, -7, 3, -7, -7, -7, -7};
    const int8_t ones[9] = {1, 1, 1, 1, 1, 1, 1, 1, 1};
    const nn_conv_t p = box3x3(ones, 1u, 1u, -7);
    int8_t y_c[9], y_s[9];
    assert_int_equal(nn_conv2d(&p, x, y_c, NN_PATH_C, NULL), TFG_OK);
    assert_int_equal(nn_conv2d(&p, x, y_s, NN_PATH_SIMD, NULL), TFG_OK);
    for (int i = 0; i < 9; i++) {
        assert_int_equal(y_c[i], 10);
        assert_int_equal(y_s[i], 10);
    }
}

static void test_conv_paths_agree_on_random_layers(void **state)
{
    (void)state;
    nn_rng_t rng = {0xC0FFEEu};
    static int8_t x[16 * 9 * 9], w[6 * 16 * 7 * 7], y_c[6 * 11 * 11], y_s[6 * 11 * 11];
    int32_t bias[6], m[6];
    int8_t s[6];
    for (int trial = 0; trial < 150; trial++) {
        nn_conv_t p = {.in_c = (uint16_t)nn_rng_int(&rng, 1, 16),
                       .in_h = (uint16_t)nn_rng_int(&rng, 1, 9),
                       .in_w = (uint16_t)nn_rng_int(&rng, 1, 9),
                       .out_c = (uint16_t)nn_rng_int(&rng, 1, 6),
                       .k_h = (uint8_t)nn_rng_int(&rng, 1, 7),
                       .k_w = (uint8_t)nn_rng_int(&rng, 1, 7),
                       .stride_h = (uint8_t)nn_rng_int(&rng, 1, 3),
                       .stride_w = (uint8_t)nn_rng_int(&rng, 1, 3),
                       .pad_h = (uint8_t)nn_rng_int(&rng, 0, 2),
                       .pad_w = (uint8_t)nn_rng_int(&rng, 0, 2),
                       .in_zp = nn_rng_int(&rng, -128, 127),
                       .out_zp = nn_rng_int(&rng, -128, 127),
                       .act_min = -128,
                       .act_max = 127,
                       .weights = w,
                       .bias = bias,
                       .multiplier = m,
                       .shift = s};
        if (nn_conv_out_h(&p) == 0u || nn_conv_out_w(&p) == 0u) {
            continue;
        }
        nn_rng_fill_s8(&rng, x, (uint32_t)p.in_c * p.in_h * p.in_w, -128, 127);
        nn_rng_fill_s8(&rng, w, (uint32_t)p.out_c * p.in_c * p.k_h * p.k_w, -127, 127);
        for (int c = 0; c < p.out_c; c++) {
            bias[c] = nn_rng_int(&rng, -5000, 5000);
            m[c] = nn_rng_int(&rng, 1 << 30, INT32_MAX);
            s[c] = (int8_t)nn_rng_int(&rng, -12, 0);
        }
        assert_int_equal(nn_conv2d(&p, x, y_c, NN_PATH_C, NULL), TFG_OK);
        assert_int_equal(nn_conv2d(&p, x, y_s, NN_PATH_SIMD, NULL), TFG_OK);
        assert_memory_equal(y_c, y_s, (size_t)p.out_c * nn_conv_out_h(&p) * nn_conv_out_w(&p));
    }
}

// The spec, written out: window sums in int64 (padding taps add nothing), the bias with
// int32 saturation, srdhm then rdbpot (or the left shift), the zero point, the clamp.
static void conv_reference(const nn_conv_t *p, const int8_t *x, int8_t *y, nn_sat_t *sat)
{
    const uint32_t oh = nn_conv_out_h(p), ow = nn_conv_out_w(p);
    for (uint32_t o = 0; o < p->out_c; o++) {
        for (uint32_t oy = 0; oy < oh; oy++) {
            for (uint32_t ox = 0; ox < ow; ox++) {
                int64_t sum = p->bias ? p->bias[o] : 0;
                for (uint32_t c = 0; c < p->in_c; c++) {
                    for (uint32_t ky = 0; ky < p->k_h; ky++) {
                        for (uint32_t kx = 0; kx < p->k_w; kx++) {
                            const int32_t iy = (int32_t)(oy * p->stride_h + ky) - p->pad_h;
                            const int32_t ix = (int32_t)(ox * p->stride_w + kx) - p->pad_w;
                            if (iy < 0 || ix < 0 || iy >= p->in_h || ix >= p->in_w) {
                                continue;
                            }
                            const int32_t xv =
                                x[(c * p->in_h + (uint32_t)iy) * p->in_w + (uint32_t)ix];
                            const int32_t wv =
                                p->weights[((o * p->in_c + c) * p->k_h + ky) * p->k_w + kx];
                            sum += (int64_t)(xv - p->in_zp) * wv;
                        }
                    }
                }
                const int32_t sh = p->shift[o];
                const int32_t a = nn_sat32(sum);
                const int32_t r =
                    sh > 0 ? nn_srdhm(nn_sat32((int64_t)a * ((int64_t)1 << sh)), p->multiplier[o])
                           : nn_rdbpot(nn_srdhm(a, p->multiplier[o]), (uint32_t)-sh);
                const int32_t v = (r > 1024 ? 1024 : r < -1024 ? -1024 : r) + p->out_zp;
                sat->hi += v > 127 ? 1u : 0u;
                sat->lo += v < -128 ? 1u : 0u;
                y[(o * oh + oy) * ow + ox] = (int8_t)(v < p->act_min   ? p->act_min
                                                      : v > p->act_max ? p->act_max
                                                                       : v);
            }
        }
    }
}

// Layers that reach every branch of the SIMD path (four positions at a time) and its
// fallbacks: padded copies too large for the stack, row-group packing (2x2, 4x4), 1x1,
// the most output channels a block takes and one more, windows past its limit, tails,
// partial blocks, ReLU, right shifts past 23, left shifts and saturating biases.
static void test_conv_both_paths_follow_the_spec_on_edge_layers(void **state)
{
    (void)state;
    typedef struct {
        uint16_t c, h, w, o;
        uint8_t kh, kw, stride, pad;
    } shape_t;
    static const shape_t shapes[] = {
        {8, 16, 16, 16, 3, 3, 2, 1}, // padded copy too large: bounds-checked windows
        {4, 16, 16, 8, 2, 2, 2, 0},  // the shipped tokenizer: row pairs packed directly
        {4, 16, 16, 16, 4, 4, 4, 0}, // rows of 4 packed directly
        {16, 4, 4, 1, 1, 1, 1, 0},   // 1x1 score layer
        {5, 3, 7, 3, 1, 1, 1, 0},    // 1x1 with a partial block of positions
        {3, 9, 7, 32, 3, 3, 1, 1},   // 32 channels: one block per chunk, tails of 3
        {2, 9, 9, 33, 3, 3, 1, 1},   // 33 channels: the per-position path
        {16, 6, 6, 4, 3, 3, 1, 2},   // window 144: past the four-position limit
        {8, 10, 10, 3, 4, 4, 1, 2},  // padded copy too large, rows of 4
        {3, 7, 5, 5, 3, 2, 1, 1},    // 3x2 windows from a padded copy (word rows)
        {1, 5, 5, 2, 2, 2, 1, 0},    // window of 4 exactly
    };
    nn_rng_t rng = {0xBADC0DEu};
    static int8_t x[16 * 16 * 16], w[64 * 16 * 16], y_ref[40 * 256], y_c[40 * 256], y_s[40 * 256];
    int32_t bias[40], m[40];
    int8_t sh[40];
    for (size_t i = 0; i < sizeof shapes / sizeof shapes[0]; i++) {
        const shape_t *t = &shapes[i];
        for (int variant = 0; variant < 4; variant++) {
            const int32_t out_zp = nn_rng_int(&rng, -128, 127);
            nn_conv_t p = {.in_c = t->c,
                           .in_h = t->h,
                           .in_w = t->w,
                           .out_c = t->o,
                           .k_h = t->kh,
                           .k_w = t->kw,
                           .stride_h = t->stride,
                           .stride_w = t->stride,
                           .pad_h = t->pad,
                           .pad_w = t->pad,
                           .in_zp = nn_rng_int(&rng, -128, 127),
                           .out_zp = out_zp,
                           .act_min = variant == 1 ? out_zp : -128,
                           .act_max = 127,
                           .weights = w,
                           .bias = bias,
                           .multiplier = m,
                           .shift = sh};
            nn_rng_fill_s8(&rng, x, (uint32_t)t->c * t->h * t->w, -128, 127);
            nn_rng_fill_s8(&rng, w, (uint32_t)t->o * t->c * t->kh * t->kw, -128, 127);
            for (int o = 0; o < t->o; o++) {
                bias[o] =
                    variant == 3 ? (o & 1 ? INT32_MAX : INT32_MIN) : nn_rng_int(&rng, -9000, 9000);
                m[o] = nn_rng_int(&rng, 1 << 30, INT32_MAX);
                sh[o] =
                    (int8_t)(variant == 2 ? nn_rng_int(&rng, -31, 2) : nn_rng_int(&rng, -12, -1));
            }
            nn_sat_t s_ref = {0u, 0u}, s_c = {0u, 0u}, s_s = {0u, 0u};
            const size_t n = (size_t)t->o * nn_conv_out_h(&p) * nn_conv_out_w(&p);
            conv_reference(&p, x, y_ref, &s_ref);
            assert_int_equal(nn_conv2d(&p, x, y_c, NN_PATH_C, &s_c), TFG_OK);
            assert_int_equal(nn_conv2d(&p, x, y_s, NN_PATH_SIMD, &s_s), TFG_OK);
            assert_memory_equal(y_c, y_ref, n);
            assert_memory_equal(y_s, y_ref, n);
            assert_int_equal(s_c.hi, s_ref.hi);
            assert_int_equal(s_c.lo, s_ref.lo);
            assert_int_equal(s_s.hi, s_ref.hi);
            assert_int_equal(s_s.lo, s_ref.lo);
        }
    }
}

static void test_conv_refuses_a_kernel_larger_than_the_padded_input(void **state)
{
    (void)state;
    const int8_t x[9] = {0};
    const int8_t w[25] = {0};
    nn_conv_t p = box3x3(w, 1u, 0u, 0);
    p.k_h = 5;
    p.k_w = 5;
    int8_t y[9];
    assert_int_equal(nn_conv_out_h(&p), 0);
    assert_int_equal(nn_conv2d(&p, x, y, NN_PATH_AUTO, NULL), TFG_ERR_NN_ARG);
    p.pad_h = 1;
    p.pad_w = 1;
    assert_int_equal(nn_conv2d(&p, x, y, NN_PATH_AUTO, NULL), TFG_OK);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_conv_sums_neighbourhoods_with_zero_padding),
        cmocka_unit_test(test_conv_stride_two_keeps_every_other_position),
        cmocka_unit_test(test_conv_padding_is_the_input_zero_point),
        cmocka_unit_test(test_conv_paths_agree_on_random_layers),
        cmocka_unit_test(test_conv_both_paths_follow_the_spec_on_edge_layers),
        cmocka_unit_test(test_conv_refuses_a_kernel_larger_than_the_padded_input),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
