// SPDX-License-Identifier: Apache-2.0
// One tick of the grasp state machine: watchdogs, transitions, then the
// controller command for the state it ends in.
#include <stddef.h>

#include "grasp_int.h"

grasp_cfg_t grasp_default_cfg(void)
{
    grasp_cfg_t c = {
        // Each finger carries ~46 kg of reflected rotor inertia (0.5 g*cm^2 * 258.5^2 over an
        // 8.5 mm pulley): the contact impact is v * sqrt(k * m), ~0.7 N at 2 mm/s per finger
        // on a 3 kN/m pad. Without a width hint the whole approach is that slow; with one,
        // the fingers run at the commanded speed until approach_zone_um outside it.
        .speed_default_um_s = 4000,
        .speed_max_um_s = 25000, // ~ what the 45 N PWM clamp lets the motors reach
        .approach_speed_um_s = 4000,
        .approach_zone_um = 10000,
        .approach_force_mN = 1000,
        .contact_drop_permille = 200,
        .contact_drop_min_um_s = 500,
        .contact_force_permille = 300,
        .contact_min_mN = 150,
        .contact_cruise_us = 100000u,
        .contact_time_us = 2000u,
        .start_grace_us = 300000u,
        // The impact leaves the object squeezed by whatever the fingers' momentum gave it,
        // and friction then holds that (it can be above a small target). Letting go of the
        // drive for a moment lets the excess push the fingers back, so the ramp to the
        // target always presses from below: the branch the calibration measured.
        // The excess bleeds off with tau = damping / stiffness, ~0.2 s on a stiff object; it
        // matters for small targets (friction is ~0.6 N), so large ones relax for less.
        .contact_relax_us = 300000u,
        .contact_relax_full_mN = 2000,
        .settle_time_us = 50000u,
        // HOLDING waits for both speed readings at 0 (one step is 0.2 mm/s): a finger still
        // creeping at one step is short of its target by ~0.4 N of damping.
        .still_speed_um_s = 100,
        .slip_shift_um = 1500,
        .slip_width_um = 1500,
        .slip_quiet_us = 200000u,
        .part_lost_um = 3000,
        .open_blocked_us = 300000u,
        .width_min_um = 500,
        .width_max_um = 94000,
        .width_tol_um = 300,
        .rest_speed_um_s = 400,
        .host_timeout_us = 1000000u,
        .fault_clear_us = 100000u,
    };
    return c;
}

void grasp_init(grasp_sm_t *sm, const grasp_cfg_t *cfg, uint32_t now_us)
{
    *sm = (grasp_sm_t){0};
    sm->cfg = *cfg;
    sm->state = GRASP_IDLE;
    sm->since_us = now_us;
    sm->now_us = now_us;
    sm->ceiling_mN = FORCE_HARD_CEILING_mN;
    sm->goal_width_um = cfg->width_max_um;
}

// Both fingers slower than r_um_s.
static bool both_below(const grasp_in_t *in, int32_t r_um_s)
{
    return grasp_abs(in->speed_um_s[0]) < r_um_s && grasp_abs(in->speed_um_s[1]) < r_um_s;
}

static bool both_at_rest(const grasp_sm_t *sm, const grasp_in_t *in)
{
    return both_below(in, sm->cfg.rest_speed_um_s);
}

static int32_t centre_um(const grasp_in_t *in)
{
    return (in->travel_um[0] - in->travel_um[1]) / 2;
}

static void anchor(grasp_sm_t *sm, const grasp_in_t *in)
{
    sm->anchor_width_um = in->width_um;
    sm->anchor_centre_um = centre_um(in);
}

