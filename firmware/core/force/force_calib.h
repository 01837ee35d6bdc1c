// SPDX-License-Identifier: Apache-2.0
// Per-unit calibration of the fingertip force against Goal PWM at stall.
//
// The XL430 has no current control: at stall its motor current, hence its
// torque, follows the applied voltage, i.e. the PWM duty. So the grip force
// is a monotone function of PWM above a friction offset. This module holds
// that function as a table of measured points, checks a table before it is
// used (a table is outside data: it may be wrong, stale or hostile), and
// interpolates both ways in integer arithmetic. PWM is carried in Q8 (1/256
// of a count) so that sub-count set-points survive until the dither.
#ifndef FORCE_CALIB_H
#define FORCE_CALIB_H

#include <stdbool.h>
#include <stdint.h>

#include "tfg_err.h"
#include "tfg_limits.h"

#define FORCE_CALIB_SCHEMA_VERSION 1u ///< layout/meaning version of force_calib_t (integer)
#define FORCE_CALIB_MAX_POINTS 32u    ///< most points in one table (count)
#define FORCE_CALIB_MIN_POINTS 2u     ///< fewest points in one table (count)
#define FORCE_N_FINGERS 2u            ///< fingers (one servo each)

// The limits live in the link schema ([limits]), so host and firmware cannot disagree.
#define FORCE_HARD_CEILING_mN TFG_LIMIT_HARD_CEILING_mN ///< grip force nothing may exceed (mN)
#define FORCE_MIN_mN TFG_LIMIT_MIN_FORCE_mN             ///< smallest commandable grip force (mN)
#define FORCE_PWM_FULL_SCALE TFG_LIMIT_PWM_FULL_SCALE   ///< Goal PWM for 100 % duty (counts)
#define FORCE_PWM_ABS_MAX                                                                          \
    TFG_LIMIT_PWM_ABS_MAX ///< PWM no table may need for its top point (counts)
// 45 N * 8.5 mm / 1.5 N*m * 885 = 225.7, plus 2.3 counts of friction (the 0.45 N floor),
// rounded down: 227 presses 44.95 N on the nominal unit (the simulated one measures 0.2 N
// per count over the 0.45 N floor). That is the clamp of every mode once a unit's own table
// is stored (a table's calib_id is non-zero), and the table's own 45 N PWM clamps tighter.
// Without a measured table the firmware cannot know how strong this unit's motors are, so
// it clamps where the strongest build the spread allows reaches 45 N: torque constant
// +15 %, winding -10 %, pulley -3 % and friction x0.3 give 45 N at 171.3 + 0.7 counts,
// rounded down (the simulated strongest unit presses 44.75 N at 171). A nominal unit then
// tops out near 34 N until it is calibrated; the calibration extends its table to 45 N.
// Both clamps are scaled up only as far as the housing sensor shows the copper warmer.
#define FORCE_PWM_45N_NOMINAL TFG_LIMIT_PWM_45N_NOMINAL ///< PWM for 45 N, reference build (counts)
#define FORCE_PWM_45N_UNCALIBRATED                                                                 \
    TFG_LIMIT_PWM_45N_UNCALIBRATED ///< PWM for 45 N, strongest build (counts)
#define FORCE_PWM_45N_REF_dC 250   ///< temperature of FORCE_PWM_45N_NOMINAL (0.1 degC)
// At stall the motor current, hence the force, follows PWM duty times the supply. The
// 45 N PWMs are the datasheet's 12 V figures, and a table is taken as measured at 12 V
// (the record does not say): a higher supply scales every PWM down by 12 V / supply, a
// lower one up, and the clamps only ever down, so a wrong low reading cannot raise them.
#define FORCE_SUPPLY_REF_dV 120 ///< supply of the 45 N PWMs and of a table (0.1 V)
#define FORCE_SUPPLY_MIN_dV 60  ///< lowest supply compensated for, the XL430's minimum (0.1 V)
#define FORCE_SUPPLY_MAX_dV 140 ///< highest, its default Max Voltage Limit (0.1 V)
#define FORCE_PWM_Q 8           ///< fractional bits of Q8 PWM values

