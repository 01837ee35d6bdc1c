// SPDX-License-Identifier: Apache-2.0
// 2-D convolution. Both inner loops first copy each window into a patch
// (padding as in_zp, which centres to 0) so a window is one contiguous vector
// for the dot loop; windows too large for the patch are summed in place.
#include <stddef.h>
#include <string.h>

#include "nn_conv_int.h"
#include "nn_dot.h"
#include "nn_pos4.h"
#include "nn_kernels.h"

static uint16_t nn_conv_out(uint32_t in, uint32_t k, uint32_t stride, uint32_t pad)
{
    const uint32_t span = in + 2u * pad;
    if (k == 0u || stride == 0u || span < k) {
        return 0u;
    }
    const uint32_t out = (span - k) / stride + 1u;
    return out > UINT16_MAX ? 0u : (uint16_t)out;
}

uint16_t nn_conv_out_h(const nn_conv_t *p)
{
    return nn_conv_out(p->in_h, p->k_h, p->stride_h, p->pad_h);
}

uint16_t nn_conv_out_w(const nn_conv_t *p)
{
    return nn_conv_out(p->in_w, p->k_w, p->stride_w, p->pad_w);
}

static bool nn_conv_ok(const nn_conv_t *p)
{
    const uint32_t window = (uint32_t)p->in_c * p->k_h * p->k_w;
    return p->in_c >= 1u && p->out_c >= 1u && window <= NN_MAX_DOT_LENGTH &&
           nn_conv_out_h(p) >= 1u && nn_conv_out_w(p) >= 1u && p->weights && p->in_zp >= INT8_MIN &&
           p->in_zp <= INT8_MAX && nn_quant_ok(p->out_zp, p->act_min, p->act_max) &&
           nn_channels_ok(p->multiplier, p->shift, p->out_c);
}

int32_t nn_conv_coord(uint32_t o, uint32_t stride, uint32_t pad, uint32_t t)
{
    return (int32_t)(o * stride + t) - (int32_t)pad;
}

static int32_t nn_conv_window_c(const nn_conv_t *p, const int8_t *x, const int8_t *w, uint32_t oy,
                                uint32_t ox)
{
    int32_t sum = 0;
    for (uint32_t c = 0; c < p->in_c; c++) {
        for (uint32_t ky = 0; ky < p->k_h; ky++) {
            const int32_t iy = nn_conv_coord(oy, p->stride_h, p->pad_h, ky);
            if (iy < 0 || iy >= (int32_t)p->in_h) {
                continue; // padding: in_zp - in_zp = 0
            }
            const int8_t *xrow = x + ((size_t)c * p->in_h + (uint32_t)iy) * p->in_w;
            const int8_t *wrow = w + ((size_t)c * p->k_h + ky) * p->k_w;
            for (uint32_t kx = 0; kx < p->k_w; kx++) {
                const int32_t ix = nn_conv_coord(ox, p->stride_w, p->pad_w, kx);
                if (ix >= 0 && ix < (int32_t)p->in_w) {
                    sum += ((int32_t)xrow[ix] - p->in_zp) * wrow[kx];
                }
            }
        }
    }
    return sum;
}

// Rows of k_w bytes, src stepping by in_w, patch by k_w: the window rows of one channel.
// Locals and restrict: stores to the int8 patch could otherwise alias everything, and
// the loop would reload its bounds after every byte.
static int8_t *nn_conv_rows(int8_t *restrict patch, const int8_t *src, uint32_t rows, uint32_t k_w,
                            uint32_t in_w)
{
    if (k_w == 3u) {
        for (uint32_t r = 0; r < rows; r++) {
            patch[0] = src[0];
            patch[1] = src[1];
            patch[2] = src[2];
            patch += 3;
            src += in_w;
        }
        return patch;
    }
    for (uint32_t r = 0; r < rows; r++) {
        for (uint32_t kx = 0; kx < k_w; kx++) {
            patch[kx] = src[kx];
        }
        patch += k_w;
        src += in_w;
    }
    return patch;
}

// First tap index >= 0 of a window starting at coordinate i0, and one past the last tap
// inside an image of n pixels (so taps [lo, hi) of k are real pixels, the rest padding).
static void nn_conv_taps(int32_t i0, uint32_t k, uint32_t n, uint32_t *lo, uint32_t *hi)
{
    const int32_t end = (int32_t)n - i0; // taps before the image's end
    *lo = i0 < 0 ? (uint32_t)-i0 : 0u;
    *hi = end <= 0 ? 0u : (uint32_t)end < k ? (uint32_t)end : k;
    *lo = *lo > *hi ? *hi : *lo;
}

