// SPDX-License-Identifier: Apache-2.0
// Inner loops of the MAC kernels: the dot products of one int8 vector (with
// a zero point) with the rows of an int8 matrix, each requantized to an int8
// output. The plain C and the SIMD loop give identical sums (every partial
// sum fits an int32 for k <= NN_MAX_DOT_LENGTH, so the order of the
// additions cannot matter). A weight zero point (batch matmul) is folded out
// by the caller: sum (x - zx)(w - zw) = sum (x - zx) w - zw sum (x - zx).
#ifndef NN_DOT_H
#define NN_DOT_H

#include <stdbool.h>
#include <stdint.h>

#include "nn_fixed.h"
#include "nn_kernels.h"

/// Rows the SIMD loop computes together (it shares each x load among them).
#define NN_DOT_ROWS 4u

/// Requantization of the rows of one nn_rows_s8 call (row r = output channel r).
typedef struct {
    const int32_t *bias;       ///< [rows] int32, or NULL for zeros
    const int32_t *multiplier; ///< [rows] per-channel multipliers, or NULL: m for every row
    const int8_t *shift;       ///< [rows] per-channel shifts (used with multiplier)
    int32_t m;                 ///< per-tensor multiplier (multiplier == NULL)
    int32_t s;                 ///< per-tensor shift (multiplier == NULL)
    int32_t fold;              ///< subtracted from each dot product (a folded zero-point term)
    int32_t out_zp;            ///< output zero point
    int32_t act_min;           ///< lowest output
    int32_t act_max;           ///< highest output
} nn_rows_q_t;

/// The inner loop a path runs: true for SIMD, false for plain C; *ok false for a bad path.
bool nn_path_is_simd(nn_path_t path, bool *ok);

/// y[r * y_stride] = output r of sum_{i<k} (x[i] - x_zp) * w[r * k + i] - fold, for r < rows,
/// requantized by q; saturations added to sat (not NULL). k <= NN_MAX_DOT_LENGTH.
void nn_rows_s8(bool simd, const int8_t *x, int32_t x_zp, const int8_t *w, uint32_t k,
                uint32_t rows, const nn_rows_q_t *q, int8_t *y, uint32_t y_stride, nn_sat_t *sat);

/// acc[r] = sum_{i<k} (x[i] - x_zp) * w[r * k + i] for r < n (no requantization).
void nn_dots(bool simd, const int8_t *x, int32_t x_zp, const int8_t *w, uint32_t k, uint32_t n,
             int32_t *acc);

/// y[j] = output channel `channel` of q for the sum acc[j * acc_stride] - fold, j < n:
/// one channel's constants for a run of positions (a convolution's output row order).
/// Saturations added to sat (not NULL).
void nn_requant_channel(const int32_t *acc, uint32_t n, uint32_t acc_stride, uint32_t channel,
                        const nn_rows_q_t *q, int8_t *y, nn_sat_t *sat);

/// clamp(y + out_zp, act_min, act_max) with values outside int8 counted in sat (not NULL).
static inline int8_t nn_finish_s8(int32_t y, int32_t out_zp, int32_t act_min, int32_t act_max,
                                  nn_sat_t *sat)
{
    const int32_t yc = y > 1024 ? 1024 : y < -1024 ? -1024 : y; // y + out_zp stays an int32
    const int32_t v = yc + out_zp;
    sat->hi += v > INT8_MAX ? 1u : 0u;
    sat->lo += v < INT8_MIN ? 1u : 0u;
    return (int8_t)(v < act_min ? act_min : v > act_max ? act_max : v);
}

/// nn_finish_s8(requantize(sat32(acc + bias), m, shift)): one output of a MAC kernel.
static inline int8_t nn_output_s8(int32_t acc, int32_t bias, int32_t multiplier, int32_t shift,
                                  int32_t out_zp, int32_t act_min, int32_t act_max, nn_sat_t *sat)
{
    int32_t a;
    if (__builtin_add_overflow(acc, bias, &a)) {
        a = bias < 0 ? INT32_MIN : INT32_MAX; // both had the sign of the true sum
    }
    return nn_finish_s8(nn_requant(a, multiplier, shift), out_zp, act_min, act_max, sat);
}

/// Add the counts of local into sat (which may be NULL).
static inline void nn_sat_add(nn_sat_t *sat, const nn_sat_t *local)
{
    if (sat) {
        sat->hi += local->hi;
        sat->lo += local->lo;
    }
}

/// sum_{i<k} (x[i] - x_zp): to fold a weight zero point out of dot products.
int32_t nn_sum_centred(const int8_t *x, int32_t x_zp, uint32_t k);

/// True when out_zp, act_min <= act_max are int8 values.
bool nn_quant_ok(int32_t out_zp, int32_t act_min, int32_t act_max);

/// True when every multiplier[c] is >= 0 and every shift[c] within -31..31, c < n.
bool nn_channels_ok(const int32_t *multiplier, const int8_t *shift, uint32_t n);

#endif
