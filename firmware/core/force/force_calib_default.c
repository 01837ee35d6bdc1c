// SPDX-License-Identifier: Apache-2.0
// Default calibration of the reference build, from datasheet numbers only.
// Used when no per-unit record is stored; `tfg calib force` replaces it.
//
// Assumptions (each to be replaced by a measurement):
// - XL430-W250-T stall torque 1.5 N*m at 12 V (datasheet) is what the output
//   delivers at 100 % PWM (885 counts), and stall torque scales with PWM.
// - Pulley pitch radius 8.5 mm (the 8-9 mm the paper's 0.2 N/count implies):
//   176.5 N at 100 % PWM, i.e. 199.4 mN per count; 45 N near 25 % PWM.
// - Belt and rail pass the torque on without loss at stall; the force is the
//   same along a parallel finger, so "1 cm from the fingertip" needs no lever.
// - Friction of gearbox, belt and rail is the paper's 0.45 N force floor at
//   the fingertip while moving (2.3 counts: 2, rounded down so the first
//   segment does not under-drive) and 1.4x that to break away (0.63 N, 3.2
//   counts: 4, rounded up so the kick does break away); so the force at stall
//   is 199.4 mN * (PWM - 2). (An earlier table took the XL430's generic
//   10 mN*m gear friction, 6 counts: 1.2 N, more than the whole floor, which
//   left every grasp on the reference build ~0.75 N above its target.)
// - Copper at 25 degC during the calibration.
// - Jaw geometry: fully open (95 mm, the paper's travel) at Present Position
//   200 on both servos, so the 3643-count travel of each finger stays inside
//   one turn of the absolute encoder; travel per turn 2*pi*8.5 mm = 53.4 mm.
#include "force_calib.h"

#define DEF_MN_PER_COUNT_X10 1994 // 199.4 mN per PWM count, times 10
#define DEF_PWM_RUNNING 2u
#define DEF_FORCE(pwm) ((int32_t)((DEF_MN_PER_COUNT_X10 * ((pwm) - (int32_t)DEF_PWM_RUNNING)) / 10))
#define DEF_POINT(pwm)                                                                             \
    {                                                                                              \
        (uint16_t)(pwm), 0u, DEF_FORCE(pwm)                                                        \
    }

static const force_calib_t k_default = {
    .schema_version = FORCE_CALIB_SCHEMA_VERSION,
    .n_points = 9u,
    .unit_id = 0u,
    .calib_id = 0u,
    .ref_temp_dC = 250,
    .pwm_breakaway = 4u,
    .pwm_running = DEF_PWM_RUNNING,
    .reserved = 0u,
    .pos_open_counts = {200, 200},
    .travel_um_per_rev = 53407u,
    .width_open_um = 95000u,
    .pts = {DEF_POINT(8), DEF_POINT(12), DEF_POINT(20), DEF_POINT(40), DEF_POINT(80),
            DEF_POINT(120), DEF_POINT(160), DEF_POINT(200), DEF_POINT(240)},
};

const force_calib_t *force_calib_default(void)
{
    return &k_default;
}
