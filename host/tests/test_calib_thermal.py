# SPDX-License-Identifier: Apache-2.0
"""`tfg calib thermal`: the drift test per compensation mode, shortened to one minute."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tfg.cli.main import main


def _firmware_or_skip() -> None:
    from hil_sim.lockstep import FirmwareNotBuilt

    try:
        from hil_sim.grip_lockstep import GripFirmware
        GripFirmware()
    except FirmwareNotBuilt as exc:
        pytest.skip(str(exc))


def test_short_drift_test_plots_and_reports_the_three_modes(tmp_path: Path, capsys) -> None:
    _firmware_or_skip()
    png = tmp_path / "drift.png"
    rc = main(["calib", "thermal", "--sim", "--minutes", "1", "--png", str(png), "--json"])
    assert rc == 0
    doc = json.loads(capsys.readouterr().out)
    modes = {m["mode"]: m for m in doc["modes"]}
    assert list(modes) == ["none", "sensor", "model"]
    # The copper warms within the first minute: uncompensated, the force already falls,
    # and the model holds it closest to where it started.
    assert modes["none"]["end_drift_pct"] < -1.5
    assert modes["model"]["max_drift_pct"] < modes["none"]["max_drift_pct"] / 2
    assert modes["model"]["within_limit"] and modes["model"]["limit_pct"] == 2.0
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_text_report_names_each_mode_and_the_paper_figure(tmp_path: Path, capsys) -> None:
    _firmware_or_skip()
    rc = main(["calib", "thermal", "--minutes", "0.2", "--modes", "none,model",
               "--png", str(tmp_path / "d.png")])
    text = capsys.readouterr().out
    assert rc == 0
    assert "none " in text and "model " in text and "sensor " not in text
    assert "paper ~9 %" in text and "max |drift|" in text


def test_a_real_unit_without_a_gauge_is_refused_with_what_it_needs(capsys) -> None:
    assert main(["calib", "thermal", "--port", "/dev/ttyACM0"]) == 2
    err = capsys.readouterr().err
    assert "--gauge serial --gauge-port" in err and "load-cell board" in err
    assert main(["calib", "thermal", "--port", "/dev/ttyACM0", "--gauge", "serial"]) == 2
    assert "needs --gauge-port" in capsys.readouterr().err


def test_unknown_modes_are_refused(capsys) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["calib", "thermal", "--modes", "none,magic"])
    assert exc.value.code == 2
    assert "none, sensor, model" in capsys.readouterr().err


def test_a_gauge_without_a_port_is_refused_not_ignored(capsys) -> None:
    # It used to run the simulated test and ignore the gauge the user meant to read.
    assert main(["calib", "thermal", "--gauge", "serial", "--gauge-port", "/dev/ttyUSB0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--port" in err[0], err
