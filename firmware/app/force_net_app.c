// SPDX-License-Identifier: Apache-2.0
#include "force_net_app.h"

#include <string.h>

#include "force_net_model.h"
#include "grasp/grasp_sm.h"
#include "nn/nn_model.h"

#define FNA_PAD_TAXELS FORCE_NET_TACTILE_TAXELS
#define FNA_SIDE 16u // taxels per pad side: FORCE_NET_TACTILE_TAXELS = 16 x 16
#define FNA_TOKENS (FORCE_NET_VISUAL_TOKENS * FORCE_NET_TOKEN_DIM)
#define FNA_HISTORY_US (FORCE_NET_HISTORY_MS * 1000u)
#define FNA_MAX_LAYERS 48u // layer_sat entries; a longer table fails the boot check

_Static_assert(FNA_SIDE *FNA_SIDE == FNA_PAD_TAXELS, "the network reads 16 x 16 taxels per pad");
_Static_assert(FORCE_NET_TACTILE_CHANNELS == 2u * TACT_N_PADS,
               "the network reads both pads now and their change");
_Static_assert((FORCE_NET_APP_HIST_SLOTS - 1u) * FORCE_NET_APP_SNAP_US == FNA_HISTORY_US,
               "the snapshot ring spans exactly the network's history");

// One tactile snapshot: both pads' processed taxels and the frame's end time.
typedef struct {
    int16_t taxel[TACT_N_PADS][FNA_PAD_TAXELS];
    uint32_t t_us;
    bool valid;
} fna_snap_t;

typedef struct {
    force_net_app_cfg_t cfg;
    force_net_app_io_t io;
    bool running;
    bool enabled;
    bool have_tokens;
    bool have_applied;
    uint32_t now_us;
    uint32_t next_infer_us;
    uint32_t next_snap_us;
    uint32_t snap_frames; // tactile frame count at the last snapshot
    uint8_t head;         // next ring slot to write
    fna_snap_t ring[FORCE_NET_APP_HIST_SLOTS];
    int8_t tokens[FNA_TOKENS]; // token-major, as received
    force_net_app_stats_t st;
} fna_t;

static fna_t g_fna;
static _Alignas(4) int8_t g_arena[FORCE_NET_ARENA_BYTES];
static int32_t g_raw[FORCE_NET_TACTILE_CHANNELS * FNA_PAD_TAXELS];
static nn_sat_t g_layer_sat[FNA_MAX_LAYERS];

static bool reached(uint32_t now_us, uint32_t t_us)
{
    return (int32_t)(now_us - t_us) >= 0;
}

force_net_app_cfg_t force_net_app_default_cfg(void)
{
    force_net_app_cfg_t c = {
        .period_us = 10000u,
        .token_stale_us = 100000u,
        .tactile_stale_us = 20000u,
    };
    return c;
}

static bool cfg_ok(const force_net_app_cfg_t *cfg)
{
    return cfg && cfg->period_us >= FORCE_NET_APP_PERIOD_MIN_US &&
           cfg->period_us <= FORCE_NET_APP_PERIOD_MAX_US && cfg->token_stale_us != 0u &&
           cfg->tactile_stale_us != 0u;
}

tfg_err_t force_net_app_init(const force_net_app_cfg_t *cfg, const force_net_app_io_t *io,
                             uint32_t now_us)
{
    memset(&g_fna, 0, sizeof(g_fna));
    g_fna.now_us = now_us;
    if (!cfg_ok(cfg) || !io || !io->grip_status || !io->adapt_force || !io->tactile ||
        !io->pad_usable) {
        g_fna.st.last_err = (uint16_t)TFG_ERR_NN_ARG; // what a later enable reports
        return TFG_ERR_NN_ARG;
    }
    g_fna.cfg = *cfg;
    g_fna.io = *io;
    tfg_err_t rc = nn_model_verify(&g_force_net_model);
    if (rc == TFG_OK && (g_force_net_model.net->n_layers > FNA_MAX_LAYERS ||
                         g_force_net_model.net->arena_bytes > sizeof(g_arena))) {
        rc = TFG_ERR_NN_ARENA;
    }
    if (rc != TFG_OK) {
        g_fna.st.flags = FORCE_NET_APP_FLAG_MODEL_BAD;
        g_fna.st.last_err = (uint16_t)rc;
        return rc;
    }
    g_fna.running = true;
    g_fna.next_infer_us = now_us + cfg->period_us;
    g_fna.next_snap_us = now_us;
    return TFG_OK;
}

