// SPDX-License-Identifier: Apache-2.0
#include "link_srv.h"

#include <string.h>

#include "link_srv_int.h"
#include "link_tactile.h"
#include "link_visual.h"

static bool time_reached(uint32_t now_us, uint32_t t_us)
{
    return (int32_t)(now_us - t_us) >= 0;
}

void link_srv_init(link_srv_t *s, const link_srv_ops_t *ops)
{
    memset(s, 0, sizeof(*s));
    s->ops = ops;
    link_decoder_init(&s->dec, LINK_DIR_TO_DEVICE);
    link_seq_init(&s->seq);
    link_txq_init(&s->txq, 0u);
    s->state_decimation = LINK_SRV_STATE_DECIMATION;
}

// Queue a reply and keep it: a retransmitted command gets these same bytes.
static void reply_msg(link_srv_t *s, const link_msg_t *m, uint16_t cmd_seq, uint32_t now_us)
{
    size_t n = 0u;
    if (link_msg_encode(m, s->reply, sizeof(s->reply), &n) != TFG_OK) {
        return; // our own message breaks the schema: a bug the codec tests catch
    }
    s->have_reply = true;
    s->reply_seq = cmd_seq;
    s->reply_id = m->id;
    s->reply_n = (uint16_t)n;
    (void)link_txq_send(&s->txq, s->reply_id, s->reply, s->reply_n, now_us);
}

static void ack(link_srv_t *s, uint8_t cmd_id, uint16_t cmd_seq, tfg_err_t err, int32_t detail,
                uint32_t now_us)
{
    link_msg_t m;
    memset(&m, 0, sizeof(m));
    m.id = LINK_MSG_ACK;
    m.u.ack.cmd_id = cmd_id;
    m.u.ack.cmd_seq = cmd_seq;
    m.u.ack.err = (uint16_t)err;
    m.u.ack.detail = detail;
    reply_msg(s, &m, cmd_seq, now_us);
}

static bool is_limit(tfg_err_t rc)
{
    return rc >= TFG_ERR_LIMIT_FORCE && rc <= TFG_ERR_LIMIT_PWM;
}

// The grip's answer: applied (maybe clamped: ack OK, detail = the clamp's code) or refused.
static void ack_result(link_srv_t *s, uint8_t id, uint16_t seq, tfg_err_t rc, uint32_t now_us)
{
    if (rc == TFG_OK || is_limit(rc)) {
        s->st.commands++;
        s->last_cmd_seq = seq;
        ack(s, id, seq, TFG_OK, (int32_t)rc, now_us);
    } else {
        s->st.refused++;
        // A command of another mode is refused naming the mode the gripper is in.
        int32_t detail = 0;
        if (rc == TFG_ERR_GRASP_MODE) {
            link_state_t st;
            memset(&st, 0, sizeof(st));
            s->ops->sample(&st);
            detail = st.mode;
        }
        ack(s, id, seq, rc, detail, now_us);
    }
}

static void refuse(link_srv_t *s, uint8_t id, uint16_t seq, tfg_err_t err, int32_t detail,
                   uint32_t now_us)
{
    s->st.refused++;
    ack(s, id, seq, err, detail, now_us);
}

static void on_hello(link_srv_t *s, uint16_t seq, uint32_t now_us)
{
    link_msg_t m;
    memset(&m, 0, sizeof(m));
    m.id = LINK_MSG_HELLO_REPLY;
    if (s->ops->identify) {
        s->ops->identify(&m.u.hello_reply);
    }
    m.u.hello_reply.proto_version = LINK_PROTO_VERSION;
    m.u.hello_reply.schema_hash = LINK_SCHEMA_HASH;
    m.u.hello_reply.max_payload = LINK_MAX_PAYLOAD;
    // Not kept as "the" reply: a repeated hello is answered afresh (on_frame), and the answer
    // to the last command stays for a host that re-sends that command after reconnecting.
    (void)seq;
    uint8_t buf[LINK_MAX_PAYLOAD];
    size_t n = 0u;
    if (link_msg_encode(&m, buf, sizeof(buf), &n) == TFG_OK) {
        (void)link_txq_send(&s->txq, m.id, buf, n, now_us);
    }
}

