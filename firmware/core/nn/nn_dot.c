// SPDX-License-Identifier: Apache-2.0
#include "nn_dot.h"

#include <stddef.h>

#include "nn_simd.h"

// Four rows at once: the centred x lanes are built once per 4 inputs and
// used by all four rows; each row then costs one load, two extends and two
// SMLADs per 4 MACs. SXTB16 splits a word into bytes (0, 2) and (1, 3); x
// and w are split the same way, so the lane pairs line up. k4 is a multiple
// of 4; x_off holds -x_zp in both lanes.
#if NN_HAVE_DSP
// Register-allocated by hand (GCC spills the pointers of the C version to the
// stack): 4 input bytes x 4 rows per pass in 27 instructions, 14 registers.
static void nn_dot4_simd(const int8_t *x, uint32_t x_off, const int8_t *w, uint32_t w_stride,
                         uint32_t k4, int32_t *acc)
{
    const int8_t *wa = w;                 // rows 0 and 1: [wa + stride], [wa]
    const int8_t *wb = w + 2u * w_stride; // rows 2 and 3
    const int8_t *const x_end = x + k4;
    int32_t s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    uint32_t xa, xb, v, t;
    if (k4 != 0u) {
        __asm volatile("1:\n"
                       "ldr %[xb], [%[x]], #4\n"
                       "sxtb16 %[xa], %[xb]\n"
                       "sxtb16 %[xb], %[xb], ror #8\n"
                       "sadd16 %[xa], %[xa], %[xo]\n"
                       "sadd16 %[xb], %[xb], %[xo]\n"
                       "ldr %[v], [%[wa], %[st]]\n"
                       "sxtb16 %[t], %[v]\n"
                       "sxtb16 %[v], %[v], ror #8\n"
                       "smlad %[s1], %[xa], %[t], %[s1]\n"
                       "smlad %[s1], %[xb], %[v], %[s1]\n"
                       "ldr %[v], [%[wa]], #4\n"
                       "sxtb16 %[t], %[v]\n"
                       "sxtb16 %[v], %[v], ror #8\n"
                       "smlad %[s0], %[xa], %[t], %[s0]\n"
                       "smlad %[s0], %[xb], %[v], %[s0]\n"
                       "ldr %[v], [%[wb], %[st]]\n"
                       "sxtb16 %[t], %[v]\n"
                       "sxtb16 %[v], %[v], ror #8\n"
                       "smlad %[s3], %[xa], %[t], %[s3]\n"
                       "smlad %[s3], %[xb], %[v], %[s3]\n"
                       "ldr %[v], [%[wb]], #4\n"
                       "sxtb16 %[t], %[v]\n"
                       "sxtb16 %[v], %[v], ror #8\n"
                       "smlad %[s2], %[xa], %[t], %[s2]\n"
                       "smlad %[s2], %[xb], %[v], %[s2]\n"
                       "cmp %[x], %[xe]\n"
                       "bne 1b\n"
                       : [x] "+r"(x), [wa] "+r"(wa), [wb] "+r"(wb), [s0] "+r"(s0), [s1] "+r"(s1),
                         [s2] "+r"(s2), [s3] "+r"(s3), [xa] "=&r"(xa), [xb] "=&r"(xb), [v] "=&r"(v),
                         [t] "=&r"(t)
                       : [xe] "r"(x_end), [xo] "r"(x_off), [st] "r"(w_stride)
                       : "cc", "memory");
    }
    acc[0] = s0;
    acc[1] = s1;
    acc[2] = s2;
    acc[3] = s3;
}
#else
// The same loop in C over the instruction models of nn_simd.h.
static void nn_dot4_simd(const int8_t *x, uint32_t x_off, const int8_t *w, uint32_t w_stride,
                         uint32_t k4, int32_t *acc)
{
    int32_t s[NN_DOT_ROWS] = {0, 0, 0, 0};
    for (uint32_t i = 0; i < k4; i += 4u) {
        const uint32_t xw = nn_load4(x + i);
        const uint32_t xa = nn_sadd16(nn_sxtb16(xw), x_off);
        const uint32_t xb = nn_sadd16(nn_sxtb16_ror8(xw), x_off);
        for (uint32_t r = 0; r < NN_DOT_ROWS; r++) {
            const uint32_t v = nn_load4(w + r * w_stride + i);
            s[r] = nn_smlad(xa, nn_sxtb16(v), s[r]);
            s[r] = nn_smlad(xb, nn_sxtb16_ror8(v), s[r]);
        }
    }
    for (uint32_t r = 0; r < NN_DOT_ROWS; r++) {
        acc[r] = s[r];
    }
}
#endif