tfg_err_t force_net_app_set_cfg(const force_net_app_cfg_t *cfg)
{
    if (!cfg_ok(cfg)) {
        return TFG_ERR_NN_ARG;
    }
    g_fna.next_infer_us = g_fna.next_infer_us - g_fna.cfg.period_us + cfg->period_us;
    g_fna.cfg = *cfg;
    return TFG_OK;
}

void force_net_app_get_cfg(force_net_app_cfg_t *out)
{
    *out = g_fna.cfg;
}

tfg_err_t force_net_app_enable(bool on)
{
    if (on && !g_fna.running) {
        g_fna.enabled = false;
        return g_fna.st.last_err != 0u ? (tfg_err_t)g_fna.st.last_err : TFG_ERR_NN_MODEL_HASH;
    }
    g_fna.enabled = on;
    return TFG_OK;
}

bool force_net_app_enabled(void)
{
    return g_fna.enabled;
}

tfg_err_t force_net_app_put_visual_tokens(const int8_t *tokens, uint32_t n, float scale,
                                          uint16_t frame_id, uint32_t t_capture_us, uint32_t now_us)
{
    // Tokens are quantized by the host with the model's scale: another scale means
    // another model (or a host bug), and the values would be read wrongly.
    const float want = (float)FORCE_NET_VISUAL_SCALE;
    const float diff = scale > want ? scale - want : want - scale;
    if (!tokens || n != FNA_TOKENS || !(diff <= want * 1e-5f)) {
        g_fna.st.tokens_refused++;
        return TFG_ERR_NN_ARG;
    }
    memcpy(g_fna.tokens, tokens, FNA_TOKENS);
    g_fna.have_tokens = true;
    g_fna.st.tokens_accepted++;
    g_fna.st.token_frame_id = frame_id;
    // A capture time ahead of the device clock (host estimate off) counts as now.
    g_fna.st.token_t_us = (int32_t)(now_us - t_capture_us) < 0 ? now_us : t_capture_us;
    return TFG_OK;
}

// Copy the newest processed frame into the ring when it is new.
static void snapshot(const tact_proc_t *p)
{
    if (p->rows != FNA_SIDE || p->cols != FNA_SIDE || p->stats.frames == 0u ||
        p->stats.frames == g_fna.snap_frames) {
        return;
    }
    fna_snap_t *s = &g_fna.ring[g_fna.head];
    for (uint32_t pad = 0; pad < TACT_N_PADS; pad++) {
        memcpy(s->taxel[pad], &p->out[pad * TACT_MAX_TAXELS_PER_PAD], sizeof(s->taxel[pad]));
    }
    s->t_us = p->stats.last_t_us;
    s->valid = true;
    g_fna.snap_frames = p->stats.frames;
    g_fna.head = (uint8_t)((g_fna.head + 1u) % FORCE_NET_APP_HIST_SLOTS);
}

// The snapshot closest to HISTORY before t_us, within one snapshot spacing; NULL if none.
static const fna_snap_t *history(uint32_t t_us)
{
    const fna_snap_t *best = NULL;
    uint32_t best_err = FORCE_NET_APP_SNAP_US + 1u;
    for (uint32_t i = 0; i < FORCE_NET_APP_HIST_SLOTS; i++) {
        const fna_snap_t *s = &g_fna.ring[i];
        int32_t age = (int32_t)(t_us - s->t_us);
        if (!s->valid || age <= 0) {
            continue;
        }
        int32_t d = age - (int32_t)FNA_HISTORY_US;
        uint32_t err = (uint32_t)(d < 0 ? -d : d);
        if (err < best_err) {
            best_err = err;
            best = s;
        }
    }
    return best;
}

static void count_err(tfg_err_t rc)
{
    g_fna.st.errors++;
    g_fna.st.last_err = (uint16_t)rc;
}

