// SPDX-License-Identifier: Apache-2.0
// Position controller (position mode, `move_to`): the jaw width follows a
// trapezoidal reference (speed and acceleration limited) to a target, both
// fingers kept centred, each finger's PWM from a PD law on its share of the
// width error plus the reference speed's feed-forward.
//
// Force limit: the XL430 in PWM mode has no current loop. The drive of a finger
// is bounded by the PWM the active calibration gives for the ceiling (scaled for
// the winding temperature), a fixed voltage, in both directions, at any speed. At
// stall that presses the ceiling; while moving the motor's torque-speed line
// takes force off in proportion to speed, and that slope is what keeps the
// impact under the ceiling:
//
//   finger on a part of stiffness k (N/m per side), effective moving mass m,
//   drive F_c - c*v (F_c: ceiling, c: torque-speed slope at the fingertip):
//     m x'' + c x' + k x = F_c,  x(0) = 0,  x'(0) = v0 <= v_t = F_c / c
//   With zeta = c / (2 sqrt(k m)) >= 1 the force k*x rises to F_c without
//   overshoot for any approach speed up to the terminal speed v_t (the overdamped
//   solution from x = 0 at v0 <= F_c / c never crosses F_c / k), and a
//   finger driven at no more than F_c cannot arrive faster than v_t. Below
//   zeta = 1 the overshoot is the step response's exp(-pi zeta / sqrt(1-zeta^2)):
//   1.5 % at zeta 0.8, 10 % at zeta 0.6.
//   m = (J_rotor N^2 + J_gear) / r^2 = (5e-8 * 258.5^2 + 2e-5) / 8.5e-3^2 = 46.5 kg
//       (N: gear ratio, XL430 datasheet; rotor and gear inertia: typical figures,
//       the simulator's; carriage 40 g and pulley add < 1 %),
//   c = T_stall / (w_0 r^2) = 1.5 / (6.39 * 8.5e-3^2) = 3250 N*s/m
//       (datasheet stall torque and no-load speed at 12 V; ~15 % less with the
//       winding 40 K hotter, R up),
//   so zeta >= 1 up to k = c^2 / (4 m) = 57 N/mm (42 N/mm hot, still zeta 0.93 at
//   50 N/mm: < 0.1 % overshoot), zeta >= 0.6 up to 158 N/mm. The soft pad in
//   series (20 N/mm) only lowers k. Assumes the 12 V supply the table was made at,
//   friction only helping, and no back-EMF allowance: an allowance of the measured
//   speed cancels c and turns the contact into an undamped step onto a spring,
//   which peaks near twice the ceiling whatever the speed (measured: 2 N -> 3.5 N).
// The closing speed is therefore limited to terminal_frac of that terminal speed
// ((cap - pwm_running) * speed_per_count per finger): ~0.9 mm/s jaw at 2 N,
// ~20 mm/s at 45 N. The ceiling is never above 45 N nor the table's top, and the
// force controller's hard PWM clamp still applies after this module.
//
// Reports what a WSG-50 user expects: MOVING, then ARRIVED (within the
// tolerance and at rest) or BLOCKED (at rest short of the target: something
// is in the way). BLOCKED keeps pressing toward the target at the
// ceiling-limited PWM (a hold), until the next command. Gearbox friction keeps
// whatever squeeze the stop left (the falling branch, harder than the table's
// rising one): on BLOCKED the drive lets go for relax_us, so the object pushes
// the fingers back, then presses again from below (the branch the calibration
// measured), its PWM limit rising over press_ramp_us.
//
// Pure: no hardware, no clock; the caller passes the elapsed time.
#ifndef POS_CTRL_H
#define POS_CTRL_H

#include <stdbool.h>
#include <stdint.h>

#include "force_calib.h"
#include "tfg_err.h"

/// Move state (numbers travel to the host: append only).
typedef enum {
    POS_IDLE = 0,    ///< no move commanded: no drive
    POS_MOVING = 1,  ///< following the reference to the target
    POS_ARRIVED = 2, ///< at the target within the tolerance, holding it
    POS_BLOCKED = 3, ///< stopped short of the target; pressing at most the ceiling
} pos_state_t;

/// Tuning (units in the names).
typedef struct {
    int32_t width_min_um;       ///< narrowest target accepted (um)
    int32_t width_max_um;       ///< widest target accepted (um)
    int32_t speed_default_um_s; ///< jaw speed when a command gives 0 (um/s)
    int32_t speed_max_um_s;     ///< fastest jaw speed accepted (um/s)
    int32_t
        terminal_frac_q8;   ///< jaw speed limit as a fraction of the ceiling's terminal speed (Q8)
    int32_t accel_um_s2;    ///< reference acceleration and deceleration (um/s^2)
    int32_t kp_q8_per_mm;   ///< finger PWM (Q8 counts) per mm of its position error
    int32_t kd_q8_per_mm_s; ///< finger PWM (Q8 counts) per mm/s of its speed error
    int32_t speed_per_count_um_s; ///< free-running finger speed per PWM count (um/s)
    int32_t arrive_tol_um;        ///< width error counted as arrived (um)
    int32_t block_err_um;         ///< width error that, at rest, counts as blocked (um)
    int32_t rest_speed_um_s;      ///< finger speed below which it counts as at rest (um/s)
    uint32_t settle_us;           ///< within tolerance and at rest this long -> ARRIVED (us)
    uint32_t blocked_us;          ///< at rest beyond block_err_um this long -> BLOCKED (us)
    uint32_t relax_us;            ///< BLOCKED: no drive this long before pressing again (us)
    uint32_t press_ramp_us;       ///< BLOCKED: PWM limit back up to the ceiling's over this (us)
} pos_ctrl_cfg_t;

