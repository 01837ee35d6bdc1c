// SPDX-License-Identifier: Apache-2.0
// Raw firmware-unit inputs -> int8 network inputs, int8 output -> unit (nn_model.h).
#include "nn_fixed.h"
#include "nn_kernels.h"
#include "nn_model.h"

// The exact definition for any constants (nn_model.h): saturating difference and zero point.
static int8_t nn_input_value(int32_t raw, int32_t offset, int32_t multiplier, int32_t shift,
                             int32_t zp, nn_sat_t *sat)
{
    const int32_t centred = nn_sat32((int64_t)raw - offset);
    const int32_t scaled = nn_requantize(centred, multiplier, shift);
    return nn_clamp_s8(nn_sat32((int64_t)scaled + zp), sat);
}

// One channel of a raw input. With the constants export produces (multiplier >= 0, a right
// shift of at most 23, an int8 zero point) the requantization is nn_requant_right_c, whose
// result is within +-1.5 * 2^30, so adding zp cannot overflow: the same values as
// nn_input_value, at about a fifth of its instructions (this loop quantizes every taxel
// of both pads, every frame).
static void nn_input_channel(const int32_t *raw, uint32_t n, int32_t offset, int32_t multiplier,
                             int32_t shift, int32_t zp, int8_t *out, nn_sat_t *sat)
{
    if (multiplier < 0 || shift >= 0 || shift < -23 || zp < INT8_MIN || zp > INT8_MAX) {
        for (uint32_t i = 0; i < n; i++) {
            out[i] = nn_input_value(raw[i], offset, multiplier, shift, zp, sat);
        }
        return;
    }
    // zp joins the rounding constant: floor(q / 2^k) + zp = floor((q + zp 2^k) / 2^k) for
    // k = 31 - shift, and |zp 2^k| <= 2^61 for shift >= -23 keeps the sum within +-2^63.
    const uint32_t e = (uint32_t)-shift;
    const int64_t c = nn_requant_c(e) + (int64_t)zp * ((int64_t)1 << (31u + e));
    const uint32_t e1 = e - 1u;
    uint32_t n_hi = 0u, n_lo = 0u;
    for (uint32_t i = 0; i < n; i++) {
        const int32_t v = nn_requant_right_c(nn_qsub32(raw[i], offset), multiplier, c, e1);
        n_hi += (uint32_t)(INT8_MAX - v) >> 31; // sign bits: v above 127, below -128
        n_lo += (uint32_t)(v - INT8_MIN) >> 31;
        out[i] = (int8_t)nn_sat8(v);
    }
    if (sat) {
        sat->hi += n_hi;
        sat->lo += n_lo;
    }
}

tfg_err_t nn_model_set_input(const nn_model_t *m, uint32_t index, const int32_t *raw, uint32_t n,
                             int8_t *arena, uint32_t arena_bytes, nn_sat_t *sat)
{
    if (!m || !m->inputs || index >= m->n_inputs || !raw || !arena) {
        return TFG_ERR_NN_ARG;
    }
    const nn_input_t *in = &m->inputs[index];
    if (n != (uint32_t)in->channels * in->channel_size ||
        (in->offset && (!in->multiplier || !in->shift))) {
        return TFG_ERR_NN_ARG;
    }
    if (n > arena_bytes || in->off > arena_bytes - n) {
        return TFG_ERR_NN_ARENA;
    }
    int8_t *out = arena + in->off;
    if (!in->offset) {
        nn_clamp_s8_n(raw, n, out, sat); // quantized before it reached the MCU
        return TFG_OK;
    }
    // Raw values are any int32: the difference and the zero point saturate, as int8_ref
    // does, instead of wrapping.
    for (uint32_t c = 0; c < in->channels; c++) {
        const uint32_t k = c * in->channel_size;
        nn_input_channel(raw + k, in->channel_size, in->offset[c], in->multiplier[c], in->shift[c],
                         in->zp, out + k, sat);
    }
    return TFG_OK;
}

int32_t nn_model_output(const nn_model_t *m, const int8_t *arena)
{
    const int32_t q = arena[m->net->output_off];
    return nn_requantize(q - m->output.zp, m->output.multiplier, m->output.shift);
}
