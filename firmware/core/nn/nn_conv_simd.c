// SPDX-License-Identifier: Apache-2.0
// The SIMD convolution path, in blocks of NN_POS4 output positions: each
// block's windows are copied, centred and packed once (nn_pos4_pack), then
// every filter runs over all four (nn_pos4_dot); taps past the last multiple
// of 4 are summed in C. The sums wait in acc[channel][position] for a run of
// positions and are then requantized channel by channel. A padded image
// (in_zp around it) is made once per layer, so that every window is a plain
// copy of rows without bounds checks.
#include <stdbool.h>
#include <stddef.h>
#include <string.h>

#include "nn_conv_int.h"
#include "nn_dot.h"
#include "nn_pos4.h"

// Where the windows are read from: x itself (no padding) or its padded copy.
typedef struct {
    const int8_t *img; // window (0, 0) starts here
    uint32_t row;      // bytes per image row
    size_t plane;      // bytes per channel
    bool slack;        // a row start has 4 readable bytes even at a window's last row
    bool inside;       // every window lies in img (else: nn_conv_patch, with bounds checks)
} nn_conv_src_t;

// Word-at-a-time fill and copy (newlib-nano's are byte loops); n4 a multiple of 4.
static void nn_fill4(int8_t *dst, int8_t v, size_t n4)
{
    const uint32_t w = (uint32_t)(uint8_t)v * 0x01010101u;
    for (size_t i = 0; i < n4; i += 4u) {
        memcpy(dst + i, &w, 4u);
    }
}

static void nn_copy_row(int8_t *dst, const int8_t *src, uint32_t n)
{
    uint32_t i = 0;
    for (; i + 4u <= n; i += 4u) {
        uint32_t w;
        memcpy(&w, src + i, 4u);
        memcpy(dst + i, &w, 4u);
    }
    for (; i < n; i++) {
        dst[i] = src[i];
    }
}

static nn_conv_src_t nn_conv_source(const nn_conv_t *p, const int8_t *x, int8_t *buf)
{
    const uint32_t in_w = p->in_w, in_h = p->in_h;
    nn_conv_src_t s = {x, in_w, (size_t)in_h * in_w, false, true};
    if (p->pad_h == 0u && p->pad_w == 0u) {
        return s;
    }
    const uint32_t pw = in_w + 2u * p->pad_w, ph = in_h + 2u * p->pad_h;
    const size_t bytes = (size_t)p->in_c * ph * pw;
    if (bytes + 4u > NN_CONV_PAD_MAX) {
        s.inside = false;
        return s;
    }
    nn_fill4(buf, (int8_t)p->in_zp, (bytes + 7u) & ~(size_t)3u); // >= 4 bytes of slack
    for (uint32_t c = 0; c < p->in_c; c++) {
        int8_t *dst = buf + (size_t)c * ph * pw + (size_t)p->pad_h * pw + p->pad_w;
        const int8_t *src = x + c * s.plane;
        for (uint32_t yy = 0; yy < in_h; yy++) {
            nn_copy_row(dst, src, in_w);
            dst += pw;
            src += in_w;
        }
    }
    s.img = buf;
    s.row = pw;
    s.plane = (size_t)ph * pw;
    s.slack = true;
    return s;
}

