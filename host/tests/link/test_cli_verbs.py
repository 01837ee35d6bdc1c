# SPDX-License-Identifier: Apache-2.0
"""The everyday verbs against a virtual gripper on a pty: tfg mode, stop, set-force,
clear-faults, reboot. Each must change the gripper as it says, and a refusal is one line."""

from __future__ import annotations

import json

import pytest

from tfg.cli import device_cmd
from tfg.cli.main import main as tfg


def _state(port: str):
    with device_cmd._session(port) as g:
        return g.state()


def test_mode_shows_then_switches_and_back(vg, capsys):
    assert tfg(["mode", "--port", vg.link, "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["mode"] == "FORCE"
    assert tfg(["mode", "position", "--port", vg.link]) == 0
    assert "switched to position; mode position" in capsys.readouterr().out
    assert _state(vg.link).mode == "POSITION"
    # Back to force mode: after a move an operator can always grip and open again.
    assert tfg(["mode", "force", "--port", vg.link]) == 0
    assert _state(vg.link).mode == "FORCE"


def test_an_unknown_mode_is_a_usage_error(vg, capsys):
    with pytest.raises(SystemExit) as exc:
        tfg(["mode", "turbo", "--port", vg.link])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "invalid choice: 'turbo'" in err[0]


def test_set_force_changes_the_target_of_the_grip_in_progress(vg, capsys):
    assert tfg(["grip", "--port", vg.link, "--force", "3", "--timeout", "0.3"]) in (0, 1)
    capsys.readouterr()
    assert tfg(["set-force", "5", "--port", vg.link, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["state"]["target_force_N"] == 5.0
    assert _state(vg.link).target_force_N == 5.0


def test_set_force_while_idle_is_refused_in_one_line(vg, capsys):
    assert tfg(["set-force", "5", "--port", vg.link]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "GRASP_STATE" in err[0], err


def test_stop_holds_where_the_fingers_are(vg, capsys):
    assert tfg(["open", "--port", vg.link, "--width", "90", "--speed", "10", "--no-wait"]) == 0
    capsys.readouterr()
    assert tfg(["stop", "--port", vg.link]) == 0
    assert "stopped, holding" in capsys.readouterr().out
    s = _state(vg.link)
    assert s.grasp_state not in ("OPENING", "CLOSING")


def test_clear_faults_with_none_latched_is_accepted(vg, capsys):
    assert tfg(["clear-faults", "--port", vg.link, "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["state"]["fault_flags"] == 0


def test_reboot_restarts_the_firmware_and_the_gripper_answers_again(vg, capsys):
    assert tfg(["reboot", "--port", vg.link]) == 0
    assert "restarting the firmware" in capsys.readouterr().out
    assert tfg(["info", "--port", vg.link, "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["unit_serial"] == "TFG-SIM-0001"


def test_open_after_a_move_is_never_refused(vg, capsys):
    assert tfg(["move", "60", "--port", vg.link]) == 0
    capsys.readouterr()
    assert _state(vg.link).mode == "POSITION"
    assert tfg(["open", "--port", vg.link, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["state"]["mode"] == "FORCE"
    assert out["state"]["width_mm"] > 90.0


def test_grip_in_position_mode_is_refused_naming_the_true_mode_and_the_way_out(vg, capsys):
    assert tfg(["mode", "position", "--port", vg.link]) == 0
    capsys.readouterr()
    assert tfg(["grip", "--port", vg.link, "--force", "2"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "in POSITION mode" in err[0] and "tfg mode force" in err[0], err


def test_verbose_says_the_handshake_on_stderr_and_quiet_says_nothing(vg, capsys):
    assert tfg(["info", "--port", vg.link]) == 0
    assert capsys.readouterr().err == ""  # by default: results only
    assert tfg(["-v", "info", "--port", vg.link]) == 0
    out = capsys.readouterr()
    assert "tfg: handshake: TFG-SIM-0001, firmware" in out.err
    assert "TF-Gripper on" in out.out  # the result itself stays on stdout
    assert tfg(["-vv", "mode", "force", "--port", vg.link]) == 0
    assert "set_mode applied" in capsys.readouterr().err
    assert tfg(["-q", "set-force", "5", "--port", vg.link]) == 2  # refused: still one line
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "GRASP_STATE" in err[0]
