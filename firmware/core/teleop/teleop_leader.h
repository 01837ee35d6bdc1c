// SPDX-License-Identifier: Apache-2.0
// The teleoperation leader's emulated spring. The leader device is the gripper's
// mechanism with finger rings: the operator squeezes the rings closed, and each ring's
// servo pushes back open with the force of a virtual spring (preload plus stiffness
// times the squeeze past the rest width, plus damping on the ring speed). The XL430 has
// no current sensing, so the same module also estimates the operator's force from the
// PWM applied, the ring speed (back-EMF), the winding temperature (the drive scale) and
// the unit's calibration table, with the friction band it cannot see through.
//
// Frames: travel and speed are the force controller's (closing positive). A spring
// force is positive when it pushes the ring open, against the operator's squeeze; the
// PWM it asks for is therefore negative. The most push (TELEOP_PUSH_LIMIT_mN) is a
// bound on the motor's own force, whatever the settings and the feedback say.
#ifndef TELEOP_LEADER_H
#define TELEOP_LEADER_H

#include <stdbool.h>
#include <stdint.h>

#include "force/force_calib.h"
#include "tfg_limits.h"

#define TELEOP_PUSH_LIMIT_mN                                                                       \
    TFG_LIMIT_TELEOP_PUSH_MAX_mN            ///< most a ring may ever push a finger (mN)
#define TELEOP_STIFFNESS_MAX_mN_per_mm 5000 ///< stiffest spring accepted (mN per mm)
#define TELEOP_DAMPING_MAX_mN_per_mm_s 200  ///< most damping accepted (mN per mm/s)

/// Operator-force estimate quality.
typedef enum {
    TELEOP_Q_BAD = 0,      ///< no fresh feedback: the estimate is the last one, not a reading
    TELEOP_Q_DEGRADED = 1, ///< moving, accelerating, inside the friction band or at the push limit
    TELEOP_Q_GOOD = 2,     ///< ring at rest and settled: within the stated band of the truth
} teleop_quality_t;

/// The spring the operator feels (each ring alike).
typedef struct {
    int32_t stiffness_mN_per_mm; ///< force per mm of squeeze past the rest width (mN/mm)
    int32_t preload_mN;          ///< force as soon as a ring is squeezed past rest (mN)
    int32_t rest_width_um;       ///< ring opening where the spring starts (um)
    int32_t damping_mN_per_mm_s; ///< force per mm/s of ring speed, resisting it (mN per mm/s)
    int32_t push_max_mN;         ///< most push; never above TELEOP_PUSH_LIMIT_mN (mN)
} teleop_spring_t;

/// Tuning (fixed at init; units in the names).
typedef struct {
    int32_t stall_speed_um_s;     ///< ring speed below which it counts as at rest (um/s)
    int32_t settle_us;            ///< at rest this long before the estimate is good (us)
    int32_t accel_max_um_s2;      ///< speed change above which the ring is accelerating (um/s^2)
    int32_t speed_per_count_um_s; ///< free ring speed per PWM count: the back-EMF (um/s)
    int32_t bemf_permille;        ///< share of the back-EMF the drive makes up (1/1000)
    int32_t bemf_max_um_s;        ///< ring speed the back-EMF share stops growing at (um/s)
    int32_t fric_permille;        ///< share of running friction the drive makes up (1/1000)
    bool dither;                  ///< carry sub-count PWM over ticks (sigma-delta)
} teleop_cfg_t;

/// What one tick sees of the rings (the force controller's observation).
typedef struct {
    bool valid[FORCE_N_FINGERS];          ///< feedback present and fresh
    int32_t travel_um[FORCE_N_FINGERS];   ///< closing travel from fully open (um)
    int32_t speed_um_s[FORCE_N_FINGERS];  ///< closing speed (um/s)
    int16_t present_pwm[FORCE_N_FINGERS]; ///< PWM the servo applied (counts)
    int32_t scale_q16[FORCE_N_FINGERS];   ///< PWM per newton against the table's (Q16, 65536 = 1)
} teleop_in_t;

/// Result of one tick.
typedef struct {
    int16_t pwm[FORCE_N_FINGERS];       ///< Goal PWM (counts, closing positive)
    int32_t spring_mN[FORCE_N_FINGERS]; ///< spring force asked, after the limit (mN)
    int32_t motor_mN[FORCE_N_FINGERS];  ///< motor force of the applied PWM, stall terms (mN)
    int32_t op_mN[FORCE_N_FINGERS];     ///< operator's squeeze on each ring, estimate (mN)
    uint8_t quality[FORCE_N_FINGERS];   ///< teleop_quality_t per ring
    int32_t op_force_mN;                ///< operator's squeeze, both rings averaged (mN)
    uint8_t op_quality;                 ///< teleop_quality_t, the worse ring's
    int32_t band_mN;                    ///< at rest the truth is motor_mN +- this (mN)
    bool limited;                       ///< the push limit cut the drive this tick
} teleop_out_t;

/// Leader state.
typedef struct {
    teleop_cfg_t cfg;                         ///< tuning
    teleop_spring_t spring;                   ///< spring in force (checked)
    const force_calib_t *cal;                 ///< active calibration (owned by the caller)
    int32_t dither_q8[FORCE_N_FINGERS];       ///< sigma-delta residue (Q8 counts)
    int32_t last_speed_um_s[FORCE_N_FINGERS]; ///< previous tick's speed (um/s)
    int8_t dir[FORCE_N_FINGERS];              ///< last motion: +1 closing, -1 opening, 0 none
    uint32_t rest_us[FORCE_N_FINGERS];        ///< how long the ring has been at rest (us)
    int32_t last_op_mN[FORCE_N_FINGERS];      ///< last estimate (mN), kept while blind
} teleop_leader_t;

/// Defaults for the reference build.
teleop_cfg_t teleop_default_cfg(void);

/// The spring a leader starts with: soft, no preload, rest at rest_width_um (um).
teleop_spring_t teleop_default_spring(int32_t rest_width_um);

/// Start with cfg, the default spring for cal's open width, and cal (kept by pointer).
void teleop_init(teleop_leader_t *t, const teleop_cfg_t *cfg, const force_calib_t *cal);

/// Swap the calibration (already checked).
void teleop_set_calib(teleop_leader_t *t, const force_calib_t *cal);

/// Take a spring; every field is clamped to what the module allows (push to the limit).
/// Returns true if nothing had to be clamped.
bool teleop_set_spring(teleop_leader_t *t, const teleop_spring_t *s);

/// Spring force (mN, positive pushes open) for a ring travel (um) and closing speed
/// (um/s) under the spring in force, the push limit applied.
int32_t teleop_spring_force_mN(const teleop_leader_t *t, int32_t travel_um, int32_t speed_um_s);

/// One tick: dt_us since the previous one; fills *out. Blind rings get no drive.
void teleop_step(teleop_leader_t *t, const teleop_in_t *in, uint32_t dt_us, teleop_out_t *out);

/// Forget motion history and dither (entering the mode).
void teleop_reset(teleop_leader_t *t);

#endif
