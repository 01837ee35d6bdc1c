# SPDX-License-Identifier: Apache-2.0
"""The force benchmark's physical bound and one measured grasp (hil_sim.scenarios.force_bench)."""

from __future__ import annotations

import json
import math

import pytest

from hil_sim.plant import sample_object
from hil_sim.scenarios import force_bench as fb


def test_the_bound_on_a_linear_object_is_the_closed_form():
    # Squeeze rate 2 (F_clamp - F) / c over ds/dF = 1/k + chain: the time integrates to
    # (1/k + chain) * c / 2 * ln(F_clamp / (F_clamp - F)).
    obj = sample_object("tofu", 0)
    assert obj.stiffness_exponent == 1.0
    target = 3.5
    c = fb.pad_damping_N_s_per_m()
    comp = 1.0 / obj.stiffness_K + fb.chain_compliance_m_per_N()
    closed = comp * c / 2.0 * math.log(fb.CLAMP_N / (fb.CLAMP_N - target))
    assert fb.physical_bound_s(obj, target) == pytest.approx(closed, rel=0.02)


def test_the_damping_and_chain_come_from_the_servo_and_transmission_parameters():
    # Datasheet-derived: 1.5 N*m stall at 1.4 A and 61 rpm free, 8.5 mm pulley: ~3.25 N*s/mm.
    assert fb.pad_damping_N_s_per_m() == pytest.approx(3250.0, rel=0.02)
    # Two 20 kN/m pads and two 100 kN/m belts in series: 8.3 kN/m.
    assert 1.0 / fb.chain_compliance_m_per_N() == pytest.approx(8333.0, rel=0.01)


def test_a_target_beyond_the_clamp_has_no_finite_bound():
    assert fb.physical_bound_s(sample_object("tofu", 0), 50.0) == math.inf


def test_no_grasp_beats_the_bound_and_the_record_is_strict_json(firmware_lib, tmp_path):
    grasps = fb.run(("tofu",), 1, None, fb.Protocol(record_s=1.0, step_settle_s=0.3,
                                                    track_s=0.3))
    (g,) = grasps
    assert g.bound_ms > 0
    # Nothing physical is faster than the bound: a rise below it means the bound is wrong.
    assert math.isnan(g.rise_ms) or g.rise_ms >= g.bound_ms
    summary = fb.summarise(grasps)
    path = tmp_path / "force.json"
    fb.record(path, grasps, summary, "tfg bench force --samples 1")
    doc = json.loads(path.read_text())  # strict: NaN written as null
    assert doc["format"] == "tfg-force-bench/1" and doc["machine"]["cpus"] >= 1
    assert doc["grasps"][0]["kind"] == "tofu"
    assert "tofu" in path.with_suffix(".md").read_text()


def test_the_bench_shows_its_grasps_unless_json(firmware_lib, capsys, monkeypatch):
    from tfg.cli.main import main as tfg

    args = ["bench", "force", "--samples", "1", "--kinds", "tofu", "--record-s", "0.5"]
    assert tfg(args) == 0
    assert "tfg: grasps: 1/1" in capsys.readouterr().err
    assert tfg(args + ["--json"]) == 0
    assert "grasps" not in capsys.readouterr().err
