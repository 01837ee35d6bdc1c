// SPDX-License-Identifier: Apache-2.0
// The tactile path into the grasp, run once per fw_step between tactile_app_step
// and grip_app_step:
//  * a contact onset or a slip of a usable pad becomes grip_app_tactile_contact()
//    / grip_app_tactile_slip() for the grip's next tick; events of a pad that is
//    not usable (tactile_app_pad_usable: baseline missing, disconnected, shorted
//    column) are dropped, so the grasp falls back to velocity/load and force alone;
//  * the baseline is frozen while the grasp squeezes (CONTACT, HOLDING, SLIP,
//    RELEASING; FAULT keeps what it had) and never re-captured then; once the
//    grasp is back in IDLE with no pad in contact for TACTILE_BRIDGE_REST_US, it is
//    unfrozen and captured again;
//  * faults, fault clears and finished baselines are kept for the host link
//    (tactile_bridge_pop_link_event).
// One static instance (no heap).
#ifndef TACTILE_BRIDGE_H
#define TACTILE_BRIDGE_H

#include <stdbool.h>
#include <stdint.h>

#include "tactile/tact_event.h"

#define TACTILE_BRIDGE_REST_US 100000u ///< IDLE and out of contact this long before a re-capture
#define TACTILE_BRIDGE_LINK_EVQ 8u     ///< tactile events kept for the link (count)

/// Counters and present decisions, for telemetry and tests.
typedef struct {
    uint32_t onsets_used;        ///< onsets handed to the grasp (count)
    uint32_t onsets_ignored;     ///< onsets of an unusable pad, dropped (count)
    uint32_t slips_used;         ///< slips handed to the grasp (count)
    uint32_t slips_ignored;      ///< slips of an unusable pad, dropped (count)
    uint32_t faults;             ///< tactile fault events seen (count)
    uint32_t recaptures;         ///< baseline captures started after a grasp (count)
    uint32_t link_lost;          ///< events for the link dropped, its queue full (count)
    uint32_t last_onset_t_us;    ///< frame end of the last onset handed on (us), 0 if none
    uint32_t closing_onset_t_us; ///< same, of the last one handed on while CLOSING (us)
    uint8_t frozen;              ///< 1 while the baseline is frozen
    uint8_t usable_mask;         ///< bit p: pad p usable at the last step
    uint8_t fault_mask;          ///< bit p: pad p has a reported fault (any kind)
    uint8_t recapture_due;       ///< 1 while a re-capture waits for rest
} tactile_bridge_stats_t;

/// Forget everything (call after tactile_app_init and grip_app_init).
void tactile_bridge_init(void);

/// Pass tactile events to the grasp and keep the baseline right for its state.
void tactile_bridge_step(uint32_t now_us);

/// Pop the oldest tactile event meant for the host (fault, fault cleared, baseline done).
bool tactile_bridge_pop_link_event(tact_event_t *out);

/// Copy the counters.
void tactile_bridge_stats(tactile_bridge_stats_t *out);

#endif
