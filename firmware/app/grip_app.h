// SPDX-License-Identifier: Apache-2.0
// The grip application: after each bus cycle's feedback it runs the thermal
// estimators, the grasp state machine and the force controller, and hands
// the Goal PWM to the bus app. It owns the active force calibration: loaded
// from non-volatile storage at init (the datasheet default if the stored one
// is missing or refused, with the reason reported), replaced by the host.
// One static instance (no heap). Commands take the firmware time (us).
#ifndef GRIP_APP_H
#define GRIP_APP_H

#include <stdbool.h>
#include <stdint.h>

#include "force/force_calib.h"
#include "force/force_ctrl.h"
#include "force/force_thermal.h"
#include "force/pos_ctrl.h"
#include "grasp/grasp_sm.h"
#include "teleop/teleop_leader.h"
#include "tfg_err.h"

/// Where the active calibration came from.
typedef enum {
    GRIP_CALIB_DEFAULT = 0, ///< datasheet default (nothing usable stored)
    GRIP_CALIB_STORED = 1,  ///< loaded from storage at init
    GRIP_CALIB_HOST = 2,    ///< put by the host since init (and stored)
} grip_calib_source_t;

/// Status flag bits.
enum {
    GRIP_FLAG_READY = 1u << 0,     ///< servos have run with good feedback
    GRIP_FLAG_HOST_LOST = 1u << 1, ///< host watchdog expired
    GRIP_FLAG_FROZEN = 1u << 2,    ///< force may not rise (host lost or fault)
};

/// Configuration (set at init to defaults, replaceable while IDLE).
typedef struct {
    force_ctrl_cfg_t ctrl;       ///< force controller
    grasp_cfg_t grasp;           ///< state machine
    force_thermal_cfg_t thermal; ///< winding estimator (both servos)
    uint8_t thermal_mode;        ///< force_thermal_mode_t
    uint32_t fb_timeout_us; ///< feedback older than this is stale (us); 0: 3 bus periods + 2 ms
    uint32_t fallback_period_us; ///< tick this often without bus cycles (us)
} grip_app_cfg_t;

/// Snapshot for telemetry and tests.
typedef struct {
    uint32_t t_us;        ///< time of the last tick (us)
    uint32_t ticks;       ///< control ticks since init (count)
    uint8_t state;        ///< grasp_state_t
    uint8_t thermal_mode; ///< force_thermal_mode_t in use
    uint8_t calib_source; ///< grip_calib_source_t
    uint8_t flags;        ///< GRIP_FLAG_* bits
    uint16_t calib_err;   ///< why the stored calibration is not in use (tfg_err_t), 0 if it is
    uint16_t limits;      ///< FORCE_LIM_* of the last tick
    uint32_t unit_id;     ///< of the active calibration
    uint32_t calib_id;    ///< of the active calibration
    int32_t target_mN;    ///< grasp target force (mN)
    int32_t ceiling_mN;   ///< grasp ceiling (mN)
    int32_t setpoint_mN;  ///< controller set-point (mN)
    int32_t force_est_mN; ///< grip force estimate (mN)
    int32_t force_pwm_mN[FORCE_N_FINGERS];     ///< estimate from PWM, per finger (mN)
    int32_t force_load_mN[FORCE_N_FINGERS];    ///< estimate from Present Load, per finger (mN)
    int32_t width_um;                          ///< jaw width (um)
    int32_t travel_um[FORCE_N_FINGERS];        ///< closing travel per finger (um)
    int32_t speed_um_s[FORCE_N_FINGERS];       ///< closing speed per finger (um/s)
    int16_t pwm[FORCE_N_FINGERS];              ///< Goal PWM sent (counts)
    int16_t comp_temp_dC[FORCE_N_FINGERS];     ///< temperature compensated for (0.1 degC)
    int16_t model_winding_dC[FORCE_N_FINGERS]; ///< modelled winding (0.1 degC)
    int16_t model_housing_dC[FORCE_N_FINGERS]; ///< modelled housing (0.1 degC)
    uint8_t sensor_C[FORCE_N_FINGERS];         ///< Present Temperature (degC)
    uint16_t reserved;                         ///< zero
    uint32_t events_dropped;                   ///< events lost to a full queue (count)
    int32_t op_force_mN;    ///< TELEOP_LEADER: operator's squeeze on the rings, estimate (mN)
    int32_t op_band_mN;     ///< TELEOP_LEADER: at rest the squeeze is within +- this (mN)
    uint8_t op_quality;     ///< TELEOP_LEADER: teleop_quality_t of op_force_mN
    uint8_t reserved_op[3]; ///< zero
} grip_status_t;

/// Defaults for the reference build.
grip_app_cfg_t grip_app_default_cfg(void);

/// Start: load the calibration from storage, IDLE. bus_period_us: the bus cycle period.
void grip_app_init(uint32_t now_us, uint32_t bus_period_us);

/// Run a control tick if a bus cycle finished since the last one (or the fallback is due).
void grip_app_step(uint32_t now_us);

/// Earliest time a tick is due without bus activity (us).
uint32_t grip_app_next_wakeup_us(void);