static int32_t nn_dot1_simd(const int8_t *x, uint32_t x_off, const int8_t *w, uint32_t k4)
{
    int32_t s = 0;
    for (uint32_t i = 0; i < k4; i += 4u) {
        const uint32_t xw = nn_load4(x + i);
        const uint32_t v = nn_load4(w + i);
        s = nn_smlad(nn_sadd16(nn_sxtb16(xw), x_off), nn_sxtb16(v), s);
        s = nn_smlad(nn_sadd16(nn_sxtb16_ror8(xw), x_off), nn_sxtb16_ror8(v), s);
    }
    return s;
}

static int32_t nn_dot1_c(const int8_t *x, int32_t x_zp, const int8_t *w, uint32_t k)
{
    int32_t sum = 0;
    for (uint32_t i = 0; i < k; i++) {
        sum += ((int32_t)x[i] - x_zp) * w[i];
    }
    return sum;
}

/// Rows whose sums are computed before they are requantized together (stack: 4 bytes each).
#define NN_ROWS_CHUNK 32u

// The SIMD loop four rows at a time; the C loop where no word of 4 inputs exists (k < 4).
void nn_dots(bool simd, const int8_t *x, int32_t x_zp, const int8_t *w, uint32_t k, uint32_t n,
             int32_t *acc)
{
    uint32_t r = 0;
    if (simd && k >= 4u) {
        // -x_zp is within int16 (-127..128), and so is any x - x_zp (-255..255).
        const uint32_t x_off = nn_dup16(-x_zp);
        const uint32_t k4 = k & ~3u;
        for (; r + NN_DOT_ROWS <= n; r += NN_DOT_ROWS) {
            nn_dot4_simd(x, x_off, w + (size_t)r * k, k, k4, acc + r);
        }
        for (; r < n; r++) {
            acc[r] = nn_dot1_simd(x, x_off, w + (size_t)r * k, k4);
        }
        if (k4 != k) {
            for (uint32_t j = 0; j < n; j++) {
                acc[j] += nn_dot1_c(x + k4, x_zp, w + (size_t)j * k + k4, k - k4);
            }
        }
        return;
    }
    for (; r < n; r++) {
        acc[r] = nn_dot1_c(x, x_zp, w + (size_t)r * k, k);
    }
}

static const int32_t k_zero_bias = 0;

// y[j * y_stride] for the n sums acc[j] of rows first + j of q. Out of line, so
// that its dozen live values get registers of their own.
__attribute__((noinline)) static void nn_requant_rows(const int32_t *acc, uint32_t n,
                                                      uint32_t first, const nn_rows_q_t *q,
                                                      int8_t *y, uint32_t y_stride, nn_sat_t *sat)
{
    // Per-tensor terms and a missing bias become arrays walked with a step of 0.
    const int8_t tensor_shift = (int8_t)q->s;
    const uint32_t bias_step = q->bias ? 1u : 0u;
    const uint32_t chan_step = q->multiplier ? 1u : 0u;
    const int32_t *bias = q->bias ? q->bias + first : &k_zero_bias;
    const int32_t *mult = q->multiplier ? q->multiplier + first : &q->m;
    const int8_t *shift = q->multiplier ? q->shift + first : &tensor_shift;
    const int32_t fold = q->fold;
    const int32_t out_zp = q->out_zp;
    const int32_t lo = q->act_min;
    const int32_t hi = q->act_max;
    uint32_t n_hi = 0u, n_lo = 0u;
    for (uint32_t j = 0; j < n; j++) {
        int32_t a = (int32_t)((int64_t)acc[j] - fold); // the true sum: fits by the k bound
        if (__builtin_add_overflow(a, *bias, &a)) {
            a = *bias < 0 ? INT32_MIN : INT32_MAX; // both had the sign of the true sum
        }
        int32_t v;
        if (__builtin_add_overflow(nn_requant(a, *mult, *shift), out_zp, &v)) {
            v = out_zp < 0 ? INT32_MIN : INT32_MAX;
        }
        n_hi += v > INT8_MAX ? 1u : 0u;
        n_lo += v < INT8_MIN ? 1u : 0u;
        *y = (int8_t)(v < lo ? lo : v > hi ? hi : v);
        y += y_stride;
        bias += bias_step;
        mult += chan_step;
        shift += chan_step;
    }
    sat->hi += n_hi;
    sat->lo += n_lo;
}

