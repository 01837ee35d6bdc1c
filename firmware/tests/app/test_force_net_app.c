// SPDX-License-Identifier: Apache-2.0
// force_net_app with the real generated network and fake grip / tactile inputs:
// rate and history, inputs assembled as the model expects, clamping, and every
// reason not to adapt (disabled, stale tokens, frozen grip, wrong grasp state).
// The visual_tokens chunk handler (link_visual) is tested here too.
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "force_net_app.h"
#include "force_net_model.h"
#include "grasp/grasp_sm.h"
#include "link_visual.h"

#define N_TOK (FORCE_NET_VISUAL_TOKENS * FORCE_NET_TOKEN_DIM)
#define TAXELS FORCE_NET_TACTILE_TAXELS

static grip_status_t g_gs;
static tact_proc_t g_proc;
static bool g_usable;
static uint32_t g_set_calls;
static int32_t g_set_mN;
static int8_t g_tokens[N_TOK];

static void fake_status(grip_status_t *out)
{
    *out = g_gs;
}

static tfg_err_t fake_adapt_force(int32_t force_mN)
{
    g_set_calls++;
    g_set_mN = force_mN;
    g_gs.target_mN = force_mN; // as the grip does
    return TFG_OK;
}

static const tact_proc_t *fake_tactile(void)
{
    return &g_proc;
}

static bool fake_usable(uint8_t pad)
{
    (void)pad;
    return g_usable;
}

static const force_net_app_io_t k_io = {fake_status, fake_adapt_force, fake_tactile, fake_usable};

// Taxel of frame t_us: a blob on each pad that grows with time (so the change is not zero).
static int16_t taxel_value(uint32_t pad, uint32_t i, uint32_t t_us)
{
    uint32_t r = i / 16u, c = i % 16u;
    int32_t d = (int32_t)(r - 8u) * (int32_t)(r - 8u) + (int32_t)(c - 7u - pad) * (int32_t)(c - 7u);
    int32_t v = 600 - 20 * d + (int32_t)(t_us / 1000u) * 3;
    return (int16_t)(v > 0 ? v : 0);
}

static void frame_at(uint32_t t_us)
{
    for (uint32_t pad = 0; pad < TACT_N_PADS; pad++) {
        for (uint32_t i = 0; i < TAXELS; i++) {
            g_proc.out[pad * TACT_MAX_TAXELS_PER_PAD + i] = taxel_value(pad, i, t_us);
        }
    }
    g_proc.stats.frames++;
    g_proc.stats.last_t_us = t_us;
}

static void put_tokens(uint32_t t_us)
{
    assert_int_equal(force_net_app_put_visual_tokens(g_tokens, N_TOK, (float)FORCE_NET_VISUAL_SCALE,
                                                     7u, t_us, t_us),
                     TFG_OK);
}

// A new tactile frame every ms and an app step, from t0 to t1 (us, exclusive); with
// g_camera, fresh tokens every 33 ms as a 30 Hz camera would send them.
static bool g_camera;

static void run(uint32_t t0, uint32_t t1)
{
    for (uint32_t t = t0; t < t1; t += 1000u) {
        if (g_camera && t % 33000u == 0u) {
            put_tokens(t);
        }
        frame_at(t);
        force_net_app_step(t);
    }
}

static force_net_app_stats_t stats(void)
{
    force_net_app_stats_t st;
    force_net_app_stats(&st);
    return st;
}

static int setup(void **state)
{
    (void)state;
    memset(&g_gs, 0, sizeof(g_gs));
    memset(&g_proc, 0, sizeof(g_proc));
    g_proc.rows = 16u;
    g_proc.cols = 16u;
    g_usable = true;
    g_camera = false;
    g_set_calls = 0u;
    g_set_mN = 0;
    g_gs.state = GRASP_HOLDING;
    g_gs.target_mN = 2000;
    g_gs.ceiling_mN = 45000;
    g_gs.width_um = 24000;
    g_gs.speed_um_s[0] = 100;
    g_gs.speed_um_s[1] = -40;
    for (uint32_t i = 0; i < N_TOK; i++) {
        g_tokens[i] = (int8_t)((int32_t)(i * 37u % 200u) - 100);
    }
    force_net_app_cfg_t cfg = force_net_app_default_cfg();
    link_visual_reset();
    return force_net_app_init(&cfg, &k_io, 0u) == TFG_OK ? 0 : -1;
}