// Force limits are checked here as well as in the grip: a request beyond them is refused,
// never clamped and obeyed, so the host learns its number was wrong.
static tfg_err_t check_force(int32_t force_mN, int32_t ceiling_mN, int32_t *detail)
{
    if (force_mN > ceiling_mN) {
        *detail = ceiling_mN;
        return TFG_ERR_LIMIT_FORCE;
    }
    if (force_mN < LINK_SRV_FORCE_MIN_mN) {
        *detail = LINK_SRV_FORCE_MIN_mN;
        return TFG_ERR_LIMIT_FORCE_FLOOR;
    }
    return TFG_OK;
}

static void on_grasp(link_srv_t *s, const link_grasp_t *g, uint16_t seq, uint32_t now_us)
{
    int32_t ceiling = g->ceiling_mN == 0 ? LINK_SRV_HARD_CEILING_mN : g->ceiling_mN;
    int32_t detail = 0;
    if (ceiling > LINK_SRV_HARD_CEILING_mN) {
        refuse(s, LINK_MSG_GRASP, seq, TFG_ERR_LIMIT_FORCE, LINK_SRV_HARD_CEILING_mN, now_us);
        return;
    }
    tfg_err_t err = check_force(g->force_mN, ceiling, &detail);
    if (err != TFG_OK) {
        refuse(s, LINK_MSG_GRASP, seq, err, detail, now_us);
        return;
    }
    tfg_err_t rc = s->ops->grasp(now_us, g->force_mN, ceiling, (int32_t)g->speed_mm_s * 1000,
                                 (int32_t)g->width_hint_um);
    ack_result(s, LINK_MSG_GRASP, seq, rc, now_us);
}

static void on_set_force(link_srv_t *s, int32_t force_mN, uint16_t seq, uint32_t now_us)
{
    link_state_t st;
    memset(&st, 0, sizeof(st));
    s->ops->sample(&st);
    int32_t ceiling = LINK_SRV_HARD_CEILING_mN;
    if (st.ceiling_mN > 0 && st.ceiling_mN < ceiling) {
        ceiling = st.ceiling_mN;
    }
    int32_t detail = 0;
    tfg_err_t err = check_force(force_mN, ceiling, &detail);
    if (err != TFG_OK) {
        refuse(s, LINK_MSG_SET_FORCE, seq, err, detail, now_us);
        return;
    }
    ack_result(s, LINK_MSG_SET_FORCE, seq, s->ops->set_force(now_us, force_mN), now_us);
}

static void on_set_mode(link_srv_t *s, uint8_t mode, uint16_t seq, uint32_t now_us)
{
    if (s->ops->grasp_state() != LINK_GRASP_STATE_IDLE) {
        refuse(s, LINK_MSG_SET_MODE, seq, TFG_ERR_GRASP_STATE, s->ops->grasp_state(), now_us);
    } else if (s->ops->set_mode != NULL) {
        tfg_err_t rc = s->ops->set_mode(now_us, mode);
        if (rc != TFG_OK) {
            refuse(s, LINK_MSG_SET_MODE, seq, rc, mode, now_us); // detail: the mode refused
        } else {
            ack_result(s, LINK_MSG_SET_MODE, seq, TFG_OK, now_us);
        }
    } else if (mode != LINK_MODE_FORCE) {
        // Without a set_mode op only force mode exists; detail names the mode refused.
        refuse(s, LINK_MSG_SET_MODE, seq, TFG_ERR_GRASP_ARG, mode, now_us);
    } else {
        ack_result(s, LINK_MSG_SET_MODE, seq, TFG_OK, now_us);
    }
}

static void on_telemetry_config(link_srv_t *s, const link_telemetry_config_t *c, uint16_t seq,
                                uint32_t now_us)
{
    s->state_decimation = c->state_decimation;
    s->tactile_decimation = c->tactile_decimation;
    s->status_period_ms = c->link_status_period_ms;
    s->next_status_us = now_us + (uint32_t)c->link_status_period_ms * 1000u;
    ack_result(s, LINK_MSG_TELEMETRY_CONFIG, seq, TFG_OK, now_us);
}

