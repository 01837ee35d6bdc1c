# SPDX-License-Identifier: Apache-2.0
"""`tfg calib force --sim`: the simulated gripper and load cell, end to end (coarse steps)."""

from __future__ import annotations

import functools
import io
from pathlib import Path

import pytest

from tfg.calib.gauges import ManualGauge
from tfg.calib.record import load_calibration
from tfg.cli.main import main

#: Steps an uncalibrated unit's clamp (171 counts) drives as asked; the map is carried
#: to 45 N along its top line (tfg.calib.clamp).
COARSE = (8, 12, 30, 90, 120, 160)


def _firmware_or_skip() -> None:
    from hil_sim.lockstep import FirmwareNotBuilt

    try:
        from hil_sim.grip_lockstep import GripFirmware
        GripFirmware()
    except FirmwareNotBuilt as exc:
        pytest.skip(str(exc))


@functools.lru_cache(maxsize=1)
def _run():
    from tfg.calib.procedure import run_sim

    return run_sim("simunit", COARSE)


def test_sim_calibration_meets_residual_and_time_budgets() -> None:
    _firmware_or_skip()
    res = _run()
    assert res.fit.flagged == []
    assert res.fit.residual_rms_N <= 0.2
    assert 0 < res.sim_duration_s < 300


def test_sim_calibration_is_pushed_and_reads_back() -> None:
    _firmware_or_skip()
    res = _run()
    assert res.put_rc == 0
    assert res.readback_ok


def test_sim_calibration_map_spans_the_commandable_range() -> None:
    _firmware_or_skip()
    table = _run().doc["table"]
    assert table[0]["force_N"] <= 2.0
    assert table[-1]["force_N"] >= 40.0
    assert all(b["force_N"] > a["force_N"] for a, b in zip(table, table[1:], strict=False))
    # Each point is the simulated unit's true stall force at that PWM: the plant's measured
    # 0.2 N per count over a 0.45 N friction floor (hil_sim/tests/test_plant_transmission.py),
    # less what the winding's warming takes during the run (copper, under 1.5 %).
    for p in table:
        truth = 0.2 * p["pwm_counts"] - 0.45
        assert p["force_N"] == pytest.approx(truth, abs=0.1 + 0.015 * truth), p


def test_sim_calibration_detects_the_friction_floor() -> None:
    _firmware_or_skip()
    fr = _run().doc["friction"]
    # The plant's chain friction is the 0.45 N floor: 2.25 counts of running friction, its
    # static friction ~1.5x that (hil_sim/plant/params.py).
    assert 1 <= fr["pwm_running_counts"] <= 3
    assert fr["pwm_running_counts"] < fr["pwm_breakaway_counts"] <= 6


def test_cli_writes_file_and_plot_and_prints_the_numbers(tmp_path: Path, capsys) -> None:
    _firmware_or_skip()
    out, png = tmp_path / "u.json", tmp_path / "u.png"
    rc = main(["calib", "force", "--sim", "--unit", "u1", "--out", str(out), "--plot", str(png),
               "--pwm", "8,30,120,225"])
    text = capsys.readouterr().out
    assert rc == 0
    assert "N RMS" in text and "simulated time" in text and "read back identical" in text
    assert load_calibration(out, unit="u1")["schema"] == "tfg-calib/1"
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_manual_gauge_typo_readings_are_flagged_point_by_point(tmp_path: Path) -> None:
    _firmware_or_skip()
    from tfg.calib.procedure import run_sim

    typed = "1.2\n-0.5\n5.6\n2.0\n23.5\n31.5\n"  # PWM 8, 12 (negative), 30, 90 (low), ...
    res = run_sim("typed", COARSE, gauge="manual",
                  manual=ManualGauge(io.StringIO(typed), io.StringIO()))
    flags = {p["pwm_counts"]: p["flags"] for p in res.doc["points"]}
    assert flags[12] == ["negative"]
    assert flags[90] == ["decreasing"]
    # The top line (PWM 120 and 160, 0.2 N per count) reaches 45 N at PWM 227.5.
    assert [p["pwm_counts"] for p in res.doc["table"]] == [8, 30, 120, 160, 227]
    assert res.doc["table"][-1]["force_N"] == pytest.approx(44.9, abs=0.01)


def test_cli_without_sim_says_what_is_missing(capsys) -> None:
    assert main(["calib", "force", "--unit", "u1"]) == 2
    assert "host link" in capsys.readouterr().err


def test_cli_manual_gauge_reads_stdin_and_reports_flagged_steps(tmp_path: Path, monkeypatch,
                                                                capsys) -> None:
    _firmware_or_skip()
    import sys

    # 21 N at PWM 90 is a misread (the line through its neighbours gives ~17.6 N).
    monkeypatch.setattr(sys, "stdin", io.StringIO("1.2\n2.0\n5.6\n11.6\n21.0\n23.6\n31.6\n"))
    rc = main(["calib", "force", "--sim", "--unit", "typed", "--gauge", "manual",
               "--out", str(tmp_path / "t.json"), "--pwm", "8,12,30,60,90,120,160"])
    text = capsys.readouterr().out
    assert rc == 0
    assert text.count("gauge reading in N?") == 7
    flagged = [line for line in text.splitlines() if "FLAGGED" in line]
    assert len(flagged) == 1 and "PWM   90" in flagged[0] and "noisy" in flagged[0]


def test_equal_lowest_readings_are_refused_not_a_traceback() -> None:
    _firmware_or_skip()
    from tfg.calib.procedure import run_sim

    with pytest.raises(ValueError, match="no two rising"):
        run_sim("flat", (8, 12, 30), gauge="manual",
                manual=ManualGauge(io.StringIO("1.0\n1.0\n1.0\n"), io.StringIO()))


def test_serial_gauge_reads_the_simulated_hx711_board_through_a_pty() -> None:
    _firmware_or_skip()
    from tfg.calib.procedure import run_sim

    # The board prints grams-force here (as many HX711 sketches do); read back in N.
    res = run_sim("serialunit", COARSE, gauge="serial", gauge_unit="g")
    direct = _run()
    assert res.doc["source"] == "sim/serial"
    assert res.fit.flagged == [] and res.fit.residual_rms_N <= 0.2
    # The same board, the same steps: through the port or read directly, the same map.
    for a, b in zip(res.doc["table"], direct.doc["table"], strict=True):
        assert a["force_N"] == pytest.approx(b["force_N"], abs=0.05)


def test_cli_serial_gauge_port_rules_are_one_line_each(capsys) -> None:
    assert main(["calib", "force", "--unit", "u1", "--gauge", "serial"]) == 2
    assert "--gauge-port" in capsys.readouterr().err
    assert main(["calib", "force", "--sim", "--unit", "u1", "--gauge", "serial",
                 "--gauge-port", "/dev/ttyUSB1"]) == 2
    assert "pseudo-terminal" in capsys.readouterr().err
    assert main(["calib", "force", "--sim", "--unit", "u1", "--gauge-port", "/dev/ttyUSB1"]) == 2
    assert "for --gauge serial" in capsys.readouterr().err


def test_a_step_above_the_firmwares_45_N_pwm_is_refused_before_anything_moves(capsys):
    from tfg.cli.main import main

    assert main(["calib", "force", "--sim", "--unit", "u1", "--pwm", "8,30,120,240"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "240 above the firmware's 45 N PWM (227 counts)" in err[0], err