tfg_err_t force_net_app_infer(const int16_t *now, const int16_t *prev, const int8_t *tokens,
                              const int32_t proprio[3], int32_t *force_mN)
{
    if (!g_fna.running) {
        return TFG_ERR_NN_MODEL_HASH; // the boot check failed (or init was never called)
    }
    const nn_model_t *m = &g_force_net_model;
    const uint32_t n_pad = TACT_N_PADS * FNA_PAD_TAXELS;
    for (uint32_t i = 0; i < n_pad; i++) {
        g_raw[i] = now[i];
        g_raw[n_pad + i] = (int32_t)now[i] - prev[i];
    }
    nn_sat_t in_sat = {0u, 0u};
    tfg_err_t rc = nn_model_set_input(m, FORCE_NET_INPUT_TACTILE, g_raw, 2u * n_pad, g_arena,
                                      sizeof(g_arena), &in_sat);
    // The model reads tokens [dim][token]; the link carries them token-major.
    int32_t vis[FNA_TOKENS];
    for (uint32_t k = 0; k < FORCE_NET_VISUAL_TOKENS; k++) {
        for (uint32_t d = 0; d < FORCE_NET_TOKEN_DIM; d++) {
            vis[d * FORCE_NET_VISUAL_TOKENS + k] = tokens[k * FORCE_NET_TOKEN_DIM + d];
        }
    }
    if (rc == TFG_OK) {
        rc = nn_model_set_input(m, FORCE_NET_INPUT_VISUAL, vis, FNA_TOKENS, g_arena,
                                sizeof(g_arena), &in_sat);
    }
    if (rc == TFG_OK) {
        rc = nn_model_set_input(m, FORCE_NET_INPUT_PROPRIO, proprio, 3u, g_arena, sizeof(g_arena),
                                &in_sat);
    }
    g_fna.st.input_saturated += in_sat.hi + in_sat.lo;
    if (rc == TFG_OK) {
        memset(g_layer_sat, 0, sizeof(g_layer_sat));
        rc = nn_net_run(m->net, g_arena, sizeof(g_arena), g_layer_sat);
    }
    if (rc != TFG_OK) {
        count_err(rc);
        return rc;
    }
    for (uint32_t i = 0; i < m->net->n_layers; i++) {
        g_fna.st.layer_saturated += g_layer_sat[i].hi; // below -128 is ReLU at work
    }
    g_fna.st.inferences++;
    *force_mN = nn_model_output(m, g_arena);
    return TFG_OK;
}

static int32_t clamp_force(int32_t f, int32_t ceiling_mN)
{
    int32_t hi = FORCE_NET_APP_HARD_CEILING_mN;
    if (ceiling_mN > 0 && ceiling_mN < hi) {
        hi = ceiling_mN;
    }
    int32_t out = f > hi ? hi : f < FORCE_NET_APP_FORCE_MIN_mN ? FORCE_NET_APP_FORCE_MIN_mN : f;
    if (out != f) {
        g_fna.st.clamped++;
    }
    return out;
}

// Why the inputs are not usable now (flag bits), 0 if they are; *prev gets the history.
static uint8_t inputs_missing(const tact_proc_t *p, uint32_t now_us, const fna_snap_t **prev)
{
    uint8_t why = 0u;
    // Ages are differences of wrapping 32-bit times: staleness is latched (tokens dropped,
    // snapshots forgotten) so that a gap longer than the wrap (71 min) cannot look fresh.
    int32_t token_age = (int32_t)(now_us - g_fna.st.token_t_us);
    if (!g_fna.have_tokens || token_age < 0 || token_age > (int32_t)g_fna.cfg.token_stale_us) {
        g_fna.have_tokens = false;
        why |= FORCE_NET_APP_FLAG_TOKENS_STALE;
    }
    *prev = NULL;
    int32_t frame_age = (int32_t)(now_us - p->stats.last_t_us);
    bool fresh = p->rows == FNA_SIDE && p->cols == FNA_SIDE && p->stats.frames != 0u &&
                 frame_age >= 0 && frame_age <= (int32_t)g_fna.cfg.tactile_stale_us;
    if (!fresh) {
        memset(g_fna.ring, 0, sizeof(g_fna.ring));
    } else if (g_fna.io.pad_usable(0u) && g_fna.io.pad_usable(1u)) {
        *prev = history(p->stats.last_t_us);
    }
    if (!*prev) {
        why |= FORCE_NET_APP_FLAG_NO_TACTILE;
    }
    return why;
}

