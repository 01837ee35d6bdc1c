# SPDX-License-Identifier: Apache-2.0
"""Monotone fit of calibration readings: flags, residuals, friction floor."""

from __future__ import annotations

import pytest

from tfg.calib.fit import fit_points, friction_running, isotonic


def _line(pwms, slope=0.2, run=5):
    return [(p, slope * (p - run)) for p in pwms]


def test_isotonic_pools_a_violating_pair_into_their_mean() -> None:
    assert isotonic([1.0, 3.0, 2.0, 4.0]) == [1.0, 2.5, 2.5, 4.0]


def test_isotonic_leaves_monotone_data_alone() -> None:
    assert isotonic([0.5, 1.0, 7.0]) == [0.5, 1.0, 7.0]


def test_clean_linear_readings_fit_with_zero_residual_and_no_flags() -> None:
    fit = fit_points(_line([8, 12, 20, 45, 90, 150, 230]))
    assert fit.flagged == []
    assert fit.residual_rms_N == pytest.approx(0.0, abs=1e-9)
    assert [p for p, _ in fit.table] == [8, 12, 20, 45, 90, 150, 230]


def test_friction_floor_is_where_the_lowest_segment_reaches_zero() -> None:
    fit = fit_points(_line([10, 20, 45, 90], run=6))
    assert fit.pwm_running_counts == 6
    assert friction_running([(10, 1.0), (20, 3.0)]) == 5


def test_negative_reading_is_flagged_and_not_used() -> None:
    readings = _line([8, 12, 20, 45, 90])
    readings[1] = (12, -1.0)
    fit = fit_points(readings)
    assert fit.points[1].flags == ["negative"]
    assert 12 not in [p for p, _ in fit.table]


def test_reading_that_falls_with_pwm_is_flagged_decreasing() -> None:
    readings = _line([8, 12, 20, 45, 90, 150])
    readings[3] = (45, 2.0)  # below the 3 N at PWM 20
    fit = fit_points(readings)
    assert fit.points[3].flags == ["decreasing"]
    assert all(p.used for i, p in enumerate(fit.points) if i != 3)


def test_reading_far_off_the_fit_is_flagged_noisy_and_neighbours_are_kept() -> None:
    readings = _line([8, 12, 20, 45, 90, 120, 150, 230])
    readings[4] = (90, readings[4][1] + 3.0)  # still monotone, 3 N high
    fit = fit_points(readings)
    assert fit.points[4].flags == ["noisy"]
    assert [p.pwm_counts for p in fit.flagged] == [90]
    assert fit.residual_rms_N < 0.01


def test_zero_reading_below_the_friction_floor_is_flagged_not_fitted() -> None:
    readings = [(3, 0.0)] + _line([8, 12, 20])
    fit = fit_points(readings)
    assert fit.points[0].flags == ["below_floor"]
    assert fit.table[0][0] == 8


def test_steps_must_rise_in_pwm() -> None:
    with pytest.raises(ValueError, match="strictly increasing"):
        fit_points([(10, 1.0), (10, 2.0)])


def test_too_few_usable_readings_is_an_error() -> None:
    with pytest.raises(ValueError, match="usable readings"):
        fit_points([(10, -1.0), (20, 3.0)])


def test_stick_slip_steps_at_the_bottom_are_left_out_as_friction_band() -> None:
    # The readings of a unit with three times the chain friction (hil_sim unit 0): the
    # step at PWM 7 sticks, so 7 -> 8 rises 0.46 N per count, more than any motor can.
    readings = [(7, 0.378), (8, 0.841), (9, 1.092), (10, 1.343), (12, 1.848), (15, 2.599),
                (20, 3.859), (45, 10.138)]
    fit = fit_points(readings)
    assert [p.pwm_counts for p in fit.flagged] == [7]
    assert fit.points[0].flags == ["friction_band"]
    assert fit.table[0][0] == 8
    assert fit.pwm_running_counts == 4  # from the 0.25 N per count line through 8..10


def test_a_steep_bottom_is_kept_when_no_map_would_be_left_without_it() -> None:
    fit = fit_points([(7, 0.3), (8, 0.8)])  # the stored-table check then refuses it
    assert fit.points[0].used and fit.table[0][0] == 7


def test_steps_stuck_flat_at_the_bottom_are_left_out_as_friction_band() -> None:
    # hil_sim unit 37 of seed 0 (x2.6 chain friction): PWM 7-10 only hold what the
    # approach left (0.33 N) before the finger breaks away near 11.
    readings = [(7, 0.331), (8, 0.337), (9, 0.334), (10, 0.334), (12, 1.132), (15, 1.728),
                (20, 2.695), (30, 4.68), (45, 7.6), (65, 11.6)]
    fit = fit_points(readings)
    assert [p.pwm_counts for p in fit.flagged] == [7, 8, 9, 10]
    assert fit.table[0][0] == 12
