// SPDX-License-Identifier: Apache-2.0
// int8 kernel benchmark image for QEMU netduinoplus2 (STM32F405): runs each
// MAC kernel through the plain C and the SIMD (SMLAD) inner loop, and the
// softmax with and without its exp table, prints instructions per MAC or per
// element on semihosting, checks that both variants give the same bytes and
// leaves QEMU with that verdict (SYS_EXIT). Run with
//   qemu-system-arm -M netduinoplus2 -nographic -monitor none -icount shift=0,sleep=off
//     -semihosting-config enable=on,target=native -kernel tfg_nn_bench.elf
// (`tfg bench nn` does this and parses the lines).
#include <stdbool.h>
#include <stdint.h>
#include <string.h>

#include "bench_count.h"
#include "nn/nn_fixed.h"
#include "nn/nn_kernels.h"
#include "port_run.h"
#include "semihost.h"
#include "text.h"

static uint32_t g_rng = 0x2545F491u;

static int32_t bench_rand(int32_t lo, int32_t hi)
{
    g_rng ^= g_rng << 13;
    g_rng ^= g_rng >> 17;
    g_rng ^= g_rng << 5;
    return lo + (int32_t)(g_rng % (uint32_t)(hi - lo + 1));
}

static void bench_fill(int8_t *p, uint32_t n, int32_t lo, int32_t hi)
{
    for (uint32_t i = 0; i < n; i++) {
        p[i] = (int8_t)bench_rand(lo, hi);
    }
}

static void bench_line(const char *a, uint32_t v1, const char *b, uint32_t v2, const char *c)
{
    char line[160];
    text_t t;
    text_init(&t, line, sizeof line);
    text_str(&t, "bench: ");
    text_str(&t, a);
    text_u32(&t, v1);
    text_str(&t, b);
    text_u32(&t, v2);
    text_str(&t, c);
    text_str(&t, "\n");
    semihost_write0(line);
}

// "<name> path=<path> work=<n> instr=<i> per=<i/n with 2 decimals>"
static void bench_report(const char *name, const char *path, const char *unit, uint32_t work,
                         uint32_t instr)
{
    char line[160];
    text_t t;
    text_init(&t, line, sizeof line);
    const uint32_t per_x100 = (uint32_t)(((uint64_t)instr * 100u + work / 2u) / work);
    text_str(&t, "bench: ");
    text_str(&t, name);
    text_str(&t, " path=");
    text_str(&t, path);
    text_str(&t, " ");
    text_str(&t, unit);
    text_str(&t, "=");
    text_u32(&t, work);
    text_str(&t, " instr=");
    text_u32(&t, instr);
    text_str(&t, " per=");
    text_u32(&t, per_x100 / 100u);
    text_str(&t, per_x100 % 100u < 10u ? ".0" : ".");
    text_u32(&t, per_x100 % 100u);
    text_str(&t, "\n");
    semihost_write0(line);
}

static bool g_all_equal = true;

static void bench_same(const char *name, const int8_t *a, const int8_t *b, uint32_t n)
{
    const bool same = memcmp(a, b, n) == 0;
    g_all_equal = g_all_equal && same;
    char line[96];
    text_t t;
    text_init(&t, line, sizeof line);
    text_str(&t, "bench: ");
    text_str(&t, name);
    text_str(&t, same ? " paths bit-exact: yes\n" : " paths bit-exact: NO\n");
    semihost_write0(line);
}

// ---- fully connected 256 x 196 (the reference layer of the int8 budget) ----
#define FC_IN 196u
#define FC_OUT 256u
static int8_t g_fc_w[FC_OUT * FC_IN];
static int8_t g_fc_x[FC_IN];
static int32_t g_fc_bias[FC_OUT], g_fc_m[FC_OUT];
static int8_t g_fc_s[FC_OUT];
static int8_t g_out_a[4096], g_out_b[4096];

