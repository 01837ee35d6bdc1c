// SPDX-License-Identifier: Apache-2.0
// Grasp state machine: what the gripper is doing, as a user of a WSG-50 or a
// Robotiq 2F-85 expects to see it, and what the force controller must do
// about it each tick. Every transition is queued as a timestamped event.
//
//   IDLE --grasp--> CLOSING --stall+load / tactile--> CONTACT --settled--> HOLDING
//   CLOSING --min width, no contact--> NO_PART
//   HOLDING --fingers move / tactile slip--> SLIP --quiet--> HOLDING
//   HOLDING, SLIP --width drops / min width--> PART_LOST
//   any --release--> RELEASING (force ramps to 0) --> OPENING --arrived/blocked--> IDLE
//   any --bus fault, servo alert, stale feedback--> FAULT --cleared--> (back)
//   IDLE --calib_drive--> CALIBRATING (host PWM, for `tfg calib force`)
// Host watchdog: when the host falls silent, held force is frozen (it may
// fall, never rise, never drop to zero on its own), motion stops, and it is
// reported; the host must command again when it returns.
#ifndef GRASP_SM_H
#define GRASP_SM_H

#include <stdbool.h>
#include <stdint.h>

#include "force/force_ctrl.h"
#include "tfg_err.h"

#define GRASP_EVQ_LEN 32u ///< events kept (count); the newest are kept when full

/// Grasp states (numbers travel to the host: append only).
typedef enum {
    GRASP_IDLE = 0,         ///< no drive
    GRASP_OPENING = 1,      ///< moving to a width (after release, or open command)
    GRASP_CLOSING = 2,      ///< approaching the object, force capped low
    GRASP_CONTACT = 3,      ///< touched: force ramping to the target
    GRASP_HOLDING = 4,      ///< target force reached and regulated
    GRASP_SLIP = 5,         ///< object moving in the grip
    GRASP_PART_LOST = 6,    ///< fingers closed further after holding: object gone
    GRASP_NO_PART = 7,      ///< closed to the minimum width without contact
    GRASP_RELEASING = 8,    ///< force ramping down to zero
    GRASP_FAULT = 9,        ///< bus fault, servo alert or stale feedback
    GRASP_CALIBRATING = 10, ///< PWM driven by the host for calibration
} grasp_state_t;

/// Why an event happened.
typedef enum {
    GRASP_WHY_COMMAND = 1,    ///< a host command
    GRASP_WHY_STALL = 2,      ///< finger stopped with load rising
    GRASP_WHY_TACTILE = 3,    ///< tactile onset or slip event
    GRASP_WHY_SETTLED = 4,    ///< set-point reached, fingers at rest
    GRASP_WHY_MOTION = 5,     ///< fingers moved while holding
    GRASP_WHY_MIN_WIDTH = 6,  ///< reached the minimum width
    GRASP_WHY_WIDTH_DROP = 7, ///< width fell well below the held width
    GRASP_WHY_ARRIVED = 8,    ///< reached the target width
    GRASP_WHY_BLOCKED = 9,    ///< stopped short of the target width
    GRASP_WHY_RELEASED = 10,  ///< force ramp reached zero
    GRASP_WHY_FAULT = 11,     ///< fault seen (code says which)
    GRASP_WHY_RECOVERED = 12, ///< fault cleared
    GRASP_WHY_HOST = 13,      ///< host watchdog
    GRASP_WHY_QUIET = 14,     ///< slip ended
} grasp_why_t;

/// Event kinds.
typedef enum {
    GRASP_EV_STATE = 1,        ///< from -> to, why; value = grip force estimate (mN)
    GRASP_EV_LIMIT = 2,        ///< request clamped; code = TFG_ERR_LIMIT_*; value = value used
    GRASP_EV_REFUSED = 3,      ///< command refused; code = why; value = grasp_cmd_id_t
    GRASP_EV_HOST_TIMEOUT = 4, ///< host silent; value = force held (mN)
    GRASP_EV_HOST_BACK = 5,    ///< host heard again; value = silence (ms)
    GRASP_EV_CALIB = 6,        ///< calibration in use; code = why stored one unused; value = id
    GRASP_EV_MOVE = 7,         ///< move_to ended; code = OK / GRASP_BLOCKED; value = width (um)
} grasp_event_type_t;

/// Command identifiers (GRASP_EV_REFUSED value).
typedef enum {
    GRASP_CMD_GRASP = 1,       ///< grasp_cmd_grasp
    GRASP_CMD_SET_FORCE = 2,   ///< grasp_cmd_set_force
    GRASP_CMD_RELEASE = 3,     ///< grasp_cmd_release
    GRASP_CMD_STOP = 4,        ///< grasp_cmd_stop
    GRASP_CMD_CALIB_DRIVE = 5, ///< grasp_cmd_calib_drive
} grasp_cmd_id_t;

