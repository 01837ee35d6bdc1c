// SPDX-License-Identifier: Apache-2.0
// Requantization, input clamping, elementwise add and transpose.
#include <stddef.h>

#include "nn_dot.h"
#include "nn_fixed.h"
#include "nn_kernels.h"

int32_t nn_requant_left(int32_t acc, int32_t multiplier, int32_t shift)
{
    return nn_srdhm_pos(nn_sat32((int64_t)acc * ((int64_t)1 << shift)), multiplier);
}

int32_t nn_requantize(int32_t acc, int32_t multiplier, int32_t shift)
{
    const int32_t s = shift > 31 ? 31 : shift < -31 ? -31 : shift;
    if (multiplier < 0) {
        // Outside the spec's range, but still defined: the general high multiply.
        const uint32_t left = s > 0 ? (uint32_t)s : 0u;
        const int32_t x = nn_sat32((int64_t)acc * ((int64_t)1 << left));
        return nn_rdbpot(nn_srdhm(x, multiplier), s > 0 ? 0u : (uint32_t)-s);
    }
    return nn_requant(acc, multiplier, s);
}

int8_t nn_clamp_s8(int32_t v, nn_sat_t *sat)
{
    if (v > INT8_MAX) {
        if (sat) {
            sat->hi++;
        }
        return INT8_MAX;
    }
    if (v < INT8_MIN) {
        if (sat) {
            sat->lo++;
        }
        return INT8_MIN;
    }
    return (int8_t)v;
}

void nn_clamp_s8_n(const int32_t *v, uint32_t n, int8_t *out, nn_sat_t *sat)
{
    for (uint32_t i = 0; i < n; i++) {
        out[i] = nn_clamp_s8(v[i], sat);
    }
}

static bool nn_zp_ok(int32_t zp)
{
    return zp >= INT8_MIN && zp <= INT8_MAX;
}

static bool nn_term_ok(int32_t multiplier, int32_t shift)
{
    return multiplier >= 0 && shift >= -31 && shift <= 31;
}

// nn_add when no term shifts left (what add_params gives: the inputs' multipliers are at
// most 1/2, shift <= 0; the output's below 1): the same requantizations with their
// constants prepared once.
static int32_t nn_add_term(int32_t x, int32_t m, int64_t c, uint32_t e1, bool e0)
{
    return e0 ? nn_srdhm_pos(x, m) : nn_requant_right_c(x, m, c, e1);
}

static void nn_add_right(const nn_add_t *p, const int8_t *a, const int8_t *b, int8_t *y,
                         nn_sat_t *sat)
{
    const int32_t scale = (int32_t)1 << p->left_shift;
    const int32_t a_zp = p->a_zp, b_zp = p->b_zp, out_zp = p->out_zp;
    const int32_t a_m = p->a_multiplier, b_m = p->b_multiplier, o_m = p->out_multiplier;
    const bool a_e0 = p->a_shift == 0, b_e0 = p->b_shift == 0;
    const int64_t a_c = a_e0 ? 0 : nn_requant_c((uint32_t)-p->a_shift);
    const int64_t b_c = b_e0 ? 0 : nn_requant_c((uint32_t)-p->b_shift);
    const int64_t o_c = nn_requant_c((uint32_t)-p->out_shift);
    const uint32_t a_e1 = a_e0 ? 0u : (uint32_t)-p->a_shift - 1u;
    const uint32_t b_e1 = b_e0 ? 0u : (uint32_t)-p->b_shift - 1u;
    const uint32_t o_e1 = (uint32_t)-p->out_shift - 1u;
    const int32_t lo = p->act_min, hi = p->act_max;
    for (uint32_t i = 0; i < p->size; i++) {
        const int32_t sa = nn_add_term(((int32_t)a[i] - a_zp) * scale, a_m, a_c, a_e1, a_e0);
        const int32_t sb = nn_add_term(((int32_t)b[i] - b_zp) * scale, b_m, b_c, b_e1, b_e0);
        const int32_t v = nn_requant_right_c(nn_qadd32(sa, sb), o_m, o_c, o_e1);
        y[i] = nn_finish_s8(v, out_zp, lo, hi, sat);
    }
}

tfg_err_t nn_add(const nn_add_t *p, const int8_t *a, const int8_t *b, int8_t *y, nn_sat_t *sat)
{
    if (!p || !a || !b || !y || !nn_zp_ok(p->a_zp) || !nn_zp_ok(p->b_zp) ||
        !nn_quant_ok(p->out_zp, p->act_min, p->act_max) || p->left_shift > 23u ||
        !nn_term_ok(p->a_multiplier, p->a_shift) || !nn_term_ok(p->b_multiplier, p->b_shift) ||
        !nn_term_ok(p->out_multiplier, p->out_shift)) {
        return TFG_ERR_NN_ARG;
    }
    const int32_t scale = (int32_t)1 << p->left_shift; // |x - zp| * scale <= 255 * 2^23
    nn_sat_t local = {0u, 0u};
    if (p->a_shift <= 0 && p->b_shift <= 0 && p->out_shift < 0) {
        nn_add_right(p, a, b, y, &local);
        nn_sat_add(sat, &local);
        return TFG_OK;
    }
    for (uint32_t i = 0; i < p->size; i++) {
        const int32_t sa =
            nn_requant(((int32_t)a[i] - p->a_zp) * scale, p->a_multiplier, p->a_shift);
        const int32_t sb =
            nn_requant(((int32_t)b[i] - p->b_zp) * scale, p->b_multiplier, p->b_shift);
        const int32_t v = nn_requant(nn_sat32((int64_t)sa + sb), p->out_multiplier, p->out_shift);
        y[i] = nn_finish_s8(v, p->out_zp, p->act_min, p->act_max, &local);
    }
    nn_sat_add(sat, &local);
    return TFG_OK;
}

tfg_err_t nn_transpose(const nn_transpose_t *p, const int8_t *x, int8_t *y)
{
    if (!p || !x || !y) {
        return TFG_ERR_NN_ARG;
    }
    for (uint32_t r = 0; r < p->rows; r++) {
        for (uint32_t c = 0; c < p->cols; c++) {
            y[(size_t)c * p->rows + r] = x[(size_t)r * p->cols + c];
        }
    }
    return TFG_OK;
}
