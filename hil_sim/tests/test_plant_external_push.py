# SPDX-License-Identifier: Apache-2.0
"""Gripper plant: an external push on the carriages (a teleoperation leader's finger rings).

With no object and Goal PWM 0, a push under the chain's breakaway friction leaves the fingers
where they are; a push well over it closes both fingers (finger 2 is mirrored: the push must
close it too), and a pull opens them. At PWM 0 the driver shorts the winding, so the back-EMF
brakes the fingers (~3.3 N per mm/s): 3 N less friction creeps at ~0.8 mm/s.
"""

from __future__ import annotations

from hil_sim.plant import GripperPlant
from hil_sim.plant.scripted import enable_pwm_mode, run_for, set_pwm

JAW_W = 0.060


def _plant(push_N: float) -> GripperPlant:
    plant = GripperPlant.build(None, jaw_width_m=JAW_W)
    enable_pwm_mode(plant)
    set_pwm(plant, 0)
    plant.set_external_push(lambda _i, _x, _v: push_N)
    return plant


def test_a_push_over_friction_closes_both_fingers_and_a_pull_opens_them():
    closed = _plant(3.0)
    run_for(closed, 0.5)
    t1, t2 = closed.pulley_travel_m
    start = 0.5 * (closed.params.max_width_m - JAW_W)
    assert t1 > start + 2e-4 and t2 > start + 2e-4
    opened = _plant(-3.0)
    run_for(opened, 0.5)
    assert all(t < start - 2e-4 for t in opened.pulley_travel_m)


def test_a_push_under_the_breakaway_friction_moves_nothing():
    plant = _plant(0.3)  # the reference build's friction is 0.45 N running, more at rest
    run_for(plant, 0.5)
    start = 0.5 * (plant.params.max_width_m - JAW_W)
    assert all(abs(t - start) < 1e-5 for t in plant.pulley_travel_m)