static void bench_fc(void)
{
    bench_fill(g_fc_w, sizeof g_fc_w, -127, 127);
    bench_fill(g_fc_x, sizeof g_fc_x, -128, 127);
    for (uint32_t c = 0; c < FC_OUT; c++) {
        g_fc_bias[c] = bench_rand(-20000, 20000);
        g_fc_m[c] = bench_rand(1 << 30, INT32_MAX);
        g_fc_s[c] = -9;
    }
    const nn_fc_t p = {.batch = 1,
                       .in_features = FC_IN,
                       .out_features = FC_OUT,
                       .in_zp = -5,
                       .out_zp = 3,
                       .act_min = -128,
                       .act_max = 127,
                       .weights = g_fc_w,
                       .bias = g_fc_bias,
                       .multiplier = g_fc_m,
                       .shift = g_fc_s};
    const nn_path_t paths[2] = {NN_PATH_C, NN_PATH_SIMD};
    int8_t *outs[2] = {g_out_a, g_out_b};
    for (int i = 0; i < 2; i++) {
        const uint32_t t0 = bench_count_now();
        (void)nn_fully_connected(&p, g_fc_x, outs[i], paths[i], NULL);
        const uint32_t t1 = bench_count_now();
        bench_report("fc_256x196", i ? "simd" : "c", "macs", FC_IN * FC_OUT,
                     bench_count_instr(t0, t1));
    }
    bench_same("fc_256x196", g_out_a, g_out_b, FC_OUT);
}

// ---- token projection: 32 tokens x (32 -> 32) ----
#define TOK 32u
#define DIM 32u
static int8_t g_tok_x[TOK * DIM], g_tok_w[DIM * DIM], g_tok_k[TOK * DIM];

static void bench_tokens(void)
{
    bench_fill(g_tok_x, sizeof g_tok_x, -128, 127);
    bench_fill(g_tok_w, sizeof g_tok_w, -127, 127);
    bench_fill(g_tok_k, sizeof g_tok_k, -128, 127);
    const nn_fc_t fc = {.batch = TOK,
                        .in_features = DIM,
                        .out_features = DIM,
                        .in_zp = 7,
                        .out_zp = -2,
                        .act_min = -128,
                        .act_max = 127,
                        .weights = g_tok_w,
                        .bias = g_fc_bias,
                        .multiplier = g_fc_m,
                        .shift = g_fc_s};
    const nn_bmm_t bmm = {.batch = 1,
                          .m = TOK,
                          .n = TOK,
                          .k = DIM,
                          .lhs_zp = -3,
                          .rhs_zp = 4,
                          .out_zp = 0,
                          .act_min = -128,
                          .act_max = 127,
                          .multiplier = 1500000000,
                          .shift = -9};
    const nn_path_t paths[2] = {NN_PATH_C, NN_PATH_SIMD};
    int8_t *outs[2] = {g_out_a, g_out_b};
    for (int i = 0; i < 2; i++) {
        uint32_t t0 = bench_count_now();
        (void)nn_fully_connected(&fc, g_tok_x, outs[i], paths[i], NULL);
        uint32_t t1 = bench_count_now();
        bench_report("fc_tokens_32x32x32", i ? "simd" : "c", "macs", TOK * DIM * DIM,
                     bench_count_instr(t0, t1));
    }
    bench_same("fc_tokens_32x32x32", g_out_a, g_out_b, TOK * DIM);
    for (int i = 0; i < 2; i++) {
        uint32_t t0 = bench_count_now();
        (void)nn_batch_matmul(&bmm, g_tok_x, g_tok_k, outs[i], paths[i], NULL);
        uint32_t t1 = bench_count_now();
        bench_report("bmm_scores_32x32x32", i ? "simd" : "c", "macs", TOK * TOK * DIM,
                     bench_count_instr(t0, t1));
    }
    bench_same("bmm_scores_32x32x32", g_out_a, g_out_b, TOK * TOK);
}

// ---- tactile tokenizer-like convolution: 2 x 16 x 16 -> 8, 3x3, padding 1 ----
static int8_t g_cv_x[2 * 16 * 16], g_cv_w[8 * 2 * 3 * 3];