/// One event (16 bytes, no padding).
typedef struct {
    uint32_t t_us;     ///< firmware time (us)
    uint8_t type;      ///< grasp_event_type_t
    uint8_t from;      ///< state before (GRASP_EV_STATE), else the present state
    uint8_t to;        ///< state after (GRASP_EV_STATE), else the present state
    uint8_t why;       ///< grasp_why_t (0 if none)
    uint16_t code;     ///< tfg_err_t where relevant, else 0
    uint16_t reserved; ///< zero
    int32_t value;     ///< meaning by type (see grasp_event_type_t)
} grasp_event_t;

/// Tuning (units in the names).
typedef struct {
    int32_t speed_default_um_s;     ///< width speed when a command gives 0 (um/s)
    int32_t speed_max_um_s;         ///< fastest width speed accepted (um/s)
    int32_t approach_speed_um_s;    ///< width speed at the width hint (um/s)
    int32_t approach_zone_um;       ///< slowing starts this far outside the hint (um)
    int32_t approach_force_mN;      ///< stall force cap before contact (mN), at most the target
    int32_t contact_drop_permille;  ///< finger slowed by this fraction of its peak speed (1/1000)
    int32_t contact_drop_min_um_s;  ///< and by at least this much (um/s): speed reading steps
    int32_t contact_force_permille; ///< while pressing above this fraction of the cap (1/1000)
    int32_t contact_min_mN;         ///< and above this force (mN)
    uint32_t contact_cruise_us;     ///< no new peak speed this long: cruising, pressing is contact
    uint32_t contact_time_us;       ///< both conditions this long (us)
    uint32_t start_grace_us;        ///< a finger at rest this long after the start is blocked (us)
    uint32_t contact_relax_us;      ///< CONTACT: drive released this long before the ramp (us)
    int32_t contact_relax_full_mN;  ///< targets at or above this do not relax (mN): boosted
    uint32_t settle_time_us;        ///< CONTACT: at target and still this long -> HOLDING (us)
    int32_t still_speed_um_s;       ///< CONTACT: finger speed counted as still, settled (um/s)
    int32_t slip_shift_um;          ///< HOLDING: object centre moved this far -> SLIP (um)
    int32_t slip_width_um;          ///< HOLDING: width changed this far -> SLIP (um)
    uint32_t slip_quiet_us;         ///< SLIP: at rest this long -> HOLDING (us)
    int32_t part_lost_um;           ///< width this far below the held width -> PART_LOST (um)
    uint32_t open_blocked_us;       ///< OPENING: at rest short of the target this long -> IDLE (us)
    int32_t width_min_um;           ///< narrowest width (the controller's soft limit) (um)
    int32_t width_max_um;           ///< widest width (the controller's soft limit) (um)
    int32_t width_tol_um;           ///< width counted as reached (um)
    int32_t rest_speed_um_s;        ///< finger speed counted as at rest (um/s)
    uint32_t host_timeout_us;       ///< host watchdog (us); 0 = off
    uint32_t fault_clear_us;        ///< fault conditions absent this long -> leave FAULT (us)
} grasp_cfg_t;

/// What the state machine sees each tick (from the bus and the controller's last output).
typedef struct {
    uint32_t now_us;  ///< firmware time (us)
    bool bus_running; ///< servo bus cycling normally (not bring-up/recovery/fault)
    bool fb_fresh;    ///< fresh feedback from both servos
    uint8_t hw_error; ///< Hardware Error Status of both servos, OR-ed (bits)
    int32_t width_um; ///< jaw width (um)
    int32_t travel_um[FORCE_N_FINGERS];     ///< closing travel per finger (um)
    int32_t speed_um_s[FORCE_N_FINGERS];    ///< closing speed per finger (um/s)
    int32_t force_est_mN;                   ///< grip force estimate (mN)
    int32_t force_load_mN[FORCE_N_FINGERS]; ///< per-finger force from Present Load (mN)
    int32_t setpoint_mN;                    ///< controller set-point after the last tick (mN)
    uint16_t ctrl_limits;                   ///< FORCE_LIM_* bits of the last tick
    bool tactile_contact; ///< tactile onset since the last tick (tactile issue wires it)
    bool tactile_slip;    ///< tactile slip since the last tick
} grasp_in_t;

