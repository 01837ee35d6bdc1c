# SPDX-License-Identifier: Apache-2.0
"""The firmware in TELEOP_LEADER mode, in lockstep with the gripper plant as a leader device.

The leader is the gripper's own mechanism (the same ``GripperPlant``: XL430s, belts,
carriages) with finger rings and no object; ``OperatorFingers`` push the rings through the
fingers' compliance. The true operator force is the fingers' force on the rings.
"""

from __future__ import annotations

from dataclasses import dataclass

from hil_sim.plant.operator import FingerParams, OperatorFingers
from hil_sim.scenarios.grip_rig import PlantRig
from tfg.link.calib_table import CalibTable

MODE_TELEOP_LEADER = 2
TICK_MS = 1.0  # the fingers' command is updated at the bus rate


@dataclass(frozen=True)
class Spring:
    """A leader spring in SI-friendly units (the firmware takes mN and um)."""

    k_N_per_mm: float
    rest_width_mm: float = 80.0
    preload_N: float = 0.0
    damping_N_per_mm_s: float = 0.0
    push_max_N: float = 10.0


@dataclass(frozen=True)
class Hold:
    """Means over a held squeeze (both rings averaged unless named)."""

    travel_mm: float        # true ring travel from the open stop (mm)
    force_N: float          # true finger force on the rings (N)
    est_N: float            # firmware's operator-force estimate (N)
    quality: int            # the worst estimate quality seen in the window (teleop_quality_t)
    speed_pp_mm_s: float    # peak-to-peak true ring speed in the window, worse ring (mm/s)


class LeaderRig:
    """PlantRig without an object, the firmware in leader mode, the operator's fingers on."""

    def __init__(self, *, calib: CalibTable | None = None,
                 fingers: FingerParams | None = None) -> None:
        self.rig = PlantRig(None, calib=calib, tactile=False)
        self.plant = self.rig.plant
        self.fw = self.rig.fw
        self.fingers = OperatorFingers(fingers)
        self._r = self.plant.params.transmission.pulley_radius_m
        self._sign = self.plant.params.transmission.closing_sign
        self.open_mm = self.plant.params.max_width_m * 1e3

    def start(self, spring: Spring) -> int:
        """Bring up, set the spring, enter leader mode with the fingers resting at the rest
        width. Returns the firmware's code for the spring (0, or LIMIT_FORCE if clamped)."""
        self.rig.start()
        rc = self.set_spring(spring)
        rest = self.rest_travel_m(spring)
        for i in (0, 1):
            self.fingers.command(i, rest)
        self.plant.set_external_push(self.fingers.force_N)
        if self.fw.set_mode(MODE_TELEOP_LEADER) != 0:
            raise RuntimeError("the firmware refused TELEOP_LEADER")
        self.run_ms(500)
        return rc

    def set_spring(self, s: Spring) -> int:
        return self.fw.set_leader_spring(int(round(s.k_N_per_mm * 1000)),
                                         int(round(s.preload_N * 1000)),
                                         int(round(s.rest_width_mm * 1000)),
                                         int(round(s.damping_N_per_mm_s * 1000)),
                                         int(round(s.push_max_N * 1000)))

    def rest_travel_m(self, s: Spring) -> float:
        """Each ring's travel at the spring's rest width (m)."""
        return 0.5 * (self.open_mm - s.rest_width_mm) * 1e-3

    def run_ms(self, ms: float) -> None:
        self.rig.run_ms(ms)

    # -- the truth --------------------------------------------------------------------------
    def ring_travel_m(self, i: int) -> float:
        return self.plant.pulley_travel_m[i]

    def ring_speed_m_s(self, i: int) -> float:
        return self._sign[i] * self._r * self.plant.servos[i].velocity_rad_s

    def true_force_N(self, i: int) -> float:
        return self.fingers.force_N(i, self.ring_travel_m(i), self.ring_speed_m_s(i))

    # -- operator actions -----------------------------------------------------------------
    def move_fingers(self, travel_m: float, speed_m_s: float = 0.02) -> None:
        """Both fingers move their command to travel_m at speed_m_s, updated every tick."""
        start = self.fingers.target_m[0]
        step = speed_m_s * TICK_MS * 1e-3
        n = max(1, int(abs(travel_m - start) / step))
        direction = 1.0 if travel_m >= start else -1.0
        for k in range(1, n + 1):
            x = start + (travel_m - start) * k / n
            for i in (0, 1):
                self.fingers.command(i, x, direction * speed_m_s)
            self.run_ms(TICK_MS)
        for i in (0, 1):
            self.fingers.command(i, travel_m, 0.0)

    def hold(self, settle_ms: float = 600.0, window_ms: float = 300.0) -> Hold:
        """Keep the fingers where they are, settle, then average over window_ms."""
        self.run_ms(settle_ms)
        n = int(window_ms / TICK_MS)
        travel = force = est = 0.0
        quality = 2
        speeds: list[list[float]] = [[], []]
        for _ in range(n):
            self.run_ms(TICK_MS)
            st = self.fw.grip_status()
            est += st.op_force_mN / 1000
            quality = min(quality, st.op_quality)
            for i in (0, 1):
                travel += self.ring_travel_m(i) * 1e3 / 2
                force += self.true_force_N(i) / 2
                speeds[i].append(self.ring_speed_m_s(i) * 1e3)
        pp = max(max(s) - min(s) for s in speeds)
        return Hold(travel / n, force / n, est / n, quality, pp)
