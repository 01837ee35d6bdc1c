# SPDX-License-Identifier: Apache-2.0
"""Hostile input to every numeric option of every command: nan, inf, negative and huge values
are refused at the command line with one line on stderr and exit 2 (never a traceback)."""

from __future__ import annotations

import argparse
import math

import pytest

from tfg.cli import devices_cmd
from tfg.cli.main import build_parser
from tfg.cli.main import main as tfg

HOSTILE = ("nan", "inf", "-inf", "1e999", "-1e999", "1e308", "-1", "99999999999999999999999")


def _commands(parser: argparse.ArgumentParser, path: tuple[str, ...] = ()):
    """(command words, its parser) for every leaf command."""
    subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not subs:
        yield path, parser
        return
    for name, child in subs[0].choices.items():
        yield from _commands(child, path + (name,))


def _numeric_options():
    for path, p in _commands(build_parser()):
        for action in p._actions:
            if hasattr(action.type, "bounds"):
                yield path, p, action


OPTIONS = list(_numeric_options())


def _argv(path, p, action, value: str) -> list[str]:
    if action.option_strings:
        return [*path, f"{action.option_strings[-1]}={value}"]
    positionals = [a for a in p._actions if not a.option_strings]
    before = ["X"] * positionals.index(action)  # placeholders for earlier positionals
    return [*path, "--", *before, value]


def _refused(value: str, lo: float, hi: float) -> bool:
    try:
        v = float(value)
    except ValueError:
        return True
    return not math.isfinite(v) or not lo <= v <= hi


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
    for path, p in _commands(build_parser()):
        for action in p._actions:
            if action.choices is None:  # a fixed list of choices bounds an int by itself
                assert action.type not in (float, int), (path, action.option_strings)


@pytest.mark.parametrize("path, p, action", OPTIONS,
                         ids=[" ".join(path) + " " + (a.option_strings or [a.dest])[-1]
                              for path, _, a in OPTIONS])
def test_hostile_numbers_are_one_line_exit_2(path, p, action, capsys):
    lo, hi = action.type.bounds
    for value in HOSTILE:
        if not _refused(value, lo, hi):
            continue  # e.g. -1 for a raw register value, which may be negative
        with pytest.raises(SystemExit) as exc:
            tfg(_argv(path, p, action, value))
        err = capsys.readouterr().err
        assert exc.value.code == 2, (value, err)
        lines = err.strip().splitlines()
        assert len(lines) == 1 and "Traceback" not in err, (value, err)
        assert "error: argument" in lines[0] and repr(value) in lines[0], lines[0]
        assert "--help" in lines[0]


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
