# SPDX-License-Identifier: Apache-2.0
"""`tfg calib force --port P`: the calibration procedure on a gripper over the host link.

The same steps as the simulated rig's (``PlantRig.measure_calibration``), driven through
the link's ``calib_drive`` command instead of the firmware's C entry point:

1. friction: with the fingers free (the gauge sits between them with some air), ramp the
   PWM from 1 count until both fingers move (state telemetry's finger velocities);
2. approach: close fast to a few mm outside the gauge, then slowly until it is touched
   (a streaming gauge reads above 0.3 N, or both fingers stop), then let go;
3. steps: each PWM held at least hold_ms, then the gauge is read once it settles;
4. the drive off and the jaw opened (friction would hold the last squeeze); the monotone
   fit, the friction floor, the record (geometry kept from the unit's active record, which
   the procedure reads first).

``LinkDevice`` keeps the drive alive: the firmware drops it when the host falls silent for
its 1 s watchdog, so every wait re-sends calib_drive every ``refresh_s``.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass, field

from tfg.calib.fit import Fit, fit_points
from tfg.calib.record import check_table, unit_id_for
from tfg.link.messages import HARD_CEILING_mN

log = logging.getLogger(__name__)

#: Least hold of each step before the gauge is read (ms), as the simulated rig's.
HOLD_MS = 200
#: Fast approach PWM (counts) and how far outside the gauge it stops (mm).
APPROACH_PWM = 150
APPROACH_MARGIN_MM = 3.0
#: Slow touch PWM (counts) and the reading that counts as touched (N).
TOUCH_PWM = 20
TOUCH_N = 0.3
#: Opening pulse after the touch (counts, s).
BACKOFF_PWM = 20
BACKOFF_S = 0.03
#: A finger faster than this is moving (mm/s): well above the velocity estimate's noise.
MOVING_MM_S = 0.2


class LinkDevice:
    """A gripper (tfg.gripper.Gripper, connected) as the calibration procedure drives it.

    refresh_s: the drive is re-sent at least this often while waiting (the firmware's
    host watchdog is 1 s)."""

    def __init__(self, gripper, refresh_s: float = 0.25) -> None:
        self.g = gripper
        self.refresh_s = refresh_s
        self.pwm: int | None = None  # None: not driving
        self._sent_s = 0.0
        self.samples: list = []  # state samples since the last take_samples()
        self._unsubscribe = gripper.subscribe(self.samples.append)

    def clock(self) -> float:
        """The link's clock (s): simulated time on a lockstep transport."""
        return self.g.t.clock()

    def drive(self, pwm: int) -> None:
        """Both fingers at pwm counts (closing positive), kept alive by wait()."""
        self.g.calib_drive(pwm, pwm)
        self.pwm = pwm
        self._sent_s = self.clock()

    def wait(self, seconds: float) -> None:
        """Let seconds pass, reading telemetry and re-sending the drive in time."""
        end = self.clock() + seconds
        while (left := end - self.clock()) > 0:
            if self.pwm is None:
                self.g.wait(left)
                continue
            due = self._sent_s + self.refresh_s - self.clock()
            if due <= 0:
                self.drive(self.pwm)
                continue
            self.g.wait(min(left, due))

    def state(self):
        """The latest state sample (tfg.gripper.GripperState)."""
        return self.g.state()

    def take_samples(self) -> list:
        """Every state sample received since the last call."""
        out = list(self.samples)
        self.samples.clear()
        return out

    def off(self) -> None:
        """End the drive: the fingers limp, the grasp machine IDLE."""
        if self.pwm is not None:
            self.g.calib_drive(0, 0)
            self.pwm = None
        self.g.stop(hold=False)

    def close(self) -> None:
        self._unsubscribe()


@dataclass
class LinkTable:
    """A measured table in the record's terms (what record.doc_from_table reads)."""

    points: list[tuple[int, int]]  # (PWM counts, force mN)
    pwm_breakaway: int
    pwm_running: int
    ref_temp_dC: int
    pos_open_counts: tuple[int, int]
    travel_um_per_rev: int
    width_open_um: int
    unit_id: int = 0
    calib_id: int = 0


@dataclass
class LinkResult:
    """A finished calibration over the link: table, fit, raw readings, link time (s)."""

    table: LinkTable
    fit: Fit
    raw: list[tuple[int, float]]
    duration_s: float
    breakaway_measured: int
    notes: list[str] = field(default_factory=list)


def measure_breakaway(dev: LinkDevice, dwell_ms: int = 60, limit: int = 40) -> int:
    """Smallest PWM that starts both free fingers moving (counts)."""
    for pwm in range(1, limit):
        dev.drive(pwm)
        dev.take_samples()
        dev.wait(dwell_ms / 1000)
        moving = [False, False]
        for s in dev.take_samples():
            moving = [m or v > MOVING_MM_S for m, v in zip(moving, s.finger_vel_mm_s, strict=True)]
        if all(moving):
            dev.drive(0)
            dev.wait(0.2)
            return pwm
    dev.off()
    raise RuntimeError(
        f"the fingers never moved below {limit} counts: is the jaw blocked "
        "or the gauge already clamped? Open the jaw and run again"
    )


