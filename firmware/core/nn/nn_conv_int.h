// SPDX-License-Identifier: Apache-2.0
// Internal to the convolution (nn_conv.c, nn_conv_simd.c): stack budgets and the
// shared window helpers.
#ifndef NN_CONV_INT_H
#define NN_CONV_INT_H

#include <stdint.h>

#include "nn_kernels.h"

/// Largest window (in_c * k_h * k_w, bytes) copied on the stack; larger ones run in place, in C.
#define NN_CONV_PATCH_MAX 512u
/// Sums held on the stack before requantization (int32 each: 512 B); out_c must not exceed it.
#define NN_CONV_ACC_MAX 128u
/// Largest window (taps) of the four-position SIMD path: its packed block is 8 bytes a tap
/// (512 B on the stack); larger windows take the per-position patch path.
#define NN_CONV_POS4_WINDOW 64u
/// Largest padded image (bytes) the SIMD path copies on the stack (2 x 18 x 18 + slack);
/// larger ones are read with bounds checks instead.
#define NN_CONV_PAD_MAX 704u

/// Signed input coordinate of kernel tap t at output position o (padding included).
int32_t nn_conv_coord(uint32_t o, uint32_t stride, uint32_t pad, uint32_t t);

/// The window of output (oy, ox) of x as one vector [c][k_h][k_w], padding taps in_zp.
void nn_conv_patch(const nn_conv_t *p, const int8_t *x, uint32_t oy, uint32_t ox,
                   int8_t *restrict patch);

/// The SIMD path: p checked, 4 <= window <= NN_CONV_POS4_WINDOW,
/// out_c <= NN_CONV_ACC_MAX / NN_POS4; saturations added to sat (not NULL).
void nn_conv2d_pos4(const nn_conv_t *p, const int8_t *x, int8_t *y, nn_sat_t *sat);

#endif