static void bench_conv(void)
{
    bench_fill(g_cv_x, sizeof g_cv_x, -128, 127);
    bench_fill(g_cv_w, sizeof g_cv_w, -127, 127);
    const nn_conv_t p = {.in_c = 2,
                         .in_h = 16,
                         .in_w = 16,
                         .out_c = 8,
                         .k_h = 3,
                         .k_w = 3,
                         .stride_h = 1,
                         .stride_w = 1,
                         .pad_h = 1,
                         .pad_w = 1,
                         .in_zp = -128,
                         .out_zp = -128,
                         .act_min = -128,
                         .act_max = 127,
                         .weights = g_cv_w,
                         .bias = g_fc_bias,
                         .multiplier = g_fc_m,
                         .shift = g_fc_s};
    const uint32_t macs = 8u * 16u * 16u * 2u * 9u;
    const nn_path_t paths[2] = {NN_PATH_C, NN_PATH_SIMD};
    int8_t *outs[2] = {g_out_a, g_out_b};
    for (int i = 0; i < 2; i++) {
        uint32_t t0 = bench_count_now();
        (void)nn_conv2d(&p, g_cv_x, outs[i], paths[i], NULL);
        uint32_t t1 = bench_count_now();
        bench_report("conv_2x16x16_to_8_3x3", i ? "simd" : "c", "macs", macs,
                     bench_count_instr(t0, t1));
    }
    bench_same("conv_2x16x16_to_8_3x3", g_out_a, g_out_b, 8u * 16u * 16u);
}

// ---- patchify convolution: 4 x 16 x 16 -> 16, 4x4 stride 4 (window 64) ----
static int8_t g_pf_x[4 * 16 * 16], g_pf_w[16 * 4 * 4 * 4];

static void bench_patchify(void)
{
    bench_fill(g_pf_x, sizeof g_pf_x, -128, 127);
    bench_fill(g_pf_w, sizeof g_pf_w, -127, 127);
    const nn_conv_t p = {.in_c = 4,
                         .in_h = 16,
                         .in_w = 16,
                         .out_c = 16,
                         .k_h = 4,
                         .k_w = 4,
                         .stride_h = 4,
                         .stride_w = 4,
                         .pad_h = 0,
                         .pad_w = 0,
                         .in_zp = -128,
                         .out_zp = -128,
                         .act_min = -128,
                         .act_max = 127,
                         .weights = g_pf_w,
                         .bias = g_fc_bias,
                         .multiplier = g_fc_m,
                         .shift = g_fc_s};
    const uint32_t macs = 16u * 4u * 4u * 64u;
    const nn_path_t paths[2] = {NN_PATH_C, NN_PATH_SIMD};
    int8_t *outs[2] = {g_out_a, g_out_b};
    for (int i = 0; i < 2; i++) {
        uint32_t t0 = bench_count_now();
        (void)nn_conv2d(&p, g_pf_x, outs[i], paths[i], NULL);
        uint32_t t1 = bench_count_now();
        bench_report("conv_4x16x16_to_16_4x4s4", i ? "simd" : "c", "macs", macs,
                     bench_count_instr(t0, t1));
    }
    bench_same("conv_4x16x16_to_16_4x4s4", g_out_a, g_out_b, 16u * 4u * 4u);
}

// ---- softmax 32 rows x 32 columns, table vs direct fixed-point exp ----
static int32_t g_exp_table[NN_SOFTMAX_TABLE_SIZE];

static void bench_softmax(void)
{
    const int32_t m = 1717986918, ls = 23, diff_min = -248; // beta 1, input scale 0.1
    bench_fill(g_tok_x, TOK * TOK, -128, 127);
    uint32_t t0 = bench_count_now();
    (void)nn_softmax_build_table(m, ls, g_exp_table);
    uint32_t t1 = bench_count_now();
    bench_report("softmax_table_build", "c", "entries", NN_SOFTMAX_TABLE_SIZE,
                 bench_count_instr(t0, t1));
    const nn_softmax_t p = {
        .rows = TOK, .cols = TOK, .diff_min = diff_min, .exp_table = g_exp_table};
    t0 = bench_count_now();
    (void)nn_softmax(&p, g_tok_x, g_out_a);
    t1 = bench_count_now();
    bench_report("softmax_32x32", "table", "elements", TOK * TOK, bench_count_instr(t0, t1));
    t0 = bench_count_now();
    (void)nn_softmax_direct(TOK, TOK, m, ls, diff_min, g_tok_x, g_out_b);
    t1 = bench_count_now();
    bench_report("softmax_32x32", "direct", "elements", TOK * TOK, bench_count_instr(t0, t1));
    bench_same("softmax_32x32", g_out_a, g_out_b, TOK * TOK);
}