static void test_network_runs_at_100_hz_once_20_ms_of_history_exist(void **state)
{
    (void)state;
    g_camera = true;
    run(0u, 200000u);
    force_net_app_stats_t st = stats();
    // Due at 10, 20, ... 190 ms: the first ones lack a frame 20 ms older.
    assert_int_equal(st.inferences + st.not_ready, 19u);
    assert_in_range(st.inferences, 16u, 18u);
    assert_int_equal(st.overruns, 0u);
    assert_int_equal(st.errors, 0u);
}

static void test_inputs_reach_the_network_as_the_model_reads_them(void **state)
{
    (void)state;
    put_tokens(0u);
    run(0u, 100000u); // the last inference at 90 ms: frames at 90 ms and 70 ms
    force_net_app_stats_t st = stats();
    assert_int_equal(st.last_t_us, 90000u);
    // Build the same input independently: [pad0, pad1, pad0 change, pad1 change],
    // tokens [dim][token], proprio (width, base force, sum of closing speeds).
    static int32_t raw[FORCE_NET_TACTILE_CHANNELS * TAXELS];
    for (uint32_t pad = 0; pad < TACT_N_PADS; pad++) {
        for (uint32_t i = 0; i < TAXELS; i++) {
            raw[pad * TAXELS + i] = taxel_value(pad, i, 90000u);
            raw[(2u + pad) * TAXELS + i] =
                taxel_value(pad, i, 90000u) - taxel_value(pad, i, 70000u);
        }
    }
    int32_t vis[N_TOK];
    for (uint32_t k = 0; k < FORCE_NET_VISUAL_TOKENS; k++) {
        for (uint32_t d = 0; d < FORCE_NET_TOKEN_DIM; d++) {
            vis[d * FORCE_NET_VISUAL_TOKENS + k] = g_tokens[k * FORCE_NET_TOKEN_DIM + d];
        }
    }
    const int32_t proprio[3] = {24000, 2000, 60};
    static int8_t arena[FORCE_NET_ARENA_BYTES];
    const nn_model_t *m = &g_force_net_model;
    assert_int_equal(
        nn_model_set_input(m, FORCE_NET_INPUT_TACTILE, raw, 4u * TAXELS, arena, sizeof arena, NULL),
        TFG_OK);
    assert_int_equal(
        nn_model_set_input(m, FORCE_NET_INPUT_VISUAL, vis, N_TOK, arena, sizeof arena, NULL),
        TFG_OK);
    assert_int_equal(
        nn_model_set_input(m, FORCE_NET_INPUT_PROPRIO, proprio, 3u, arena, sizeof arena, NULL),
        TFG_OK);
    assert_int_equal(nn_net_run(m->net, arena, sizeof arena, NULL), TFG_OK);
    assert_int_equal(st.last_out_mN, nn_model_output(m, arena));
}

static void test_disabled_it_runs_but_never_sets_force(void **state)
{
    (void)state;
    g_camera = true;
    run(0u, 300000u);
    assert_true(stats().inferences > 20u);
    assert_int_equal(g_set_calls, 0u);
    assert_int_equal(stats().flags & FORCE_NET_APP_FLAG_ENABLED, 0u);
}

static void test_enabled_while_holding_the_force_goes_to_the_grip(void **state)
{
    (void)state;
    force_net_app_enable(true);
    put_tokens(0u);
    run(0u, 60000u);
    force_net_app_stats_t st = stats();
    assert_true(st.applied >= 1u);
    assert_int_equal(g_set_mN, st.last_applied_mN);
    assert_true(st.flags & FORCE_NET_APP_FLAG_ADAPTING);
}

