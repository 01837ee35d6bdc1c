# SPDX-License-Identifier: Apache-2.0
"""Sampled gripper units: the drawn spread reaches the simulated servos and transmission."""

from __future__ import annotations

import math

import pytest

from hil_sim.plant import GripperParams
from hil_sim.plant.units import UnitRanges, _servo_base, nominal_unit, sample_unit, sample_units


def test_unit_factors_of_one_reproduce_the_datasheet_servo():
    base = _servo_base(GripperParams(), 1.0, 1.0)
    assert base.stall_torque_Nm == pytest.approx(1.5)
    assert base.stall_current_A == pytest.approx(1.4)
    assert base.no_load_speed_rpm == pytest.approx(61.0)


def test_torque_constant_and_resistance_factors_land_in_the_servo_model():
    gp = GripperParams()
    nominal = gp.servo_params(_servo_base(gp, 1.0, 1.0))
    varied = gp.servo_params(_servo_base(gp, 1.15, 0.9))
    assert varied.torque_constant_Nm_per_A / nominal.torque_constant_Nm_per_A == pytest.approx(1.15)
    assert varied.winding_resistance_ohm / nominal.winding_resistance_ohm == pytest.approx(0.9)
    # The gears' own viscous loss is kept: the no-load speed is the motor's consequence.
    assert varied.viscous_friction_Nm_s_per_rad == pytest.approx(
        nominal.viscous_friction_Nm_s_per_rad, rel=1e-6)


def test_every_drawn_factor_stays_inside_its_range_and_units_differ():
    r = UnitRanges()
    units = sample_units(40, seed=3)
    for u in units:
        f = u.factors
        assert r.friction_factor[0] <= f["friction_factor"] <= r.friction_factor[1]
        kt_lo, kt_hi = r.torque_constant_factor
        assert kt_lo <= f["torque_constant_factor"] <= kt_hi
        assert all(abs(h) <= 40 for h in f["horn_offset_counts"])
        t = u.params.transmission
        assert t.rail_coulomb_friction_N == pytest.approx(
            GripperParams().transmission.rail_coulomb_friction_N * f["friction_factor"])
        assert u.params.pad.stiffness_N_per_m == pytest.approx(2.0e4 * f["pad_stiffness_factor"])
        assert u.load_cell.tare_error_N == f["load_cell_tare_error_N"]
    frictions = sorted(u.factors["friction_factor"] for u in units)
    assert frictions[0] < 0.6 and frictions[-1] > 1.8  # log-uniform over x0.3..x3
    assert len({u.factors["torque_constant_factor"] for u in units}) == 40


def test_a_unit_is_the_same_drawn_alone_or_in_a_batch():
    assert sample_units(5, seed=9)[4].factors == sample_units(6, seed=9)[4].factors
    again = sample_unit(__import__("numpy").random.default_rng((9, 7919, 4)), 4)
    assert again.factors == sample_units(5, seed=9)[4].factors


def test_horn_offsets_move_the_open_stop_reading():
    u = sample_units(1, seed=1)[0]
    h1, h2 = u.factors["horn_offset_counts"]
    a1, a2 = u.params.transmission.open_angle_rad
    assert a1 * 4096 / (2 * math.pi) == pytest.approx(200 + h1)
    assert -a2 * 4096 / (2 * math.pi) == pytest.approx(200 + h2)
    assert nominal_unit().params == GripperParams()


def test_the_running_friction_skips_steps_that_only_hold_the_approach():
    # hil_sim unit 21 of seed 0: PWM 7-10 read the same 0.39 N, then the line rises.
    from hil_sim.scenarios.grip_rig import _running_pwm

    pts = [(7, 389), (8, 389), (9, 388), (10, 389), (12, 1183), (15, 1750)]
    assert _running_pwm(pts) == 9  # the 12 -> 15 line (0.19 N per count) crosses 0 at 9.9
    assert _running_pwm([(10, 1000), (20, 3000)]) == 5