/// Feedback of one tick (from force_ctrl_observe).
typedef struct {
    bool valid;                          ///< fresh feedback from both fingers
    int32_t width_um;                    ///< jaw width (um)
    int32_t travel_um[FORCE_N_FINGERS];  ///< each finger's closing travel from fully open (um)
    int32_t speed_um_s[FORCE_N_FINGERS]; ///< each finger's closing speed (um/s)
    int32_t scale_q16[FORCE_N_FINGERS];  ///< winding R(T)/R(T_cal) per finger (Q16, 65536 = 1)
} pos_ctrl_in_t;

/// Controller state.
typedef struct {
    pos_ctrl_cfg_t cfg;       ///< tuning
    const force_calib_t *cal; ///< active calibration (owned by the caller, checked)
    uint8_t state;            ///< pos_state_t
    int32_t target_um;        ///< commanded width (um)
    int32_t speed_um_s;       ///< cruise jaw speed of the move (um/s)
    int32_t ceiling_mN;       ///< force limit of the move (mN), at most 45 N and the table top
    bool ref_started;         ///< the reference has been seeded from the measured width
    int64_t ref_nm;           ///< reference width (nm: sub-um steps accumulate exactly)
    int32_t ref_v_um_s;       ///< reference width rate (um/s, negative while closing)
    uint32_t arrive_us;       ///< how long the arrived condition has held (us)
    uint32_t block_us;        ///< how long the blocked condition has held (us)
    uint32_t relax_left_us;   ///< BLOCKED: time left without drive (us)
    uint32_t press_us;        ///< BLOCKED: time pressing again since the relax (us)
} pos_ctrl_t;

/// Defaults for the reference build.
pos_ctrl_cfg_t pos_ctrl_default_cfg(void);

/// Start IDLE with cfg and a checked calibration cal (kept by pointer).
void pos_ctrl_init(pos_ctrl_t *p, const pos_ctrl_cfg_t *cfg, const force_calib_t *cal);

/// Swap the calibration (already checked); a move in progress uses it from the next tick.
void pos_ctrl_set_calib(pos_ctrl_t *p, const force_calib_t *cal);

/// Start a move to width_um (um) at speed_um_s (um/s; 0 = default) pressing at most ceiling_mN
/// (mN; 0 = 45 N). The speed is also limited to pos_ctrl_ceiling_speed_um_s: the drive is held to
/// the ceiling's PWM, and the fingers cannot follow a faster reference. A new move starts from
/// where the reference is now (no jump). Refused with TFG_ERR_GRASP_ARG for a negative speed or
/// ceiling; width, speed and ceiling are clamped to the limits, which returns TFG_ERR_LIMIT_WIDTH /
/// _SPEED / _FORCE (the move still starts).
tfg_err_t pos_ctrl_move(pos_ctrl_t *p, int32_t width_um, int32_t speed_um_s, int32_t ceiling_mN);

/// End the move: IDLE, no drive.
void pos_ctrl_halt(pos_ctrl_t *p);

/// Stop where the jaw is now: the target becomes the present reference (decelerating at the
/// configured rate), the state stays MOVING until it has settled. No effect when IDLE.
void pos_ctrl_stop_here(pos_ctrl_t *p);

/// One tick of dt_us: PWM per finger (Q8 counts, positive closes) into pwm_q8. Returns true when
/// the state changed this tick (MOVING -> ARRIVED / BLOCKED). No drive while IDLE or blind.
bool pos_ctrl_step(pos_ctrl_t *p, const pos_ctrl_in_t *in, uint32_t dt_us,
                   int32_t pwm_q8[FORCE_N_FINGERS]);

/// Largest PWM (Q8 counts) a finger at rest may press with under the move's ceiling, at the
/// calibration temperature: what the table gives for the ceiling.
int32_t pos_ctrl_cap_q8(const pos_ctrl_t *p);

/// Jaw speed (um/s) the move's ceiling allows: terminal_frac_q8 of the speed both fingers reach
/// at the ceiling's PWM (at the calibration temperature).
int32_t pos_ctrl_ceiling_speed_um_s(const pos_ctrl_t *p);

/// Printable move state name ("BLOCKED"), "?" if unknown.
const char *pos_state_name(uint8_t state);

#endif
