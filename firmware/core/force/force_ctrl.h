// SPDX-License-Identifier: Apache-2.0
// Force controller: from what the grasp state machine wants (squeeze at a
// force, move to a width, nothing) and the servos' feedback to one Goal PWM
// per finger, plus the force and width estimates reported each tick.
//
// Sign convention: positive PWM closes the jaw on both fingers. Bring-up sets
// Drive Mode "reverse" on the mirrored servo, so in each servo's user frame
// positive PWM, positive velocity and increasing Present Position all mean
// "closing" (checked against hil_sim's XL430 in tests/test_force_*.py).
//
// The 45 N hard ceiling is enforced twice: the force set-point is clamped to
// min(grasp ceiling, 45 N, table top), and as the very last step each finger's
// PWM magnitude is clamped to the PWM the table gives for that force and to
// the datasheet's PWM for 45 N (FORCE_PWM_45N_NOMINAL, which no table can
// raise), both scaled for the coolest plausible winding (the housing sensor),
// so no path (centring, speed loop, breakaway kick, dither, calibration drive,
// a table that under-reports force) can push harder.
#ifndef FORCE_CTRL_H
#define FORCE_CTRL_H

#include <stdbool.h>
#include <stdint.h>

#include "force_calib.h"

/// What the controller is asked to do this tick.
typedef enum {
    FORCE_CTRL_OFF = 0,     ///< no drive: PWM 0
    FORCE_CTRL_SQUEEZE = 1, ///< regulate the grip force at the set-point
    FORCE_CTRL_MOVE = 2,    ///< move to a width at a speed, stall force capped
    FORCE_CTRL_RAW = 3,     ///< calibration: host PWM, datasheet 45 N cap and soft limits only
} force_ctrl_mode_t;

/// Limits that acted this tick (bit set).
enum {
    FORCE_LIM_CEILING = 1u << 0, ///< force request above the grasp ceiling / 45 N / table top
    FORCE_LIM_PWM = 1u << 1,     ///< a finger's PWM hit the hard PWM clamp
    FORCE_LIM_WIDTH = 1u << 2,   ///< a soft jaw limit cut the drive
    FORCE_LIM_SLEW = 1u << 3,    ///< the set-point is still slewing to the target
    FORCE_LIM_BOOST = 1u << 4,   ///< driving above the set-point toward a raised target
};

/// Tuning (fixed at init; units in the names).
typedef struct {
    int32_t slew_mN_per_ms;        ///< largest set-point change (mN per ms)
    int32_t width_min_um;          ///< soft limit: narrowest width driven to (um)
    int32_t width_max_um;          ///< soft limit: widest width driven to (um)
    int32_t limit_zone_um;         ///< drive toward a soft limit fades to 0 over this (um)
    int32_t centre_deadband_um;    ///< SQUEEZE: finger travel difference left alone (um)
    int32_t centre_gain_q8_per_mm; ///< SQUEEZE: centring PWM (Q8) per mm beyond the deadband
    int32_t centre_max_q8;         ///< SQUEEZE: largest centring PWM (Q8 counts)
    int32_t move_centre_per_s;     ///< MOVE: finger speed correction per um of imbalance (1/s)
    int32_t speed_per_count_um_s;  ///< free-running finger speed per PWM count (um/s)
    int32_t free_load_permille;    ///< share of a free finger's PWM Present Load shows (1/1000)
    int32_t squeeze_ff_permille;  ///< SQUEEZE: share of a closing finger's speed PWM added (1/1000)
    int32_t vel_gain_q8_per_mm_s; ///< MOVE: PWM (Q8) per mm/s of finger speed error
    int32_t pos_gain_per_s;       ///< MOVE: width speed per um of distance to go (1/s)
    int32_t width_tol_um;         ///< MOVE: distance counted as arrived (um)
    int32_t stall_speed_um_s;     ///< finger speed below which it counts as at rest (um/s)
    int32_t tempco_ppm_per_K;     ///< winding resistance rise (ppm/K): 3900 for copper
    int32_t learn_min_speed_um_s; ///< MOVE: free running at least this fast teaches speed/count
    int32_t squeeze_ff_max_um_s;  ///< SQUEEZE: finger speed the speed share stops growing at
    int32_t boost_min_target_mN;  ///< SQUEEZE boost: only toward targets at least this (mN)
    int32_t boost_permille;       ///< SQUEEZE boost: extra force per target force (1/1000)
    int32_t boost_min_mN;         ///< boost: least extra force (mN), for a speed worth reading
    int32_t boost_max_mN;         ///< boost: most extra force (mN)
    int32_t boost_stop_permille;  ///< boost ends this share short of the target (1/1000) ...
    int32_t boost_stop_min_mN;    ///< ... or this many mN short, whichever is more (mN)
    uint32_t boost_lead_us;       ///< boost end looks this far ahead along the force's rise (us)
    int32_t boost_stiff_mN_per_mm; ///< stiffest grip the chain allows (mN per mm of width)
    uint32_t boost_min_us;         ///< a boost lasts at least this long (us)
    uint32_t boost_max_us;         ///< a boost lasts at most this long (us)
    bool dither;                   ///< carry sub-count PWM over ticks (sigma-delta)
} force_ctrl_cfg_t;

/// Feedback of one tick, per finger (raw servo units unless named).
typedef struct {
    bool valid[FORCE_N_FINGERS];               ///< feedback present and fresh
    int16_t present_pwm[FORCE_N_FINGERS];      ///< Present PWM (counts)
    int16_t present_load[FORCE_N_FINGERS];     ///< Present Load (0.1 %, inferred by the servo)
    int32_t present_velocity[FORCE_N_FINGERS]; ///< Present Velocity (0.229 rpm)
    int32_t present_position[FORCE_N_FINGERS]; ///< Present Position (1/4096 rev)
    int16_t winding_dC[FORCE_N_FINGERS];       ///< winding temperature to compensate for (0.1 degC)
    int16_t sensor_dC[FORCE_N_FINGERS];        ///< housing sensor (0.1 degC): bounds the winding
    uint16_t supply_dV[FORCE_N_FINGERS];       ///< servo input voltage (0.1 V), 0 if not read
} force_ctrl_fb_t;