void nn_requant_channel(const int32_t *acc, uint32_t n, uint32_t acc_stride, uint32_t channel,
                        const nn_rows_q_t *q, int8_t *y, nn_sat_t *sat)
{
    const int32_t bias = q->bias ? q->bias[channel] : 0;
    const int32_t mult = q->multiplier ? q->multiplier[channel] : q->m;
    const int32_t shift = q->multiplier ? q->shift[channel] : q->s;
    const int32_t out_zp = q->out_zp;
    const int32_t lo = q->act_min;
    const int32_t hi = q->act_max;
    uint32_t n_hi = 0u, n_lo = 0u;
    if (shift >= 0 || q->fold != 0) {
        // Rare (a multiplier >= 1, a folded term): the row requantization, one at a time.
        const nn_rows_q_t one = {.bias = &bias,
                                 .m = mult,
                                 .s = shift,
                                 .fold = q->fold,
                                 .out_zp = out_zp,
                                 .act_min = lo,
                                 .act_max = hi};
        for (uint32_t j = 0; j < n; j++) {
            nn_requant_rows(acc + (size_t)j * acc_stride, 1u, 0u, &one, y + j, 1u, sat);
        }
        return;
    }
    // A right shift e: nn_requant_right_c's result r is within +-1.5 * 2^30, so r + out_zp
    // cannot overflow, and the sign bits of 127 - v and v + 128 count the saturations
    // without branches. For e <= 23 out_zp goes into the rounding constant (floor(q / 2^k)
    // + zp = floor((q + zp 2^k) / 2^k), k = 31 + e; |zp 2^k| <= 2^61 keeps the sum within
    // +-2^63), which frees a register for the loop.
    const uint32_t e = (uint32_t)-shift;
    const bool zp_in_c = e <= 23u;
    const int64_t c = nn_requant_c(e) + (zp_in_c ? (int64_t)out_zp * ((int64_t)1 << (31u + e)) : 0);
    const int32_t zp_after = zp_in_c ? 0 : out_zp;
    const uint32_t e1 = e - 1u;
    const int32_t *a = acc;
    if (lo == INT8_MIN && hi == INT8_MAX && zp_in_c && acc_stride == 1u) {
        // The convolutions' case, with the fewest live values (no spills on the M4).
        for (uint32_t j = 0; j < n; j++) {
            const int32_t v = nn_requant_right_c(nn_qadd32(a[j], bias), mult, c, e1);
            n_hi += (uint32_t)(INT8_MAX - v) >> 31;
            n_lo += (uint32_t)(v - INT8_MIN) >> 31;
            y[j] = (int8_t)nn_sat8(v);
        }
    } else if (lo == INT8_MIN && hi == INT8_MAX) { // no activation beyond the int8 range
        for (uint32_t j = 0; j < n; j++) {
            const int32_t v = nn_requant_right_c(nn_qadd32(*a, bias), mult, c, e1) + zp_after;
            a += acc_stride;
            n_hi += (uint32_t)(INT8_MAX - v) >> 31;
            n_lo += (uint32_t)(v - INT8_MIN) >> 31;
            y[j] = (int8_t)nn_sat8(v);
        }
    } else {
        for (uint32_t j = 0; j < n; j++) {
            const int32_t v = nn_requant_right_c(nn_qadd32(*a, bias), mult, c, e1) + zp_after;
            a += acc_stride;
            n_hi += (uint32_t)(INT8_MAX - v) >> 31;
            n_lo += (uint32_t)(v - INT8_MIN) >> 31;
            const int32_t s8 = nn_sat8(v);
            y[j] = (int8_t)(s8 < lo ? lo : s8 > hi ? hi : s8);
        }
    }
    sat->hi += n_hi;
    sat->lo += n_lo;
}

void nn_rows_s8(bool simd, const int8_t *x, int32_t x_zp, const int8_t *w, uint32_t k,
                uint32_t rows, const nn_rows_q_t *q, int8_t *y, uint32_t y_stride, nn_sat_t *sat)
{
    int32_t acc[NN_ROWS_CHUNK];
    for (uint32_t r = 0; r < rows; r += NN_ROWS_CHUNK) {
        const uint32_t n = rows - r < NN_ROWS_CHUNK ? rows - r : NN_ROWS_CHUNK;
        nn_dots(simd, x, x_zp, w + (size_t)r * k, k, n, acc);
        nn_requant_rows(acc, n, r, q, y + (size_t)r * y_stride, y_stride, sat);
    }
}

int32_t nn_sum_centred(const int8_t *x, int32_t x_zp, uint32_t k)
{
    int32_t sum = 0;
    for (uint32_t i = 0; i < k; i++) {
        sum += (int32_t)x[i] - x_zp;
    }
    return sum;
}

bool nn_path_is_simd(nn_path_t path, bool *ok)
{
    *ok = path == NN_PATH_AUTO || path == NN_PATH_C || path == NN_PATH_SIMD;
    return path == NN_PATH_SIMD || (path == NN_PATH_AUTO && NN_HAVE_DSP);
}

bool nn_quant_ok(int32_t out_zp, int32_t act_min, int32_t act_max)
{
    return out_zp >= INT8_MIN && out_zp <= INT8_MAX && act_min >= INT8_MIN && act_max <= INT8_MAX &&
           act_min <= act_max;
}

bool nn_channels_ok(const int32_t *multiplier, const int8_t *shift, uint32_t n)
{
    if (!multiplier || !shift) {
        return false;
    }
    for (uint32_t c = 0; c < n; c++) {
        if (multiplier[c] < 0 || shift[c] < -31 || shift[c] > 31) {
            return false;
        }
    }
    return true;
}