// The window of output (oy, ox) as one vector [c][ky][kx]; taps in the padding are in_zp
// (which centres to 0). Inside the image: straight row copies. At a border: in_zp, then
// the rectangle of real taps copied row by row.
void nn_conv_patch(const nn_conv_t *p, const int8_t *x, uint32_t oy, uint32_t ox,
                   int8_t *restrict patch)
{
    const int32_t iy0 = nn_conv_coord(oy, p->stride_h, p->pad_h, 0u);
    const int32_t ix0 = nn_conv_coord(ox, p->stride_w, p->pad_w, 0u);
    const uint32_t in_c = p->in_c, k_h = p->k_h, k_w = p->k_w, in_w = p->in_w;
    const size_t in_plane = (size_t)p->in_h * in_w;
    uint32_t ky0, ky1, kx0, kx1;
    nn_conv_taps(iy0, k_h, p->in_h, &ky0, &ky1);
    nn_conv_taps(ix0, k_w, in_w, &kx0, &kx1);
    if (ky0 == 0u && ky1 == k_h && kx0 == 0u && kx1 == k_w) {
        const int8_t *src = x + (size_t)(uint32_t)iy0 * in_w + (uint32_t)ix0;
        if (k_h == 1u && k_w == 1u) { // 1x1: one tap per channel
            for (uint32_t c = 0; c < in_c; c++) {
                patch[c] = src[c * in_plane];
            }
            return;
        }
        for (uint32_t c = 0; c < in_c; c++) {
            patch = nn_conv_rows(patch, src + c * in_plane, k_h, k_w, in_w);
        }
        return;
    }
    memset(patch, (int8_t)p->in_zp, (size_t)in_c * k_h * k_w);
    if (ky0 == ky1 || kx0 == kx1) {
        return; // all padding
    }
    // Real taps start at image row iy0 + ky0 >= 0 and column ix0 + kx0 >= 0.
    const int8_t *src =
        x + (size_t)(uint32_t)(iy0 + (int32_t)ky0) * in_w + (uint32_t)(ix0 + (int32_t)kx0);
    for (uint32_t c = 0; c < in_c; c++) {
        int8_t *dst = patch + ((size_t)c * k_h + ky0) * k_w + kx0;
        const int8_t *row = src + c * in_plane;
        for (uint32_t ky = ky0; ky < ky1; ky++) {
            for (uint32_t kx = 0; kx < kx1 - kx0; kx++) {
                dst[kx] = row[kx];
            }
            dst += k_w;
            row += in_w;
        }
    }
}

// Patch path (both inner loops): each output position's window is copied once and its dot
// products with all out_c filters are taken (four filters per pass of the SIMD loop, which
// shares every input word among them); the sums of up to NN_CONV_ACC_MAX outputs wait in
// acc[position][channel] and are then requantized channel by channel, so that each
// channel's constants are loaded once per run of positions.
static void nn_conv2d_patch(const nn_conv_t *p, const int8_t *x, int8_t *y, bool simd,
                            nn_sat_t *sat)
{
    const uint32_t ow = nn_conv_out_w(p);
    const uint32_t plane = (uint32_t)nn_conv_out_h(p) * ow;
    const uint32_t window = (uint32_t)p->in_c * p->k_h * p->k_w;
    const uint32_t out_c = p->out_c;
    const uint32_t chunk = NN_CONV_ACC_MAX / out_c; // >= 1: checked by the caller
    const int32_t in_zp = p->in_zp;
    const int8_t *const weights = p->weights;
    const nn_rows_q_t q = {.bias = p->bias,
                           .multiplier = p->multiplier,
                           .shift = p->shift,
                           .out_zp = p->out_zp,
                           .act_min = p->act_min,
                           .act_max = p->act_max};
    int32_t acc[NN_CONV_ACC_MAX];
    int8_t patch[NN_CONV_PATCH_MAX];
    uint32_t oy = 0u, ox = 0u;
    for (uint32_t pos0 = 0; pos0 < plane; pos0 += chunk) {
        const uint32_t n = plane - pos0 < chunk ? plane - pos0 : chunk;
        for (uint32_t j = 0; j < n; j++) {
            nn_conv_patch(p, x, oy, ox, patch);
            nn_dots(simd, patch, in_zp, weights, window, out_c, acc + j * out_c);
            if (++ox == ow) {
                ox = 0u;
                oy++;
            }
        }
        for (uint32_t o = 0; o < out_c; o++) {
            nn_requant_channel(acc + o, n, out_c, o, &q, y + (size_t)o * plane + pos0, sat);
        }
    }
}

