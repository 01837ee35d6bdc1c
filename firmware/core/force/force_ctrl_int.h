// SPDX-License-Identifier: Apache-2.0
// Private to force_ctrl*.c: the pieces of one controller tick.
#ifndef FORCE_CTRL_INT_H
#define FORCE_CTRL_INT_H

#include "force_ctrl.h"

/// |v|, for values far from INT32_MIN.
static inline int32_t ctrl_abs(int32_t v)
{
    return v < 0 ? -v : v;
}

/// v limited to [lo, hi].
static inline int32_t ctrl_clamp(int32_t v, int32_t lo, int32_t hi)
{
    return v < lo ? lo : (v > hi ? hi : v);
}

/// num / den rounded to nearest, halves away from zero; den > 0.
static inline int32_t ctrl_div_round(int32_t num, int32_t den)
{
    return num >= 0 ? (num + den / 2) / den : -((-num + den / 2) / den);
}

/// SQUEEZE: clamp and slew the set-point, PWM per finger through the table, centring.
void ctrl_squeeze(force_ctrl_t *c, const force_ctrl_cmd_t *cmd, force_ctrl_out_t *out,
                  const int32_t scale_q16[FORCE_N_FINGERS], uint32_t dt_us,
                  int32_t pwm_q8[FORCE_N_FINGERS]);

/// MOVE: per-finger speed loop toward the target width, breakaway kick, stall-force cap.
void ctrl_move(force_ctrl_t *c, const force_ctrl_cmd_t *cmd, const force_ctrl_fb_t *fb,
               force_ctrl_out_t *out, const int32_t scale_q16[FORCE_N_FINGERS],
               int32_t pwm_q8[FORCE_N_FINGERS]);

/// SQUEEZE boost: the force to drive with this tick (mN; 0 = none), see force_ctrl_boost.c.
int32_t ctrl_boost(force_ctrl_t *c, const force_ctrl_cmd_t *cmd, const force_ctrl_out_t *out,
                   int32_t target, int32_t ceiling, uint32_t dt_us);

/// MOVE: learn finger i's free-running speed per PWM count at commanded speed v_cmd_um_s.
void ctrl_learn_speed(force_ctrl_t *c, const force_ctrl_fb_t *fb, const force_ctrl_out_t *out,
                      unsigned i, int32_t v_cmd_um_s);

/// Fade drive toward a soft jaw limit to zero (any mode that drives).
void ctrl_soft_limits(const force_ctrl_t *c, force_ctrl_out_t *out,
                      int32_t pwm_q8[FORCE_N_FINGERS]);

#endif
