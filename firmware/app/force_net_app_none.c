// SPDX-License-Identifier: Apache-2.0
// force_net_app for an image built without the force network (TFG_FORCE_NET OFF):
// nothing runs, tokens are refused as unsupported, the stats say the model is absent.
#include <string.h>

#include "force_net_app.h"

static force_net_app_stats_t g_none_st;
static uint32_t g_none_now_us;

force_net_app_cfg_t force_net_app_default_cfg(void)
{
    force_net_app_cfg_t c = {
        .period_us = 10000u, .token_stale_us = 100000u, .tactile_stale_us = 20000u};
    return c;
}

tfg_err_t force_net_app_init(const force_net_app_cfg_t *cfg, const force_net_app_io_t *io,
                             uint32_t now_us)
{
    (void)cfg, (void)io;
    memset(&g_none_st, 0, sizeof(g_none_st));
    g_none_st.flags = FORCE_NET_APP_FLAG_MODEL_BAD;
    g_none_st.last_err = (uint16_t)TFG_ERR_LINK_UNSUPPORTED;
    g_none_now_us = now_us;
    return TFG_ERR_LINK_UNSUPPORTED;
}

tfg_err_t force_net_app_set_cfg(const force_net_app_cfg_t *cfg)
{
    (void)cfg;
    return TFG_ERR_LINK_UNSUPPORTED;
}

void force_net_app_get_cfg(force_net_app_cfg_t *out)
{
    *out = force_net_app_default_cfg();
}

void force_net_app_step(uint32_t now_us)
{
    g_none_now_us = now_us;
}

uint32_t force_net_app_next_wakeup_us(void)
{
    return g_none_now_us + 1000000u;
}

tfg_err_t force_net_app_enable(bool on)
{
    return on ? TFG_ERR_LINK_UNSUPPORTED : TFG_OK; // no network: adaptation cannot start
}

bool force_net_app_enabled(void)
{
    return false;
}

tfg_err_t force_net_app_put_visual_tokens(const int8_t *tokens, uint32_t n, float scale,
                                          uint16_t frame_id, uint32_t t_capture_us, uint32_t now_us)
{
    (void)tokens, (void)n, (void)scale, (void)frame_id, (void)t_capture_us, (void)now_us;
    g_none_st.tokens_refused++;
    return TFG_ERR_LINK_UNSUPPORTED;
}

tfg_err_t force_net_app_infer(const int16_t *now, const int16_t *prev, const int8_t *tokens,
                              const int32_t proprio[3], int32_t *force_mN)
{
    (void)now, (void)prev, (void)tokens, (void)proprio, (void)force_mN;
    return TFG_ERR_LINK_UNSUPPORTED;
}

uint32_t force_net_app_token_count(void)
{
    return 0u;
}

uint32_t force_net_app_token_dim(void)
{
    return 0u;
}

void force_net_app_stats(force_net_app_stats_t *out)
{
    *out = g_none_st;
}

uint32_t force_net_app_stats_bytes(void)
{
    return (uint32_t)sizeof(force_net_app_stats_t);
}
