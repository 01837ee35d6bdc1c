# SPDX-License-Identifier: Apache-2.0
"""`tfg calib thermal --port P`: the 20 % PWM drift test on a gripper over the host link.

For each compensation mode (set over the link with ``set_thermal_mode``), the gripper
grasps the gauge at the force its active calibration gives at 20 % PWM, holds for the
test's minutes while the gauge is read every ``sample_s``, lets go, and (on a real unit)
cools for ``cool_s`` before the next mode. Drift = the gauge's reading relative to its
first one of the hold. The winding temperature is not measurable over the link: only the
housing sensor (state telemetry) is recorded; the winding series is NaN.
"""

from __future__ import annotations

import math

from tfg.calib.thermal import LIMITS_PCT, ModeResult
from tfg.link.messages import PWM_45N_UNCALIBRATED

#: 20 % of the XL430's 885-count PWM range: the paper's drive.
DRIVE_PWM = 177


def target_at_pwm_N(table: list[dict], pwm: int = DRIVE_PWM) -> float:
    """The force (N) a calibration table (record "table" rows) gives at pwm counts."""
    pts = [(int(r["pwm_counts"]), float(r["force_N"])) for r in table]
    for (p0, f0), (p1, f1) in zip(pts, pts[1:], strict=False):
        if p0 <= pwm <= p1:
            return f0 + (f1 - f0) * (pwm - p0) / (p1 - p0)
    raise ValueError(
        f"the gripper's calibration spans PWM {pts[0][0]}..{pts[-1][0]}, not "
        f"{pwm}: calibrate it first (`tfg calib force --port P --push`)"
    )


def run_mode(
    g, reader, mode: str, target_N: float, minutes: float, sample_s: float, settle_s: float = 3.0
) -> ModeResult:
    """One mode on gripper g (connected, IDLE, the gauge between the fingers)."""
    g.set_thermal_mode(mode)
    g.grasp(target_N)
    end = g.t.clock() + settle_s
    while g.state().grasp_state != "HOLDING":
        if g.t.clock() > end:
            g.release()
            raise RuntimeError(
                f"mode {mode}: not holding {settle_s:g} s after the grasp "
                f"({g.state().grasp_state}): is the gauge between the fingers?"
            )
        g.wait(0.01)
    g.wait(settle_s)
    t0 = g.t.clock()
    t_s: list[float] = []
    force_N: list[float] = []
    sensor_C: list[float] = []
    try:
        while True:
            t = g.t.clock() - t0
            force_N.append(float(reader.read(DRIVE_PWM)))
            t_s.append(t)
            sensor_C.append(max(g.state().servo_temp_C))
            if t >= minutes * 60.0:
                break
            next_t = min(t + sample_s, minutes * 60.0)  # reading the gauge took some of it
            g.wait(max(0.0, t0 + next_t - g.t.clock()))
    finally:
        g.release()
    start = force_N[0]
    if start <= 0:
        raise RuntimeError(
            f"mode {mode}: the gauge read {start:.3f} N while holding "
            f"{target_N:.2f} N: check its wiring and unit"
        )
    drifts = [100.0 * (f - start) / start for f in force_N]
    return ModeResult(
        mode,
        target_N,
        start,
        force_N[-1],
        drifts[-1],
        max(abs(d) for d in drifts),
        LIMITS_PCT.get(mode),
        t_s,
        force_N,
        [math.nan] * len(t_s),
        sensor_C,
    )


def run_link(
    g,
    reader,
    table: list[dict],
    modes: tuple[str, ...],
    minutes: float,
    sample_s: float = 10.0,
    cool_s: float = 0.0,
) -> list[ModeResult]:
    """The drift test on gripper g, once per mode; cools cool_s between modes."""
    st = g.state()
    if st.mode != "FORCE" or st.grasp_state not in ("IDLE", "NO_PART"):
        raise RuntimeError(
            f"the gripper is {st.grasp_state} in {st.mode} mode: release it "
            "and set force mode first"
        )
    if g.calib_get()[1] == 0:
        raise RuntimeError(
            f"the 20 % PWM drive ({DRIVE_PWM} counts) is above what the firmware presses "
            f"before this unit's own table is stored ({PWM_45N_UNCALIBRATED} counts, 45 N on "
            "the strongest build): calibrate it first (`tfg calib force --port P --push`)"
        )
    target_N = target_at_pwm_N(table)
    out = []
    try:
        for i, mode in enumerate(modes):
            if i and cool_s > 0:
                g.wait(cool_s)
            out.append(run_mode(g, reader, mode, target_N, minutes, sample_s))
    finally:
        g.set_thermal_mode("model")  # the boot default: leave the unit as it would start
    return out