// The window at (oy, ox) from a source where it lies inside: k_h rows of k_w bytes per
// channel. With slack, a row of up to 4 taps is one word (its extra bytes land where the
// next row goes, or in the patch's own slack). Locals and restrict: int8 stores could
// otherwise alias the bounds, which would be reloaded after every byte.
static void nn_conv_window(const nn_conv_src_t *s, const nn_conv_t *p, uint32_t oy, uint32_t ox,
                           int8_t *restrict patch)
{
    const uint32_t in_c = p->in_c, k_h = p->k_h, k_w = p->k_w, row = s->row;
    const size_t plane = s->plane;
    const int8_t *src = s->img + (size_t)oy * p->stride_h * row + (size_t)ox * p->stride_w;
    if (k_h == 1u && k_w == 1u) { // 1x1: one tap per channel
        for (uint32_t c = 0; c < in_c; c++) {
            patch[c] = src[c * plane];
        }
        return;
    }
    const bool words = s->slack && k_w <= 4u;
    for (uint32_t c = 0; c < in_c; c++) {
        const int8_t *r = src + c * plane;
        for (uint32_t ky = 0; ky < k_h; ky++) {
            if (words) {
                uint32_t w;
                memcpy(&w, r, 4u);
                memcpy(patch, &w, 4u);
            } else if (k_w == 2u) {
                uint16_t h;
                memcpy(&h, r, 2u);
                memcpy(patch, &h, 2u);
            } else {
                for (uint32_t kx = 0; kx < k_w; kx++) {
                    patch[kx] = r[kx];
                }
            }
            patch += k_w;
            r += row;
        }
    }
}

// Windows whose every 4 taps are whole rows: k_w == 4 (a row a group) or k_w == 2 with
// k_h even (two rows a group). Those are packed straight from the source, without a patch.
static bool nn_conv_rows_are_groups(const nn_conv_t *p)
{
    return p->k_w == 4u || (p->k_w == 2u && (p->k_h & 1u) == 0u);
}

// Source offsets of a window's row groups (window 0 at 0): group g = (channel, row pair
// or row), in the tap order of the weights. Returns the group count (window / 4).
static uint32_t nn_conv_group_offsets(const nn_conv_src_t *s, const nn_conv_t *p, uint32_t *off)
{
    const uint32_t rows_per_group = p->k_w == 2u ? 2u : 1u;
    uint32_t g = 0;
    for (uint32_t c = 0; c < p->in_c; c++) {
        for (uint32_t ky = 0; ky < p->k_h; ky += rows_per_group) {
            off[g++] = (uint32_t)(c * s->plane + (size_t)ky * s->row);
        }
    }
    return g;
}

// nn_pos4_pack of the window starting at src, read straight from the source by groups.
static void nn_conv_pack_direct(const int8_t *src, const uint32_t *off, uint32_t groups,
                                uint32_t row, bool two, uint32_t x_off, uint32_t *out)
{
    if (two) { // taps (ky, 0), (ky, 1), (ky + 1, 0), (ky + 1, 1): bytes 0..3
        for (uint32_t g = 0; g < groups; g++) {
            const int8_t *r = src + off[g];
            uint16_t h0, h1;
            memcpy(&h0, r, 2u);
            memcpy(&h1, r + row, 2u);
            const uint32_t xw = (uint32_t)h0 | (uint32_t)h1 << 16;
            out[0] = nn_sadd16(nn_sxtb16(xw), x_off);
            out[NN_POS4] = nn_sadd16(nn_sxtb16_ror8(xw), x_off);
            out += 2u * NN_POS4;
        }
        return;
    }
    for (uint32_t g = 0; g < groups; g++) {
        const uint32_t xw = nn_load4(src + off[g]);
        out[0] = nn_sadd16(nn_sxtb16(xw), x_off);
        out[NN_POS4] = nn_sadd16(nn_sxtb16_ror8(xw), x_off);
        out += 2u * NN_POS4;
    }
}

// The packed words of a slot past the last position: centred zeros.
static void nn_pos4_zero(uint32_t k4, uint32_t slot, uint32_t *blk)
{
    for (uint32_t i = 0; i < k4; i += 4u) {
        blk[2u * i + slot] = 0u;
        blk[2u * i + NN_POS4 + slot] = 0u;
    }
}

