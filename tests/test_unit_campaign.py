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
from tfg.link.messages import PWM_45N_UNCALIBRATED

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
def test_a_strong_units_first_calibration_stays_under_45_N_and_its_map_reaches_it(firmware_lib):
    # Unit 0 of seed 0: torque constant x1.15, winding resistance x0.92, so its motor
    # presses ~25 % more per count than the reference build's: 45 N near PWM 185. Before its
    # own table the firmware clamps at the strongest build's 45 N PWM (171 counts).
    from hil_sim.plant import rigid_block
    from hil_sim.scenarios.grip_rig import PlantRig
    from tfg.calib.procedure import run_sim
    from tfg.calib.record import to_calib_table

    unit = uc.sample_unit(np.random.default_rng((0, 7919, 0)), 0)
    assert unit.factors["torque_constant_factor"] / unit.factors["resistance_factor"] > 1.2
    res = run_sim(unit.name, plant=unit, seed=5)
    readings = [(p["pwm_counts"], p["force_N"]) for p in res.doc["points"]]
    assert readings[-1][0] <= PWM_45N_UNCALIBRATED
    assert 35.0 < max(f for _, f in readings) < 45.0
    top_pwm, top_N = res.doc["table"][-1]["pwm_counts"], res.doc["table"][-1]["force_N"]
    assert 44.5 < top_N <= 45.0 and readings[-1][0] < top_pwm < 200
    # The carried point is the unit's own truth: a 45 N grasp on its table presses 45 N.
    rig = PlantRig(rigid_block(0.03, 2e5), jaw_width_m=0.034, tactile=False,
                   params=unit.params, servo_base=unit.servo_base,
                   calib=to_calib_table(res.doc))
    rig.start()
    assert rig.fw.grasp(45_000) == 0
    rig.run_ms(4000)
    assert 45.0 * 0.97 < rig.mean_force_N(50) <= 45.0 * 1.01
