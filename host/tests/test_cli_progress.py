# SPDX-License-Identifier: Apache-2.0
"""Progress of long jobs: a bar on a terminal, a line per tenth when piped, nothing quiet."""

from __future__ import annotations

import io

from tfg.cli import progress


def test_piped_progress_is_a_line_per_tenth_and_every_item_passes(monkeypatch, capsys):
    monkeypatch.setattr("sys.stderr", io.StringIO())
    assert list(progress.steps(range(20), 20, "grasps")) == list(range(20))
    lines = __import__("sys").stderr.getvalue().splitlines()
    assert lines[0] == "tfg: grasps: 2/20" and lines[-1] == "tfg: grasps: 20/20"
    assert len(lines) == 10


def test_disabled_progress_says_nothing(monkeypatch):
    err = io.StringIO()
    monkeypatch.setattr("sys.stderr", err)
    assert list(progress.steps(iter("abc"), 3, "x", enabled=False)) == ["a", "b", "c"]
    assert err.getvalue() == ""


def test_a_terminal_gets_a_bar(monkeypatch):
    class Tty(io.StringIO):
        def isatty(self):
            return True

    err = Tty()
    monkeypatch.setattr("sys.stderr", err)
    assert list(progress.steps(range(5), 5, "modes")) == list(range(5))
    shown = err.getvalue()
    assert "modes:" in shown and "/5 [" in shown and "|" in shown  # tqdm's bar, with an ETA


def test_a_meter_counts_in_any_steps_and_says_each_tenth_once(monkeypatch):
    err = io.StringIO()
    monkeypatch.setattr("sys.stderr", err)
    meter = progress.Meter(200, "samples", unit="sample")
    for done in (15, 15, 45, 200, 200):  # a trial's samples at a time; repeats change nothing
        meter.to(done)
    assert err.getvalue().splitlines() == ["tfg: samples: 45/200", "tfg: samples: 200/200"]


def test_a_meter_takes_its_bar_off_the_terminal_when_done(monkeypatch):
    class Tty(io.StringIO):
        def isatty(self):
            return True

    err = Tty()
    monkeypatch.setattr("sys.stderr", err)
    meter = progress.Meter(10, "data", unit="sample")
    meter.to(4)
    assert "data:" in err.getvalue() and "/10 [" in err.getvalue()
    shown = len(err.getvalue())
    meter.to(10)  # closed here: what the job prints next starts on a clean line
    cleared = err.getvalue()[shown:]
    assert cleared.endswith("\r")  # the bar line blanked out
