// SPDX-License-Identifier: Apache-2.0
// A fake grip that records what reaches it, and the host end of the link (link_srv_fakes.h).
#include "link_srv_fakes.h"

#include <string.h>

lsf_grip_t lsf;

void lsf_reset(void)
{
    memset(&lsf, 0, sizeof(lsf));
    lsf.state = LINK_GRASP_STATE_IDLE;
    lsf.mode = LINK_MODE_FORCE;
    lsf.ceiling_mN = LINK_SRV_HARD_CEILING_mN;
    lsf.rc = TFG_OK;
    lsf.calib_rc = TFG_OK;
    lsf.baseline_rc = TFG_OK;
    lsf.last_thermal_mode = -1;
    lsf.decimation = 0xFFFFu;
}

static tfg_err_t f_grasp(uint32_t t, int32_t f, int32_t c, int32_t v, int32_t w)
{
    (void)t;
    lsf.n_grasp++;
    lsf.last_force = f;
    lsf.last_ceiling = c;
    lsf.last_speed = v;
    lsf.last_hint = w;
    return lsf.rc;
}

static tfg_err_t f_set_force(uint32_t t, int32_t f)
{
    (void)t;
    lsf.n_set_force++;
    lsf.last_force = f;
    return lsf.rc;
}

static tfg_err_t f_release(uint32_t t, int32_t w, int32_t v)
{
    (void)t;
    (void)w;
    (void)v;
    lsf.n_release++;
    return lsf.rc;
}

static tfg_err_t f_stop(uint32_t t, uint8_t mode)
{
    (void)t;
    (void)mode;
    lsf.n_stop++;
    return lsf.rc;
}

static void f_alive(uint32_t t)
{
    (void)t;
    lsf.n_alive++;
}

static uint8_t f_state(void)
{
    return lsf.state;
}

static void f_sample(link_state_t *out)
{
    out->grasp_state = lsf.state;
    out->mode = lsf.mode;
    out->fault_flags = lsf.faults;
    out->ceiling_mN = lsf.ceiling_mN;
    out->est_force_mN = 1234;
}

static bool f_pop_event(link_event_t *out)
{
    if (lsf.events_left <= 0) {
        return false;
    }
    lsf.events_left--;
    memset(out, 0, sizeof(*out));
    out->kind = LINK_EVENT_KIND_GRASP_STATE;
    return true;
}

static void f_identify(link_hello_reply_t *out)
{
    out->fw_version_major = 7;
    out->calib_id = 99;
}

static tfg_err_t f_move_to(uint32_t t, int32_t w, int32_t v, int32_t c)
{
    (void)t;
    (void)v;
    lsf.n_move++;
    lsf.last_width = w;
    lsf.last_move_ceiling = c;
    return TFG_OK;
}

static uint16_t f_calib_get(uint8_t *out, uint32_t *id)
{
    memcpy(out, lsf.calib_store, lsf.calib_len);
    *id = lsf.calib_stored_id;
    return lsf.calib_len;
}

static tfg_err_t f_calib_put(uint32_t t, const uint8_t *rec, uint16_t n, uint32_t id)
{
    (void)t;
    lsf.n_calib_put++;
    if (lsf.calib_rc != TFG_OK) {
        return lsf.calib_rc;
    }
    memcpy(lsf.calib_store, rec, n);
    lsf.calib_len = n;
    lsf.calib_stored_id = id;
    return TFG_OK;
}

static tfg_err_t f_reboot(uint32_t t, bool boot)
{
    (void)t;
    lsf.n_reboot += !boot;
    lsf.n_boot += boot;
    return TFG_OK;
}

static tfg_err_t f_baseline(uint32_t t, uint8_t n)
{
    (void)t;
    lsf.baseline_n = n;
    return lsf.baseline_rc;
}

static tfg_err_t f_request(uint32_t t, uint8_t n)
{
    (void)t;
    lsf.requested = n;
    return TFG_OK;
}