// Bounds on a table segment's slope. The datasheet gives ~200 mN per count (1.5 N*m
// stall torque at 885 counts over an 8.5 mm pulley); a table outside half to twice that
// describes another machine, or a broken fit.
#define FORCE_CALIB_SLOPE_MIN_mN                                                                   \
    TFG_LIMIT_CALIB_SLOPE_MIN_mN_per_count ///< least slope a table may have (mN per PWM count)
#define FORCE_CALIB_SLOPE_MAX_mN                                                                   \
    TFG_LIMIT_CALIB_SLOPE_MAX_mN_per_count ///< most slope a table may have (mN per PWM count)

/// One measured point of the map.
typedef struct {
    uint16_t pwm;      ///< Goal PWM held at stall (counts, 1/885 of full drive)
    uint16_t reserved; ///< zero (keeps the layout free of padding)
    int32_t force_mN;  ///< grip force measured at that PWM (mN)
} force_calib_point_t;

/// A unit's calibration: force map, friction, temperature, jaw zero.
typedef struct {
    uint16_t schema_version; ///< FORCE_CALIB_SCHEMA_VERSION of the writer (integer)
    uint16_t n_points;       ///< valid entries in pts (count)
    uint32_t unit_id;        ///< serial number of the gripper this is for (0: generic)
    uint32_t calib_id;       ///< identifies this calibration run (e.g. its Unix time, s)
    int16_t ref_temp_dC;     ///< winding temperature during the calibration (0.1 degC)
    uint16_t pwm_breakaway;  ///< PWM that starts a resting finger moving (counts)
    uint16_t pwm_running;    ///< PWM below which a moving finger stops (counts)
    uint16_t reserved;       ///< zero
    int32_t
        pos_open_counts[FORCE_N_FINGERS]; ///< Present Position with the jaw fully open (1/4096 rev)
    uint32_t travel_um_per_rev;           ///< finger travel per servo revolution (um)
    uint32_t width_open_um;               ///< jaw width when fully open (um)
    force_calib_point_t pts[FORCE_CALIB_MAX_POINTS]; ///< points, PWM and force increasing
} force_calib_t;

/// Check a table; expect_unit_id 0 accepts any unit. TFG_OK or the first thing wrong.
tfg_err_t force_calib_check(const force_calib_t *c, uint32_t expect_unit_id);

/// The reference build's table derived from datasheet numbers (see force_calib_default.c).
const force_calib_t *force_calib_default(void);

/// PWM (Q8 counts) the table gives for force_mN at the calibration temperature: 0 for no
/// force, linear from pwm_running up to the first point, flat beyond the last.
int32_t force_calib_pwm_q8(const force_calib_t *c, int32_t force_mN);

/// Grip force (mN) the table gives for a stall PWM (Q8 counts); 0 at or below pwm_running,
/// linear from there to the first point, flat beyond the last.
int32_t force_calib_force_mN(const force_calib_t *c, int32_t pwm_q8);

/// Largest force the table covers (mN), never above FORCE_HARD_CEILING_mN.
int32_t force_calib_max_mN(const force_calib_t *c);

/// Replace *active with a checked copy of *next. A table for another unit is refused unless
/// *active is generic (unit 0). On refusal *active is unchanged.
tfg_err_t force_calib_put(force_calib_t *active, const force_calib_t *next);

#define FORCE_CALIB_REC_MAGIC 0x42414354u ///< "TCAB" little-endian: a calibration record
#define FORCE_CALIB_REC_HEADER 12u        ///< magic, version, length, CRC (bytes)
/// Bytes of an encoded record: header plus the packed table.
#define FORCE_CALIB_REC_BYTES (FORCE_CALIB_REC_HEADER + 36u + 8u * FORCE_CALIB_MAX_POINTS)

/// Serialise c (little-endian, fixed layout) with magic and CRC-32 into out; returns bytes.
uint32_t force_calib_encode(const force_calib_t *c, uint8_t out[FORCE_CALIB_REC_BYTES]);

/// Parse a record of n bytes into *c (not checked beyond framing: call force_calib_check).
tfg_err_t force_calib_decode(const uint8_t *rec, uint32_t n, force_calib_t *c);

/// CRC-32 (IEEE 802.3, reflected, init and final XOR 0xFFFFFFFF) of n bytes.
uint32_t force_crc32(const uint8_t *p, uint32_t n);

#endif