// Width speed while closing: the commanded speed far from the object, down to the
// approach speed over the approach zone outside the width hint.
static int32_t closing_speed(const grasp_sm_t *sm, int32_t width_um)
{
    const grasp_cfg_t *k = &sm->cfg;
    int32_t fast = sm->speed_um_s;
    int32_t slow = k->approach_speed_um_s < fast ? k->approach_speed_um_s : fast;
    if (sm->hint_um <= 0) {
        return fast;
    }
    int32_t d = width_um - sm->hint_um;
    if (d <= 0) {
        return slow;
    }
    if (d >= k->approach_zone_um) {
        return fast;
    }
    return slow + (int32_t)((int64_t)(fast - slow) * d / k->approach_zone_um);
}

// How long CONTACT lets go of the drive before ramping (us).
static uint32_t relax_us(const grasp_sm_t *sm)
{
    const grasp_cfg_t *k = &sm->cfg;
    // Above contact_relax_full_mN the fingers' momentum and the friction band (~0.9 N) are
    // small beside the target, and the boost presses from below anyway.
    return sm->target_mN < k->contact_relax_full_mN ? k->contact_relax_us : 0u;
}

// Stall force allowed while closing: the target far outside a width hint (room to
// accelerate), the low approach force near it or without one.
static int32_t approach_cap(const grasp_sm_t *sm, int32_t width_um)
{
    int32_t a = sm->cfg.approach_force_mN;
    a = a < sm->target_mN ? a : sm->target_mN;
    bool far = sm->hint_um > 0 && width_um - sm->hint_um > sm->cfg.approach_zone_um;
    return far ? sm->target_mN : a;
}

static void grasp_limit_events(grasp_sm_t *sm, const grasp_in_t *in)
{
    uint16_t rising = (uint16_t)(in->ctrl_limits & ~sm->last_limits);
    sm->last_limits = in->ctrl_limits;
    if (rising & FORCE_LIM_CEILING) {
        grasp_event(sm, sm->now_us, GRASP_EV_LIMIT, 0u, TFG_ERR_LIMIT_FORCE, in->setpoint_mN);
    }
    if (rising & FORCE_LIM_PWM) {
        grasp_event(sm, sm->now_us, GRASP_EV_LIMIT, 0u, TFG_ERR_LIMIT_PWM, in->force_est_mN);
    }
    if (rising & FORCE_LIM_WIDTH) {
        grasp_event(sm, sm->now_us, GRASP_EV_LIMIT, 0u, TFG_ERR_LIMIT_WIDTH, in->width_um);
    }
}

static void grasp_watch_host(grasp_sm_t *sm, const grasp_in_t *in)
{
    uint32_t to = sm->cfg.host_timeout_us;
    if (to == 0u || !sm->host_seen || sm->host_lost || in->now_us - sm->host_last_us <= to) {
        return;
    }
    sm->host_lost = true;
    grasp_event(sm, sm->now_us, GRASP_EV_HOST_TIMEOUT, GRASP_WHY_HOST, TFG_ERR_GRIP_HOST_TIMEOUT,
                in->setpoint_mN);
    uint8_t s = sm->state == GRASP_FAULT ? sm->fault_from : sm->state;
    if (grasp_is_force_state(s)) {
        sm->frozen = true; // keep what is held, never more
    } else if (s == GRASP_CLOSING || s == GRASP_OPENING || s == GRASP_CALIBRATING) {
        if (sm->state == GRASP_FAULT) {
            sm->fault_from = GRASP_IDLE;
        } else {
            grasp_enter(sm, GRASP_IDLE, GRASP_WHY_HOST, TFG_ERR_GRIP_HOST_TIMEOUT);
        }
    }
}

static uint8_t resume_state(uint8_t from)
{
    switch (from) {
    case GRASP_HOLDING:
    case GRASP_SLIP:
        return GRASP_HOLDING;
    case GRASP_CONTACT:
    case GRASP_PART_LOST:
    case GRASP_RELEASING:
    case GRASP_NO_PART:
        return from;
    default:
        return GRASP_IDLE; // a move is not resumed unattended
    }
}