/// Command of one tick.
typedef struct {
    uint8_t mode;       ///< force_ctrl_mode_t
    bool freeze_up;     ///< SQUEEZE: the set-point may fall but not rise (host lost, fault)
    bool seed;          ///< SQUEEZE: start the set-point from seed_mN (contact: no dip)
    int32_t seed_mN;    ///< set-point to start from when seed (mN)
    bool boost;         ///< SQUEEZE: drive above a newly raised target until the force nears it
    int32_t force_mN;   ///< SQUEEZE: target grip force (mN)
    int32_t ceiling_mN; ///< per-grasp ceiling (mN); clamped to 45 N
    int32_t width_um;   ///< MOVE: target width (um)
    int32_t speed_um_s; ///< MOVE: width speed, both fingers together (um/s)
    int32_t cap_mN;     ///< MOVE: most force the closing drive may press with at stall (mN)
    int16_t raw_pwm[FORCE_N_FINGERS]; ///< RAW: PWM per finger (counts)
} force_ctrl_cmd_t;

/// Result of one tick.
typedef struct {
    int16_t pwm[FORCE_N_FINGERS];           ///< Goal PWM to send (counts)
    int32_t setpoint_mN;                    ///< force set-point after clamps and slew (mN)
    int32_t width_um;                       ///< jaw width (um)
    int32_t travel_um[FORCE_N_FINGERS];     ///< each finger's closing travel from fully open (um)
    int32_t speed_um_s[FORCE_N_FINGERS];    ///< each finger's closing speed (um/s)
    int32_t force_pwm_mN[FORCE_N_FINGERS];  ///< force from Present PWM through the table (mN)
    int32_t force_load_mN[FORCE_N_FINGERS]; ///< force from Present Load through the table (mN)
    int32_t force_move_mN[FORCE_N_FINGERS]; ///< force from Present PWM less the speed's share (mN)
    int32_t force_est_mN;                   ///< grip force estimate (mN), see force_ctrl.c
    int32_t pwm_hard_q8[FORCE_N_FINGERS];   ///< hard PWM clamp this tick (Q8 counts)
    uint16_t limits;                        ///< FORCE_LIM_* bits
} force_ctrl_out_t;

/// Controller state.
typedef struct {
    force_ctrl_cfg_t cfg;               ///< tuning
    const force_calib_t *cal;           ///< active calibration (owned by the caller, checked)
    int32_t setpoint_mN;                ///< slewed force set-point (mN)
    int32_t dither_q8[FORCE_N_FINGERS]; ///< sigma-delta residue (Q8 counts)
    uint8_t last_mode;                  ///< mode of the previous tick (force_ctrl_mode_t)
    int32_t spc_q8[FORCE_N_FINGERS];    ///< learnt free speed per PWM count (um/s, Q8)
    bool boosting;                      ///< a boost is on
    int32_t boost_for_mN;               ///< the target the last boost was for (mN)
    uint32_t boost_us;                  ///< how long the boost has been on (us)
    int32_t boost_w0_um;                ///< jaw width when the boost began (um)
    int32_t boost_from_mN;              ///< the target before the raise the boost is for (mN)
    int32_t boost_v_slow_um_s;          ///< closing speed smoothed over ~8 ms (um/s)
    int32_t boost_n;                    ///< samples in the boost's force-squeeze fit (count)
    int64_t boost_sum_s;                ///< fit sums: squeeze (um) ...
    int64_t boost_sum_f;                ///< ... force estimate (mN) ...
    int64_t boost_sum_ss;               ///< ... squeeze squared (um^2) ...
    int64_t boost_sum_sf;               ///< ... squeeze times force (um*mN)
} force_ctrl_t;

/// Defaults for the reference build.
force_ctrl_cfg_t force_ctrl_default_cfg(void);

/// Start with cfg and a checked calibration cal (kept by pointer).
void force_ctrl_init(force_ctrl_t *c, const force_ctrl_cfg_t *cfg, const force_calib_t *cal);

/// Swap the calibration (already checked); the set-point is kept.
void force_ctrl_set_calib(force_ctrl_t *c, const force_calib_t *cal);

/// One tick: dt_us since the previous tick; fills *out. Without valid feedback of both fingers
/// MOVE and RAW drive nothing; SQUEEZE goes on through the table from the last values given
/// (it needs no feedback), so a servo's short recovery does not drop the object.
void force_ctrl_step(force_ctrl_t *c, const force_ctrl_cmd_t *cmd, const force_ctrl_fb_t *fb,
                     uint32_t dt_us, force_ctrl_out_t *out);

/// Temperature scale R(T)/R(T_cal) for a winding at temp_dC (Q16, 65536 = 1).
int32_t force_ctrl_temp_scale_q16(const force_ctrl_t *c, int16_t temp_dC);

/// PWM per newton against the table's: the temperature scale times the supply's,
/// FORCE_SUPPLY_REF_dV / supply_dV (0: not read, taken as the reference) (Q16, 65536 = 1).
int32_t force_ctrl_drive_scale_q16(const force_ctrl_t *c, int16_t temp_dC, uint16_t supply_dV);

/// What the feedback alone says (width, travel, speed, force estimates) into *out, no drive.
void force_ctrl_observe(const force_ctrl_t *c, const force_ctrl_fb_t *fb, force_ctrl_out_t *out);

#endif