static void dispatch(link_srv_t *s, const link_msg_t *m, uint16_t seq, uint32_t now_us)
{
    switch (m->id) {
    case LINK_MSG_HELLO:
        on_hello(s, seq, now_us);
        break;
    case LINK_MSG_OPEN:
        ack_result(s, m->id, seq,
                   s->ops->release(now_us, (int32_t)m->u.open.width_um,
                                   (int32_t)m->u.open.speed_mm_s * 1000),
                   now_us);
        break;
    case LINK_MSG_GRASP:
        on_grasp(s, &m->u.grasp, seq, now_us);
        break;
    case LINK_MSG_SET_FORCE:
        on_set_force(s, m->u.set_force.force_mN, seq, now_us);
        break;
    case LINK_MSG_STOP:
        ack_result(s, m->id, seq, s->ops->stop(now_us, m->u.stop.stop_mode), now_us);
        break;
    case LINK_MSG_SET_MODE:
        on_set_mode(s, m->u.set_mode.mode, seq, now_us);
        break;
    case LINK_MSG_TELEMETRY_CONFIG:
        on_telemetry_config(s, &m->u.telemetry_config, seq, now_us);
        break;
    case LINK_MSG_PING: {
        link_msg_t r;
        memset(&r, 0, sizeof(r));
        r.id = LINK_MSG_PONG;
        r.u.pong.nonce = m->u.ping.nonce;
        r.u.pong.rx_t_us = now_us;
        reply_msg(s, &r, seq, now_us);
        break;
    }
    case LINK_MSG_MOVE_TO:
        link_srv_on_move_to(s, &m->u.move_to, seq, now_us);
        break;
    case LINK_MSG_CALIB_GET:
        link_srv_on_calib_get(s, m->u.calib_get.offset, seq, now_us);
        break;
    case LINK_MSG_CALIB_PUT:
        link_srv_on_calib_put(s, &m->u.calib_put, seq, now_us);
        break;
    case LINK_MSG_CALIB_COMMIT:
        link_srv_on_calib_commit(s, &m->u.calib_commit, seq, now_us);
        break;
    case LINK_MSG_REBOOT:
    case LINK_MSG_BOOTLOADER:
        link_srv_on_reboot(s, m->id, seq, now_us);
        break;
    case LINK_MSG_TACTILE_BASELINE:
    case LINK_MSG_TACTILE_REQUEST:
        ack_result(s, m->id, seq, link_tactile_command(s, m, now_us), now_us);
        break;
    case LINK_MSG_CLEAR_FAULTS:
        link_srv_on_clear_faults(s, m->u.clear_faults.fault_mask, seq, now_us);
        break;
    case LINK_MSG_CALIB_DRIVE:
    case LINK_MSG_SET_THERMAL_MODE:
    case LINK_MSG_SET_LEADER_SPRING:
        link_srv_on_calib_cmd(s, m, seq, now_us);
        break;
    case LINK_MSG_VISUAL_TOKENS:
        ack_result(s, m->id, seq, link_visual_on_chunk(&m->u.visual_tokens, now_us), now_us);
        break;
    default:
        // In the schema but not implemented by this firmware yet: refused, detail = 1.
        refuse(s, m->id, seq, TFG_ERR_LINK_UNKNOWN_MSG, 1, now_us);
        break;
    }
}

void link_srv_reply(link_srv_t *s, const link_msg_t *m, uint16_t cmd_seq, uint32_t now_us)
{
    reply_msg(s, m, cmd_seq, now_us);
}

void link_srv_refuse(link_srv_t *s, uint8_t id, uint16_t seq, tfg_err_t err, int32_t detail,
                     uint32_t now_us)
{
    refuse(s, id, seq, err, detail, now_us);
}

void link_srv_done(link_srv_t *s, uint8_t id, uint16_t seq, tfg_err_t rc, int32_t detail,
                   uint32_t now_us)
{
    if (rc == TFG_OK && detail != 0) {
        s->st.commands++;
        s->last_cmd_seq = seq;
        ack(s, id, seq, TFG_OK, detail, now_us);
    } else {
        ack_result(s, id, seq, rc, now_us);
    }
}

static void on_frame(link_srv_t *s, const link_frame_t *f, uint32_t now_us)
{
    static link_msg_t m; // big (tactile/calib unions): keep it off the stack
    uint16_t seq = f->hdr.seq;
    link_seq_verdict_t v = link_seq_check(&s->seq, seq, f->hdr.flags);
    if (s->ops->host_alive) {
        s->ops->host_alive(now_us);
    }
    if (v == LINK_SEQ_DUP) {
        s->st.dup++;
        if (f->hdr.msg_id == LINK_MSG_HELLO) {
            on_hello(s, seq, now_us); // idempotent: a lost hello_reply is simply made again
        } else if (s->have_reply && s->reply_seq == seq) {
            (void)link_txq_send(&s->txq, s->reply_id, s->reply, s->reply_n, now_us);
        } else {
            ack(s, f->hdr.msg_id, seq, TFG_ERR_LINK_DUPLICATE, 0, now_us);
        }
        return;
    }
    if (v == LINK_SEQ_STALE) {
        refuse(s, f->hdr.msg_id, seq, TFG_ERR_LINK_STALE, 0, now_us);
        return;
    }
    tfg_err_t err = link_msg_decode(&m, f->hdr.msg_id, f->payload, f->n_payload);
    if (err != TFG_OK) {
        refuse(s, f->hdr.msg_id, seq, err, 0, now_us);
        return;
    }
    dispatch(s, &m, seq, now_us);
}