// True while FAULT holds the state machine.
static bool grasp_watch_fault(grasp_sm_t *sm, const grasp_in_t *in)
{
    bool bad = !in->bus_running || !in->fb_fresh || in->hw_error != 0u;
    if (!sm->ready) {
        sm->ready = !bad; // nothing to protect before the servos have ever run
        return false;
    }
    if (bad) {
        sm->good_since_us = in->now_us;
        if (sm->state != GRASP_FAULT) {
            uint16_t code = in->hw_error != 0u ? TFG_ERR_DEV_ALERT : TFG_ERR_GRIP_FEEDBACK;
            sm->fault_from = sm->state;
            sm->fault_code = code;
            grasp_enter(sm, GRASP_FAULT, GRASP_WHY_FAULT, code);
        }
        return true;
    }
    if (sm->state != GRASP_FAULT) {
        return false;
    }
    if (in->now_us - sm->good_since_us < sm->cfg.fault_clear_us) {
        return true;
    }
    uint8_t to = resume_state(sm->fault_from);
    grasp_enter(sm, to, GRASP_WHY_RECOVERED, sm->fault_code);
    if (to == GRASP_HOLDING) {
        anchor(sm, in);
    }
    return false;
}

static void step_closing(grasp_sm_t *sm, const grasp_in_t *in)
{
    const grasp_cfg_t *k = &sm->cfg;
    if (in->width_um <= k->width_min_um + k->width_tol_um) {
        grasp_enter(sm, GRASP_NO_PART, GRASP_WHY_MIN_WIDTH, 0u);
        return;
    }
    uint8_t why = 0u;
    int32_t v_cmd = closing_speed(sm, in->width_um) / 2;
    int64_t press = (int64_t)k->contact_force_permille * approach_cap(sm, in->width_um) / 1000;
    press = press > k->contact_min_mN ? press : k->contact_min_mN;
    bool blocked_ok = in->now_us - sm->since_us >= k->start_grace_us;
    bool touched = false;
    for (unsigned i = 0u; i < FORCE_N_FINGERS; i++) {
        // A finger slowing down from its own top speed (never above the commanded one: a
        // slower command is not a contact) while its motor presses harder: something is in
        // the way. Either finger will do: objects are rarely centred.
        int32_t v = in->speed_um_s[i];
        if (v > sm->peak_um_s[i]) {
            sm->peak_um_s[i] = v;
            sm->peak_t_us[i] = in->now_us;
        }
        // Pressing while cruising (no new top speed for a while) is contact too, and the
        // earliest sign of it: the speed reading moves in 0.2 mm/s steps, the load does not.
        bool cruising = sm->peak_um_s[i] > k->contact_drop_min_um_s &&
                        in->now_us - sm->peak_t_us[i] >= k->contact_cruise_us;
        int32_t ref = sm->peak_um_s[i] < v_cmd ? sm->peak_um_s[i] : v_cmd;
        int32_t drop = (int32_t)((int64_t)ref * k->contact_drop_permille / 1000);
        drop = drop > k->contact_drop_min_um_s ? drop : k->contact_drop_min_um_s;
        bool pushing = in->force_load_mN[i] >= press;
        bool slowed = ref - v >= drop;
        bool blocked = blocked_ok && v < k->rest_speed_um_s; // touching from the start
        touched = touched || (pushing && (slowed || blocked || cruising));
    }
    if (in->tactile_contact) {
        why = GRASP_WHY_TACTILE;
    } else if (grasp_held_for(sm, touched, k->contact_time_us)) {
        why = GRASP_WHY_STALL;
    }
    if (why != 0u) {
        // The ramp starts from nothing after the relax (see contact_relax_us).
        sm->seed_mN = 0;
        sm->seed_pending = true;
        grasp_enter(sm, GRASP_CONTACT, why, 0u);
    }
}

// Lost or slipping, checked in HOLDING and SLIP. True if the state changed.
static bool check_lost(grasp_sm_t *sm, const grasp_in_t *in)
{
    const grasp_cfg_t *k = &sm->cfg;
    if (in->width_um <= k->width_min_um + k->width_tol_um) {
        grasp_enter(sm, GRASP_PART_LOST, GRASP_WHY_MIN_WIDTH, 0u);
        return true;
    }
    if (sm->anchor_width_um - in->width_um > k->part_lost_um) {
        grasp_enter(sm, GRASP_PART_LOST, GRASP_WHY_WIDTH_DROP, 0u);
        return true;
    }
    return false;
}

