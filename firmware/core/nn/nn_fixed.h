// SPDX-License-Identifier: Apache-2.0
// Fixed-point primitives of the int8 kernels (gemmlowp semantics), written
// without undefined behaviour: right shifts of negative values go through
// nn_asr*, which is floor division by a power of two whatever the compiler
// does with signed >>; products are formed in 64 bits.
#ifndef NN_FIXED_H
#define NN_FIXED_H

#include <stdint.h>

#if defined(__ARM_FEATURE_DSP) && __ARM_FEATURE_DSP
/// 1 where the requantization and saturating adds are ARMv7E-M instructions (SMLAL, QADD).
#define NN_FIXED_ASM 1
#else
#define NN_FIXED_ASM 0
#endif

/// floor(x / 2^n) for n in 0..63.
static inline int64_t nn_asr64(int64_t x, uint32_t n)
{
    return x < 0 ? ~(~x >> n) : x >> n;
}

/// floor(x / 2^n) for n in 0..31.
static inline int32_t nn_asr32(int32_t x, uint32_t n)
{
    return x < 0 ? ~(~x >> n) : x >> n;
}

/// v clamped to the int32 range.
static inline int32_t nn_sat32(int64_t v)
{
    return v > INT32_MAX ? INT32_MAX : v < INT32_MIN ? INT32_MIN : (int32_t)v;
}

/// round(a * b / 2^31), ties towards +infinity; INT32_MIN * INT32_MIN saturates to INT32_MAX.
static inline int32_t nn_srdhm(int32_t a, int32_t b)
{
    if (a == INT32_MIN && b == INT32_MIN) {
        return INT32_MAX;
    }
    // |a * b| <= 2^62 - 2^31 here, and the result is within int32.
    return (int32_t)nn_asr64((int64_t)a * b + ((int64_t)1 << 30), 31u);
}

/// x / 2^e rounded to nearest, ties away from zero, for e in 0..31.
static inline int32_t nn_rdbpot(int32_t x, uint32_t e)
{
    const int32_t mask = (int32_t)((1u << e) - 1u);
    const int32_t remainder = x & mask;
    const int32_t threshold = (mask >> 1) + (x < 0 ? 1 : 0);
    return nn_asr32(x, e) + (remainder > threshold ? 1 : 0);
}

/// x * 2^e saturated to int32, for e in 1..30 (SaturatingRoundingMultiplyByPOT<e>).
static inline int32_t nn_sat_shl(int32_t x, uint32_t e)
{
    const int32_t threshold = (int32_t)((1u << (31u - e)) - 1u);
    if (x > threshold) {
        return INT32_MAX;
    }
    if (x < -threshold) {
        return INT32_MIN;
    }
    return (int32_t)((int64_t)x * ((int64_t)1 << e));
}

/// u read as a two's complement int32 (without an implementation-defined conversion).
static inline int32_t nn_s32(uint32_t u)
{
    return u <= (uint32_t)INT32_MAX ? (int32_t)u : (int32_t)(u - 0x80000000u) - INT32_MAX - 1;
}

/// nn_srdhm for b >= 0: the saturating case cannot occur, and since the result fits an
/// int32, the low word of the (modular) 64-bit shift is the floor.
static inline int32_t nn_srdhm_pos(int32_t a, int32_t b)
{
    const uint64_t p = (uint64_t)((int64_t)a * b + ((int64_t)1 << 30));
    return nn_s32((uint32_t)(p >> 31));
}

/// The shift > 0 case of nn_requant (a multiplier >= 1: rare), kept out of line
/// (nn_elementwise.c) so the common path stays one 32 x 32 multiply.
int32_t nn_requant_left(int32_t acc, int32_t multiplier, int32_t shift);

/// a, opaque to the optimiser. A widening multiply of it stays one 32 x 32 -> 64 bit
/// multiply(-accumulate): GCC otherwise widens a saturated sum to 64 bits first and
/// multiplies 64 x 64 (three multiplies and the carries).
static inline int32_t nn_opaque32(int32_t a)
{
#if defined(__GNUC__)
    __asm("" : "+r"(a));
#endif
    return a;
}

/// The rounding constant of nn_requant_right for a right shift e in 1..31: 2^30 + 2^(30 + e).
static inline int64_t nn_requant_c(uint32_t e)
{
    return ((int64_t)1 << 30) + ((int64_t)1 << (30u + e));
}

