# SPDX-License-Identifier: Apache-2.0
"""The PWM a calibration may ask for, and a measured map carried up to 45 N.

The firmware clamps every drive, the calibration drive included, at the PWM that
presses 45 N (firmware/core/force/force_ctrl.c). Until a unit's own table is stored
(a table with calib_id 0 was not measured on this unit) that is the strongest build's
45 N PWM, where a nominal unit presses about 34 N; afterwards it is the smaller of the
reference build's and the stored table's. A step above the clamp would be pressed at
the clamp and read as a flat top, so a calibration leaves such steps out, measures at
the highest PWM it may use, and extends the map along its straight top to 45 N.
"""

from __future__ import annotations

import math

from tfg.link import messages

#: Share of the clamp a step may use: the firmware scales its clamp with the housing's
#: temperature against 25 degC (copper, -0.39 %/K), so at 15 degC it sits 3.9 % lower.
STEP_SHARE = 0.96
HARD_CEILING_N = messages.HARD_CEILING_mN / 1000
#: Readings at or above this share of the top reading fit the top line (the map is
#: straight above the friction band: stall torque follows the PWM duty).
TOP_LINE_SHARE = 0.5


def clamp_counts(calib_id: int, points_mN: list[tuple[int, int]]) -> int:
    """The firmware's 25 degC clamp (counts) under the stored table: its calib_id and its
    points [(pwm_counts, force_mN)]."""
    if calib_id == 0:
        return messages.PWM_45N_UNCALIBRATED
    top_pwm = float(points_mN[-1][0])
    for (pa, fa), (pb, fb) in zip(points_mN, points_mN[1:], strict=False):
        if fb >= messages.HARD_CEILING_mN:
            top_pwm = pa + (pb - pa) * (messages.HARD_CEILING_mN - fa) / (fb - fa)
            break
    return min(messages.PWM_45N_NOMINAL, int(math.floor(top_pwm)))


def drivable_steps(pwms: tuple[int, ...], clamp: int) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """(steps to drive, steps left out) of a sweep under the clamp (counts): the steps the
    clamp could flatten are left out and the highest usable PWM takes their place."""
    top = int(math.floor(clamp * STEP_SHARE))
    kept = tuple(p for p in pwms if p <= top)
    dropped = tuple(p for p in pwms if p > top)
    if dropped and (not kept or kept[-1] < top):
        kept += (top,)
    return kept, dropped


def reach_ceiling(table: list[tuple[int, float]]) -> list[tuple[int, float]]:
    """``table`` [(pwm_counts, force_N)] with a last point at 45 N (or at the most PWM any
    table may use) along the least-squares line of its top readings, if it stops short.
    The point's PWM is rounded down, so it never presses more than its force says."""
    if table[-1][1] >= HARD_CEILING_N or len(table) < 2:
        return list(table)
    top = [(p, f) for p, f in table if f >= TOP_LINE_SHARE * table[-1][1]]
    if len(top) < 2:
        top = table[-2:]
    n = len(top)
    mp = sum(p for p, _ in top) / n
    mf = sum(f for _, f in top) / n
    sxx = sum((p - mp) ** 2 for p, _ in top)
    slope = sum((p - mp) * (f - mf) for p, f in top) / sxx
    if slope <= 0:
        return list(table)
    last_p, last_f = table[-1]
    pwm = min(messages.PWM_ABS_MAX,
              int(math.floor(last_p + (HARD_CEILING_N - last_f) / slope)))
    if pwm <= last_p:
        return list(table)
    return [*table, (pwm, round(last_f + slope * (pwm - last_p), 4))]


def left_out_note(dropped: tuple[int, ...], clamp: int) -> str:
    """One line for the user on steps a sweep leaves out under the clamp (counts)."""
    return (f"PWM steps {', '.join(map(str, dropped))} left out: the firmware clamps at "
            f"{clamp} counts under this table (45 N on the strongest build until the unit's "
            "own table is stored); the map is carried to 45 N along its top line; push it "
            "and calibrate again to measure the top")
