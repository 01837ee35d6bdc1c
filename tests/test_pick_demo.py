# SPDX-License-Identifier: Apache-2.0
"""`tfg sim pick`: a cherry tomato picked with force control over the host link."""

from __future__ import annotations

import json
import subprocess
import sys


def test_pick_a_cherry_tomato_end_to_end(tmp_path, firmware_lib):
    png = tmp_path / "pick.png"
    result = subprocess.run([sys.executable, "-m", "tfg.cli.main", "sim", "pick", "--object",
                             "tomato", "--seed", "1", "--png", str(png), "--json"],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["outcome"] == "held"
    assert "HOLDING" in report["states"]
    # The force reached the target (the window's middle) without overshooting it: the
    # tomato's whole window (0.5-7 N) would let a loop that never got there pass.
    target = report["target_N"]
    assert 0.85 * target <= report["peak_force_N"] <= 1.10 * target  # measured: 0.97
    assert png.stat().st_size > 10_000
    assert report["tact_sum_peak"] > 1000  # the pads see the tomato (plotted below the force)
    assert report["tactile_onsets"] >= 1
    # The lift waited for HOLDING, and HOLDING came with the force in its band (measured:
    # 3.62 N of 3.75 N at 2.18 s).
    assert report["t_holding_s"] is not None and report["t_holding_s"] < 5.0
    assert abs(report["holding_true_N"] - target) <= max(0.1, 0.05 * target)


def test_pick_refuses_a_force_outside_the_gripper_range():
    result = subprocess.run([sys.executable, "-m", "tfg.cli.main", "sim", "pick", "--force",
                             "60"], capture_output=True, text=True, timeout=60)
    assert result.returncode == 2
    assert "0.45..45 N" in result.stderr.strip().splitlines()[-1]