// Chunks of an 8x16 half frame whose first count marks them as the fake's.
static bool f_chunk(uint16_t decimation, link_tactile_chunk_t *out)
{
    lsf.decimation = decimation;
    if (lsf.chunks_left == 0u) {
        return false;
    }
    lsf.chunks_left--;
    memset(out, 0, sizeof(*out));
    out->n_rows = 8u;
    out->n_cols = 16u;
    out->n_chunks = 4u;
    out->n_counts = 128u;
    out->counts[0] = 777u;
    return true;
}

static tfg_err_t f_calib_drive(uint32_t t, const int16_t pwm[2])
{
    (void)t;
    lsf.n_calib_drive++;
    lsf.last_pwm[0] = pwm[0];
    lsf.last_pwm[1] = pwm[1];
    return pwm[0] > 232 ? TFG_ERR_LIMIT_PWM : TFG_OK; // a clamp: driven, and said so
}

static tfg_err_t f_set_thermal_mode(uint32_t t, uint8_t mode)
{
    (void)t;
    lsf.last_thermal_mode = mode;
    return TFG_OK;
}

static tfg_err_t f_set_leader_spring(uint32_t t, const link_set_leader_spring_t *spring)
{
    (void)t;
    lsf.n_leader_spring++;
    lsf.last_spring = *spring;
    // A clamp of the grip's own: taken, and said so.
    return spring->stiffness_mN_per_mm > 3000u ? TFG_ERR_LIMIT_FORCE : TFG_OK;
}

const link_srv_ops_t lsf_ops = {
    .grasp = f_grasp,
    .set_force = f_set_force,
    .release = f_release,
    .stop = f_stop,
    .host_alive = f_alive,
    .grasp_state = f_state,
    .sample = f_sample,
    .pop_event = f_pop_event,
    .identify = f_identify,
    .move_to = f_move_to,
    .calib_get = f_calib_get,
    .calib_put = f_calib_put,
    .reboot = f_reboot,
    .tactile_baseline = f_baseline,
    .tactile_request = f_request,
    .tactile_chunk = f_chunk,
    .calib_drive = f_calib_drive,
    .set_thermal_mode = f_set_thermal_mode,
    .set_leader_spring = f_set_leader_spring,
};

const link_srv_ops_t lsf_basic_ops = {
    .grasp = f_grasp,
    .set_force = f_set_force,
    .release = f_release,
    .stop = f_stop,
    .grasp_state = f_state,
    .sample = f_sample,
};

size_t lsf_frame(uint8_t id, uint16_t seq, uint8_t flags, uint32_t t_us, const uint8_t *payload,
                 size_t n, uint8_t *out)
{
    link_hdr_t h = {LINK_PROTO_VERSION, id, flags, seq, t_us};
    return link_frame_encode(&h, payload, n, out, LINK_FRAME_MAX_WIRE);
}

bool lsf_send_msg(link_srv_t *s, const link_msg_t *m, uint16_t seq, uint32_t now_us)
{
    uint8_t payload[LINK_MAX_PAYLOAD];
    uint8_t wire[LINK_FRAME_MAX_WIRE];
    size_t n = 0u;
    if (link_msg_encode(m, payload, sizeof(payload), &n) != TFG_OK) {
        return false;
    }
    size_t len = lsf_frame(m->id, seq, seq == 0u ? LINK_FLAG_SYNC : 0u, 0u, payload, n, wire);
    return len > 0u && link_srv_rx(s, wire, len, now_us) == len;
}

int lsf_drain(link_srv_t *s, link_decoder_t *dec, size_t piece, lsf_on_frame_t on_frame, void *ctx)
{
    uint8_t buf[LINK_FRAME_MAX_WIRE];
    size_t cap = piece < sizeof(buf) ? piece : sizeof(buf);
    int frames = 0;
    bool broken = false;
    size_t n;
    while ((n = link_srv_pull(s, buf, cap)) > 0u) {
        for (size_t i = 0u; i < n; i++) {
            static link_frame_t f; // a full frame: off the stack
            tfg_err_t err = TFG_OK;
            link_dec_result_t r = link_decoder_push(dec, buf[i], &f, &err);
            if (r == LINK_DEC_ERROR) {
                broken = true;
            } else if (r == LINK_DEC_FRAME) {
                frames++;
                on_frame(&f, ctx);
            }
        }
    }
    return broken ? -1 : frames;
}