static void run_once(uint32_t now_us)
{
    grip_status_t gs;
    g_fna.io.grip_status(&gs);
    // The base force is the target set by anyone but this app (the host, the grasp logic).
    if (!g_fna.have_applied || gs.target_mN != g_fna.st.last_applied_mN) {
        g_fna.st.base_mN = gs.target_mN;
    }
    const tact_proc_t *p = g_fna.io.tactile();
    const fna_snap_t *prev = NULL;
    uint8_t why = inputs_missing(p, now_us, &prev);
    g_fna.st.flags = (uint8_t)(why | (g_fna.enabled ? FORCE_NET_APP_FLAG_ENABLED : 0u));
    if (why) {
        g_fna.st.not_ready++;
        return;
    }
    static int16_t now_taxels[TACT_N_PADS * FNA_PAD_TAXELS];
    for (uint32_t pad = 0; pad < TACT_N_PADS; pad++) {
        memcpy(&now_taxels[pad * FNA_PAD_TAXELS], &p->out[pad * TACT_MAX_TAXELS_PER_PAD],
               FNA_PAD_TAXELS * sizeof(int16_t));
    }
    const int32_t proprio[3] = {gs.width_um, g_fna.st.base_mN, gs.speed_um_s[0] + gs.speed_um_s[1]};
    int32_t out_mN = 0;
    if (force_net_app_infer(now_taxels, &prev->taxel[0][0], g_fna.tokens, proprio, &out_mN) !=
        TFG_OK) {
        return;
    }
    g_fna.st.last_t_us = now_us;
    g_fna.st.last_out_mN = out_mN;
    const int32_t f = clamp_force(out_mN, gs.ceiling_mN);
    const bool force_state = gs.state == GRASP_HOLDING || gs.state == GRASP_SLIP;
    // Frozen or host lost: the grip refuses the network's force then (checked here first to
    // count only forces it can take).
    const bool frozen = (gs.flags & (GRIP_FLAG_FROZEN | GRIP_FLAG_HOST_LOST)) != 0u;
    if (!g_fna.enabled || !force_state || frozen) {
        return;
    }
    g_fna.st.flags |= FORCE_NET_APP_FLAG_ADAPTING;
    if (f == gs.target_mN) {
        return;
    }
    tfg_err_t rc = g_fna.io.adapt_force(f);
    if (rc == TFG_OK || (rc >= TFG_ERR_LIMIT_FORCE && rc <= TFG_ERR_LIMIT_PWM)) {
        g_fna.st.applied++;
        g_fna.st.last_applied_mN = f;
        g_fna.have_applied = true;
    }
}

void force_net_app_step(uint32_t now_us)
{
    g_fna.now_us = now_us;
    if (!g_fna.running) {
        return;
    }
    if (reached(now_us, g_fna.next_snap_us)) {
        snapshot(g_fna.io.tactile());
        g_fna.next_snap_us += FORCE_NET_APP_SNAP_US;
        if (reached(now_us, g_fna.next_snap_us)) { // woken late: no catching up
            g_fna.next_snap_us = now_us + FORCE_NET_APP_SNAP_US;
        }
    }
    if (reached(now_us, g_fna.next_infer_us)) {
        const uint32_t missed = (now_us - g_fna.next_infer_us) / g_fna.cfg.period_us;
        g_fna.st.overruns += missed;
        g_fna.next_infer_us += (missed + 1u) * g_fna.cfg.period_us;
        run_once(now_us);
    }
}

uint32_t force_net_app_next_wakeup_us(void)
{
    if (!g_fna.running) {
        return g_fna.now_us + 1000000u;
    }
    return reached(g_fna.next_snap_us, g_fna.next_infer_us) ? g_fna.next_infer_us
                                                            : g_fna.next_snap_us;
}

uint32_t force_net_app_token_count(void)
{
    return FORCE_NET_VISUAL_TOKENS;
}

uint32_t force_net_app_token_dim(void)
{
    return FORCE_NET_TOKEN_DIM;
}

void force_net_app_stats(force_net_app_stats_t *out)
{
    *out = g_fna.st;
}

uint32_t force_net_app_stats_bytes(void)
{
    return (uint32_t)sizeof(force_net_app_stats_t);
}