static void test_output_is_clamped_to_the_grasp_ceiling(void **state)
{
    (void)state;
    force_net_app_enable(true);
    g_gs.ceiling_mN = 500; // just above the floor: any useful network asks for more
    put_tokens(0u);
    run(0u, 60000u);
    assert_true(g_set_calls >= 1u);
    assert_int_equal(g_set_mN, 500);
    assert_true(stats().last_out_mN > 500);
    assert_true(stats().clamped >= 1u);
}

static void test_stale_tokens_stop_adaptation_and_say_so(void **state)
{
    (void)state;
    force_net_app_enable(true);
    g_gs.state = GRASP_SLIP;
    put_tokens(0u);
    run(0u, 101000u); // tokens from t = 0 are stale from 100 ms on
    const uint32_t calls = g_set_calls;
    const uint32_t runs = stats().inferences;
    g_gs.target_mN = 1234; // the host changes the target: the network would answer
    run(101000u, 300000u);
    force_net_app_stats_t st = stats();
    assert_true(st.flags & FORCE_NET_APP_FLAG_TOKENS_STALE);
    assert_int_equal(st.inferences, runs);
    assert_true(st.not_ready >= 19u);
    assert_int_equal(g_set_calls, calls);
    put_tokens(300000u); // fresh tokens: adapting again
    run(300000u, 320000u);
    assert_true(g_set_calls > calls);
}

static void test_frozen_or_not_holding_grip_is_never_adapted(void **state)
{
    (void)state;
    force_net_app_enable(true);
    put_tokens(0u);
    g_gs.flags = GRIP_FLAG_FROZEN;
    run(0u, 60000u);
    g_gs.flags = GRIP_FLAG_HOST_LOST;
    run(60000u, 120000u);
    g_gs.flags = 0u;
    g_gs.state = GRASP_CONTACT;
    put_tokens(120000u);
    run(120000u, 200000u);
    assert_true(stats().inferences > 10u);
    assert_int_equal(g_set_calls, 0u);
}

static void test_unusable_pad_or_stopped_frames_give_no_inference(void **state)
{
    (void)state;
    g_camera = true;
    g_usable = false;
    run(0u, 60000u);
    assert_int_equal(stats().inferences, 0u);
    assert_true(stats().flags & FORCE_NET_APP_FLAG_NO_TACTILE);
    g_usable = true;
    run(60000u, 100000u);
    const uint32_t runs = stats().inferences;
    assert_true(runs >= 1u);
    for (uint32_t t = 100000u; t < 150000u; t += 1000u) { // frames stop
        force_net_app_step(t);
    }
    assert_true(stats().inferences <= runs + 2u); // within tactile_stale_us only
    const uint32_t stopped = stats().inferences;
    run(150000u, 165000u); // frames again: the history before the gap is forgotten
    assert_int_equal(stats().inferences, stopped);
    run(165000u, 200000u);
    assert_true(stats().inferences > stopped);
}

static void test_tokens_silent_longer_than_the_clock_wrap_stay_stale(void **state)
{
    (void)state;
    force_net_app_enable(true);
    put_tokens(0u);
    run(0u, 200000u); // stale from 100 ms on
    const uint32_t runs = stats().inferences;
    // The host goes silent for 71 minutes (steps once a second, no tactile frames either),
    for (uint64_t t = 1000000u; t < 0x100000000ull - 1000000u; t += 1000000u) {
        force_net_app_step((uint32_t)t);
    }
    // then frames resume across the wrap: the old tokens' 32-bit age reads 0..80 ms again.
    for (uint32_t k = 0; k < 100u; k++) {
        const uint32_t t = 0u - 20000u + k * 1000u;
        frame_at(t);
        force_net_app_step(t);
    }
    assert_int_equal(stats().inferences, runs);
    assert_true(stats().flags & FORCE_NET_APP_FLAG_TOKENS_STALE);
}