/// Replace the configuration (checked); only while IDLE, else TFG_ERR_GRASP_STATE.
tfg_err_t grip_app_set_cfg(const grip_app_cfg_t *cfg);

/// Copy the configuration in use.
void grip_app_get_cfg(grip_app_cfg_t *out);

/// Choose the thermal compensation (force_thermal_mode_t); TFG_ERR_GRASP_ARG if unknown.
tfg_err_t grip_app_set_thermal_mode(uint8_t mode);

/// Commands (see grasp_sm.h); all count as the host being alive.
tfg_err_t grip_app_grasp(uint32_t now_us, int32_t force_mN, int32_t ceiling_mN, int32_t speed_um_s,
                         int32_t width_hint_um);
/// New target force (mN).
tfg_err_t grip_app_set_force(uint32_t now_us, int32_t force_mN);
/// Target force (mN) from the on-board force network (RETAF adaptation): like set_force
/// but not a host command, so the host watchdog keeps running. TFG_ERR_GRASP_STATE
/// (nothing changes) unless in a force state (grasp_is_force_state) and not frozen (host lost,
/// fault); clamped to [FORCE_MIN_mN, grasp ceiling <= 45 N] (TFG_ERR_LIMIT_FORCE[_FLOOR]).
tfg_err_t grip_app_adapt_force(int32_t force_mN);
/// Release and open to width_um (0 = fully) at speed_um_s (um/s, 0 = fastest); never refused
/// for the mode: a position move ends and the gripper is back in force mode.
tfg_err_t grip_app_release(uint32_t now_us, int32_t width_um, int32_t speed_um_s);
/// Stop all drive.
tfg_err_t grip_app_stop(uint32_t now_us);
/// Calibration drive: PWM per finger (counts).
tfg_err_t grip_app_calib_drive(uint32_t now_us, const int16_t pwm[FORCE_N_FINGERS]);
/// The host was heard (any valid frame).
void grip_app_host_alive(uint32_t now_us);
/// A tactile onset (contact) was detected; used at the next tick.
void grip_app_tactile_contact(void);
/// A tactile slip was detected; used at the next tick.
void grip_app_tactile_slip(void);

/// Check, store and activate an encoded calibration record (force_calib_encode layout).
/// Refused (nothing changes) if malformed, invalid, for another unit, or while squeezing.
tfg_err_t grip_app_calib_put(const uint8_t *rec, uint32_t n);

/// Erase the stored calibration and fall back to the default; not while squeezing.
tfg_err_t grip_app_calib_erase(void);

/// Encode the active calibration into out; returns bytes (FORCE_CALIB_REC_BYTES).
uint32_t grip_app_calib_get(uint8_t out[FORCE_CALIB_REC_BYTES]);

/// Copy the status.
void grip_app_status(grip_status_t *out);

/// Control ticks since init (count); cheap, for callers that run on every wake-up.
uint32_t grip_app_ticks(void);

/// Pop the oldest grasp event; false if none.
bool grip_app_pop_event(grasp_event_t *out);

/// Control modes (the link's enums.mode values).
typedef enum {
    GRIP_MODE_FORCE = 0,    ///< grasp force control (grasp / release / set_force)
    GRIP_MODE_POSITION = 1, ///< width control (grip_app_move_to), force limited by a ceiling
    GRIP_MODE_TELEOP_LEADER =
        2, ///< finger-ring leader: the rings render a spring (teleop_leader.h)
} grip_mode_t;

/// Position-mode snapshot.
typedef struct {
    uint8_t mode;       ///< grip_mode_t
    uint8_t move_state; ///< pos_state_t
    int32_t target_um;  ///< move target width (um)
    int32_t ceiling_mN; ///< move force ceiling (mN)
} grip_pos_status_t;

/// Switch mode (grip_mode_t): only while IDLE (TFG_ERR_GRASP_STATE otherwise); leaving
/// POSITION ends the move (no drive). TFG_ERR_GRASP_ARG for a mode this build lacks.
tfg_err_t grip_app_set_mode(uint32_t now_us, uint8_t mode);

/// Leader mode: take a spring (teleop_leader.h); applied at once in any mode. Clamped to what
/// the firmware allows (push at most TELEOP_PUSH_LIMIT_mN): TFG_ERR_LIMIT_FORCE if anything was.
tfg_err_t grip_app_set_leader_spring(const teleop_spring_t *spring);

/// Copy the leader spring in force.
void grip_app_leader_spring(teleop_spring_t *out);

/// Present mode (grip_mode_t).
uint8_t grip_app_mode(void);

/// Position mode: move to width_um (um) at speed_um_s (um/s, 0 = default), pressing at most
/// ceiling_mN (mN, 0 = 45 N). TFG_ERR_GRASP_MODE outside POSITION mode; clamps as pos_ctrl_move.
/// The end is queued as a GRASP_EV_MOVE event (code TFG_OK arrived, TFG_ERR_GRASP_BLOCKED).
tfg_err_t grip_app_move_to(uint32_t now_us, int32_t width_um, int32_t speed_um_s,
                           int32_t ceiling_mN);

/// Copy the position-mode status.
void grip_app_pos_status(grip_pos_status_t *out);

#endif
