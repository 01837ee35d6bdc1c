# SPDX-License-Identifier: Apache-2.0
"""tfg.calib.clamp: which steps a calibration drives, and the map carried to 45 N."""

from __future__ import annotations

import pytest

from tfg.calib.clamp import clamp_counts, drivable_steps, reach_ceiling
from tfg.link.messages import PWM_45N_NOMINAL, PWM_45N_UNCALIBRATED


def test_a_table_not_measured_on_the_unit_gets_the_strongest_builds_clamp() -> None:
    assert clamp_counts(0, [(8, 1200), (227, 45000)]) == PWM_45N_UNCALIBRATED


def test_a_measured_table_clamps_at_its_own_45_N_never_above_the_nominal() -> None:
    strong = [(10, 2000), (150, 37000), (190, 47000)]  # 45 N at PWM 182
    assert clamp_counts(9, strong) == 182
    weak = [(10, 1000), (280, 40000)]  # tops out under 45 N
    assert clamp_counts(9, weak) == PWM_45N_NOMINAL
    assert clamp_counts(9, [(10, 1000), (160, 30000)]) == 160


def test_steps_the_clamp_could_flatten_are_left_out_and_the_top_usable_one_added() -> None:
    kept, dropped = drivable_steps((8, 30, 120, 150, 180, 225), PWM_45N_UNCALIBRATED)
    assert dropped == (180, 225)
    assert kept == (8, 30, 120, 150, 164)  # 96 % of 171: the clamp at a 15 degC housing
    assert drivable_steps((8, 30, 120), PWM_45N_UNCALIBRATED) == ((8, 30, 120), ())


def test_the_map_is_carried_along_its_top_line_to_45_N() -> None:
    table = [(8, 1.2), (30, 5.6), (90, 17.6), (120, 23.6), (161, 31.8)]  # 0.2 N per count
    out = reach_ceiling(table)
    assert out[:-1] == table
    assert out[-1] == (227, pytest.approx(45.0)) and out[-1][1] <= 45.0
    assert reach_ceiling([(8, 1.2), (230, 45.3)]) == [(8, 1.2), (230, 45.3)]


def test_a_weak_units_carried_point_stops_at_the_most_pwm_a_table_may_use() -> None:
    out = reach_ceiling([(10, 1.0), (100, 11.8), (200, 23.8)])  # 0.12 N per count
    assert out[-1][0] == 300 and out[-1][1] == pytest.approx(35.8)
