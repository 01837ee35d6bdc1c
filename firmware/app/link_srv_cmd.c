// SPDX-License-Identifier: Apache-2.0
// Link server handlers beyond the grasp basics. Every field the host sends
// is checked before anything acts on it: the decoder has checked the schema
// ranges, these check what depends on state (staged bytes, the ceiling).
#include <string.h>

#include "link/link_crc32.h"
#include "link_srv_int.h"

_Static_assert(LINK_SRV_CALIB_MAX_BYTES <= 0xFFFFu, "blob lengths travel as u16");

void link_srv_on_move_to(link_srv_t *s, const link_move_to_t *m, uint16_t seq, uint32_t now_us)
{
    int32_t ceiling = m->ceiling_mN == 0 ? LINK_SRV_HARD_CEILING_mN : m->ceiling_mN;
    if (ceiling > LINK_SRV_HARD_CEILING_mN) {
        link_srv_refuse(s, LINK_MSG_MOVE_TO, seq, TFG_ERR_LIMIT_FORCE, LINK_SRV_HARD_CEILING_mN,
                        now_us);
        return;
    }
    link_state_t st;
    memset(&st, 0, sizeof(st));
    s->ops->sample(&st);
    if (s->ops->move_to == NULL || st.mode != LINK_MODE_POSITION) {
        // detail = the mode the unit is in, so the host can say "switch to POSITION first".
        link_srv_refuse(s, LINK_MSG_MOVE_TO, seq, TFG_ERR_GRASP_MODE, st.mode, now_us);
        return;
    }
    tfg_err_t rc =
        s->ops->move_to(now_us, (int32_t)m->width_um, (int32_t)m->speed_mm_s * 1000, ceiling);
    link_srv_done(s, LINK_MSG_MOVE_TO, seq, rc, 0, now_us);
}

void link_srv_on_calib_get(link_srv_t *s, uint16_t offset, uint16_t seq, uint32_t now_us)
{
    if (s->ops->calib_get == NULL) {
        link_srv_refuse(s, LINK_MSG_CALIB_GET, seq, TFG_ERR_LINK_UNSUPPORTED, 0, now_us);
        return;
    }
    uint32_t calib_id = 0u;
    uint16_t n = s->ops->calib_get(s->calib_rd, &calib_id);
    if (n > LINK_SRV_CALIB_MAX_BYTES) {
        n = LINK_SRV_CALIB_MAX_BYTES; // a record longer than the buffer would be a build bug
    }
    static link_msg_t r; // ~270 bytes: off the stack
    memset(&r, 0, sizeof(r));
    r.id = LINK_MSG_CALIB_CHUNK;
    link_calib_chunk_t *c = &r.u.calib_chunk;
    c->calib_id = calib_id;
    c->total_len = n;
    c->offset = offset;
    c->blob_crc32 = link_crc32(0u, s->calib_rd, n);
    if (offset < n) {
        uint16_t left = (uint16_t)(n - offset);
        c->n_data = left < LINK_CALIB_CHUNK_DATA_MAX ? left : (uint16_t)LINK_CALIB_CHUNK_DATA_MAX;
        memcpy(c->data, &s->calib_rd[offset], c->n_data);
    }
    s->st.commands++;
    s->last_cmd_seq = seq;
    link_srv_reply(s, &r, seq, now_us);
}

void link_srv_on_calib_put(link_srv_t *s, const link_calib_put_t *m, uint16_t seq, uint32_t now_us)
{
    if (s->ops->calib_put == NULL) {
        link_srv_refuse(s, LINK_MSG_CALIB_PUT, seq, TFG_ERR_LINK_UNSUPPORTED, 0, now_us);
        return;
    }
    if (m->total_len > LINK_SRV_CALIB_MAX_BYTES) {
        link_srv_refuse(s, LINK_MSG_CALIB_PUT, seq, TFG_ERR_CAL_STAGE_LENGTH,
                        (int32_t)LINK_SRV_CALIB_MAX_BYTES, now_us);
        return;
    }
    if ((uint32_t)m->offset + m->n_data > m->total_len) {
        link_srv_refuse(s, LINK_MSG_CALIB_PUT, seq, TFG_ERR_LINK_FIELD_RANGE, m->total_len, now_us);
        return;
    }
    if (m->offset == 0u) {
        s->stage_total = m->total_len; // offset 0 starts a new blob, whatever was staged
        s->stage_n = 0u;
    } else if (s->stage_total != m->total_len || m->offset != s->stage_n) {
        // In order only: detail = the offset expected next (0: start again).
        link_srv_refuse(s, LINK_MSG_CALIB_PUT, seq, TFG_ERR_CAL_STAGE_LENGTH,
                        s->stage_total == m->total_len ? s->stage_n : 0, now_us);
        return;
    }
    memcpy(&s->stage[s->stage_n], m->data, m->n_data);
    s->stage_n = (uint16_t)(s->stage_n + m->n_data);
    link_srv_done(s, LINK_MSG_CALIB_PUT, seq, TFG_OK, s->stage_n, now_us);
}

