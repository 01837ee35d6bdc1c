# SPDX-License-Identifier: Apache-2.0
"""`tfg bench units` shows how far along it is (a unit takes ~10 s), unless --json."""

from __future__ import annotations

import pytest

from tfg.cli.main import main as tfg


@pytest.mark.slow
def test_the_bench_shows_its_units_unless_json(firmware_lib, capsys):
    args = ["bench", "units", "--units", "1", "--sweep-units", "0", "--kinds", "tofu"]
    assert tfg(args) == 0
    assert capsys.readouterr().err.splitlines() == ["tfg: units: 1/1"]
    assert tfg(args + ["--json"]) == 0
    assert "units" not in capsys.readouterr().err