size_t link_srv_rx(link_srv_t *s, const uint8_t *bytes, size_t n, uint32_t now_us)
{
    size_t i = 0u;
    while (i < n) {
        // One frame makes at most one reply: with a slot free it can always be answered.
        if (link_txq_room(&s->txq, LINK_CLASS_REPLY) == 0u) {
            s->st.rx_held++;
            break;
        }
        link_frame_t f;
        tfg_err_t err = TFG_OK;
        link_dec_result_t r = link_decoder_push(&s->dec, bytes[i], &f, &err);
        i++;
        if (r == LINK_DEC_FRAME) {
            on_frame(s, &f, now_us);
        }
    }
    return i;
}

static void send_state(link_srv_t *s, uint32_t now_us)
{
    link_msg_t m;
    memset(&m, 0, sizeof(m));
    m.id = LINK_MSG_STATE;
    s->ops->sample(&m.u.state);
    m.u.state.last_cmd_seq = s->last_cmd_seq;
    m.u.state.tlm_dropped = (uint16_t)s->txq.st.tlm_dropped;
    s->st.tlm_offered++;
    (void)link_txq_send_msg(&s->txq, &m, now_us); // full: dropped and counted by the queue
}

static void send_status(link_srv_t *s, uint32_t now_us)
{
    link_msg_t m;
    memset(&m, 0, sizeof(m));
    m.id = LINK_MSG_LINK_STATUS;
    link_link_status_t *ls = &m.u.link_status;
    ls->rx_frames = s->dec.st.frames;
    ls->rx_err_cobs = s->dec.st.err_cobs;
    ls->rx_err_crc = s->dec.st.err_crc;
    ls->rx_err_too_long = s->dec.st.err_too_long;
    ls->rx_err_too_short = s->dec.st.err_too_short;
    ls->rx_err_version = s->dec.st.err_version;
    ls->rx_err_unknown = s->dec.st.err_unknown;
    ls->rx_err_length = s->dec.st.err_length;
    ls->rx_lost = s->seq.st.lost;
    ls->rx_dup = s->seq.st.dup;
    ls->tx_frames = s->txq.st.frames_sent;
    ls->tx_tlm_dropped = s->txq.st.tlm_dropped;
    ls->tx_prio_refused = s->txq.st.prio_refused;
    s->st.tlm_offered++;
    (void)link_txq_send_msg(&s->txq, &m, now_us);
}

void link_srv_poll(link_srv_t *s, uint32_t ticks, uint32_t now_us)
{
    if (!s->ticked) {
        s->ticked = true;
        s->last_tick = ticks;
    } else if (ticks != s->last_tick) {
        uint32_t d = s->state_decimation;
        bool due = d != 0u && ticks / d != s->last_tick / d;
        s->last_tick = ticks;
        if (due) {
            send_state(s, now_us);
        }
    }
    // Events share the reply queue: keep one slot free so a command can always be answered.
    link_event_t ev;
    while (s->ops->pop_event && link_txq_room(&s->txq, LINK_CLASS_EVENT) >= 2u &&
           s->ops->pop_event(&ev)) {
        link_msg_t m;
        memset(&m, 0, sizeof(m));
        m.id = LINK_MSG_EVENT;
        m.u.event = ev;
        (void)link_txq_send_msg(&s->txq, &m, now_us);
    }
    if (s->status_period_ms != 0u && time_reached(now_us, s->next_status_us)) {
        send_status(s, now_us);
        s->next_status_us = now_us + (uint32_t)s->status_period_ms * 1000u;
    }
    link_tactile_poll(s, now_us); // after state and status: chunks take what room is left
}

size_t link_srv_pull(link_srv_t *s, uint8_t *dst, size_t cap)
{
    return link_txq_pull(&s->txq, dst, cap);
}

bool link_srv_tx_pending(const link_srv_t *s)
{
    return !link_txq_idle(&s->txq);
}

uint32_t link_srv_next_due_us(const link_srv_t *s, uint32_t now_us)
{
    if (s->status_period_ms == 0u) {
        return now_us + 1000000u;
    }
    return s->next_status_us;
}