// 1x1, stride 1, no padding (a fully connected layer over the positions of a [C][P]
// image), both paths: four positions' sums advance together, one weight load per
// channel, and the zero point is folded out once: sum (x - zp) w = sum x w - zp sum w.
static void nn_conv2d_1x1(const nn_conv_t *p, const int8_t *x, int8_t *y, nn_sat_t *sat)
{
    const uint32_t plane = (uint32_t)p->in_h * p->in_w, in_c = p->in_c;
    const int32_t in_zp = p->in_zp;
    const nn_rows_q_t q = {.bias = p->bias,
                           .multiplier = p->multiplier,
                           .shift = p->shift,
                           .out_zp = p->out_zp,
                           .act_min = p->act_min,
                           .act_max = p->act_max};
    int32_t acc[NN_CONV_ACC_MAX];
    for (uint32_t o = 0; o < p->out_c; o++) {
        const int8_t *w = p->weights + (size_t)o * in_c;
        int32_t w_sum = 0;
        for (uint32_t c = 0; c < in_c; c++) {
            w_sum += w[c];
        }
        const int32_t fold = in_zp * w_sum; // |fold| <= 128 * 128 * 32768 < 2^31
        for (uint32_t pos0 = 0; pos0 < plane; pos0 += NN_CONV_ACC_MAX) {
            const uint32_t n = plane - pos0 < NN_CONV_ACC_MAX ? plane - pos0 : NN_CONV_ACC_MAX;
            const int8_t *xp = x + pos0;
            uint32_t j = 0;
            for (; j + 4u <= n; j += 4u) {
                int32_t s0 = 0, s1 = 0, s2 = 0, s3 = 0;
                const int8_t *xc = xp + j;
                for (uint32_t c = 0; c < in_c; c++) {
                    const int32_t wc = w[c];
                    s0 += xc[0] * wc;
                    s1 += xc[1] * wc;
                    s2 += xc[2] * wc;
                    s3 += xc[3] * wc;
                    xc += plane;
                }
                acc[j] = s0 - fold;
                acc[j + 1u] = s1 - fold;
                acc[j + 2u] = s2 - fold;
                acc[j + 3u] = s3 - fold;
            }
            for (; j < n; j++) {
                int32_t s = 0;
                for (uint32_t c = 0; c < in_c; c++) {
                    s += xp[(size_t)c * plane + j] * w[c];
                }
                acc[j] = s - fold;
            }
            nn_requant_channel(acc, n, 1u, o, &q, y + (size_t)o * plane + pos0, sat);
        }
    }
}

tfg_err_t nn_conv2d(const nn_conv_t *p, const int8_t *x, int8_t *y, nn_path_t path, nn_sat_t *sat)
{
    bool path_ok = false;
    const bool simd = nn_path_is_simd(path, &path_ok);
    if (!p || !x || !y || !path_ok || !nn_conv_ok(p)) {
        return TFG_ERR_NN_ARG;
    }
    const uint32_t oh = nn_conv_out_h(p);
    const uint32_t ow = nn_conv_out_w(p);
    const uint32_t window = (uint32_t)p->in_c * p->k_h * p->k_w;
    const size_t plane = (size_t)oh * ow;
    nn_sat_t local = {0u, 0u};
    if (p->k_h == 1u && p->k_w == 1u && p->stride_h == 1u && p->stride_w == 1u && p->pad_h == 0u &&
        p->pad_w == 0u) {
        nn_conv2d_1x1(p, x, y, &local);
        nn_sat_add(sat, &local);
        return TFG_OK;
    }
    if (simd && window >= 4u && window <= NN_CONV_POS4_WINDOW &&
        p->out_c <= NN_CONV_ACC_MAX / NN_POS4) {
        nn_conv2d_pos4(p, x, y, &local);
        nn_sat_add(sat, &local);
        return TFG_OK;
    }
    if (window <= NN_CONV_PATCH_MAX && p->out_c <= NN_CONV_ACC_MAX) {
        nn_conv2d_patch(p, x, y, simd, &local);
        nn_sat_add(sat, &local);
        return TFG_OK;
    }
    // Windows too large for the stack patch: straight from the image, plain C.
    for (uint32_t o = 0; o < p->out_c; o++) {
        const int8_t *w = p->weights + (size_t)o * window;
        for (uint32_t oy = 0; oy < oh; oy++) {
            for (uint32_t ox = 0; ox < ow; ox++) {
                y[o * plane + (size_t)oy * ow + ox] = nn_output_s8(
                    nn_conv_window_c(p, x, w, oy, ox), p->bias ? p->bias[o] : 0, p->multiplier[o],
                    p->shift[o], p->out_zp, p->act_min, p->act_max, &local);
            }
        }
    }
    nn_sat_add(sat, &local);
    return TFG_OK;
}
