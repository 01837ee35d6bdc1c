# SPDX-License-Identifier: Apache-2.0
"""Closed-loop holds through the firmware's own grasp (hil_sim.scenarios.grasp_campaign).

One sampled object per type with the simulated unit's `tfg calib force --sim`
calibration (calib/sim_unit.json), a shortened carry; the 100-per-type figures
are the command's (firmware/core/force/RESULTS.md).
"""

from __future__ import annotations

import pytest

from hil_sim.plant import KINDS, sample_object
from hil_sim.scenarios import grasp_campaign as gc
from hil_sim.scenarios.grip_rig import SIM_UNIT_CALIB, load_calib

SHORT = gc.Protocol(table_hold_s=0.3, carry_s=0.3)


@pytest.fixture(scope="module")
def sim_unit(firmware_lib):
    return load_calib(SIM_UNIT_CALIB)


@pytest.mark.parametrize("kind", KINDS)
def test_a_window_middle_grasp_of_each_type_holds_without_overshoot(sim_unit, kind):
    trial = gc.run_trial(gc.object_for(kind, 0), sim_unit, protocol=SHORT)
    assert trial.hold_state == "HOLDING", trial
    assert trial.failures == [], trial
    assert trial.overshoot_pct <= 10.0, trial
    assert trial.end_state == "HOLDING"


def test_closing_on_a_chip_at_3_N_breaks_it(sim_unit):
    trial = gc.run_trial(gc.object_for("chip", 0), sim_unit, target_mN=gc.CHIP_BREAK_mN,
                         protocol=SHORT)
    assert "break" in trial.failures


def test_too_little_force_on_a_heavy_tofu_is_counted_as_slip_and_drop(sim_unit):
    heavy = sample_object("tofu", 0).with_(width_m=0.05, height_m=0.05, depth_m=0.05,
                                           mass_kg=0.13, mu_static=0.5, mu_kinetic=0.4)
    trial = gc.run_trial(heavy, sim_unit, target_mN=600, protocol=SHORT)
    assert {"slip", "drop"} <= set(trial.failures)
    (summary,) = gc.summarise([trial])
    assert summary.held_pct == 0.0 and summary.failures["drop"] == 1


def test_campaign_samples_are_reproducible_one_by_one():
    assert gc.object_for("tomato", 3, seed=1) == gc.object_for("tomato", 3, seed=1)
    assert gc.object_for("tomato", 3, seed=1) != gc.object_for("tomato", 4, seed=1)


def test_a_missing_calibration_file_says_how_to_make_one(tmp_path):
    with pytest.raises(ValueError, match="tfg calib force --sim"):
        load_calib(str(tmp_path / "nope.json"))


def test_the_campaign_command_shows_its_grasps_unless_quiet(sim_unit, capsys):
    args = ["--n", "1", "--kinds", "tofu", "--chip-n", "1", "--jobs", "1"]
    assert gc.main(args) == 0
    shown = capsys.readouterr()
    assert shown.err.splitlines() == ["tfg: grasps: 1/1", "tfg: chips at 3 N: 1/1"]
    assert "tofu" in shown.out
    assert gc.main([*args, "-q"]) == 0
    assert capsys.readouterr().err == ""


def test_tfg_bench_grasps_runs_the_campaign_and_writes_its_trials(sim_unit, capsys, tmp_path):
    import json

    from tfg.cli.main import main as tfg

    out = tmp_path / "trials.json"
    assert tfg(["bench", "grasps", "--n", "1", "--kinds", "tofu", "--chip-n", "0", "--jobs",
                "1", "--json", str(out)]) == 0
    rows = [line.split() for line in capsys.readouterr().out.splitlines()]
    tofu = next(r for r in rows if r and r[0] == "tofu")
    assert tofu[1] == "1"  # one object of the type, grasped
    trials = json.loads(out.read_text())["trials"]
    assert [t["kind"] for t in trials] == ["tofu"]
    with pytest.raises(SystemExit) as exc:  # a usage error: one line, exit 2
        tfg(["bench", "grasps", "--kinds", "banana"])
    assert exc.value.code == 2
