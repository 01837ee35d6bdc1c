// SPDX-License-Identifier: Apache-2.0
#include "link_app.h"

#include <string.h>

#include "bus_app.h"
#include "force_net_app.h"
#include "grip_app.h"
#include "hal_link.h"
#include "hal_sys.h"
#include "link_model.h"
#include "tactile_link.h"
#include "tfg_version.h"

_Static_assert(FORCE_CALIB_REC_BYTES <= LINK_SRV_CALIB_MAX_BYTES, "record fits the link buffer");
_Static_assert(HAL_SYS_UID_BYTES == LINK_HELLO_REPLY_UNIT_SERIAL_COUNT, "serial is the MCU UID");
// The grasp states travel as they are: the schema's enum and the state machine's must agree.
#define LINK_APP_SAME(name)                                                                        \
    _Static_assert((int)GRASP_##name == (int)LINK_GRASP_STATE_##name,                              \
                   "grasp state " #name ": grasp_sm.h vs schema");
LINK_APP_SAME(IDLE)
LINK_APP_SAME(OPENING)
LINK_APP_SAME(CLOSING)
LINK_APP_SAME(CONTACT)
LINK_APP_SAME(HOLDING)
LINK_APP_SAME(SLIP)
LINK_APP_SAME(PART_LOST)
LINK_APP_SAME(NO_PART)
LINK_APP_SAME(RELEASING)
LINK_APP_SAME(FAULT)
LINK_APP_SAME(CALIBRATING)
_Static_assert((int)LINK_GRASP_STATE_COUNT == (int)GRASP_CALIBRATING + 1,
               "the schema has extra grasp states");
_Static_assert((int)GRIP_MODE_FORCE == (int)LINK_MODE_FORCE &&
                   (int)GRIP_MODE_POSITION == (int)LINK_MODE_POSITION &&
                   (int)GRIP_MODE_TELEOP_LEADER == (int)LINK_MODE_TELEOP_LEADER,
               "grip modes are the link's mode values");
_Static_assert(LINK_CALIB_DRIVE_PWM_COUNT == FORCE_N_FINGERS, "one calib_drive PWM per finger");
_Static_assert(LINK_THERMAL_MODE_MODEL == (int)FORCE_THERMAL_MODEL &&
                   LINK_THERMAL_MODE_SENSOR == (int)FORCE_THERMAL_SENSOR &&
                   LINK_THERMAL_MODE_NONE == (int)FORCE_THERMAL_NONE,
               "the schema's thermal modes are the firmware's");

#define RX_CHUNK 64u  // bytes read from hal_link per call
#define TX_CHUNK 128u // bytes pulled from the queue per write

typedef struct {
    link_srv_t srv;
    uint8_t rx[RX_CHUNK];
    uint16_t rx_n;   // bytes in rx
    uint16_t rx_off; // bytes of rx already consumed
    uint8_t tx[TX_CHUNK];
    uint16_t tx_n;   // bytes in tx
    uint16_t tx_off; // bytes of tx already written
    bool tx_blocked; // the last write was refused in part
    uint32_t control_period_us;
    uint8_t restart;     // hal_sys_restart_t asked for by the host; 0 = none
    uint32_t restart_us; // when it was asked for (us)
    uint32_t up_last_us; // uptime: firmware time of the last step (us)
    uint32_t up_rem_us;  // uptime below one ms (us)
    uint32_t up_ms;      // uptime (ms), reported in hello so a host can tell a restart
} link_app_t;

static link_app_t link_g;

static tfg_err_t op_grasp(uint32_t now_us, int32_t force_mN, int32_t ceiling_mN, int32_t speed_um_s,
                          int32_t width_hint_um)
{
    return grip_app_grasp(now_us, force_mN, ceiling_mN, speed_um_s, width_hint_um);
}

static tfg_err_t op_set_force(uint32_t now_us, int32_t force_mN)
{
    return grip_app_set_force(now_us, force_mN);
}

static tfg_err_t op_release(uint32_t now_us, int32_t width_um, int32_t speed_um_s)
{
    return grip_app_release(now_us, width_um, speed_um_s);
}

static tfg_err_t op_stop(uint32_t now_us, uint8_t stop_mode)
{
    grip_status_t st;
    grip_app_status(&st);
    if (stop_mode == LINK_STOP_MODE_HOLD && grasp_is_force_state(st.state)) {
        // Hold: keep squeezing, but never harder than now.
        int32_t f = st.force_est_mN < st.target_mN ? st.force_est_mN : st.target_mN;
        return grip_app_set_force(now_us, f < FORCE_MIN_mN ? FORCE_MIN_mN : f);
    }
    return grip_app_stop(now_us);
}

static void op_host_alive(uint32_t now_us)
{
    grip_app_host_alive(now_us);
}

// The grip's states 0..9 are the schema's; CALIBRATING (host-driven PWM) has no schema value.
static uint8_t link_state_of(uint8_t grip_state)
{
    return grip_state < LINK_GRASP_STATE_COUNT ? grip_state : (uint8_t)LINK_GRASP_STATE_IDLE;
}

static uint8_t op_grasp_state(void)
{
    grip_status_t st;
    grip_app_status(&st);
    return link_state_of(st.state);
}

static uint32_t fault_flags(const grip_status_t *st)
{
    uint32_t f = 0u;
    if (st->flags & GRIP_FLAG_HOST_LOST) {
        f |= LINK_FAULT_LINK_TIMEOUT;
    }
    if (bus_app_state() == BUS_APP_FAULT) {
        f |= LINK_FAULT_BUS;
    }
    for (uint8_t i = 0u; i < BUS_APP_N_SERVOS; i++) {
        bus_feedback_t fb;
        if (bus_app_feedback(i, &fb) && fb.valid && fb.hw_error_status != 0u) {
            f |= LINK_FAULT_SERVO_HW_ERROR;
        }
    }
    return f;
}

static void op_sample(link_state_t *out)
{
    grip_status_t st;
    grip_app_status(&st);
    out->grasp_state = link_state_of(st.state);
    // ADAPTIVE is the grip's force mode with the network's adaptation on.
    out->mode = force_net_app_enabled() ? (uint8_t)LINK_MODE_ADAPTIVE : grip_app_mode();
    out->fault_flags = fault_flags(&st);
    out->target_force_mN = st.target_mN;
    out->est_force_mN = st.force_est_mN;
    out->ceiling_mN = st.ceiling_mN;
    out->width_um = st.width_um;
    for (unsigned i = 0u; i < FORCE_N_FINGERS && i < LINK_STATE_GOAL_PWM_COUNT; i++) {
        out->finger_vel_um_s[i] = st.speed_um_s[i];
        out->servo_temp_dC[i] = (int16_t)(st.sensor_C[i] * 10);
        out->goal_pwm[i] = st.pwm[i];
    }
    tactile_link_fill_state(out);
}

static bool op_pop_event(link_event_t *out)
{
    if (tactile_link_pop_event(out)) {
        return true;
    }
    grasp_event_t ev;
    while (grip_app_pop_event(&ev)) {
        memset(out, 0, sizeof(*out));
        out->t_event_us = ev.t_us;
        out->state_from = link_state_of(ev.from);
        out->state_to = link_state_of(ev.to);
        out->code = ev.code;
        out->value = ev.value;
        switch (ev.type) {
        case GRASP_EV_STATE:
            out->kind = LINK_EVENT_KIND_GRASP_STATE;
            return true;
        case GRASP_EV_LIMIT:
            out->kind = LINK_EVENT_KIND_LIMIT;
            return true;
        case GRASP_EV_HOST_TIMEOUT:
            out->kind = LINK_EVENT_KIND_FAULT_SET;
            out->code = TFG_ERR_GRIP_HOST_TIMEOUT;
            out->fault_flags = LINK_FAULT_LINK_TIMEOUT;
            return true;
        case GRASP_EV_MOVE:
            out->kind = LINK_EVENT_KIND_MOVE_DONE;
            return true;
        case GRASP_EV_HOST_BACK:
            out->kind = LINK_EVENT_KIND_FAULT_CLEARED;
            return true;
        default:
            break; // refusals are in the ack already; calibration events are not reported yet
        }
    }
    return false;
}

static uint8_t version_part(const char **p)
{
    unsigned v = 0u;
    while (**p >= '0' && **p <= '9') {
        v = v * 10u + (unsigned)(**p - '0');
        (*p)++;
    }
    if (**p == '.') {
        (*p)++;
    }
    return v > 255u ? 255u : (uint8_t)v;
}

static void op_identify(link_hello_reply_t *out)
{
    const char *p = tfg_fw_version;
    out->fw_version_major = version_part(&p);
    out->fw_version_minor = version_part(&p);
    out->fw_version_patch = version_part(&p);
    hal_sys_unique_id(out->unit_serial);
    grip_status_t st;
    grip_app_status(&st);
    out->calib_id = st.calib_source == GRIP_CALIB_DEFAULT ? 0u : st.calib_id;
    out->model_hash = link_model_hash();
    out->control_period_us = (uint16_t)link_g.control_period_us;
    out->uptime_ms = link_g.up_ms;
    hal_link_kind_t kind = hal_link_kind();
    out->capabilities |= kind == HAL_LINK_USB ? LINK_CAPABILITY_USB : 0u;
    out->capabilities |= kind == HAL_LINK_UART ? LINK_CAPABILITY_UART_LINK : 0u;
    out->capabilities |= out->model_hash != 0u ? LINK_CAPABILITY_FORCE_NET : 0u;
    out->capabilities |= hal_sys_has_bootloader() ? LINK_CAPABILITY_BOOTLOADER : 0u;
    out->capabilities |= tactile_link_capabilities();
}

static uint16_t op_calib_get(uint8_t *out, uint32_t *calib_id)
{
    grip_status_t st;
    grip_app_status(&st);
    *calib_id = st.calib_source == GRIP_CALIB_DEFAULT ? 0u : st.calib_id;
    return (uint16_t)grip_app_calib_get(out);
}

static tfg_err_t op_calib_put(uint32_t now_us, const uint8_t *rec, uint16_t n, uint32_t calib_id)
{
    (void)now_us;
    static force_calib_t c; // ~300 bytes: off the stack
    tfg_err_t e = force_calib_decode(rec, n, &c);
    if (e != TFG_OK) {
        return e;
    }
    if (c.calib_id != calib_id) {
        return TFG_ERR_CAL_STAGE_ID; // the host's record and its commit disagree
    }
    return grip_app_calib_put(rec, n);
}

// ADAPTIVE = force mode + the force network's adaptation (force_net_app); any other mode
// is the grip's and turns adaptation off. The server has checked the grip is IDLE.
static tfg_err_t op_set_mode(uint32_t now_us, uint8_t mode)
{
    if (mode == LINK_MODE_TELEOP_FOLLOWER) {
        return TFG_ERR_LINK_UNSUPPORTED; // reserved: following a leader is not built yet
    }
    if (mode != LINK_MODE_ADAPTIVE) {
        tfg_err_t rc = grip_app_set_mode(now_us, mode);
        if (rc == TFG_OK) {
            (void)force_net_app_enable(false); // disabling is never refused
        }
        return rc;
    }
    // Refused, nothing changes: no network in this build, or it failed its boot check.
    tfg_err_t rc = force_net_app_enable(true);
    if (rc == TFG_OK) {
        rc = grip_app_set_mode(now_us, GRIP_MODE_FORCE);
        if (rc != TFG_OK) {
            (void)force_net_app_enable(false);
        }
    }
    return rc;
}

// Calibration drive: only in plain force mode (not position, not ADAPTIVE, where something
// else owns the PWM); the grasp machine checks ready and IDLE/CALIBRATING itself.
static tfg_err_t op_calib_drive(uint32_t now_us, const int16_t pwm[2])
{
    if (grip_app_mode() != GRIP_MODE_FORCE || force_net_app_enabled()) {
        return TFG_ERR_GRASP_MODE;
    }
    const int16_t p[FORCE_N_FINGERS] = {pwm[0], pwm[1]};
    return grip_app_calib_drive(now_us, p);
}

static tfg_err_t op_set_leader_spring(uint32_t now_us, const link_set_leader_spring_t *m)
{
    (void)now_us;
    // rest_width_um is schema-bounded to 200 mm: it fits an int32_t.
    teleop_spring_t s = {
        .stiffness_mN_per_mm = m->stiffness_mN_per_mm,
        .preload_mN = m->preload_mN,
        .rest_width_um = (int32_t)m->rest_width_um,
        .damping_mN_per_mm_s = m->damping_mN_per_mm_s,
        .push_max_mN = m->push_max_mN,
    };
    return grip_app_set_leader_spring(&s);
}

static tfg_err_t op_set_thermal_mode(uint32_t now_us, uint8_t mode)
{
    (void)now_us;
    return grip_app_set_thermal_mode(mode); // link_thermal_mode_t = force_thermal_mode_t
}

static tfg_err_t op_reboot(uint32_t now_us, bool bootloader)
{
    if (bootloader && !hal_sys_has_bootloader()) {
        return TFG_ERR_LINK_UNSUPPORTED;
    }
    // Open first: a restart drops the servos' torque, and nothing may be left squeezed
    // by a drive that stops mid-grasp. Refusal (e.g. already open) changes nothing here.
    (void)grip_app_set_mode(now_us, GRIP_MODE_FORCE); // ends a position move (if IDLE)
    (void)grip_app_release(now_us, 0, 0);
    link_g.restart = (uint8_t)(bootloader ? HAL_SYS_RESTART_BOOTLOADER : HAL_SYS_RESTART_FIRMWARE);
    link_g.restart_us = now_us;
    return TFG_OK;
}

static const link_srv_ops_t grip_ops = {
    .grasp = op_grasp,
    .set_force = op_set_force,
    .release = op_release,
    .stop = op_stop,
    .host_alive = op_host_alive,
    .grasp_state = op_grasp_state,
    .sample = op_sample,
    .pop_event = op_pop_event,
    .identify = op_identify,
    .move_to = grip_app_move_to,
    .set_mode = op_set_mode,
    .calib_get = op_calib_get,
    .calib_put = op_calib_put,
    .reboot = op_reboot,
    .clear_faults = NULL, // faults are derived live from their causes: nothing is latched
    .tactile_baseline = tactile_link_baseline,
    .tactile_request = tactile_link_request,
    .tactile_chunk = tactile_link_chunk,
    .calib_drive = op_calib_drive,
    .set_thermal_mode = op_set_thermal_mode,
    .set_leader_spring = op_set_leader_spring,
};

void link_app_init(uint32_t now_us, uint32_t control_period_us)
{
    memset(&link_g, 0, sizeof(link_g));
    link_g.control_period_us = control_period_us > 0xFFFFu ? 0xFFFFu : control_period_us;
    link_g.up_last_us = now_us;
    link_srv_init(&link_g.srv, &grip_ops);
}

static void do_rx(uint32_t now_us)
{
    for (;;) {
        if (link_g.rx_off == link_g.rx_n) {
            link_g.rx_n = (uint16_t)hal_link_read(link_g.rx, sizeof(link_g.rx));
            link_g.rx_off = 0u;
            if (link_g.rx_n == 0u) {
                return;
            }
        }
        size_t left = (size_t)(link_g.rx_n - link_g.rx_off);
        size_t used = link_srv_rx(&link_g.srv, &link_g.rx[link_g.rx_off], left, now_us);
        link_g.rx_off = (uint16_t)(link_g.rx_off + used);
        if (used < left) {
            return; // reply queue full: the rest waits until frames have left
        }
    }
}

static void do_tx(void)
{
    link_g.tx_blocked = false;
    for (;;) {
        if (link_g.tx_off == link_g.tx_n) {
            link_g.tx_n = (uint16_t)link_srv_pull(&link_g.srv, link_g.tx, sizeof(link_g.tx));
            link_g.tx_off = 0u;
            if (link_g.tx_n == 0u) {
                return;
            }
        }
        size_t left = (size_t)(link_g.tx_n - link_g.tx_off);
        size_t put = hal_link_write(&link_g.tx[link_g.tx_off], left);
        link_g.tx_off = (uint16_t)(link_g.tx_off + put);
        if (put < left) {
            link_g.tx_blocked = true;
            return;
        }
    }
}

// A requested restart happens once the ack has left and the grip is open (or too late).
static void restart_if_due(uint32_t now_us)
{
    uint32_t age_us = now_us - link_g.restart_us;
    if (link_g.restart == 0u || age_us < LINK_APP_RESTART_MIN_US) {
        return;
    }
    grip_status_t st;
    grip_app_status(&st);
    bool sent = link_g.tx_off == link_g.tx_n && !link_srv_tx_pending(&link_g.srv);
    bool open =
        !grasp_is_force_state(st.state) && st.state != GRASP_OPENING && st.state != GRASP_RELEASING;
    if ((sent && open) || age_us >= LINK_APP_RESTART_MAX_US) {
        hal_sys_restart((hal_sys_restart_t)link_g.restart);
        link_g.restart = 0u; // host port: the request is recorded and we go on
    }
}

void link_app_step(uint32_t now_us)
{
    link_g.up_rem_us += now_us - link_g.up_last_us; // 32-bit time wraps; the sum does not
    link_g.up_last_us = now_us;
    link_g.up_ms += link_g.up_rem_us / 1000u;
    link_g.up_rem_us %= 1000u;
    do_rx(now_us);
    if (hal_link_connected()) {
        // The loop wakes for every tactile scan line: the ticks, not a whole status copy.
        link_srv_poll(&link_g.srv, grip_app_ticks(), now_us);
        do_tx();
    }
    do_rx(now_us); // room may have been made by the write
    restart_if_due(now_us);
}

uint32_t link_app_next_wakeup_us(uint32_t now_us)
{
    bool rx_waiting = link_g.rx_off < link_g.rx_n || hal_link_rx_pending() > 0u;
    if (rx_waiting && link_txq_room(&link_g.srv.txq, LINK_CLASS_REPLY) > 0u) {
        return now_us;
    }
    if (link_g.tx_blocked || rx_waiting || link_g.restart != 0u) {
        return now_us + LINK_APP_TX_RETRY_US;
    }
    return link_srv_next_due_us(&link_g.srv, now_us);
}

const link_srv_t *link_app_srv(void)
{
    return &link_g.srv;
}
