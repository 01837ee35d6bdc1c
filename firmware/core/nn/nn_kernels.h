// SPDX-License-Identifier: Apache-2.0
// int8 kernels of the on-board force network. The arithmetic is the TFLite
// int8 spec as TFLite Micro's reference kernels compute it, bit-exact with
// the Python reference host/src/tfg/nn/int8_ref.py (the executable spec):
//   real = (q - zero_point) * scale; weights int8 with zero point 0; bias int32;
//   acc = sat32(bias + sum (x - x_zp) * (w - w_zp));
//   y = clamp(requantize(acc, m, shift) + out_zp, act_min, act_max)
// with the "double rounding" requantization (nn_requantize; the kernels compute
// it as one equal rounding, nn_requant_right_c in nn_fixed.h). ReLU is an
// act_min at the output zero point. Where TFLite overflows an int32 (a
// multiplier >= 1 times a large acc, bias + dot, the add's inner sum) the
// result saturates instead.
//
// The MAC kernels (fully connected, conv2d, batch matmul) have two inner
// loops, bit-exact with each other: plain C, and a dual 16-bit MAC loop
// (SMLAD) used when the compiler targets a core with the DSP extension
// (__ARM_FEATURE_DSP, e.g. Cortex-M4). NN_PATH_AUTO picks the fastest one
// the build has; NN_PATH_SIMD on a core without DSP runs a portable C
// emulation of the SIMD loop (for tests). The SIMD conv2d takes four output
// positions per pass (nn_pos4.h); a 1x1 conv2d runs one C loop on both paths.
// Tensors are row-major int8; all pointers must be valid for the sizes in the
// parameters; outputs must not overlap inputs unless a kernel says so.
#ifndef NN_KERNELS_H
#define NN_KERNELS_H

#include <stdint.h>

#include "tfg_err.h"

/// Longest dot product a MAC kernel accepts (terms): every partial sum fits an int32.
#define NN_MAX_DOT_LENGTH 32768u
/// Longest softmax row (columns): keeps the sum of exponentials below 2^28.
#define NN_SOFTMAX_MAX_COLS 511u
/// Entries of a softmax exp table: one per diff = x - max(row) in [-255, 0], at diff + 255.
#define NN_SOFTMAX_TABLE_SIZE 256u
/// Default left shift of the add inputs (TFLite's value for int8).
#define NN_ADD_LEFT_SHIFT 20

/// Which inner loop a MAC kernel runs.
typedef enum {
    NN_PATH_AUTO = 0, ///< SIMD where the core has DSP instructions, else plain C
    NN_PATH_C = 1,    ///< plain C
    NN_PATH_SIMD = 2, ///< dual 16-bit MAC (SMLAD); emulated in C on other cores
} nn_path_t;

/// Outputs whose requantized value (zero point added, before the activation clamp) left int8.
typedef struct {
    uint32_t hi; ///< above 127 (count): the calibrated range was too small
    uint32_t lo; ///< below -128 (count): expected under ReLU, else a range problem
} nn_sat_t;

/// Fully connected layer, per output channel quantization.
typedef struct {
    uint16_t batch;            ///< rows of the input (count), e.g. tokens
    uint16_t in_features;      ///< K, 1..NN_MAX_DOT_LENGTH
    uint16_t out_features;     ///< N >= 1
    int32_t in_zp;             ///< input zero point, -128..127
    int32_t out_zp;            ///< output zero point, -128..127
    int32_t act_min;           ///< lowest output (int8 value; out_zp for ReLU)
    int32_t act_max;           ///< highest output (int8 value)
    const int8_t *weights;     ///< [out_features][in_features], zero point 0
    const int32_t *bias;       ///< [out_features] int32 at scale s_in * s_w[o]; NULL = zeros
    const int32_t *multiplier; ///< [out_features] requantization multipliers m, 0..2^31-1
    const int8_t *shift;       ///< [out_features] requantization shifts, -31..31
} nn_fc_t;

/// 2-D convolution over one [C][H][W] image, per output channel quantization.
typedef struct {
    uint16_t in_c;             ///< input channels
    uint16_t in_h;             ///< input height (pixels)
    uint16_t in_w;             ///< input width (pixels)
    uint16_t out_c;            ///< output channels
    uint8_t k_h;               ///< kernel height (pixels), >= 1
    uint8_t k_w;               ///< kernel width (pixels), >= 1
    uint8_t stride_h;          ///< vertical stride (pixels), >= 1
    uint8_t stride_w;          ///< horizontal stride (pixels), >= 1
    uint8_t pad_h;             ///< rows of in_zp added above and below (pixels)
    uint8_t pad_w;             ///< columns of in_zp added left and right (pixels)
    int32_t in_zp;             ///< input zero point, -128..127 (also the padding value)
    int32_t out_zp;            ///< output zero point
    int32_t act_min;           ///< lowest output
    int32_t act_max;           ///< highest output
    const int8_t *weights;     ///< [out_c][in_c][k_h][k_w]
    const int32_t *bias;       ///< [out_c]; NULL = zeros
    const int32_t *multiplier; ///< [out_c]
    const int8_t *shift;       ///< [out_c]
} nn_conv_t;

