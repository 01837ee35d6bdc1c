// SPDX-License-Identifier: Apache-2.0
#include "link_visual.h"

#include <stdbool.h>
#include <string.h>

#include "force_net_app.h"

#define LV_MAX_VALUES 512u // largest token set assembled (bytes); the shipped model: 64
#define LV_MAX_CHUNKS ((LV_MAX_VALUES + LINK_CHUNK_BYTES - 1u) / LINK_CHUNK_BYTES)

_Static_assert(LV_MAX_CHUNKS < 32u, "the received-chunk mask is one 32-bit word");

typedef struct {
    bool active;       // a frame is being assembled
    uint16_t frame_id; // which
    uint32_t got_mask; // chunks received (bit per index)
    int8_t values[LV_MAX_VALUES];
} link_visual_t;

static link_visual_t g_lv;

void link_visual_reset(void)
{
    memset(&g_lv, 0, sizeof(g_lv));
}

tfg_err_t link_visual_on_chunk(const link_visual_tokens_t *m, uint32_t now_us)
{
    if (m->tokens_version != 1u) {
        return TFG_ERR_LINK_FIELD_RANGE;
    }
    if (force_net_app_token_count() == 0u) {
        return TFG_ERR_LINK_UNSUPPORTED; // no network in this build
    }
    const uint32_t total = (uint32_t)m->frame_tokens * m->token_dim;
    if (m->frame_tokens != force_net_app_token_count() ||
        m->token_dim != force_net_app_token_dim() || total > LV_MAX_VALUES) {
        return TFG_ERR_NN_ARG;
    }
    const uint32_t chunks = (total + LINK_CHUNK_BYTES - 1u) / LINK_CHUNK_BYTES;
    if (m->n_chunks != chunks || m->chunk_index >= chunks) {
        return TFG_ERR_LINK_FIELD_RANGE;
    }
    const uint32_t first = (uint32_t)m->chunk_index * LINK_CHUNK_BYTES;
    const uint32_t want = total - first < LINK_CHUNK_BYTES ? total - first : LINK_CHUNK_BYTES;
    if (m->n_tokens != want) {
        return m->n_tokens < want ? TFG_ERR_LINK_PAYLOAD_SHORT : TFG_ERR_LINK_PAYLOAD_LONG;
    }
    if (!g_lv.active || g_lv.frame_id != m->frame_id) { // a new frame drops a partial one
        g_lv.active = true;
        g_lv.frame_id = m->frame_id;
        g_lv.got_mask = 0u;
    }
    memcpy(&g_lv.values[first], m->tokens, want);
    g_lv.got_mask |= 1u << m->chunk_index;
    if (g_lv.got_mask != (1u << chunks) - 1u) {
        return TFG_OK;
    }
    g_lv.active = false;
    return force_net_app_put_visual_tokens(g_lv.values, total, m->scale, m->frame_id,
                                           m->t_capture_us, now_us);
}