static void step_holding(grasp_sm_t *sm, const grasp_in_t *in)
{
    const grasp_cfg_t *k = &sm->cfg;
    if (check_lost(sm, in)) {
        return;
    }
    bool at_rest = both_at_rest(sm, in);
    if ((in->ctrl_limits & FORCE_LIM_SLEW) || (at_rest && in->width_um < sm->anchor_width_um)) {
        // A new set-point, or a soft object still settling under it: the object is still
        // there, the held width follows it down (only a sudden drop means it is gone).
        sm->anchor_width_um = in->width_um;
    }
    if (in->tactile_slip) {
        grasp_enter(sm, GRASP_SLIP, GRASP_WHY_TACTILE, 0u);
        return;
    }
    int32_t shift = grasp_abs(centre_um(in) - sm->anchor_centre_um);
    int32_t dw = grasp_abs(in->width_um - sm->anchor_width_um);
    if (shift > k->slip_shift_um || dw > k->slip_width_um) {
        grasp_enter(sm, GRASP_SLIP, GRASP_WHY_MOTION, 0u);
    }
}

static void step_slip(grasp_sm_t *sm, const grasp_in_t *in)
{
    if (check_lost(sm, in)) {
        return;
    }
    bool quiet = both_at_rest(sm, in) && !in->tactile_slip;
    if (grasp_held_for(sm, quiet, sm->cfg.slip_quiet_us)) {
        grasp_enter(sm, GRASP_HOLDING, GRASP_WHY_QUIET, 0u);
        anchor(sm, in);
    }
}

static void step_contact(grasp_sm_t *sm, const grasp_in_t *in)
{
    const grasp_cfg_t *k = &sm->cfg;
    if (in->width_um <= k->width_min_um + k->width_tol_um) {
        grasp_enter(sm, GRASP_NO_PART, GRASP_WHY_MIN_WIDTH, 0u);
        return;
    }
    // A set-point under the target is still ramping, unless it is all the controller can
    // give (the table's top, the ceiling): a unit whose table ends under 45 N holds there.
    bool capped = (in->ctrl_limits & FORCE_LIM_CEILING) != 0u;
    bool ramping = in->now_us - sm->since_us < relax_us(sm) ||
                   (in->ctrl_limits & (FORCE_LIM_SLEW | FORCE_LIM_BOOST)) ||
                   (in->setpoint_mN < sm->target_mN && !capped);
    bool settled = !ramping && !sm->frozen && both_below(in, sm->cfg.still_speed_um_s);
    if (sm->frozen && !(in->ctrl_limits & FORCE_LIM_SLEW) && both_at_rest(sm, in)) {
        settled = true; // held where the host left it: that is the force now
    }
    if (grasp_held_for(sm, settled, k->settle_time_us)) {
        grasp_enter(sm, GRASP_HOLDING, GRASP_WHY_SETTLED, 0u);
        anchor(sm, in);
    }
}

static void step_opening(grasp_sm_t *sm, const grasp_in_t *in)
{
    const grasp_cfg_t *k = &sm->cfg;
    bool rest = both_at_rest(sm, in);
    if (rest && grasp_abs(in->width_um - sm->goal_width_um) <= k->width_tol_um) {
        grasp_enter(sm, GRASP_IDLE, GRASP_WHY_ARRIVED, 0u);
        return;
    }
    bool started = in->now_us - sm->since_us >= k->start_grace_us;
    if (grasp_held_for(sm, rest && started, k->open_blocked_us)) {
        grasp_enter(sm, GRASP_IDLE, GRASP_WHY_BLOCKED, 0u);
    }
}

