// SPDX-License-Identifier: Apache-2.0
#include "link_tactile.h"

#include <string.h>

tfg_err_t link_tactile_command(link_srv_t *s, const link_msg_t *m, uint32_t now_us)
{
    const link_srv_ops_t *ops = s->ops;
    if (m->id == LINK_MSG_TACTILE_BASELINE && ops->tactile_baseline != NULL) {
        return ops->tactile_baseline(now_us, m->u.tactile_baseline.n_frames);
    }
    if (m->id == LINK_MSG_TACTILE_REQUEST && ops->tactile_request != NULL) {
        return ops->tactile_request(now_us, m->u.tactile_request.n_frames);
    }
    return TFG_ERR_LINK_UNKNOWN_MSG; // no pads on this build
}

void link_tactile_poll(link_srv_t *s, uint32_t now_us)
{
    static link_msg_t m; // ~280 bytes: off the stack
    if (s->ops->tactile_chunk == NULL) {
        return;
    }
    while (link_txq_room(&s->txq, LINK_CLASS_TELEMETRY) >= 2u) {
        memset(&m, 0, sizeof(m));
        m.id = LINK_MSG_TACTILE_CHUNK;
        if (!s->ops->tactile_chunk(s->tactile_decimation, &m.u.tactile_chunk)) {
            return;
        }
        s->st.tlm_offered++;
        (void)link_txq_send_msg(&s->txq, &m, now_us);
    }
}