static void test_base_force_is_the_hosts_target_not_the_networks(void **state)
{
    (void)state;
    force_net_app_enable(true);
    put_tokens(0u);
    run(0u, 60000u);
    assert_true(g_set_calls >= 1u);
    assert_int_equal(stats().base_mN, 2000); // the grip now holds the network's force
    g_gs.target_mN = 3100;                   // the host sets a new one
    run(60000u, 71000u);
    assert_int_equal(stats().base_mN, 3100);
}

static void test_late_steps_count_overruns(void **state)
{
    (void)state;
    put_tokens(0u);
    run(0u, 30000u);
    frame_at(65000u);
    force_net_app_step(65000u); // due at 30, 40, 50, 60 ms: three missed
    assert_int_equal(stats().overruns, 3u);
    assert_true(force_net_app_next_wakeup_us() <= 70000u);
}

static void test_tokens_of_another_shape_or_scale_are_refused(void **state)
{
    (void)state;
    assert_int_equal(force_net_app_put_visual_tokens(g_tokens, N_TOK - 1u,
                                                     (float)FORCE_NET_VISUAL_SCALE, 1u, 0u, 0u),
                     TFG_ERR_NN_ARG);
    assert_int_equal(force_net_app_put_visual_tokens(
                         g_tokens, N_TOK, (float)FORCE_NET_VISUAL_SCALE * 2.0f, 1u, 0u, 0u),
                     TFG_ERR_NN_ARG);
    assert_int_equal(stats().tokens_refused, 2u);
    assert_int_equal(stats().tokens_accepted, 0u);
}

static link_visual_tokens_t chunk(void)
{
    link_visual_tokens_t m;
    memset(&m, 0, sizeof(m));
    m.tokens_version = 1u;
    m.frame_id = 42u;
    m.n_chunks = 1u;
    m.frame_tokens = FORCE_NET_VISUAL_TOKENS;
    m.token_dim = FORCE_NET_TOKEN_DIM;
    m.scale = (float)FORCE_NET_VISUAL_SCALE;
    m.t_capture_us = 5000u;
    m.n_tokens = N_TOK;
    memcpy(m.tokens, g_tokens, N_TOK);
    return m;
}

static void test_visual_tokens_chunk_reaches_the_app(void **state)
{
    (void)state;
    link_visual_tokens_t m = chunk();
    assert_int_equal(link_visual_on_chunk(&m, 6000u), TFG_OK);
    assert_int_equal(stats().tokens_accepted, 1u);
    assert_int_equal(stats().token_frame_id, 42u);
    assert_int_equal(stats().token_t_us, 5000u);
}

static void test_visual_tokens_of_wrong_layout_are_refused(void **state)
{
    (void)state;
    link_visual_tokens_t m = chunk();
    m.token_dim = FORCE_NET_TOKEN_DIM + 1u;
    assert_int_equal(link_visual_on_chunk(&m, 0u), TFG_ERR_NN_ARG);
    m = chunk();
    m.frame_tokens = 1u;
    assert_int_equal(link_visual_on_chunk(&m, 0u), TFG_ERR_NN_ARG);
    m = chunk();
    m.n_chunks = 2u;
    assert_int_equal(link_visual_on_chunk(&m, 0u), TFG_ERR_LINK_FIELD_RANGE);
    m = chunk();
    m.chunk_index = 1u;
    assert_int_equal(link_visual_on_chunk(&m, 0u), TFG_ERR_LINK_FIELD_RANGE);
    m = chunk();
    m.n_tokens = N_TOK - 1u;
    assert_int_equal(link_visual_on_chunk(&m, 0u), TFG_ERR_LINK_PAYLOAD_SHORT);
    m = chunk();
    m.tokens_version = 2u;
    assert_int_equal(link_visual_on_chunk(&m, 0u), TFG_ERR_LINK_FIELD_RANGE);
    m = chunk();
    m.scale = 1.0f;
    assert_int_equal(link_visual_on_chunk(&m, 0u), TFG_ERR_NN_ARG);
    assert_int_equal(stats().tokens_accepted, 0u);
}

