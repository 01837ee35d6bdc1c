// SPDX-License-Identifier: Apache-2.0
#include "tactile_bridge.h"

#include <string.h>

#include "grasp/grasp_sm.h"
#include "grip_app.h"
#include "tactile_app.h"

typedef struct {
    tactile_bridge_stats_t st;
    bool was_frozen; // frozen at the last step (FAULT keeps it)
    bool rest_on;    // IDLE with no pad in contact since rest_since_us
    uint32_t rest_since_us;
    tact_event_t evq[TACTILE_BRIDGE_LINK_EVQ];
    uint8_t ev_head;
    uint8_t ev_n;
    uint32_t frames_seen; // tactile_app frames processed at the last look (count)
} tactile_bridge_t;

static tactile_bridge_t bridge_g;

void tactile_bridge_init(void)
{
    memset(&bridge_g, 0, sizeof bridge_g);
}

static void link_push(const tact_event_t *e)
{
    tactile_bridge_t *b = &bridge_g;
    if (b->ev_n == TACTILE_BRIDGE_LINK_EVQ) { // keep the newest: the host sees the present
        b->ev_head = (uint8_t)((b->ev_head + 1u) % TACTILE_BRIDGE_LINK_EVQ);
        b->ev_n--;
        b->st.link_lost++;
    }
    b->evq[(b->ev_head + b->ev_n) % TACTILE_BRIDGE_LINK_EVQ] = *e;
    b->ev_n++;
}

bool tactile_bridge_pop_link_event(tact_event_t *out)
{
    tactile_bridge_t *b = &bridge_g;
    if (b->ev_n == 0u) {
        return false;
    }
    *out = b->evq[b->ev_head];
    b->ev_head = (uint8_t)((b->ev_head + 1u) % TACTILE_BRIDGE_LINK_EVQ);
    b->ev_n--;
    return true;
}

static bool pad_ok(uint8_t pad)
{
    return pad < TACT_N_PADS && tactile_app_pad_usable(pad);
}

static void handle_event(const tact_event_t *e, uint8_t state)
{
    tactile_bridge_stats_t *st = &bridge_g.st;
    switch (e->type) {
    case TACT_EV_CONTACT_ONSET:
        if (pad_ok(e->pad)) {
            grip_app_tactile_contact();
            st->onsets_used++;
            st->last_onset_t_us = e->t_us;
            if (state == GRASP_CLOSING) {
                st->closing_onset_t_us = e->t_us; // the one that can end the approach
            }
        } else {
            st->onsets_ignored++;
        }
        break;
    case TACT_EV_SLIP:
        if (pad_ok(e->pad)) {
            grip_app_tactile_slip();
            st->slips_used++;
        } else {
            st->slips_ignored++;
        }
        break;
    case TACT_EV_FAULT:
        st->faults++;
        link_push(e);
        break;
    case TACT_EV_FAULT_CLEARED:
    case TACT_EV_BASELINE_DONE:
        link_push(e);
        break;
    default:
        break; // contact end, frames lost: nothing for the grasp or the host
    }
}

// States in which the object is (or may still be) squeezed: never re-baseline there.
static bool freeze_state(uint8_t state)
{
    return state == GRASP_CONTACT || state == GRASP_HOLDING || state == GRASP_SLIP ||
           state == GRASP_RELEASING;
}

static bool any_contact(void)
{
    const tact_proc_t *p = tactile_app_proc();
    for (uint8_t pad = 0u; pad < TACT_N_PADS; pad++) {
        if (tact_proc_in_contact(p, pad)) {
            return true;
        }
    }
    return false;
}

static void manage_baseline(uint32_t now_us, uint8_t state)
{
    tactile_bridge_t *b = &bridge_g;
    bool frozen = state == GRASP_FAULT ? b->was_frozen : freeze_state(state);
    if (frozen != b->was_frozen) {
        tactile_app_freeze_baseline(frozen);
        if (!frozen) {
            b->st.recapture_due = 1u; // the hold is over: the pads have changed since
        }
        b->was_frozen = frozen;
        b->rest_on = false;
    }
    b->st.frozen = frozen ? 1u : 0u;
    if (!b->st.recapture_due) {
        return;
    }
    bool rest = state == GRASP_IDLE && !any_contact();
    if (!rest) {
        b->rest_on = false;
        return;
    }
    if (!b->rest_on) {
        b->rest_on = true;
        b->rest_since_us = now_us;
    }
    // The film recovers slowly after a release (tens of ms): let it settle first.
    if (now_us - b->rest_since_us >= TACTILE_BRIDGE_REST_US &&
        tactile_app_capture_baseline() == TFG_OK) {
        b->st.recapture_due = 0u;
        b->st.recaptures++;
    }
}

static void update_masks(void)
{
    const tact_proc_t *p = tactile_app_proc();
    uint8_t usable = 0u;
    uint8_t faulty = 0u;
    for (uint8_t pad = 0u; pad < TACT_N_PADS; pad++) {
        const tact_pad_faults_t *f = tact_proc_faults(p, pad);
        if (pad_ok(pad)) {
            usable |= (uint8_t)(1u << pad);
        }
        if (f->disconnected || f->saturated || f->dead_rows != 0u || f->dead_cols != 0u ||
            f->shorted_cols != 0u) {
            faulty |= (uint8_t)(1u << pad);
        }
    }
    bridge_g.st.usable_mask = usable;
    bridge_g.st.fault_mask = faulty;
}

void tactile_bridge_step(uint32_t now_us)
{
    if (!tactile_app_running()) {
        return;
    }
    // Events and new features only come with a frame (a few hundred per second); the
    // app wakes far more often than that, for every scan line.
    uint32_t frames = tactile_app_proc()->stats.frames;
    if (frames == bridge_g.frames_seen && tactile_app_proc()->evq.n == 0u) {
        return;
    }
    bridge_g.frames_seen = frames;
    grip_status_t gs;
    grip_app_status(&gs);
    tact_event_t e;
    while (tactile_app_pop_event(&e)) {
        handle_event(&e, gs.state);
    }
    manage_baseline(now_us, gs.state);
    update_masks();
}

void tactile_bridge_stats(tactile_bridge_stats_t *out)
{
    *out = bridge_g.st;
}
