# SPDX-License-Identifier: Apache-2.0
"""The simulator as a judge (hil_sim.scenarios.unit_campaign): a sampled unit calibrated on
its own noisy load cell, then grasps where physics says they must fail as well as where
they should hold. The 50-unit figures are `tfg bench units`' (results/units/units.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hil_sim.scenarios import unit_campaign as uc
from hil_sim.scenarios.grasp_campaign import Protocol, object_for

SHORT = Protocol(table_hold_s=0.3, carry_s=0.3)


@pytest.fixture(scope="module")
def judged(firmware_lib):
    # Unit 3 of seed 0; the vine's lowest target (0.5 N) cannot pull a stem that takes at
    # least 1 N to detach with at most 2 x 0.9 x 0.5 N of friction; twice past the chip's
    # window top (1.95 N) is above the largest break force a chip is drawn with (1.8 N).
    return uc.run_unit(3, 0, ("chip", "vine_tomato"), (-0.5, 2.0), SHORT)


@pytest.mark.slow
def test_the_unit_is_calibrated_on_its_own_and_holds_at_the_middle(judged):
    assert judged.calib_error is None
    assert judged.factors["friction_factor"] != 1.0
    own = [t for t in judged.trials if t.calib == "unit" and t.fraction == 0.5]
    assert [t.kind for t in own] == ["chip", "vine_tomato"]
    assert all(t.held for t in own), own
    assert 35.0 < judged.force_at_clamp_N < 60.0


@pytest.mark.slow
def test_failures_appear_where_physics_puts_them(judged):
    by = {(t.kind, t.fraction): t for t in judged.trials if t.calib == "unit"}
    assert ("chip", -0.5) not in by  # 0.075 N: under the firmware's floor, not swept
    low_vine = by[("vine_tomato", -0.5)]
    assert low_vine.target_N == pytest.approx(0.5)
    assert "not_detached" in low_vine.failures
    # Commanded past its break force, a chip is either broken or, where the loop stops
    # short, held with HOLDING said out of band: never a clean success.
    crushed = by[("chip", 2.0)]
    assert crushed.target_N > object_for("chip", 3).break_force_N
    assert not (crushed.held and crushed.in_band), crushed
    assert ("break" in crushed.failures) == (crushed.peak_N >= object_for("chip", 3).break_force_N)


@pytest.mark.slow
def test_the_summaries_count_what_the_trials_say(judged, tmp_path):
    mid = uc.middle_summary([judged])
    assert {(m["kind"], m["calib"]) for m in mid} == {
        ("chip", "unit"), ("chip", "default"), ("vine_tomato", "unit"),
        ("vine_tomato", "default")}
    sweep = uc.sweep_summary([judged])
    chip = {s["fraction"]: s for s in sweep if s["kind"] == "chip"}
    hard = next(t for t in judged.trials if t.kind == "chip" and t.fraction == 2.0)
    assert chip[2.0]["held_pct"] == 100.0 * hard.held
    assert chip[2.0]["in_band_pct"] == 100.0 * hard.in_band
    assert chip[2.0]["failures"] == {f: 1 for f in hard.failures}
    assert chip[0.5]["held_pct"] == 100.0
    paths = uc.plot_curves([judged], tmp_path)
    assert [p.name for p in paths] == ["units_chip.png", "units_vine_tomato.png"]
    assert all(p.stat().st_size > 5000 for p in paths)


def test_a_unit_whose_calibration_is_refused_says_why(monkeypatch, firmware_lib):
    import tfg.calib.procedure as proc

    def refuse(*a, **k):
        raise RuntimeError("the fit is not a usable map (test)")

    monkeypatch.setattr(proc, "run_sim", refuse)
    table, at_clamp, why = uc.calibrate(uc.sample_unit(0, 0), seed=1)
    assert table is None and math.isnan(at_clamp) and "usable map" in why


@pytest.mark.slow
def test_a_strong_unit_is_calibrated_up_to_45_N_and_no_further(firmware_lib):
    # Unit 0 of seed 0: torque constant x1.15, winding resistance x0.92, so its motor
    # presses ~25 % more per count than the reference build's: 45 N near PWM 185.
    from tfg.calib.procedure import run_sim

    unit = uc.sample_unit(np.random.default_rng((0, 7919, 0)), 0)
    assert unit.factors["torque_constant_factor"] / unit.factors["resistance_factor"] > 1.2
    res = run_sim(unit.name, plant=unit, seed=5)
    readings = [(p["pwm_counts"], p["force_N"]) for p in res.doc["points"]]
    assert readings[-1][1] >= 45.0 and readings[-1][0] < 225
    assert all(f < 45.0 for _, f in readings[:-1])
    assert readings[-1][1] < 45.0 + 0.3 * 30  # one step of at most 30 counts past it