void link_srv_on_calib_commit(link_srv_t *s, const link_calib_commit_t *m, uint16_t seq,
                              uint32_t now_us)
{
    if (s->ops->calib_put == NULL) {
        link_srv_refuse(s, LINK_MSG_CALIB_COMMIT, seq, TFG_ERR_LINK_UNSUPPORTED, 0, now_us);
        return;
    }
    uint16_t staged = s->stage_total == m->total_len ? s->stage_n : 0u;
    s->stage_total = 0u; // one commit per staging, whatever its outcome
    s->stage_n = 0u;
    if (staged != m->total_len) {
        link_srv_refuse(s, LINK_MSG_CALIB_COMMIT, seq, TFG_ERR_CAL_STAGE_LENGTH, staged, now_us);
        return;
    }
    uint32_t crc = link_crc32(0u, s->stage, staged);
    if (crc != m->blob_crc32) {
        link_srv_refuse(s, LINK_MSG_CALIB_COMMIT, seq, TFG_ERR_CAL_STAGE_CRC, (int32_t)crc, now_us);
        return;
    }
    tfg_err_t rc = s->ops->calib_put(now_us, s->stage, staged, m->calib_id);
    if (rc != TFG_OK) {
        link_srv_refuse(s, LINK_MSG_CALIB_COMMIT, seq, rc, 0, now_us);
        return;
    }
    link_srv_done(s, LINK_MSG_CALIB_COMMIT, seq, TFG_OK, 0, now_us);
}

void link_srv_on_reboot(link_srv_t *s, uint8_t id, uint16_t seq, uint32_t now_us)
{
    tfg_err_t rc = TFG_ERR_LINK_UNSUPPORTED;
    if (s->ops->reboot != NULL) {
        rc = s->ops->reboot(now_us, id == LINK_MSG_BOOTLOADER);
    }
    if (rc != TFG_OK) {
        link_srv_refuse(s, id, seq, rc, 0, now_us);
        return;
    }
    link_srv_done(s, id, seq, TFG_OK, 0, now_us);
}

void link_srv_on_clear_faults(link_srv_t *s, uint32_t mask, uint16_t seq, uint32_t now_us)
{
    uint32_t still = 0u;
    tfg_err_t rc = TFG_OK;
    if (s->ops->clear_faults != NULL) {
        rc = s->ops->clear_faults(now_us, mask, &still);
    } else {
        link_state_t st;
        memset(&st, 0, sizeof(st));
        s->ops->sample(&st);
        still = st.fault_flags;
    }
    still &= mask;
    if (rc == TFG_OK && still != 0u) {
        rc = TFG_ERR_GRIP_FAULT_ACTIVE;
    }
    if (rc != TFG_OK) {
        link_srv_refuse(s, LINK_MSG_CLEAR_FAULTS, seq, rc, (int32_t)still, now_us);
        return;
    }
    link_srv_done(s, LINK_MSG_CLEAR_FAULTS, seq, TFG_OK, 0, now_us);
}

void link_srv_on_calib_cmd(link_srv_t *s, const link_msg_t *m, uint16_t seq, uint32_t now_us)
{
    tfg_err_t rc = TFG_ERR_LINK_UNSUPPORTED;
    if (m->id == LINK_MSG_CALIB_DRIVE && s->ops->calib_drive != NULL) {
        rc = s->ops->calib_drive(now_us, m->u.calib_drive.pwm);
    } else if (m->id == LINK_MSG_SET_THERMAL_MODE && s->ops->set_thermal_mode != NULL) {
        rc = s->ops->set_thermal_mode(now_us, m->u.set_thermal_mode.thermal_mode);
    } else if (m->id == LINK_MSG_SET_LEADER_SPRING && s->ops->set_leader_spring != NULL) {
        rc = s->ops->set_leader_spring(now_us, &m->u.set_leader_spring);
    }
    // A clamp (LIMIT_*) still drives: link_srv_done acks it as executed with the code.
    link_srv_done(s, m->id, seq, rc, 0, now_us);
}
