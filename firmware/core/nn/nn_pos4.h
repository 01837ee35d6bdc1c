// SPDX-License-Identifier: Apache-2.0
// The SIMD convolution loop (internal to nn_conv_simd.c, inline there so that a call per
// filter costs no prologue): one filter against the windows of four output positions at
// once. The windows are packed once (centred, sign-extended to int16 lanes) and then
// serve every filter; each filter word is extended once and used by all four positions.
// Per 4 taps x 4 positions: one weight load, two extends, two 4-word loads and 8 dual
// MACs (15 instructions with the loop, against 27 per 4 taps x 4 filters in nn_dot.c,
// which must extend and centre the inputs again for every 4 filters).
#ifndef NN_POS4_H
#define NN_POS4_H

#include <stdint.h>

#include "nn_simd.h"

/// Output positions (columns) one pass of nn_pos4_dot computes together.
#define NN_POS4 4u

/// Pack the centred window patch[0..k4) of position `slot` (< NN_POS4) into blk, which
/// holds 2 * k4 words for NN_POS4 positions: per 4 taps, the words (x0, x2) of slots 0..3
/// then (x1, x3) of slots 0..3, x - x_zp in int16 lanes (the SXTB16 pairing of a weight
/// word). k4 is a multiple of 4.
static inline void nn_pos4_pack(const int8_t *patch, int32_t x_zp, uint32_t k4, uint32_t slot,
                                uint32_t *blk)
{
    // -x_zp is within int16 (-127..128), and so is any x - x_zp (-255..255).
    const uint32_t x_off = nn_dup16(-x_zp);
    uint32_t *out = blk + slot;
    for (uint32_t i = 0; i < k4; i += 4u) {
        const uint32_t xw = nn_load4(patch + i);
        out[0] = nn_sadd16(nn_sxtb16(xw), x_off);            // taps i, i + 2
        out[NN_POS4] = nn_sadd16(nn_sxtb16_ror8(xw), x_off); // taps i + 1, i + 3
        out += 2u * NN_POS4;
    }
}

/// acc[p] = sum_{i<k4} (x_p[i] - x_zp) * w[i] for the NN_POS4 windows packed in blk
/// (k4 a multiple of 4, w k4 weights; any alignment).
#if NN_HAVE_DSP
static inline void nn_pos4_dot(const uint32_t *blk, const int8_t *w, uint32_t k4, int32_t *acc)
{
    // LDM loads in register-number order: the four lanes words get fixed, ascending
    // registers (r7 is left out: the Thumb frame pointer of unoptimised builds).
    register uint32_t a0 __asm("r4");
    register uint32_t a1 __asm("r5");
    register uint32_t a2 __asm("r6");
    register uint32_t a3 __asm("r8");
    const int8_t *const w_end = w + k4;
    int32_t s0 = 0, s1 = 0, s2 = 0, s3 = 0;
    uint32_t lo, hi;
    if (k4 != 0u) {
        __asm volatile("1:\n"
                       "ldr %[lo], [%[w]], #4\n"
                       "sxtb16 %[hi], %[lo], ror #8\n"
                       "sxtb16 %[lo], %[lo]\n"
                       "ldmia %[b]!, {%[a0], %[a1], %[a2], %[a3]}\n"
                       "smlad %[s0], %[a0], %[lo], %[s0]\n"
                       "smlad %[s1], %[a1], %[lo], %[s1]\n"
                       "smlad %[s2], %[a2], %[lo], %[s2]\n"
                       "smlad %[s3], %[a3], %[lo], %[s3]\n"
                       "ldmia %[b]!, {%[a0], %[a1], %[a2], %[a3]}\n"
                       "smlad %[s0], %[a0], %[hi], %[s0]\n"
                       "smlad %[s1], %[a1], %[hi], %[s1]\n"
                       "smlad %[s2], %[a2], %[hi], %[s2]\n"
                       "smlad %[s3], %[a3], %[hi], %[s3]\n"
                       "cmp %[w], %[we]\n"
                       "bne 1b\n"
                       : [b] "+r"(blk), [w] "+r"(w), [s0] "+r"(s0), [s1] "+r"(s1), [s2] "+r"(s2),
                         [s3] "+r"(s3), [lo] "=&r"(lo), [hi] "=&r"(hi), [a0] "=&r"(a0),
                         [a1] "=&r"(a1), [a2] "=&r"(a2), [a3] "=&r"(a3)
                       : [we] "r"(w_end)
                       : "cc", "memory");
    }
    acc[0] = s0;
    acc[1] = s1;
    acc[2] = s2;
    acc[3] = s3;
}
#else
// The same loop in C over the instruction models of nn_simd.h.
static inline void nn_pos4_dot(const uint32_t *blk, const int8_t *w, uint32_t k4, int32_t *acc)
{
    int32_t s[NN_POS4] = {0, 0, 0, 0};
    for (uint32_t i = 0; i < k4; i += 4u) {
        const uint32_t v = nn_load4(w + i);
        const uint32_t lo = nn_sxtb16(v);
        const uint32_t hi = nn_sxtb16_ror8(v);
        for (uint32_t p = 0; p < NN_POS4; p++) {
            s[p] = nn_smlad(blk[p], lo, s[p]);
            s[p] = nn_smlad(blk[NN_POS4 + p], hi, s[p]);
        }
        blk += 2u * NN_POS4;
    }
    for (uint32_t p = 0; p < NN_POS4; p++) {
        acc[p] = s[p];
    }
}
#endif

#endif
