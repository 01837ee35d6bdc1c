# SPDX-License-Identifier: Apache-2.0
"""Monotone fit of force against PWM, point-by-point flags, friction floor.

The map the firmware stores must rise strictly with PWM, so the fit is an
isotonic (pool-adjacent-violators) regression of the readings that make
sense; readings that do not (negative, falling with PWM, far off the fit) are
flagged and left out, never silently used.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from tfg.calib.clamp import reach_ceiling

#: A reading this far below the last good one (N) is "decreasing", not noise.
DECREASE_TOL_N = 0.05
#: A residual beyond max(NOISY_ABS_N, NOISY_REL * force) marks a reading "noisy".
NOISY_ABS_N = 0.5
NOISY_REL = 0.03
#: Readings at or under this (N) lie below the friction floor: no force yet.
FLOOR_N = 0.05
#: A lowest segment steeper or flatter than this ratio of the upper steps' slope is
#: stick-slip at the friction band, not the motor's map (1).
BAND_SLOPE_RATIO = 1.5


@dataclass
class Point:
    """One calibration step: PWM held (counts), the reference reading (N), verdict."""

    pwm_counts: int
    force_N: float
    fit_force_N: float | None = None
    residual_N: float | None = None
    flags: list[str] = field(default_factory=list)

    @property
    def used(self) -> bool:
        return not self.flags


@dataclass
class Fit:
    """The fitted map: every point with its flags, the table points, residual RMS (N)."""

    points: list[Point]
    table: list[tuple[int, float]]
    residual_rms_N: float
    pwm_running_counts: int

    @property
    def flagged(self) -> list[Point]:
        return [p for p in self.points if p.flags]


def isotonic(values: list[float], weights: list[float] | None = None) -> list[float]:
    """Least-squares non-decreasing fit of values (pool adjacent violators)."""
    w = list(weights) if weights is not None else [1.0] * len(values)
    blocks: list[list[float]] = []  # [mean, weight, count]
    for v, wi in zip(values, w, strict=True):
        blocks.append([v, wi, 1])
        while len(blocks) > 1 and blocks[-2][0] > blocks[-1][0]:
            m2, w2, n2 = blocks.pop()
            m1, w1, n1 = blocks.pop()
            blocks.append([(m1 * w1 + m2 * w2) / (w1 + w2), w1 + w2, n1 + n2])
    out: list[float] = []
    for mean, _w, n in blocks:
        out.extend([mean] * int(n))
    return out


def _flag_sense(points: list[Point]) -> None:
    last_good: float | None = None
    for p in points:
        if not math.isfinite(p.force_N):
            p.flags.append("not_a_number")
        elif p.force_N < -FLOOR_N:
            p.flags.append("negative")
        elif p.force_N <= FLOOR_N:
            p.flags.append("below_floor")
        elif last_good is not None and p.force_N < last_good - DECREASE_TOL_N:
            p.flags.append("decreasing")
        else:
            last_good = p.force_N


def _interp(pwms: list[int], forces: list[float], pwm: int) -> float:
    """Piecewise-linear through (pwms, forces), extended along the end segments."""
    if len(pwms) == 1:
        return forces[0]
    i = 1
    while i < len(pwms) - 1 and pwms[i] < pwm:
        i += 1
    pa, pb, fa, fb = pwms[i - 1], pwms[i], forces[i - 1], forces[i]
    return fa + (fb - fa) * (pwm - pa) / (pb - pa)


def _slope(a: Point, b: Point) -> float:
    return (b.force_N - a.force_N) / (b.pwm_counts - a.pwm_counts)


def _flag_friction_band(points: list[Point]) -> None:
    # Just above the running friction a finger sticks and slips: a low step can press
    # what the approach left (flat: the PWM rose, the force did not) or less than the line
    # through the steps above it says (steep), whatever the motor's torque constant. A
    # unit with much chain friction shows it over several steps. The firmware's map runs
    # linear from the running friction to the first point anyway: leave out, flagged, each
    # lowest step whose segment slope is not within BAND_SLOPE_RATIO of the slope over the
    # upper half of the steps, while at least three steps are left.
    while True:
        used = [p for p in points if p.used]
        if len(used) < 4:
            return
        ref = _slope(used[len(used) // 2], used[-1])
        first = _slope(used[0], used[1])
        if ref <= 0 or 1 / BAND_SLOPE_RATIO <= first / ref <= BAND_SLOPE_RATIO:
            return
        used[0].flags.append("friction_band")


def _fit_used(points: list[Point]) -> None:
    # The table is the isotonic fit of every used reading. A point's residual is taken
    # against the fit of the OTHER readings (leave one out): the isotonic fit passes
    # through any monotone data, so residuals against it would say nothing.
    used = [p for p in points if p.used]
    fitted = isotonic([p.force_N for p in used])
    for i, (p, f) in enumerate(zip(used, fitted, strict=True)):
        p.fit_force_N = f
        others = used[:i] + used[i + 1:]
        if not others:
            p.residual_N = 0.0
            continue
        iso = isotonic([o.force_N for o in others])
        p.residual_N = p.force_N - _interp([o.pwm_counts for o in others], iso, p.pwm_counts)


def _noisy_limit_N(p: Point) -> float:
    return max(NOISY_ABS_N, NOISY_REL * abs(p.fit_force_N or 0.0))


def fit_points(readings: list[tuple[int, float]]) -> Fit:
    """Flag and fit readings [(pwm_counts, force_N)], PWM strictly increasing."""
    pwms = [pwm for pwm, _ in readings]
    if any(b <= a for a, b in zip(pwms, pwms[1:], strict=False)):
        raise ValueError("calibration steps must have strictly increasing PWM")
    points = [Point(int(pwm), float(f)) for pwm, f in readings]
    _flag_sense(points)
    _flag_friction_band(points)
    _fit_used(points)
    # An outlier also spoils its neighbours' leave-one-out residuals: flag the worst
    # reading beyond the limit, refit, repeat.
    while sum(p.used for p in points) > 3:
        worst = max((p for p in points if p.used), key=lambda p: abs(p.residual_N)
                    / _noisy_limit_N(p))
        if abs(worst.residual_N) <= _noisy_limit_N(worst):
            break
        worst.flags.append("noisy")
        worst.fit_force_N = worst.residual_N = None
        _fit_used(points)
    used = [p for p in points if p.used]
    if len(used) < 2:
        raise ValueError(f"only {len(used)} usable readings: a map needs at least 2")
    # Under an uncalibrated unit's clamp the steps stop near 34 N: the map is straight
    # there, so its top line carries it to 45 N.
    table = reach_ceiling(_table(used))
    rms = math.sqrt(sum(p.residual_N**2 for p in used) / len(used))
    return Fit(points, table, rms, friction_running(table))


def _table(used: list[Point]) -> list[tuple[int, float]]:
    # Pooled (tied) fit values would give a flat segment the firmware refuses: merge each
    # tie into one point at its mean PWM.
    table: list[tuple[int, float]] = []
    i = 0
    while i < len(used):
        j = i
        while j + 1 < len(used) and used[j + 1].fit_force_N == used[i].fit_force_N:
            j += 1
        group = used[i:j + 1]
        pwm = int(round(sum(p.pwm_counts for p in group) / len(group)))
        table.append((pwm, used[i].fit_force_N))
        i = j + 1
    return table


def friction_running(table: list[tuple[int, float]]) -> int:
    """PWM where the lowest segment of the map reaches zero force (counts): the running
    friction, what the motor spends before any force reaches the object."""
    (p0, f0), (p1, f1) = table[0], table[1]
    zero = p0 - f0 * (p1 - p0) / (f1 - f0)
    return max(0, min(p0, int(math.floor(zero))))
