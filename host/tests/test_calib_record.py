# SPDX-License-Identifier: Apache-2.0
"""Calibration files: refused with the reason when unusable; the shipped default is current."""

from __future__ import annotations

import copy
import json
import re
from pathlib import Path

import pytest

from tfg.calib.record import (
    CalibrationError,
    load_calibration,
    save_calibration,
    to_calib_table,
    unit_id_for,
)
from tfg.cli.main import main

REPO = Path(__file__).resolve().parents[2]
DEFAULT_FILE = REPO / "calib" / "default_reference.json"


def _good() -> dict:
    return {
        "schema": "tfg-calib/1", "unit": "u7", "unit_id": unit_id_for("u7"), "calib_id": 1,
        "temp_C": 25.0,
        "friction": {"pwm_breakaway_counts": 9, "pwm_running_counts": 6},
        "geometry": {"pos_open_counts": [200, 200], "travel_um_per_rev": 53407,
                     "width_open_um": 95000},
        "table": [{"pwm_counts": p, "force_N": round(0.1994 * (p - 6), 3)}
                  for p in (8, 20, 80, 160, 240)],
    }


def _write(tmp_path: Path, doc: dict) -> Path:
    return save_calibration(doc, tmp_path / "c.json")


def test_good_file_loads(tmp_path: Path) -> None:
    doc = load_calibration(_write(tmp_path, _good()), unit="u7")
    assert doc["table"][0]["pwm_counts"] == 8


def _bad(mutate):
    doc = copy.deepcopy(_good())
    mutate(doc)
    return doc


@pytest.mark.parametrize("mutate, fragment", [
    (lambda d: d["table"][2].update(force_N=1.0), "not monotone"),
    (lambda d: d["table"][2].update(pwm_counts=20), "not monotone"),
    (lambda d: d["table"][0].update(force_N=2.5), "out of range: first point"),
    (lambda d: d.update(temp_C=120.0), "out of range"),
    (lambda d: d["table"][4].update(force_N=200.0), "out of range: slope"),
    (lambda d: d["friction"].update(pwm_running_counts=20), "out of range"),
    (lambda d: d.update(schema="tfg-calib/2"), "other schema"),
    (lambda d: d.pop("schema"), "other schema"),
    (lambda d: d.update(unit="u8"), "other unit"),
    (lambda d: d.pop("friction"), "malformed"),
])
def test_unusable_file_is_refused_saying_which(tmp_path: Path, mutate, fragment: str) -> None:
    path = _write(tmp_path, _bad(mutate))
    with pytest.raises(CalibrationError, match=fragment):
        load_calibration(path, unit="u7")


def test_any_unit_is_accepted_when_none_is_asked(tmp_path: Path) -> None:
    doc = _bad(lambda d: d.update(unit="u8", unit_id=unit_id_for("u8")))
    assert load_calibration(_write(tmp_path, doc))["unit"] == "u8"


def test_not_json_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "c.json"
    path.write_text("{oops")
    with pytest.raises(CalibrationError, match="not JSON"):
        load_calibration(path)


def test_calib_show_refuses_with_one_line_and_exit_2(tmp_path: Path, capsys) -> None:
    path = _write(tmp_path, _bad(lambda d: d["table"][3].update(force_N=0.5)))
    assert main(["calib", "show", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not monotone" in err[0]


def test_calib_show_prints_a_good_file(tmp_path: Path, capsys) -> None:
    assert main(["calib", "show", str(_write(tmp_path, _good())), "--unit", "u7"]) == 0
    assert "PWM  240" in capsys.readouterr().out


def test_shipped_default_file_is_usable_and_states_assumptions() -> None:
    doc = load_calibration(DEFAULT_FILE)
    assert doc["unit_id"] == 0
    assert len(doc["assumptions"]) >= 5


def test_shipped_default_file_matches_the_firmware_default_table() -> None:
    from hil_sim.lockstep import FirmwareNotBuilt
    from tfg.link.calib_table import CalibTable

    try:
        from hil_sim.grip_lockstep import GripFirmware
        fw_rec = GripFirmware().calib_default()
    except FirmwareNotBuilt as exc:
        pytest.skip(str(exc))
    doc = json.loads(DEFAULT_FILE.read_text())
    assert to_calib_table(doc).encode() == CalibTable.decode(fw_rec).encode(), (
        "calib/default_reference.json is stale: run "
        "`tfg calib default --out calib/default_reference.json`")


@pytest.mark.parametrize("change, says", [
    (lambda d: d.pop("unit"), "unit must be the unit's name"),
    (lambda d: d.update(fit=5), "fit must be an object"),
    (lambda d: d.update(points=7), "points must be a list"),
    (lambda d: d["table"][0].update(pwm_counts="8"), "pwm_counts must be a whole number"),
    (lambda d: d["table"][0].update(pwm_counts=8.7), "pwm_counts must be a whole number"),
    (lambda d: d.update(calib_id=2**40), "calib_id 1099511627776 outside 0..4294967295"),
    (lambda d: d["geometry"].update(travel_um_per_rev=0), "travel_um_per_rev 0 outside"),
    (lambda d: d.update(unit_id=12345), "unit_id 12345 is not unit 'u7'"),
])
def test_one_validator_refuses_what_show_and_push_used_to_let_through(tmp_path, capsys,
                                                                       change, says):
    # show crashed with a traceback on the first three, push truncated or stored the rest.
    from tfg.cli.main import main as tfg

    path = _write(tmp_path, _bad(change))
    with pytest.raises(CalibrationError, match=re.escape(says)):
        load_calibration(path)
    assert tfg(["calib", "show", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and says in err[0], err


def test_a_pulled_file_named_by_its_unit_id_is_valid(tmp_path):
    uid = unit_id_for("u7")
    doc = _bad(lambda d: d.update(unit=f"unit-{uid:08x}"))
    assert load_calibration(_write(tmp_path, doc))["unit_id"] == uid