def approach(dev: LinkDevice, gauge_width_mm: float, touched, timeout_s: float = 15.0) -> None:
    """Close fast to APPROACH_MARGIN_MM outside the gauge, then slowly until touched()."""
    if dev.state().width_mm > gauge_width_mm + APPROACH_MARGIN_MM:
        dev.drive(APPROACH_PWM)
        end = dev.clock() + timeout_s
        while dev.state().width_mm > gauge_width_mm + APPROACH_MARGIN_MM:
            if dev.clock() > end:
                dev.off()
                raise RuntimeError(
                    f"the jaw did not reach {gauge_width_mm:g} mm in "
                    f"{timeout_s:g} s: check --gauge-width-mm"
                )
            dev.wait(0.005)
    dev.drive(TOUCH_PWM)
    end = dev.clock() + timeout_s
    while not touched():
        if dev.clock() > end:
            dev.off()
            raise RuntimeError(
                f"nothing touched the fingers within {timeout_s:g} s at "
                f"{TOUCH_PWM} counts: is the gauge between them?"
            )
        dev.wait(0.005)
    # Let go: a short opening pulse sheds the squeeze friction would otherwise hold (a
    # stall is only seen once PWM 20 presses fully), so every step presses from below.
    dev.drive(-BACKOFF_PWM)
    dev.wait(BACKOFF_S)
    dev.drive(0)
    dev.wait(0.3)


def stalled(dev: LinkDevice, samples: int = 10):
    """touched() for gauges that cannot stream: both fingers still for `samples` samples
    after having moved (the gauge stops them)."""
    seen = {"still": 0, "moved": False}

    def check() -> bool:
        for s in dev.take_samples():
            seen["moved"] = seen["moved"] or all(v > MOVING_MM_S for v in s.finger_vel_mm_s)
            still = all(abs(v) < MOVING_MM_S for v in s.finger_vel_mm_s)
            seen["still"] = seen["still"] + 1 if still and seen["moved"] else 0
        return seen["still"] >= samples

    return check


def run_link(
    dev: LinkDevice,
    reader,
    geometry: dict,
    unit: str,
    pwms: tuple[int, ...],
    *,
    gauge_width_mm: float = 20.0,
    hold_ms: int = HOLD_MS,
    touched=None,
    each=None,
) -> LinkResult:
    """The procedure on dev. reader.read(pwm) -> N once the step is held; touched(): the
    approach's contact test (default: the fingers stall); geometry: the active record's
    pos_open_counts / travel_um_per_rev / width_open_um, kept; each(steps, n), if given,
    wraps the stream of PWM steps (a progress display)."""
    from tfg.calib.procedure import check_steps

    check_steps(pwms)  # before anything moves
    t0 = dev.clock()
    st = dev.state()
    if st.mode != "FORCE" or st.grasp_state != "IDLE":
        raise RuntimeError(
            f"the gripper is {st.grasp_state} in {st.mode} mode: release it "
            "and set force mode (`tfg mode force`) first"
        )
    raw: list[tuple[int, float]] = []
    try:
        breakaway = measure_breakaway(dev)
        log.info("breakaway: %d counts", breakaway)
        approach(dev, gauge_width_mm, touched or stalled(dev))
        wrap = each or (lambda it, n: it)
        for k, pwm in wrap(enumerate(pwms, 1), len(pwms)):
            dev.drive(pwm)
            dev.wait(hold_ms / 1000)
            raw.append((pwm, float(reader.read(pwm))))
            log.info("step %d/%d: PWM %d -> %.3f N", k, len(pwms), pwm, raw[-1][1])
            if raw[-1][1] >= HARD_CEILING_mN / 1000:
                # A strong unit reaches 45 N below the 45 N PWM of the reference build: the
                # table now covers the ceiling, and higher steps would load the gauge and
                # the fingers past what the gripper may ever press.
                log.info("45 N reached at PWM %d: no higher steps", pwm)
                break
        temp_C = max(dev.state().servo_temp_C)
    finally:
        dev.off()
    dev.g.release()  # friction would hold the last squeeze: open, as the rig leaves it
    if len([f for _, f in raw if f > 0]) < 2:
        raise ValueError(
            f"readings {raw} have no two positive steps to fit: is the gauge "
            "between the fingers and read in the right unit?"
        )
    fit = fit_points(raw)
    running = fit.pwm_running_counts
    table = LinkTable(
        points=[(p, int(round(f * 1000))) for p, f in fit.table],
        pwm_breakaway=max(breakaway, running),
        pwm_running=running,
        ref_temp_dC=int(round(temp_C * 10)),
        pos_open_counts=tuple(geometry["pos_open_counts"]),
        travel_um_per_rev=int(geometry["travel_um_per_rev"]),
        width_open_um=int(geometry["width_open_um"]),
        unit_id=unit_id_for(unit),
        calib_id=int(time.time()) & 0xFFFFFFFF,
    )
    why = check_table(
        [(p, f / 1000) for p, f in table.points], table.pwm_breakaway, running, temp_C
    )
    if why is not None:
        raise RuntimeError(f"the fit is not a usable map ({why})")
    return LinkResult(table, fit, raw, dev.clock() - t0, breakaway)