static void test_rate_can_be_raised_to_500_hz_while_running(void **state)
{
    (void)state;
    g_camera = true;
    run(0u, 100000u);
    const uint32_t runs = stats().inferences;
    force_net_app_cfg_t cfg = force_net_app_default_cfg();
    cfg.period_us = FORCE_NET_APP_PERIOD_MIN_US;
    assert_int_equal(force_net_app_set_cfg(&cfg), TFG_OK);
    run(100000u, 200000u);
    assert_in_range(stats().inferences - runs, 49u, 51u);
    cfg.period_us = FORCE_NET_APP_PERIOD_MAX_US + 1u;
    assert_int_equal(force_net_app_set_cfg(&cfg), TFG_ERR_NN_ARG);
    force_net_app_get_cfg(&cfg);
    assert_int_equal(cfg.period_us, FORCE_NET_APP_PERIOD_MIN_US);
}

static void test_bad_configuration_is_refused(void **state)
{
    (void)state;
    force_net_app_cfg_t cfg = force_net_app_default_cfg();
    cfg.period_us = FORCE_NET_APP_PERIOD_MIN_US - 1u;
    assert_int_equal(force_net_app_init(&cfg, &k_io, 0u), TFG_ERR_NN_ARG);
    cfg = force_net_app_default_cfg();
    assert_int_equal(force_net_app_init(&cfg, NULL, 0u), TFG_ERR_NN_ARG);
    // Not running: adaptation (set_mode ADAPTIVE) is refused with the init's error.
    assert_int_equal(force_net_app_enable(true), TFG_ERR_NN_ARG);
    assert_false(force_net_app_enabled());
    cfg.period_us = FORCE_NET_APP_PERIOD_MIN_US; // 500 Hz is allowed
    assert_int_equal(force_net_app_init(&cfg, &k_io, 0u), TFG_OK);
    assert_int_equal(force_net_app_enable(true), TFG_OK);
    assert_true(force_net_app_enabled());
    assert_int_equal(force_net_app_enable(false), TFG_OK);
    assert_false(force_net_app_enabled());
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_network_runs_at_100_hz_once_20_ms_of_history_exist, setup),
        cmocka_unit_test_setup(test_inputs_reach_the_network_as_the_model_reads_them, setup),
        cmocka_unit_test_setup(test_disabled_it_runs_but_never_sets_force, setup),
        cmocka_unit_test_setup(test_enabled_while_holding_the_force_goes_to_the_grip, setup),
        cmocka_unit_test_setup(test_output_is_clamped_to_the_grasp_ceiling, setup),
        cmocka_unit_test_setup(test_stale_tokens_stop_adaptation_and_say_so, setup),
        cmocka_unit_test_setup(test_frozen_or_not_holding_grip_is_never_adapted, setup),
        cmocka_unit_test_setup(test_unusable_pad_or_stopped_frames_give_no_inference, setup),
        cmocka_unit_test_setup(test_tokens_silent_longer_than_the_clock_wrap_stay_stale, setup),
        cmocka_unit_test_setup(test_base_force_is_the_hosts_target_not_the_networks, setup),
        cmocka_unit_test_setup(test_late_steps_count_overruns, setup),
        cmocka_unit_test_setup(test_tokens_of_another_shape_or_scale_are_refused, setup),
        cmocka_unit_test_setup(test_visual_tokens_chunk_reaches_the_app, setup),
        cmocka_unit_test_setup(test_visual_tokens_of_wrong_layout_are_refused, setup),
        cmocka_unit_test_setup(test_rate_can_be_raised_to_500_hz_while_running, setup),
        cmocka_unit_test_setup(test_bad_configuration_is_refused, setup),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