static void bench_add(void)
{
    // add_params(0.1, 0.2, 0.3)
    const nn_add_t p = {.size = TOK * DIM,
                        .a_zp = 3,
                        .b_zp = -5,
                        .out_zp = 2,
                        .a_multiplier = 1073741824,
                        .b_multiplier = 1073741824,
                        .out_multiplier = 1431655765,
                        .a_shift = -1,
                        .b_shift = 0,
                        .out_shift = -19,
                        .left_shift = NN_ADD_LEFT_SHIFT,
                        .act_min = -128,
                        .act_max = 127};
    const uint32_t t0 = bench_count_now();
    (void)nn_add(&p, g_tok_x, g_tok_k, g_out_a, NULL);
    const uint32_t t1 = bench_count_now();
    bench_report("add_1024", "c", "elements", TOK * DIM, bench_count_instr(t0, t1));
}

// ---- the requantization's SMLAL/QADD/SSAT forms on the M4 against their C definitions ----
static uint32_t bench_requant_cases(uint32_t e, int32_t acc, int32_t m, int32_t zp)
{
    const int32_t want = nn_rdbpot(nn_srdhm(acc, m), e); // the spec's two roundings
    const int64_t c = nn_requant_c(e);
    uint32_t bad = nn_requant_right_c(acc, m, c, e - 1u) != want;
    bad += nn_requantize(acc, m, -(int32_t)e) != want;
    if (e <= 23u) { // the output zero point folded into the constant, as the kernels do
        const int64_t cz = c + (int64_t)zp * ((int64_t)1 << (31u + e));
        bad += nn_requant_right_c(acc, m, cz, e - 1u) != want + zp;
    }
    const int64_t sum = (int64_t)acc + m, diff = (int64_t)acc - m;
    bad += nn_qadd32(acc, m) != nn_sat32(sum);
    bad += nn_qsub32(acc, -m) != nn_sat32(sum);
    bad += nn_qsub32(acc, m) != nn_sat32(diff);
    bad += nn_sat8(nn_asr32(acc, e)) != nn_clamp_s8(nn_asr32(acc, e), NULL);
    return bad;
}

static void bench_requant_check(void)
{
    static const int32_t edge_acc[] = {0,         1,          -1,      2,          -2,    INT32_MAX,
                                       INT32_MIN, -INT32_MAX, 1 << 30, -(1 << 30), 12345, -12345};
    static const int32_t edge_m[] = {0, 1, 2, 1 << 29, 1 << 30, (1 << 30) + 1, INT32_MAX};
    uint32_t cases = 0u, bad = 0u;
    for (uint32_t e = 1u; e <= 31u; e++) {
        for (uint32_t i = 0; i < sizeof edge_acc / sizeof edge_acc[0]; i++) {
            for (uint32_t j = 0; j < sizeof edge_m / sizeof edge_m[0]; j++) {
                bad += bench_requant_cases(e, edge_acc[i], edge_m[j], -128);
                cases++;
            }
        }
        for (uint32_t k = 0; k < 2000u; k++) {
            (void)bench_rand(0, 1); // next state: its 32 bits as acc, then as m
            const int32_t acc = nn_asr32(nn_s32(g_rng), k % 24u);
            (void)bench_rand(0, 1);
            const int32_t m = (int32_t)(g_rng >> 1);
            bad += bench_requant_cases(e, acc, m, bench_rand(-128, 127));
            cases++;
        }
    }
    g_all_equal = g_all_equal && bad == 0u;
    bench_line("requantize on the M4 (SMLAL, QADD/QSUB, SSAT) vs the C spec: cases=", cases,
               " differing=", bad, bad == 0u ? " (all equal)" : " (MISMATCH)");
}

int main(void)
{
    bench_count_init();
    semihost_write0("bench: int8 kernels, instructions = SysTick ticks / 0.168 "
                    "(QEMU -icount shift=0)\n");
    const uint32_t calib_iter = 100000u;
    bench_line("calibration loop expected=", 2u * calib_iter,
               " measured=", bench_count_calibrate(calib_iter), " instr");
    bench_requant_check();
    bench_fc();
    bench_tokens();
    bench_conv();
    bench_patchify();
    bench_softmax();
    bench_add();
    semihost_write0(g_all_equal ? "bench: PASS\n" : "bench: FAIL\n");
    semihost_exit(g_all_equal);
    for (;;) {
        __asm volatile("wfi");
    }
}

void port_run_on_fault(void)
{
    if (semihost_present()) {
        semihost_exit(false);
    }
}