static void grasp_transitions(grasp_sm_t *sm, const grasp_in_t *in)
{
    switch (sm->state) {
    case GRASP_CLOSING:
        step_closing(sm, in);
        break;
    case GRASP_CONTACT:
        step_contact(sm, in);
        break;
    case GRASP_HOLDING:
        step_holding(sm, in);
        break;
    case GRASP_SLIP:
        step_slip(sm, in);
        break;
    case GRASP_RELEASING:
        if (in->now_us != sm->since_us && in->setpoint_mN <= 0) {
            grasp_enter(sm, GRASP_OPENING, GRASP_WHY_RELEASED, 0u);
        }
        break;
    case GRASP_OPENING:
        step_opening(sm, in);
        break;
    default:
        break; // IDLE, NO_PART, PART_LOST, CALIBRATING, FAULT wait for a command or the fault
    }
}

static void grasp_squeeze(const grasp_sm_t *sm, int32_t force_mN, force_ctrl_cmd_t *cmd)
{
    cmd->mode = FORCE_CTRL_SQUEEZE;
    cmd->force_mN = force_mN;
    cmd->freeze_up = sm->frozen || sm->state == GRASP_FAULT;
    // Reach a new target fast: contact after the relax, or a raised target while holding.
    cmd->boost = force_mN > 0 && sm->state != GRASP_RELEASING;
}

static void grasp_command(grasp_sm_t *sm, const grasp_in_t *in, force_ctrl_cmd_t *cmd)
{
    *cmd = (force_ctrl_cmd_t){0};
    cmd->mode = FORCE_CTRL_OFF;
    cmd->ceiling_mN = sm->ceiling_mN;
    uint8_t s = sm->state == GRASP_FAULT ? sm->fault_from : sm->state;
    if (sm->state == GRASP_FAULT && !grasp_is_force_state(s) && s != GRASP_RELEASING) {
        return; // a fault stops motion; only squeezing (or letting go) goes on
    }
    switch (s) {
    case GRASP_CLOSING:
        cmd->mode = FORCE_CTRL_MOVE;
        cmd->width_um = sm->cfg.width_min_um;
        cmd->speed_um_s = closing_speed(sm, in->width_um);
        cmd->cap_mN = approach_cap(sm, in->width_um);
        break;
    case GRASP_CONTACT: {
        bool relax = sm->state == GRASP_CONTACT && in->now_us - sm->since_us < relax_us(sm);
        grasp_squeeze(sm, relax ? 0 : sm->target_mN, cmd);
        break;
    }
    case GRASP_HOLDING:
    case GRASP_SLIP:
    case GRASP_PART_LOST:
        grasp_squeeze(sm, sm->target_mN, cmd);
        break;
    case GRASP_RELEASING:
        grasp_squeeze(sm, 0, cmd);
        break;
    case GRASP_OPENING:
        cmd->mode = FORCE_CTRL_MOVE;
        cmd->width_um = sm->goal_width_um;
        cmd->speed_um_s = sm->speed_um_s;
        cmd->cap_mN = sm->cfg.approach_force_mN;
        break;
    case GRASP_CALIBRATING:
        cmd->mode = FORCE_CTRL_RAW;
        cmd->raw_pwm[0] = sm->raw_pwm[0];
        cmd->raw_pwm[1] = sm->raw_pwm[1];
        break;
    default:
        break;
    }
    if (cmd->mode == FORCE_CTRL_SQUEEZE && sm->seed_pending) {
        cmd->seed = true;
        cmd->seed_mN = sm->seed_mN;
        sm->seed_pending = false;
    }
}

void grasp_step(grasp_sm_t *sm, const grasp_in_t *in, force_ctrl_cmd_t *cmd)
{
    sm->now_us = in->now_us;
    sm->last_force_mN = in->force_est_mN;
    grasp_limit_events(sm, in);
    grasp_watch_host(sm, in);
    if (!grasp_watch_fault(sm, in)) {
        grasp_transitions(sm, in);
    }
    grasp_command(sm, in, cmd);
}
