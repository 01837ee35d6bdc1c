// SPDX-License-Identifier: Apache-2.0
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "nn/nn_fixed.h"
#include "nn/nn_kernels.h"
#include "nn_test_util.h"

#define M_HALF 1073741824 // 2^30: 0.5 in Q31
#define M_MAX 2147483647  // 2^31 - 1

static void test_requantize_rounds_twice_ties_away_from_zero(void **state)
{
    (void)state;
    // M = 0.25: the high multiply rounds x/2 up, the divide by 2 rounds away from zero.
    const int32_t acc[] = {1, 2, 3, -1, -2, -3, 5, -5};
    const int32_t want[] = {1, 1, 1, 0, -1, -1, 2, -1};
    for (size_t i = 0; i < sizeof acc / sizeof acc[0]; i++) {
        assert_int_equal(nn_requantize(acc[i], M_HALF, -1), want[i]);
    }
}

static void test_requantize_by_one_is_identity(void **state)
{
    (void)state;
    // 1.0 = 2^30 * 2^(1 - 31).
    assert_int_equal(nn_requantize(12345, M_HALF, 1), 12345);
    assert_int_equal(nn_requantize(-12345, M_HALF, 1), -12345);
    assert_int_equal(nn_requantize(0, M_HALF, 1), 0);
}

static void test_requantize_left_shift_saturates_instead_of_overflowing(void **state)
{
    (void)state;
    assert_int_equal(nn_requantize(INT32_MAX, M_HALF, 1), 1073741824);
    assert_int_equal(nn_requantize(INT32_MIN, M_MAX, 31), -2147483647);
    assert_int_equal(nn_requantize(INT32_MIN, M_MAX, 40), -2147483647); // clamped to 31
}

static void test_requantize_handles_the_largest_right_shift(void **state)
{
    (void)state;
    assert_int_equal(nn_requantize(INT32_MAX, M_MAX, -31), 1);
    assert_int_equal(nn_requantize(INT32_MIN, M_MAX, -31), -1);
    assert_int_equal(nn_requantize(INT32_MAX, M_MAX, -99), 1); // clamped to -31
    assert_int_equal(nn_requantize(1 << 20, M_HALF, -31), 0);
}

static void test_requantize_with_zero_multiplier_gives_zero(void **state)
{
    (void)state;
    assert_int_equal(nn_requantize(INT32_MAX, 0, 0), 0);
    assert_int_equal(nn_requantize(INT32_MIN, 0, 31), 0);
}

static void test_high_multiply_saturates_its_one_overflow(void **state)
{
    (void)state;
    assert_int_equal(nn_srdhm(INT32_MIN, INT32_MIN), INT32_MAX);
    assert_int_equal(nn_srdhm(INT32_MIN, INT32_MAX), -2147483647);
    assert_int_equal(nn_srdhm(1 << 30, 1), 1);    // 0.5 rounds up
    assert_int_equal(nn_srdhm(-(1 << 30), 1), 0); // -0.5 rounds up too
}

static void test_rounding_divide_breaks_ties_away_from_zero(void **state)
{
    (void)state;
    assert_int_equal(nn_rdbpot(5, 1), 3);
    assert_int_equal(nn_rdbpot(-5, 1), -3);
    assert_int_equal(nn_rdbpot(-6, 2), -2); // -1.5
    assert_int_equal(nn_rdbpot(-5, 2), -1); // -1.25
    assert_int_equal(nn_rdbpot(INT32_MIN, 31), -1);
    assert_int_equal(nn_rdbpot(INT32_MAX, 31), 1);
    assert_int_equal(nn_rdbpot(7, 0), 7);
}

static void test_clamp_counts_values_outside_int8(void **state)
{
    (void)state;
    const int32_t v[] = {-129, -128, 0, 127, 128, INT32_MAX, INT32_MIN};
    int8_t out[7];
    nn_sat_t sat = {0u, 0u};
    nn_clamp_s8_n(v, 7u, out, &sat);
    const int8_t want[] = {-128, -128, 0, 127, 127, 127, -128};
    assert_memory_equal(out, want, sizeof want);
    assert_int_equal(sat.hi, 2);
    assert_int_equal(sat.lo, 2);
    assert_int_equal(nn_clamp_s8(300, NULL), 127);
}