/// nn_rdbpot(nn_srdhm_pos(acc, m), e) for m >= 0, e in 1..31, as one rounding, with
/// c = nn_requant_c(e) and e1 = e - 1 prepared by the caller. Both roundings are floors of
/// the same product, so they merge: floor((acc * m + 2^30 + 2^(30 + e) - t) / 2^(31 + e)),
/// where 2^30 is srdhm's half, 2^(30 + e) rdbpot's half times 2^31, and t = 2^31 when the
/// srdhm result x is negative (ties away from zero), else 0. x < 0 only if acc < 0, and
/// where acc < 0 but x = 0 both tie rules give 0, so the sign of acc picks t. The sum
/// stays within +-2^63, and the result is its high word shifted right by e - 1.
static inline int32_t nn_requant_right_c(int32_t acc, int32_t m, int64_t c, uint32_t e1)
{
#if NN_FIXED_ASM
    // t as a 64-bit addend from the sign word s = acc >> 31: (hi, lo) = (s, s << 31).
    const uint32_t c_lo = (uint32_t)(uint64_t)c;
    const int32_t c_hi = (int32_t)nn_asr64(c, 32u);
    uint32_t lo, s;
    int32_t hi;
    __asm("asr %[s], %[a], #31\n\t"
          "adds %[lo], %[clo], %[s], lsl #31\n\t"
          "adc %[hi], %[chi], %[s]\n\t"
          "smlal %[lo], %[hi], %[a], %[m]\n\t"
          "asr %[hi], %[hi], %[e1]"
          : [lo] "=&r"(lo), [hi] "=&r"(hi), [s] "=&r"(s)
          : [a] "r"(acc), [m] "r"(m), [e1] "r"(e1), [clo] "r"(c_lo), [chi] "r"(c_hi)
          : "cc");
    return hi;
#else
    const int32_t a = nn_opaque32(acc);
    const int64_t q = (int64_t)a * m + c - (a < 0 ? ((int64_t)1 << 31) : 0);
    return nn_asr32((int32_t)nn_asr64(q, 32u), e1);
#endif
}

/// v clamped to int8 (one SSAT on the M4).
static inline int32_t nn_sat8(int32_t v)
{
#if NN_FIXED_ASM
    int32_t r;
    __asm("ssat %0, #8, %1" : "=r"(r) : "r"(v));
    return r;
#else
    return v > INT8_MAX ? INT8_MAX : v < INT8_MIN ? INT8_MIN : v;
#endif
}

/// sat32(a + b) (one QADD on the M4).
static inline int32_t nn_qadd32(int32_t a, int32_t b)
{
#if NN_FIXED_ASM
    int32_t r;
    __asm("qadd %0, %1, %2" : "=r"(r) : "r"(a), "r"(b));
    return r;
#else
    int32_t r;
    if (__builtin_add_overflow(a, b, &r)) {
        r = b < 0 ? INT32_MIN : INT32_MAX; // both had the sign of the true sum
    }
    return r;
#endif
}

/// sat32(a - b) (one QSUB on the M4).
static inline int32_t nn_qsub32(int32_t a, int32_t b)
{
#if NN_FIXED_ASM
    int32_t r;
    __asm("qsub %0, %1, %2" : "=r"(r) : "r"(a), "r"(b));
    return r;
#else
    int32_t r;
    if (__builtin_sub_overflow(a, b, &r)) {
        r = a < 0 ? INT32_MIN : INT32_MAX; // the true difference has a's sign
    }
    return r;
#endif
}

/// nn_rdbpot(nn_srdhm_pos(acc, m), e) for m >= 0 and e in 1..31 (nn_requant_right_c).
static inline int32_t nn_requant_right(int32_t acc, int32_t m, uint32_t e)
{
    return nn_requant_right_c(acc, m, nn_requant_c(e), e - 1u);
}

/// nn_requantize for multiplier >= 0 and shift within -31..31 (what the kernels check).
static inline int32_t nn_requant(int32_t acc, int32_t multiplier, int32_t shift)
{
    if (shift > 0) {
        return nn_requant_left(acc, multiplier, shift);
    }
    if (shift == 0) {
        return nn_srdhm_pos(acc, multiplier);
    }
    return nn_requant_right(acc, multiplier, (uint32_t)-shift);
}

#endif