void nn_conv2d_pos4(const nn_conv_t *p, const int8_t *x, int8_t *y, nn_sat_t *sat)
{
    const uint32_t ow = nn_conv_out_w(p);
    const uint32_t plane = (uint32_t)nn_conv_out_h(p) * ow;
    const uint32_t window = (uint32_t)p->in_c * p->k_h * p->k_w;
    const uint32_t k4 = window & ~3u;
    const uint32_t tail = window - k4;
    const uint32_t out_c = p->out_c;
    // A multiple of NN_POS4, >= NN_POS4 (out_c <= NN_CONV_ACC_MAX / NN_POS4).
    const uint32_t chunk = NN_CONV_ACC_MAX / out_c / NN_POS4 * NN_POS4;
    const int32_t in_zp = p->in_zp;
    const int8_t *const weights = p->weights;
    const nn_rows_q_t q = {.bias = p->bias,
                           .multiplier = p->multiplier,
                           .shift = p->shift,
                           .out_zp = p->out_zp,
                           .act_min = p->act_min,
                           .act_max = p->act_max};
    uint32_t padded[NN_CONV_PAD_MAX / 4u]; // words: aligned for the fill
    int32_t acc[NN_CONV_ACC_MAX];
    uint32_t blk[2u * NN_CONV_POS4_WINDOW];
    int8_t patch[NN_CONV_POS4_WINDOW + 4u]; // + the slack of a last row copied as a word
    int8_t tails[NN_POS4][4];
    const nn_conv_src_t src = nn_conv_source(p, x, (int8_t *)padded);
    const bool direct = src.inside && nn_conv_rows_are_groups(p); // then tail == 0
    const uint32_t x_off = nn_dup16(-in_zp);
    uint32_t goff[NN_CONV_POS4_WINDOW / 4u];
    const uint32_t groups = direct ? nn_conv_group_offsets(&src, p, goff) : 0u;
    uint32_t oy = 0u, ox = 0u;
    for (uint32_t pos0 = 0; pos0 < plane; pos0 += chunk) {
        const uint32_t n = plane - pos0 < chunk ? plane - pos0 : chunk;
        for (uint32_t j = 0; j < n; j += NN_POS4) {
            for (uint32_t slot = 0; slot < NN_POS4 && direct; slot++) {
                if (j + slot >= n) {
                    nn_pos4_zero(k4, slot, blk);
                    continue;
                }
                nn_conv_pack_direct(src.img + (size_t)oy * p->stride_h * src.row +
                                        (size_t)ox * p->stride_w,
                                    goff, groups, src.row, p->k_w == 2u, x_off, blk + slot);
                if (++ox == ow) {
                    ox = 0u;
                    oy++;
                }
            }
            for (uint32_t slot = 0; slot < NN_POS4 && !direct; slot++) {
                if (j + slot >= n) {
                    memset(patch, (int8_t)in_zp, window); // past the end: centred zeros
                } else if (src.inside) {
                    nn_conv_window(&src, p, oy, ox, patch);
                } else {
                    nn_conv_patch(p, x, oy, ox, patch);
                }
                if (j + slot < n && ++ox == ow) {
                    ox = 0u;
                    oy++;
                }
                nn_pos4_pack(patch, in_zp, k4, slot, blk);
                memcpy(tails[slot], patch + k4, tail);
            }
            if (tail == 0u) { // the common case, as lean a loop as the filters allow
                const int8_t *w = weights;
                int32_t *a = acc + j;
                for (uint32_t o = 0; o < out_c; o++) {
                    nn_pos4_dot(blk, w, k4, a);
                    w += window;
                    a += chunk;
                }
                continue;
            }
            for (uint32_t o = 0; o < out_c; o++) {
                const int8_t *w = weights + (size_t)o * window;
                int32_t *a = acc + o * chunk + j;
                nn_pos4_dot(blk, w, k4, a);
                for (uint32_t slot = 0; slot < NN_POS4; slot++) {
                    int32_t sum = 0;
                    for (uint32_t i = 0; i < tail; i++) {
                        sum += ((int32_t)tails[slot][i] - in_zp) * w[k4 + i];
                    }
                    a[slot] += sum;
                }
            }
        }
        for (uint32_t o = 0; o < out_c; o++) {
            nn_requant_channel(acc + o * chunk, n, 1u, o, &q, y + (size_t)o * plane + pos0, sat);
        }
    }
}