// The two roundings of the spec, one after the other (gemmlowp's form).
static int32_t two_step(int32_t acc, int32_t m, uint32_t e)
{
    return nn_rdbpot(nn_srdhm(acc, m), e);
}

static void test_one_rounding_form_equals_the_two_roundings(void **state)
{
    (void)state;
    // nn_requant_right_c (one multiply-accumulate, the sign of acc picking the tie rule,
    // the output zero point folded in) against srdhm then rdbpot, for every right shift:
    // edge values, ties (multipliers that are powers of two) and random words.
    static const int32_t edge_acc[] = {0,         1,          -1,      2,          -2,    INT32_MAX,
                                       INT32_MIN, -INT32_MAX, 1 << 30, -(1 << 30), 12345, -12345};
    static const int32_t edge_m[] = {0,        1, 2, 1 << 29, 1 << 30, (1 << 30) + 1, INT32_MAX - 1,
                                     INT32_MAX};
    nn_rng_t rng = {0x1234567u};
    uint32_t bad = 0u;
    for (uint32_t e = 1u; e <= 31u; e++) {
        const int64_t c = nn_requant_c(e);
        for (size_t i = 0; i < sizeof edge_acc / sizeof edge_acc[0]; i++) {
            for (size_t j = 0; j < sizeof edge_m / sizeof edge_m[0]; j++) {
                const int32_t want = two_step(edge_acc[i], edge_m[j], e);
                bad += nn_requant_right_c(edge_acc[i], edge_m[j], c, e - 1u) != want;
                bad += nn_requantize(edge_acc[i], edge_m[j], -(int32_t)e) != want;
            }
        }
        for (int32_t acc = -3000; acc <= 3000; acc++) { // ties: m a power of two
            bad += nn_requant_right_c(acc, 1 << 30, c, e - 1u) != two_step(acc, 1 << 30, e);
            bad += nn_requant_right_c(acc, 1 << 28, c, e - 1u) != two_step(acc, 1 << 28, e);
        }
        for (int k = 0; k < 20000; k++) {
            int32_t acc = (int32_t)nn_rng_next(&rng);
            acc = k & 1 ? acc : acc / (int32_t)(1u + (nn_rng_next(&rng) & 0xFFFFu));
            const int32_t m = (int32_t)(nn_rng_next(&rng) >> 1);
            const int32_t zp = nn_rng_int(&rng, -128, 127);
            bad += nn_requant_right_c(acc, m, c, e - 1u) != two_step(acc, m, e);
            if (e <= 23u) { // the zero point folded into the constant, as the kernels do
                const int64_t cz = c + (int64_t)zp * ((int64_t)1 << (31u + e));
                bad += nn_requant_right_c(acc, m, cz, e - 1u) != two_step(acc, m, e) + zp;
            }
        }
    }
    assert_int_equal(bad, 0);
}

static void test_saturating_helpers_clamp_at_the_int_limits(void **state)
{
    (void)state;
    assert_int_equal(nn_qadd32(INT32_MAX, 1), INT32_MAX);
    assert_int_equal(nn_qadd32(INT32_MIN, -1), INT32_MIN);
    assert_int_equal(nn_qadd32(-5, 3), -2);
    assert_int_equal(nn_qsub32(INT32_MIN, 1), INT32_MIN);
    assert_int_equal(nn_qsub32(0, INT32_MIN), INT32_MAX);
    assert_int_equal(nn_qsub32(7, 9), -2);
    assert_int_equal(nn_sat8(128), 127);
    assert_int_equal(nn_sat8(-129), -128);
    assert_int_equal(nn_sat8(-7), -7);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_requantize_rounds_twice_ties_away_from_zero),
        cmocka_unit_test(test_requantize_by_one_is_identity),
        cmocka_unit_test(test_requantize_left_shift_saturates_instead_of_overflowing),
        cmocka_unit_test(test_requantize_handles_the_largest_right_shift),
        cmocka_unit_test(test_requantize_with_zero_multiplier_gives_zero),
        cmocka_unit_test(test_high_multiply_saturates_its_one_overflow),
        cmocka_unit_test(test_rounding_divide_breaks_ties_away_from_zero),
        cmocka_unit_test(test_clamp_counts_values_outside_int8),
        cmocka_unit_test(test_one_rounding_form_equals_the_two_roundings),
        cmocka_unit_test(test_saturating_helpers_clamp_at_the_int_limits),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
