# SPDX-License-Identifier: Apache-2.0
"""Hostile input to every numeric option of every command: nan, inf, negative and huge values
are refused at the command line with one line on stderr and exit 2 (never a traceback); so
are truncated, binary and wrong-typed files given to every command that reads one. The cases
come from tfg.cli.hostile, which `tfg bench bus-faults --record` also runs."""

from __future__ import annotations

from pathlib import Path

import pytest

from tfg.cli import devices_cmd, hostile
from tfg.cli.main import build_parser
from tfg.cli.main import main as tfg

OPTIONS = hostile.numeric_options()


def test_the_table_covers_the_options_the_issue_names():
    names = {(" ".join(path), a.option_strings[-1] if a.option_strings else a.dest)
             for path, _, a in OPTIONS}
    for want in [("grip", "--force"), ("grip", "--ceiling"), ("grip", "--speed"),
                 ("grip", "--width-hint"), ("move", "--ceiling"), ("move", "--speed"),
                 ("move", "width"), ("open", "--width"), ("monitor", "--rate"),
                 ("nn check", "--max-listed"), ("calib force", "--hold-ms"),
                 ("train force-net", "--lr"), ("servo write", "value")]:
        assert want in names, want


def test_no_option_parses_a_bare_float_or_int():
    for path, p in hostile.commands(build_parser()):
        for action in p._actions:
            if action.choices is None:  # a fixed list of choices bounds an int by itself
                assert action.type not in (float, int), (path, action.option_strings)


@pytest.mark.parametrize("path, p, action", OPTIONS,
                         ids=[" ".join(path) + " " + hostile.option_name(a)
                              for path, _, a in OPTIONS])
def test_hostile_numbers_are_one_line_exit_2(path, p, action):
    lo, hi = action.type.bounds
    tried = 0
    for case in hostile.number_cases():
        if case.command != " ".join(path) or case.target != hostile.option_name(action):
            continue
        tried += 1
        out = hostile.run(case)
        assert out.ok, (case.value, out.exit_code, out.stderr)
        line = out.lines[0]
        assert "error: argument" in line and repr(case.value) in line, line
        assert "--help" in line
    # Every value outside the range was tried (-1 may be fine, e.g. a raw register value).
    assert tried == sum(hostile.out_of_range(v, lo, hi) for v in hostile.HOSTILE_NUMBERS) > 0


def test_the_file_readers_cover_every_command_with_a_file_argument():
    named = {r.command for r in hostile.FILE_READERS}
    assert {"calib show", "calib push", "flash", "nn check", "export", "bench force",
            "bench nn"} <= named


@pytest.fixture(scope="module")
def file_cases(tmp_path_factory) -> list[hostile.Case]:
    return hostile.file_cases(Path(tmp_path_factory.mktemp("hostile_files")))


@pytest.mark.parametrize("reader", range(len(hostile.FILE_READERS)),
                         ids=[r.command for r in hostile.FILE_READERS])
def test_hostile_files_are_one_line_exit_2(reader, file_cases):
    mine = [c for c in file_cases if c.command == hostile.FILE_READERS[reader].command]
    assert [c.value for c in mine] == list(hostile.FILE_KINDS)
    for case in mine:
        out = hostile.run(case)
        assert out.ok, (case.value, out.exit_code, out.stderr)
        assert "tfg: error:" in out.lines[0]


@pytest.mark.parametrize("argv", [
    ["move", "--ceiling", "2"],  # the width missing
    ["move", "10", "--port"],  # --port without a value
    ["flash"],  # no image
    ["nosuchcommand"],
    ["calib", "force", "--unit", "bad name!", "--sim"],
    ["servo", "scan", "--port", "p", "--bauds", "12345"],
])
def test_every_usage_error_is_one_line_with_a_pointer_to_help(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        tfg(argv)
    assert exc.value.code == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "error:" in lines[0] and "--help" in lines[0], lines


def test_tfg_port_names_the_gripper_when_port_is_not_given(monkeypatch, capsys):
    monkeypatch.setenv("TFG_PORT", "/dev/tfg-from-env")
    assert tfg(["info"]) == 2  # the port from the environment was used: it is not there
    assert "/dev/tfg-from-env: no such port" in capsys.readouterr().err
    monkeypatch.delenv("TFG_PORT")
    monkeypatch.setattr(devices_cmd, "candidate_ports", lambda extra=None: [])
    assert tfg(["info"]) == 2  # none plugged in: says how to name one
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--port" in err and "TFG_PORT" in err


def test_the_one_gripper_plugged_in_is_found_without_port(monkeypatch, capsys):
    monkeypatch.delenv("TFG_PORT", raising=False)
    one = [{"port": "/dev/tfg-plugged-in"}]
    monkeypatch.setattr(devices_cmd, "candidate_ports", lambda extra=None: one)
    assert tfg(["info"]) == 2  # it was used: the path is not there
    assert "/dev/tfg-plugged-in: no such port" in capsys.readouterr().err
    two = [{"port": "/dev/ttyACM0"}, {"port": "/dev/ttyACM1"}]
    monkeypatch.setattr(devices_cmd, "candidate_ports", lambda extra=None: two)
    assert tfg(["monitor"]) == 2
    err = capsys.readouterr().err
    assert "2 TF-Grippers plugged in (/dev/ttyACM0, /dev/ttyACM1)" in err
