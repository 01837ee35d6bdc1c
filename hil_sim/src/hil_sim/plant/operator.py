# SPDX-License-Identifier: Apache-2.0
"""The operator's thumb and finger in a teleoperation leader's rings.

Each finger pushes its ring's carriage through its own compliance: a spring-damper from a
commanded position along the ring's travel (closing positive). A ring encloses the
fingertip, so the finger pulls as well as pushes. The true force on ring i is what
``force_N`` returns at the ring's travel and speed; ``GripperPlant.set_external_push``
applies it at every servo substep.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class FingerParams:
    """Compliance between the commanded finger position and the ring."""

    stiffness_N_per_m: float = 2000.0
    """Assumption: 2 N/mm, the order of a fingertip pulp's stiffness under a few newtons of
    pinch (it stiffens from well under 1 N/mm to several N/mm as the load grows); one
    linear value, since only the ring's side of the loop is being measured."""
    damping_N_s_per_m: float = 20.0
    """Assumption: 20 N*s/m, a lightly damped fingertip (about a tenth of critical against
    the ring's ~46 kg reflected mass at 2 N/mm); it only shapes transients."""


class OperatorFingers:
    """Two fingers, each a spring-damper from a commanded travel (m) and speed (m/s)."""

    def __init__(self, params: FingerParams | None = None) -> None:
        self.params = params or FingerParams()
        self.target_m = [0.0, 0.0]
        self.target_speed_m_s = [0.0, 0.0]

    def command(self, i: int, travel_m: float, speed_m_s: float = 0.0) -> None:
        """Finger i now aims at travel_m (m, closing positive), moving at speed_m_s."""
        self.target_m[i] = travel_m
        self.target_speed_m_s[i] = speed_m_s

    def force_N(self, i: int, travel_m: float, velocity_m_s: float) -> float:
        """Closing force finger i puts on its ring at the ring's travel and speed (N)."""
        p = self.params
        return (p.stiffness_N_per_m * (self.target_m[i] - travel_m)
                + p.damping_N_s_per_m * (self.target_speed_m_s[i] - velocity_m_s))
