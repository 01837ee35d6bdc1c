# SPDX-License-Identifier: Apache-2.0
"""`tfg bench bus-faults --record` writes the reliability file itself: the fault-rate sweep
and the hostile-input table as JSON with machine, commit and command, and the Markdown made
from that JSON."""

from __future__ import annotations

import json
import sys

import pytest

from tfg.cli import bench_reliability, hostile
from tfg.cli.main import main as tfg


@pytest.mark.slow
def test_record_writes_the_sweep_and_the_hostile_table(firmware_lib, tmp_path, monkeypatch,
                                                       capsys):
    monkeypatch.setattr(bench_reliability, "SWEEP_P_FAULT", (0.0, 0.4))
    out = tmp_path / "reliability.json"
    argv = ["-q", "bench", "bus-faults", "--cycles", "300", "--record", str(out)]
    monkeypatch.setattr(sys, "argv", ["tfg", *argv])  # what the record names as its command
    assert tfg(argv) == 0
    body = json.loads(out.read_text())
    assert body["format"] == "tfg-reliability/1"
    assert {"host", "commit", "cpus"} <= set(body["machine"])
    assert body["command"] == "tfg " + " ".join(argv)
    rows = body["bus_faults"]
    assert [r["p_fault"] for r in rows] == [0.0, 0.4]
    assert rows[0]["faults"] == 0 and rows[1]["faults"] > 50
    assert all(r["cycles"] == 300 and r["unreported_faults"] == 0 for r in rows)
    cases = body["hostile_input"]
    assert len(cases) == len(hostile.number_cases()) + 3 * len(hostile.FILE_READERS)
    assert all(c["ok"] and c["exit"] == 2 and c["stderr_lines"] == 1 for c in cases)
    md = out.with_suffix(".md").read_text()
    assert md == bench_reliability.markdown(body)  # the page is made from the JSON alone
    assert f"| 0.4 | 300 | {rows[1]['faults']} |" in md
    assert f"{len(cases)} of {len(cases)}" in md
    assert "wrote" in capsys.readouterr().out


def test_markdown_lists_a_case_that_was_not_refused_properly():
    body = {"command": "tfg bench bus-faults --record x.json",
            "machine": {"host": "h", "cpus": 2, "commit": "abc"}, "bus_faults": [],
            "hostile_input": [{"command": "grip", "target": "--force", "value": "nan",
                               "exit": 1, "stderr_lines": 3, "ok": False,
                               "message": "Traceback (most recent call last):"}]}
    md = bench_reliability.markdown(body)
    assert "Refused in one line with exit 2: 0 of 1." in md
    assert "| grip | --force | nan | 1 | 3 | Traceback" in md