/// Batched matrix product out[b] = lhs[b] x rhs[b]^T, per-tensor quantization, no bias.
typedef struct {
    uint16_t batch;     ///< independent products (count)
    uint16_t m;         ///< rows of lhs and of the output
    uint16_t n;         ///< rows of rhs = columns of the output
    uint16_t k;         ///< shared depth, 1..NN_MAX_DOT_LENGTH
    int32_t lhs_zp;     ///< lhs zero point
    int32_t rhs_zp;     ///< rhs zero point
    int32_t out_zp;     ///< output zero point
    int32_t act_min;    ///< lowest output
    int32_t act_max;    ///< highest output
    int32_t multiplier; ///< requantization multiplier m
    int32_t shift;      ///< requantization shift, -31..31
} nn_bmm_t;

/// Softmax over the last axis; output scale 1/256, zero point -128.
typedef struct {
    uint16_t rows;            ///< independent rows (count)
    uint16_t cols;            ///< row length, 1..NN_SOFTMAX_MAX_COLS
    int32_t diff_min;         ///< diffs below this give -128 and add nothing (<= 0)
    const int32_t *exp_table; ///< [NN_SOFTMAX_TABLE_SIZE] from nn_softmax_build_table
} nn_softmax_t;

/// Elementwise add of two int8 tensors of the same shape (TFLite's scheme).
typedef struct {
    uint32_t size;          ///< elements (count)
    int32_t a_zp;           ///< zero point of a
    int32_t b_zp;           ///< zero point of b
    int32_t out_zp;         ///< output zero point
    int32_t a_multiplier;   ///< a to the common scale: m
    int32_t b_multiplier;   ///< b to the common scale: m
    int32_t out_multiplier; ///< common scale to the output: m
    int8_t a_shift;         ///< shift paired with a_multiplier
    int8_t b_shift;         ///< shift paired with b_multiplier
    int8_t out_shift;       ///< shift paired with out_multiplier
    uint8_t left_shift;     ///< headroom bits of the centred inputs, 0..23 (NN_ADD_LEFT_SHIFT)
    int32_t act_min;        ///< lowest output
    int32_t act_max;        ///< highest output
} nn_add_t;

/// 2-D int8 transpose [rows][cols] -> [cols][rows] (a layout op, exact).
typedef struct {
    uint16_t rows; ///< input rows
    uint16_t cols; ///< input columns
} nn_transpose_t;

/// round(acc * m * 2^(shift - 31)) by double rounding: x = sat32(acc * 2^max(shift, 0)),
/// h = (x * m + 2^30) >> 31, then a rounding (half away from zero) divide by 2^max(-shift, 0).
/// shift is clamped to -31..31.
int32_t nn_requantize(int32_t acc, int32_t multiplier, int32_t shift);

/// Clamp v to int8, counting values above 127 or below -128 in sat (may be NULL).
int8_t nn_clamp_s8(int32_t v, nn_sat_t *sat);

/// Quantized network inputs: out[i] = clamp_s8(v[i]) for n values, saturations counted.
void nn_clamp_s8_n(const int32_t *v, uint32_t n, int8_t *out, nn_sat_t *sat);

/// Output rows/columns of a convolution ((in + 2 pad - k) / stride + 1; 0 if it does not fit).
uint16_t nn_conv_out_h(const nn_conv_t *p);

/// See nn_conv_out_h.
uint16_t nn_conv_out_w(const nn_conv_t *p);

/// y[batch][out_features] = fully connected layer of x[batch][in_features]; sat may be NULL.
tfg_err_t nn_fully_connected(const nn_fc_t *p, const int8_t *x, int8_t *y, nn_path_t path,
                             nn_sat_t *sat);

/// y[out_c][out_h][out_w] = convolution of x[in_c][in_h][in_w]; sat may be NULL.
tfg_err_t nn_conv2d(const nn_conv_t *p, const int8_t *x, int8_t *y, nn_path_t path, nn_sat_t *sat);

/// out[batch][m][n] = lhs[batch][m][k] x rhs[batch][n][k]^T; sat may be NULL.
tfg_err_t nn_batch_matmul(const nn_bmm_t *p, const int8_t *lhs, const int8_t *rhs, int8_t *out,
                          nn_path_t path, nn_sat_t *sat);

/// Fill table[NN_SOFTMAX_TABLE_SIZE] with the fixed-point exp of every diff in [-255, 0]
/// (entries beyond the input radius of input_left_shift are 0 and never used).
tfg_err_t nn_softmax_build_table(int32_t input_multiplier, int32_t input_left_shift,
                                 int32_t *table);

/// Softmax of x[rows][cols] into y using the exp table; y may be x (in place).
tfg_err_t nn_softmax(const nn_softmax_t *p, const int8_t *x, int8_t *y);

/// The same softmax computing every exp in fixed point, without a table (reference, slow).
tfg_err_t nn_softmax_direct(uint16_t rows, uint16_t cols, int32_t input_multiplier,
                            int32_t input_left_shift, int32_t diff_min, const int8_t *x, int8_t *y);

/// y = a + b elementwise, requantized; y may be a or b; sat may be NULL.
tfg_err_t nn_add(const nn_add_t *p, const int8_t *a, const int8_t *b, int8_t *y, nn_sat_t *sat);

/// y[cols][rows] = x[rows][cols]^T; y must not overlap x.
tfg_err_t nn_transpose(const nn_transpose_t *p, const int8_t *x, int8_t *y);

#endif
