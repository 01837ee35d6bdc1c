# SPDX-License-Identifier: Apache-2.0
"""Tab completion in the shell (argcomplete): what `register-python-argcomplete tfg` asks
the command for, answered in-process and through the real entry point."""

from __future__ import annotations

import io
import os
import subprocess
import sys
from pathlib import Path

import pytest

from tfg.cli import main as cli_main

ROOT = Path(__file__).resolve().parents[2]


def _shell_asks(monkeypatch, line: str) -> None:
    """The environment bash's completion function sets for the words typed so far."""
    monkeypatch.setenv("_ARGCOMPLETE", "1")
    monkeypatch.setenv("_ARGCOMPLETE_IFS", "\n")
    monkeypatch.setenv("COMP_LINE", line)
    monkeypatch.setenv("COMP_POINT", str(len(line)))


def _completions(monkeypatch, line: str) -> list[str]:
    import argcomplete.finders
    from argcomplete import io as arg_io

    # argcomplete's debug stream is fd 9, which under pytest may be the fault handler's.
    monkeypatch.setattr(argcomplete.finders.CompletionFinder, "_init_debug_stream",
                        lambda self: setattr(arg_io, "debug_stream", io.StringIO()))
    _shell_asks(monkeypatch, line)
    out = io.StringIO()
    with pytest.raises(SystemExit) as done:
        cli_main.complete(cli_main.build_parser(), exit_method=sys.exit, output_stream=out)
    assert done.value.code == 0
    return [w.strip() for w in out.getvalue().split("\n") if w.strip()]


def test_a_prefix_completes_to_its_command(monkeypatch):
    assert _completions(monkeypatch, "tfg ca") == ["calib"]


def test_a_command_lists_its_subcommands(monkeypatch):
    words = _completions(monkeypatch, "tfg calib ")
    assert {"force", "show", "default", "thermal", "push", "pull"} <= set(words)


def test_options_complete_too(monkeypatch):
    assert "--port" in _completions(monkeypatch, "tfg monitor --p")


def test_an_ordinary_run_does_not_even_import_argcomplete():
    env = {k: v for k, v in os.environ.items() if k != "_ARGCOMPLETE"}
    probe = ("import sys; from tfg.cli import main as m; m.complete(m.build_parser()); "
             "print('argcomplete' in sys.modules)")
    r = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "False"


def test_the_entry_point_answers_the_shell(tmp_path):
    answer = tmp_path / "completions"
    env = dict(os.environ, _ARGCOMPLETE="1", _ARGCOMPLETE_IFS="\n", COMP_LINE="tfg ser",
               COMP_POINT="7", _ARGCOMPLETE_STDOUT_FILENAME=str(answer))
    r = subprocess.run([sys.executable, "-m", "tfg"], env=env, capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 0, r.stderr
    assert answer.read_text().split() == ["servo"]
    assert "PYTHON_ARGCOMPLETE_OK" in (ROOT / "host/src/tfg/cli/main.py").read_text()[:1024]