/// State machine instance.
typedef struct {
    grasp_cfg_t cfg;                     ///< tuning
    uint8_t state;                       ///< grasp_state_t
    uint8_t fault_from;                  ///< state FAULT interrupted
    uint16_t fault_code;                 ///< why FAULT (tfg_err_t)
    uint32_t since_us;                   ///< entry time of the state (us)
    bool ready;                          ///< servos have run with good feedback at least once
    int32_t target_mN;                   ///< grasp force (mN)
    int32_t ceiling_mN;                  ///< grasp ceiling (mN)
    int32_t speed_um_s;                  ///< commanded width speed (um/s)
    int32_t hint_um;                     ///< expected object width (um), 0 = none
    int32_t goal_width_um;               ///< OPENING target (um)
    int16_t raw_pwm[FORCE_N_FINGERS];    ///< CALIBRATING drive (counts)
    int32_t peak_um_s[FORCE_N_FINGERS];  ///< CLOSING: fastest closing speed so far, per finger
    uint32_t peak_t_us[FORCE_N_FINGERS]; ///< when each finger last set its peak (us)
    bool cond_on;                        ///< the watched condition held last tick
    uint32_t cond_since_us;              ///< since when it holds (us)
    bool seed_pending;                   ///< next SQUEEZE tick starts the set-point from seed_mN
    int32_t seed_mN;                     ///< set-point to start SQUEEZE from (mN)
    int32_t anchor_width_um;             ///< width when HOLDING began (um)
    int32_t anchor_centre_um;            ///< object centre offset when HOLDING began (um)
    bool frozen;                         ///< force may not rise (host lost)
    bool host_seen;                      ///< host heard at least once
    bool host_lost;                      ///< host watchdog expired
    uint32_t host_last_us;               ///< last time the host was heard (us)
    uint32_t good_since_us;              ///< fault conditions absent since (us)
    uint16_t last_limits;                ///< FORCE_LIM_* of the previous tick (edge detection)
    uint32_t now_us;                     ///< time of the last tick (us)
    int32_t last_force_mN;               ///< grip force estimate of the last tick (mN)
    grasp_event_t evq[GRASP_EVQ_LEN];    ///< event ring
    uint8_t ev_head;                     ///< oldest event's slot
    uint8_t ev_n;                        ///< events queued (count)
    uint32_t ev_dropped;                 ///< oldest events overwritten (count)
} grasp_sm_t;

/// Defaults for the reference build.
grasp_cfg_t grasp_default_cfg(void);

/// Start in IDLE, not ready, at now_us.
void grasp_init(grasp_sm_t *sm, const grasp_cfg_t *cfg, uint32_t now_us);

/// One tick: update the state from *in and fill the controller command *cmd.
void grasp_step(grasp_sm_t *sm, const grasp_in_t *in, force_ctrl_cmd_t *cmd);

/// Close on an object: force and ceiling (mN; ceiling 0 = 45 N), width speed (um/s; 0 =
/// default), expected width (um; 0 = unknown). Clamped values are used and reported.
tfg_err_t grasp_cmd_grasp(grasp_sm_t *sm, uint32_t now_us, int32_t force_mN, int32_t ceiling_mN,
                          int32_t speed_um_s, int32_t width_hint_um);

/// New target force while closing or holding (mN), clamped to the grasp ceiling.
tfg_err_t grasp_cmd_set_force(grasp_sm_t *sm, uint32_t now_us, int32_t force_mN);

/// Let go: ramp the force to zero, then open to width_um (0 = fully) at speed_um_s (um/s;
/// 0 = speed_max_um_s: nothing is touched while opening).
tfg_err_t grasp_cmd_release(grasp_sm_t *sm, uint32_t now_us, int32_t width_um, int32_t speed_um_s);

/// Stop: no drive, IDLE (an explicit host decision, reported like any transition).
tfg_err_t grasp_cmd_stop(grasp_sm_t *sm, uint32_t now_us);

/// Calibration: drive each finger with the given PWM (counts), from IDLE or CALIBRATING.
tfg_err_t grasp_cmd_calib_drive(grasp_sm_t *sm, uint32_t now_us,
                                const int16_t pwm[FORCE_N_FINGERS]);

/// The host was heard at now_us (any valid frame); commands count too.
void grasp_host_alive(grasp_sm_t *sm, uint32_t now_us);

/// Queue an event stamped t_us (the oldest is dropped when full).
void grasp_event(grasp_sm_t *sm, uint32_t t_us, uint8_t type, uint8_t why, uint16_t code,
                 int32_t value);

/// Pop the oldest event; false if none.
bool grasp_pop_event(grasp_sm_t *sm, grasp_event_t *out);

/// True in the states where the object is squeezed at the target force (CONTACT..PART_LOST).
bool grasp_is_force_state(uint8_t state);

/// Printable state name ("HOLDING"), "?" if unknown.
const char *grasp_state_name(uint8_t state);

#endif
